#pragma once
// `adaptive`: Algorithm 2 of METHOD.md. Learns Q(x, v) = <Σ_P A_P²> over ray origin x and
// direction v while rendering and emits daylight with density (7), p* ∝ g sqrt(Q), mixed with
// `uniform` by a defensive fraction. A bin is a direction region (about 10° of sky, or the
// sun); within it, positions across the direction on the disk's square are a quadtree.
#include "emission/direction_regions.h"
#include "emission/emission_strategy.h"
#include "emission/learned_density.h"
#include "emission/uniform_emission.h"

namespace fenestra {

class AdaptiveEmission : public EmissionStrategy {
  public:
    static constexpr double kDefaultDefensive = 0.2;
    static constexpr int kThetaRegions = 9, kPhiRegions = 36;

    AdaptiveEmission(const LightSources& sources, double defensive,
                     LearnedDensity::Settings settings = {});
    std::string name() const override { return "adaptive"; }
    EmittedRay sample(Rng& rng) const override;
    double density(const EmittedRay& ray) const override;
    void feedback(const EmittedRay& ray, double sum_a2) override {
        learned_.record(ray.cell, sum_a2);
    }
    void end_pass() override { learned_.update(); }
    std::vector<std::pair<std::string, double>> state() const override;

  private:
    // Position of a daylight ray across its direction, in the square [-1, 1]² of the disk.
    std::pair<double, double> square_point(const EmittedRay& ray) const;
    double learned_density(const EmittedRay& ray) const;  // per projected area x solid angle

    const LightSources& sources_;
    UniformEmission base_;
    double defensive_;
    DirectionRegions regions_;
    LearnedDensity learned_;
};

}  // namespace fenestra
