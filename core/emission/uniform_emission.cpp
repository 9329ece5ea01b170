#include "emission/uniform_emission.h"

namespace fenestra {

UniformEmission::UniformEmission(const LightSources& sources)
    : sources_(sources),
      source_choice_({sources.sky_flux(), sources.sun_flux(), sources.surface_flux()}) {}

EmittedRay UniformEmission::sample(Rng& rng) const {
    return sample_source(static_cast<Source>(source_choice_.sample(rng.uniform())), rng);
}

EmittedRay UniformEmission::sample_source(Source source, Rng& rng) const {
    if (source == Source::Surface) return sources_.sample_surface(rng, source_choice_.pmf(2));
    EmittedRay ray;
    ray.source = source;
    Vec3 v;
    double radiance_over_pdf;  // per unit projected area of the disk
    double sky_radiance = 0;
    if (source == Source::Sky) {
        const Sky& sky = *sources_.sky();
        int cell = static_cast<int>(sources_.sky_cells().sample(rng.uniform()));
        Sky::Direction d = sky.sample_in_cell(cell, rng.uniform(), rng.uniform());
        v = d.v;
        sky_radiance = d.luminance;
        ray.cell = static_cast<uint32_t>(cell);
        radiance_over_pdf = d.luminance * sky.cell_solid_angle(cell) /
                            (source_choice_.pmf(0) * sources_.sky_cells().pmf(cell));
    } else {
        const Sun& sun = *sources_.sun();
        v = sun.sample(rng.uniform(), rng.uniform());
        radiance_over_pdf = sun.normal_illuminance() / source_choice_.pmf(1);
    }
    ray.direction = -v;
    ray.origin = sources_.disk_point(v, rng);
    ray.radiance = Rgb(source == Source::Sky ? sky_radiance : sources_.sun()->luminance());
    ray.flux = Rgb(radiance_over_pdf * sources_.disk_area());
    return ray;
}

double UniformEmission::density(const EmittedRay& ray) const {
    if (ray.source == Source::Surface) return sources_.surface_density(ray, source_choice_.pmf(2));
    const Vec3 v = -ray.direction;
    if (sources_.offset_from_center(ray.origin, v) > sources_.disk_radius()) return 0.0;
    const double per_area = 1.0 / sources_.disk_area();
    if (ray.source == Source::Sky) {
        const Sky& sky = *sources_.sky();
        int cell = sky.cell_of(v);
        if (cell < 0) return 0.0;
        return source_choice_.pmf(0) * sources_.sky_cells().pmf(cell) / sky.cell_solid_angle(cell) *
               per_area;
    }
    const Sun& sun = *sources_.sun();
    return sun.contains(v) ? source_choice_.pmf(1) / sun.solid_angle() * per_area : 0.0;
}

}  // namespace fenestra
