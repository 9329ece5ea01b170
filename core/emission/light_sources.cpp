#include "emission/light_sources.h"

#include "math/frame.h"
#include "math/sampling.h"

namespace fenestra {

LightSources::LightSources(const Scene& scene, const std::optional<Sky>& sky,
                           const std::optional<Sun>& sun)
    : scene_(scene), sky_(sky), sun_(sun), disk_radius_(scene.radius() * 1.001) {
    if (sky_) {
        sky_cells_ = AliasTable(sky_->cell_flux());
        for (int c = 0; c < sky_->cell_count(); ++c)
            sky_inverse_density_.push_back(
                sky_cells_.pmf(c) > 0 ? sky_->cell_solid_angle(c) / sky_cells_.pmf(c) : 0.0);
        sky_flux_ = sky_->total_radiance_integral() * disk_area();
    }
    if (sun_) sun_flux_ = sun_->normal_illuminance() * disk_area();
    std::vector<double> weights;
    for (uint32_t t : scene.emitter_triangles())
        weights.push_back(2 * kPi * scene.area(t) * scene.material(t).luminance.luminance());
    surface_triangles_ = Distribution1D(weights);
    surface_flux_ = surface_triangles_.total();
}

double LightSources::offset_from_center(Vec3 origin, Vec3 v) const {
    Vec3 r = origin - scene_.center();
    return length(r - v * dot(r, v));
}

double LightSources::sky_luminance(Vec3 v) const {
    return sky_ ? sky_->luminance(v) : 0.0;
}

EmittedRay LightSources::sample_surface(Rng& rng, double source_probability) const {
    double pmf_index_u = rng.uniform();
    std::size_t k = surface_triangles_.sample(pmf_index_u);
    uint32_t t = scene_.emitter_triangles()[k];
    Vec3 bary = sample_triangle(rng.uniform(), rng.uniform());
    Vec3 p =
        scene_.vertex(t, 0) * bary.x + scene_.vertex(t, 1) * bary.y + scene_.vertex(t, 2) * bary.z;
    Vec3 n = scene_.normal(t) * (rng.uniform() < 0.5 ? 1.0 : -1.0);
    EmittedRay ray;
    ray.source = Source::Surface;
    ray.triangle = t;
    ray.emitter = static_cast<uint32_t>(k);
    ray.direction = Frame(n).to_world(sample_cosine_hemisphere(rng));
    ray.origin = p + n * scene_.epsilon();
    // Density in projected area x solid angle: pmf / area for the point, 1/(2π) for a
    // cosine-weighted direction on one of two sides.
    double p_proj = source_probability * surface_triangles_.pmf(k) / scene_.area(t) / (2 * kPi);
    ray.radiance = scene_.material(t).luminance;
    ray.flux = ray.radiance / p_proj;
    return ray;
}

double LightSources::surface_density(const EmittedRay& ray, double source_probability) const {
    return source_probability * surface_triangles_.pmf(ray.emitter) / scene_.area(ray.triangle) /
           (2 * kPi);
}

}  // namespace fenestra
