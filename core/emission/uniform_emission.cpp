#include "emission/uniform_emission.h"

#include <algorithm>
#include <initializer_list>

#include "math/sampling.h"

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
    for (Source source : {Source::Sky, Source::Sun})
        for (int left = count[static_cast<int>(source)]; left > 0; left -= kBatch) {
            const int m = std::min(left, kBatch);
            sample_daylight<kBatch>(source, rng, rays, m);
            rays += m;
        }
    for (int i = 0; i < count[2]; ++i)
        *rays++ = sources_.sample_surface(rng, source_choice_.pmf(2));
}

EmittedRay UniformEmission::sample_source(Source source, Rng& rng) const {
    if (source == Source::Surface) return sources_.sample_surface(rng, source_choice_.pmf(2));
    EmittedRay ray;
    sample_daylight<1>(source, rng, &ray, 1);
    return ray;
}

template <int Capacity>
void UniformEmission::sample_daylight(Source source, Rng& rng, EmittedRay* rays, int n) const {
    if (source == Source::Sky) {
        int cells[Capacity];
        double u[Capacity][2];
        for (int i = 0; i < n; ++i) {
            cells[i] = static_cast<int>(sources_.sky_cells().sample(rng.uniform()));
            u[i][0] = rng.uniform();
            u[i][1] = rng.uniform();
        }
        for (int i = 0; i < n; ++i) {
            const int cell = cells[i];
            const Sky::Direction d = sources_.sky()->sample_in_cell(cell, u[i][0], u[i][1]);
            // g/p per unit projected area of the disk, times the disk's area.
            const double flux =
                d.luminance * sources_.sky_cell_inverse_density(cell) * sky_flux_scale_;
            // Every field written (the caller's buffer holds old rays), the origin below: not
            // `EmittedRay{}` and then the fields, whose zeroing was a sixth of this function.
            rays[i] = {{},          -d.v,   Rgb(flux), Rgb(d.luminance),
                       Source::Sky, 0,      0,         static_cast<uint32_t>(cell),
                       0.0f,        kNoCell};
        }
    } else {
        Vec3 disc[Capacity];
        sample_disk(rng, disc, n);
        for (int i = 0; i < n; ++i)
            rays[i] = {{},
                       -sources_.sun()->sample(disc[i]),
                       Rgb(sun_flux_),
                       Rgb(sun_luminance_),
                       Source::Sun,
                       0,
                       0,
                       0,
                       0.0f,
                       kNoCell};
    }
    Vec3 disk[Capacity];
    sample_disk(rng, disk, n);
    for (int i = 0; i < n; ++i) rays[i].origin = sources_.disk_point(-rays[i].direction, disk[i]);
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
