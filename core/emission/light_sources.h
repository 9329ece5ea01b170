#pragma once
// The daylight and surface sources as the physics defines them: radiance g and the flux each
// sends into the scene. Strategies decide how to sample them.
#include <optional>

#include "emission/emitted_ray.h"
#include "math/alias_table.h"
#include "math/distribution.h"
#include "math/frame.h"
#include "math/rng.h"
#include "scene/scene.h"

namespace fenestra {

class LightSources {
  public:
    LightSources(const Scene& scene, const std::optional<Sky>& sky, const std::optional<Sun>& sun);

    const Scene& scene() const { return scene_; }
    const std::optional<Sky>& sky() const { return sky_; }
    const std::optional<Sun>& sun() const { return sun_; }

    // Photometric flux (lm) each source sends through the disk that covers the scene.
    double sky_flux() const { return sky_flux_; }
    double sun_flux() const { return sun_flux_; }
    double surface_flux() const { return surface_flux_; }
    double total_flux() const { return sky_flux_ + sun_flux_ + surface_flux_; }

    // The disk perpendicular to a direction that covers the scene's bounding sphere.
    double disk_radius() const { return disk_radius_; }
    double disk_area() const { return kPi * disk_radius_ * disk_radius_; }
    // A point on that disk, placed outside the scene on the side the light comes from.
    // Inline: every daylight ray calls it.
    Vec3 disk_point(Vec3 toward_source, Vec3 unit_disk_point) const {
        const Vec3 d = unit_disk_point * disk_radius_;
        return scene_.center() + Frame(toward_source).to_world({d.x, d.y, 0}) +
               toward_source * (2 * disk_radius_);
    }
    // Distance from the scene centre to the line, across the direction: > radius means the
    // disk cannot have produced it.
    double offset_from_center(Vec3 origin, Vec3 toward_source) const;

    // Radiance of a daylight source looking toward the source (sky: bilinear table; sun: disc).
    double sky_luminance(Vec3 toward_source) const;
    // Sky cells in proportion to ∫ L dω; every forward sky ray draws one.
    const AliasTable& sky_cells() const { return sky_cells_; }
    // Solid angle over probability of cell c: the inverse of the direction density of a
    // cell drawn from sky_cells() and a direction uniform in it.
    double sky_cell_inverse_density(int c) const { return sky_inverse_density_[c]; }
    const Distribution1D& surface_triangles() const { return surface_triangles_; }
    // Emitting surfaces: a point and a cosine-weighted direction on a random side.
    EmittedRay sample_surface(Rng& rng, double source_probability) const;
    double surface_density(const EmittedRay& ray, double source_probability) const;

  private:
    const Scene& scene_;
    std::optional<Sky> sky_;
    std::optional<Sun> sun_;
    double sky_flux_ = 0, sun_flux_ = 0, surface_flux_ = 0, disk_radius_ = 0;
    AliasTable sky_cells_;
    std::vector<double> sky_inverse_density_;
    Distribution1D surface_triangles_;
};

}  // namespace fenestra
