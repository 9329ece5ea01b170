#pragma once
// `adaptive`: Algorithm 2 of METHOD.md. Learns Q(x, v) = <Σ_P A_P²> over ray origin x and
// direction v while rendering and emits daylight with density (7), p* ∝ g sqrt(Q) (made
// robust as LearnedDensity explains), mixed by a defensive fraction with an unguided density
// (`uniform`'s directions, origins over the scene box's silhouette: BoxSilhouette, and with the
// openings known, half of them over their box's). A bin is a direction region (30° x 45° of sky, or
// the sun); within it, positions across the direction on the disk's square are a quadtree. Regions
// are coarse on purpose: a window straddling leaves of a finer region is learned from too few rays,
// and the leaves that have not yet seen its rare light leave it to a few defensive rays with large
// weights (measured on `house`: 10° regions were worse than `uniform` at equal time, 30° x 45°
// about 2x better in RMS).
#include <optional>

#include "emission/box_silhouette.h"
#include "emission/direction_regions.h"
#include "emission/emission_strategy.h"
#include "emission/learned_density.h"
#include "emission/portals.h"
#include "emission/uniform_emission.h"

namespace fenestra {

class AdaptiveEmission : public EmissionStrategy {
  public:
    // Issue 4's default. With the defensive rays over the box's silhouette, 0.2 measured
    // better than practical path guiding's 0.5 (20 s, 4 seeds, RMS: house 92 -> 85, snow
    // 172 -> 162, inner room 1.68 -> 1.28); before it, 0.2 was 2x worse in variance on
    // `house`, whose defensive rays then mostly missed.
    static constexpr double kDefaultDefensive = 0.2;
    static constexpr int kThetaRegions = 3, kPhiRegions = 8;
    // With `openings` (the glass panes standing in for them, emission_factory's openings_for),
    // this share of the defensive rays has its origins over the silhouette of the openings' box,
    // grown by kOpeningsMargin (within the scene's box), instead of the scene box's. On a house
    // on a 300 m ground, a defensive ray through a window carried ~3000 times a learned one's
    // flux, and a few of them held most of the region's error (20 s, 8 seeds: snow RMS 257 ->
    // 173, house 174 -> 115, inner room 4 seeds 0.568 -> 0.577).
    static constexpr double kOpeningsShare = 0.5, kOpeningsMargin = 0.5;

    AdaptiveEmission(const LightSources& sources, double defensive,
                     LearnedDensity::Settings settings = {}, const Portals* openings = nullptr);
    std::string name() const override { return "adaptive"; }
    EmittedRay sample(Rng& rng) const override;
    double density(const EmittedRay& ray) const override;
    // A ray and its density here, for strategies that mix this one in. A daylight ray's flux
    // is not set yet (sample() sets it); an emitting surface's is the base's own.
    struct Drawn {
        EmittedRay ray;
        double density;
    };
    Drawn draw(Rng& rng) const;
    // The leaf that holds a ray here (LearnedDensity::kNoLeaf for none) and its density: for
    // mixtures whose other parts' rays teach this one.
    struct Located {
        uint32_t leaf;
        double density;
    };
    Located locate(const EmittedRay& ray) const;
    void feedback(const EmittedRay& ray, const RayOutcome& outcome) override {
        learned_.record(ray.cell, outcome.sum_a2);
    }
    // Feedback for a ray that this strategy drew with probability `weight` (LearnedDensity).
    void feedback(const EmittedRay& ray, const RayOutcome& outcome, double weight) {
        learned_.record(ray.cell, outcome.sum_a2, weight);
    }
    bool learns() const override { return true; }
    void end_pass() override { learned_.update(); }
    std::vector<std::pair<std::string, double>> state() const override;

  private:
    // Position of a daylight ray across its direction, in the square [-1, 1]² of the disk.
    std::pair<double, double> square_point(const EmittedRay& ray) const;
    // The defensive share's density of a daylight ray: `uniform`'s directions, with origins
    // uniform over the silhouette of the scene's box instead of the disk (0 off it), and over
    // the openings' box for their share.
    double defensive_density(const EmittedRay& ray) const;
    // The same for the line through `point` along `toward_source`, from its density under
    // `uniform`.
    double defensive_density(Vec3 point, Vec3 toward_source, double uniform_density) const;
    // The density (per projected area x solid angle) from the defensive density of the ray and
    // where the learned part would draw it: region (-1: nowhere), leaf, p(v | region).
    double mixture(double base, int region, uint32_t leaf, double direction) const;
    // Of the defensive rays, the share over openings_box_.
    double openings_share() const { return openings_box_ ? kOpeningsShare : 0.0; }

    const LightSources& sources_;
    UniformEmission base_;
    BoxSilhouette silhouette_;
    std::optional<BoxSilhouette> openings_box_;
    double defensive_;
    DirectionRegions regions_;
    LearnedDensity learned_;
};

}  // namespace fenestra
