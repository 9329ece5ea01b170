#pragma once
// `portal+adaptive`: the learned density of Algorithm 2 over the portal parametrisation, so a
// correct marking and the learning multiply. A bin is (direction region, portal triangle);
// within it the learned quadtree is over the triangle itself (the unit square that
// Portals::sample_point maps onto it). Directions in a sky region follow g |v·n_t| exactly
// (rejection against the region's largest |v·n_t|, normalised by the exact fluxes of
// PortalSkyFlux); lines through N portals are accepted with probability 1/N, as in `portal`.
// Mixed with `portal` (itself mixed with `uniform`) and with `adaptive` over the whole
// scene, so any marking stays unbiased, and light that reaches the portals only after a
// bounce outside (sunlit ground, reveals) or enters through unmarked openings is learned by
// `adaptive` instead of being left to a few `uniform` rays with large weights. Each learned
// part learns from every ray, weighted by the probability that it drew the ray, so that a
// cell's rays count in expectation as many as the part's own draws there and its mean is, in
// expectation, the one its own rays give. Without portals (no portal faces, and no glass panes
// standing in for them) it is `adaptive`.
#include <array>
#include <memory>

#include "emission/adaptive_emission.h"
#include "emission/direction_regions.h"
#include "emission/emission_strategy.h"
#include "emission/learned_density.h"
#include "emission/mixture_share.h"
#include "emission/portal_emission.h"

namespace fenestra {

class PortalAdaptiveEmission : public EmissionStrategy {
  public:
    static constexpr double kDefaultDefensive = 0.2;  // share of the rest emitted by `portal`
    // The share of rays emitted by `adaptive` is chosen from the rays (MixtureShare), between
    // three tenths and nine tenths, because the best share differs by scene. On the tagged
    // house half or more of the region's error was light reflected in through a window after
    // one bounce outside, which only `adaptive` emits (20 s, 4 seeds: RMS 245 with a quarter,
    // 126 with half, 106 with three quarters); it moves to 0.8-0.9 there after the first pass
    // (which, like every start, is at the least). The estimate cannot weigh rare heavy rays it
    // has not met, and the least share bounds their weight: on the inner room the heavy seeds'
    // worst rays were sunlight reflected by the ground into the window, drawn while the share
    // sat at a tenth, with some 800 times a typical ray's weight (one carried 95% of a seed's
    // Σ y² in the region). With three tenths the least: RMS 0.489 against 0.626 (20 s, 12
    // seeds; worst seed 0.71 against 1.12); starting at half instead, with a tenth the least,
    // one seed of 12 read 14.6 (295 passes; session 35). Half was the least until session 24,
    // a tenth until 35.
    static constexpr double kLeastAdaptiveShare = 0.3, kMostAdaptiveShare = 0.9;
    // What drawing and weighing one ray costs, in rays traced (the cost MixtureShare weighs):
    // a ray took 1.0 µs plus 0.086 µs per ray it traced on the inner room, 1.4 µs plus 0.17 µs
    // on the tagged house (one thread, shares of a tenth and nine tenths).
    static constexpr double kDrawCost = 10;

    // `openings`: as for PortalEmission.
    PortalAdaptiveEmission(const LightSources& sources, double defensive,
                           std::shared_ptr<const Portals> openings);
    std::string name() const override { return "portal+adaptive"; }
    EmittedRay sample(Rng& rng) const override;
    double density(const EmittedRay& ray) const override;
    void feedback(const EmittedRay& ray, const RayOutcome& outcome) override;
    bool learns() const override { return true; }
    void end_pass() override;
    std::vector<std::string> warnings() const override;
    const Portals* portals() const { return portal_.portals(); }
    std::vector<std::pair<std::string, double>> state() const override;

  private:
    int bin(int region, uint32_t triangle) const {
        return region * static_cast<int>(triangles_) + static_cast<int>(triangle);
    }
    // The learned through-portals leaves of a line's first two crossings (kNoLeaf for none):
    // the cells it teaches. Crossings come sorted by triangle, so a hull's face other than its
    // lowest-numbered one would never learn from the lines through it if only the first did.
    using Leaves = std::array<uint32_t, 2>;
    Leaves through_portals_leaves(const EmittedRay& ray,
                                  const std::vector<PortalCrossing>& crossings) const;
    // Learned density of a daylight line, given the portal crossings it makes and the leaves
    // of the first two.
    double learned_density(const EmittedRay& ray, const std::vector<PortalCrossing>& crossings,
                           const Leaves& leaves) const;
    // The density of the part that emits through the portals: `portal` and the learned one.
    // The whole strategy's density from the adaptive part's and the crossings.
    double mixture(const EmittedRay& ray, double adaptive_density,
                   const std::vector<PortalCrossing>& crossings, const Leaves& leaves) const;
    double through_portals_density(const EmittedRay& ray,
                                   const std::vector<PortalCrossing>& crossings,
                                   const Leaves& leaves) const;
    // Sets the ray's flux, first_part_probability and second_cells from the mixture.
    void weigh(EmittedRay& ray, double adaptive_density,
               const std::vector<PortalCrossing>& crossings) const;
    EmittedRay propose_learned(Rng& rng) const;
    EmittedRay sample_through_portals(Rng& rng) const;

    const LightSources& sources_;
    PortalEmission portal_;
    std::unique_ptr<AdaptiveEmission> adaptive_;  // alone when nothing is marked
    double defensive_;
    std::size_t triangles_ = 0;
    DirectionRegions regions_;
    std::vector<double> region_flux_;   // [region * planes + plane]: ∫_region g |v·n_p| dω
    std::vector<double> region_bound_;  // [region * planes + plane]: max |v·n_p| over the region
    std::unique_ptr<LearnedDensity> learned_;
    MixtureShare adaptive_share_{kLeastAdaptiveShare, kMostAdaptiveShare, 0.1};
};

}  // namespace fenestra
