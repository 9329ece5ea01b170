#include "emission/adaptive_emission.h"

#include "math/frame.h"

namespace fenestra {
namespace {

std::vector<double> region_weights(const DirectionRegions& regions) {
    std::vector<double> w;
    for (int r = 0; r < regions.count(); ++r) w.push_back(regions.radiance_integral(r));
    return w;
}

}  // namespace

AdaptiveEmission::AdaptiveEmission(const LightSources& sources, double defensive,
                                   LearnedDensity::Settings settings)
    : sources_(sources),
      base_(sources),
      defensive_(defensive),
      regions_(sources, kThetaRegions, kPhiRegions),
      learned_(region_weights(regions_), settings) {}

std::pair<double, double> AdaptiveEmission::square_point(const EmittedRay& ray) const {
    const Frame frame(-ray.direction);
    const Vec3 offset = ray.origin - sources_.scene().center();
    const double inv = 1.0 / sources_.disk_radius();
    return {dot(offset, frame.s) * inv, dot(offset, frame.t) * inv};
}

double AdaptiveEmission::learned_density(const EmittedRay& ray) const {
    const Vec3 v = -ray.direction;
    const int r = regions_.region_of(ray.source, v);
    if (r < 0) return 0.0;
    const auto [x, y] = square_point(ray);
    // p(v | region) x the learned density of (region, point) per unit area of the square,
    // whose unit area stands for R².
    const double radius = sources_.disk_radius();
    return regions_.density(r, v) * learned_.density(r, learned_.leaf(r, x, y)) / (radius * radius);
}

double AdaptiveEmission::density(const EmittedRay& ray) const {
    if (!learned_.learned() || ray.source == Source::Surface) return base_.density(ray);
    const double daylight =
        base_.source_probability(Source::Sky) + base_.source_probability(Source::Sun);
    return defensive_ * base_.density(ray) + (1 - defensive_) * daylight * learned_density(ray);
}

EmittedRay AdaptiveEmission::sample(Rng& rng) const {
    EmittedRay ray;
    const double p_sky = base_.source_probability(Source::Sky),
                 p_sun = base_.source_probability(Source::Sun);
    const double u = rng.uniform();
    if (!learned_.learned()) {
        ray = base_.sample(rng);
    } else if (u >= p_sky + p_sun) {
        ray = base_.sample_source(Source::Surface, rng);
    } else if (rng.uniform() < defensive_) {
        ray = base_.sample_source(u < p_sky ? Source::Sky : Source::Sun, rng);
    } else {
        const LearnedDensity::Draw d = learned_.sample(rng);
        const DirectionRegions::Draw dir = regions_.sample(d.bin, rng);
        ray.source = d.bin == regions_.sun_region() ? Source::Sun : Source::Sky;
        ray.radiance = Rgb(dir.luminance);
        const Frame frame(dir.v);
        const double radius = sources_.disk_radius();
        ray.origin = sources_.scene().center() + (frame.s * d.x + frame.t * d.y) * radius +
                     dir.v * (2 * radius);
        ray.direction = -dir.v;
    }
    ray.cell = LearnedDensity::kNoLeaf;
    if (ray.source == Source::Surface) return ray;  // the base's own weight
    const int r = regions_.region_of(ray.source, -ray.direction);
    if (r >= 0) {
        const auto [x, y] = square_point(ray);
        ray.cell = learned_.leaf(r, x, y);
    }
    const double m = density(ray);
    ray.flux = m > 0 ? ray.radiance / m : Rgb();
    return ray;
}

std::vector<std::pair<std::string, double>> AdaptiveEmission::state() const {
    return {{"cells", static_cast<double>(learned_.leaf_count())},
            {"cells_with_data", static_cast<double>(learned_.leaves_with_data())},
            {"memory_bytes", static_cast<double>(learned_.memory_bytes())},
            {"memory_bound_bytes", static_cast<double>(learned_.settings().memory_bytes)},
            {"learned", learned_.learned() ? 1.0 : 0.0}};
}

}  // namespace fenestra
