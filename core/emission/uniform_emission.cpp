#include "emission/uniform_emission.h"

namespace fenestra {

UniformEmission::UniformEmission(const LightSources& sources)
    : sources_(sources),
      source_choice_({sources.sky_flux(), sources.sun_flux(), sources.surface_flux()}) {
    if (source_choice_.pmf(0) > 0) sky_flux_scale_ = sources_.disk_area() / source_choice_.pmf(0);
    if (source_choice_.pmf(1) > 0) {
        const Sun& sun = *sources_.sun();
        sun_flux_ = sun.normal_illuminance() * sources_.disk_area() / source_choice_.pmf(1);
        sun_luminance_ = sun.luminance();
    }
}

// source_choice_.sample(u) by two comparisons: an empty bin's range is empty, and the last
// edge is 1.
Source UniformEmission::source_for(double u) const {
    return static_cast<Source>((u >= source_choice_.cdf(1)) + (u >= source_choice_.cdf(2)));
}

EmittedRay UniformEmission::sample(Rng& rng) const {
    return sample_source(source_for(rng.uniform()), rng);
}

// Each ray's source drawn as sample() draws it, then the rays made source by source: given the
// counts, the rays of a source are independent draws from it, so the batch is n independent
// rays in another order.
void UniformEmission::sample_batch(Rng& rng, EmittedRay* rays, int n) const {
    int count[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) ++count[static_cast<int>(source_for(rng.uniform()))];
    int k = 0;
    for (int source = 0; source < 3; ++source)
        for (int i = 0; i < count[source]; ++i)
            rays[k++] = sample_source(static_cast<Source>(source), rng);
}

EmittedRay UniformEmission::sample_source(Source source, Rng& rng) const {
    if (source == Source::Surface) return sources_.sample_surface(rng, source_choice_.pmf(2));
    return sample_daylight(source, rng);
}

// One named result and one return, so that the ray is built in place (a copy through the
// stack stalled on store forwarding).
EmittedRay UniformEmission::sample_daylight(Source source, Rng& rng) const {
    EmittedRay ray;
    ray.source = source;
    Vec3 v;
    if (source == Source::Sky) {
        const int cell = static_cast<int>(sources_.sky_cells().sample(rng.uniform()));
        const Sky::Direction d = sources_.sky()->sample_in_cell(cell, rng.uniform(), rng.uniform());
        v = d.v;
        ray.cell = static_cast<uint32_t>(cell);
        ray.radiance = Rgb(d.luminance);
        // g/p per unit projected area of the disk, times the disk's area.
        ray.flux = Rgb(d.luminance * sources_.sky_cell_inverse_density(cell) * sky_flux_scale_);
    } else {
        v = sources_.sun()->sample(rng.uniform(), rng.uniform());
        ray.radiance = Rgb(sun_luminance_);
        ray.flux = Rgb(sun_flux_);
    }
    ray.direction = -v;
    ray.origin = sources_.disk_point(v, rng);
    return ray;
}

double UniformEmission::density(const EmittedRay& ray) const {
    if (ray.source == Source::Surface) return sources_.surface_density(ray, source_choice_.pmf(2));
    const Vec3 v = -ray.direction;
    if (sources_.offset_from_center(ray.origin, v) > sources_.disk_radius()) return 0.0;
    if (ray.source == Source::Sky) {
        const int cell = sources_.sky()->cell_of(v);
        return cell < 0 ? 0.0 : daylight_density(Source::Sky, cell);
    }
    return sources_.sun()->contains(v) ? daylight_density(Source::Sun, 0) : 0.0;
}

double UniformEmission::daylight_density(Source source, int sky_cell) const {
    const double per_area = 1.0 / sources_.disk_area();
    if (source == Source::Sky)
        return source_choice_.pmf(0) * sources_.sky_cells().pmf(sky_cell) /
               sources_.sky()->cell_solid_angle(sky_cell) * per_area;
    return source_choice_.pmf(1) / sources_.sun()->solid_angle() * per_area;
}

}  // namespace fenestra
