#pragma once
// Diffuse bounces outside, aimed at the openings. Daylight that lands on the ground or a facade
// before it passes any portal reaches the interior only through the few cosine bounces that
// find a window (the externally reflected component). Under `portal` those paths start from
// the defensive `uniform` rays, which carry about a thousand times a portal ray's flux, so
// each is a firefly. Where a forward ray leaves a diffuse surface before it has crossed a
// portal, its direction is drawn from a mix of the cosine density and one toward the portal
// triangles in front of the surface, each chosen by its approximate solid angle, then a point
// uniform on it. The weight divides by the mixture's density, and the cosine share keeps every
// direction possible, so the estimate stays exact.
#include <vector>

#include "emission/portals.h"
#include "math/rng.h"
#include "math/vec3.h"

namespace fenestra {

class PortalBounce {
  public:
    static constexpr double kPortalShare = 0.5;  // of the bounces from a surface facing a portal

    explicit PortalBounce(const Portals& portals);

    struct Draw {
        Vec3 direction;
        // (cos/π) / mixture density: the factor on the reflected flux; 0 for a direction
        // drawn into the surface, which carries nothing.
        double weight;
    };
    // A bounce from x, on the side of unit normal `side`.
    Draw sample(Vec3 x, Vec3 side, Rng& rng) const;
    // The mixture's density per solid angle of `direction` from x.
    double pdf(Vec3 x, Vec3 side, Vec3 direction) const;
    // Whether the segment from `origin` along unit `direction` up to `distance` crosses a portal.
    bool crosses(Vec3 origin, Vec3 direction, double distance) const {
        return portals_.crosses(origin, direction, distance);
    }

  private:
    // Every triangle's choice weight seen from x, its approximate solid angle (0 behind the
    // surface, edge-on, or seen from its indoor side), into `weights`; returns their sum. Once per
    // bounce, in one loop over arrays of the triangles' centres, normals and areas whose iterations
    // are independent, so their square roots and divisions overlap: computed per triangle three
    // times per bounce, the weights were a seventh of `portal+adaptive`'s time on the tagged house.
    double choice_weights(Vec3 x, Vec3 side, std::vector<double>& weights) const;
    double portal_pdf(Vec3 x, Vec3 direction, const std::vector<double>& weights,
                      double total) const;
    // The mixture's density, given the weights and their sum (> 0).
    double mixture_pdf(Vec3 x, Vec3 side, Vec3 direction, const std::vector<double>& weights,
                       double total) const;

    const Portals& portals_;
    std::vector<double> centre_x_, centre_y_, centre_z_, normal_x_, normal_y_, normal_z_, area_;
    std::vector<double> bound_radius2_;  // squared radius of a sphere about the centre holding it
    std::vector<double> outdoor_side_;   // PortalTriangle::outdoor_side
};

}  // namespace fenestra
