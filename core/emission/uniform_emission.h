#pragma once
// `uniform`: no optimisation. Each source is chosen in proportion to its flux; daylight
// directions follow the sky table and the sun disc, origins are uniform on the disk that
// covers the scene; emitting surfaces emit by area and luminance, cosine-weighted.
#include "emission/emission_strategy.h"
#include "emission/light_sources.h"

namespace fenestra {

class UniformEmission : public EmissionStrategy {
  public:
    explicit UniformEmission(const LightSources& sources);
    std::string name() const override { return "uniform"; }
    EmittedRay sample(Rng& rng) const override;
    double density(const EmittedRay& ray) const override;

  private:
    const LightSources& sources_;
    Distribution1D source_choice_;  // sky, sun, surfaces
};

}  // namespace fenestra
