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
    int batch_size() const override { return kBatch; }
    void sample_batch(Rng& rng, EmittedRay* rays, int n) const override;
    double density(const EmittedRay& ray) const override;
    // One source's own sampling, for strategies that mix with this one per source.
    EmittedRay sample_source(Source source, Rng& rng) const;
    double source_probability(Source source) const {
        return source_choice_.pmf(static_cast<std::size_t>(source));
    }
    // density() of a daylight ray known to start on the disk, in sky cell `sky_cell` (unused
    // for the sun) or inside the sun's disc: no lookups, for rays drawn just now.
    double daylight_density(Source source, int sky_cell) const;

  private:
    // Rays drawn source by source: long enough runs that the sky-or-sun branch, a ~16 ns
    // misprediction per ray when drawn one at a time, predicts.
    static constexpr int kBatch = 64;
    Source source_for(double u) const;  // the source a uniform number u chooses
    // n <= Capacity rays of the sky or the sun, drawn in sweeps (every ray's cell and
    // uniforms, then every direction and flux, then every origin), so that neighbouring rays'
    // independent arithmetic overlaps instead of waiting on one ray's chain of lookups.
    // Capacity sizes the scratch arrays, which are zeroed on every call: 1 for a single ray.
    template <int Capacity>
    void sample_daylight(Source source, Rng& rng, EmittedRay* rays, int n) const;

    const LightSources& sources_;
    Distribution1D source_choice_;  // sky, sun, surfaces
    // Per-ray constants, so that a ray costs no divisions: the flux of a sun ray, and what a
    // sky ray's luminance times its cell's inverse density is multiplied by for its flux.
    double sun_flux_ = 0, sun_luminance_ = 0, sky_flux_scale_ = 0;
};

}  // namespace fenestra
