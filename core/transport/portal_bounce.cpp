#include "transport/portal_bounce.h"

#include <algorithm>
#include <cmath>

#include "math/frame.h"
#include "math/sampling.h"

namespace fenestra {
namespace {

// Distance along the unit `direction` from x to triangle t (Möller-Trumbore), or 0 for none.
double distance_to(const PortalTriangle& t, Vec3 x, Vec3 direction) {
    const Vec3 e1 = t.b - t.a, e2 = t.c - t.a, p = cross(direction, e2);
    const double det = dot(e1, p);
    if (det == 0) return 0;
    const double inv = 1 / det;
    const Vec3 s = x - t.a;
    const double u = dot(s, p) * inv;
    if (u < 0 || u > 1) return 0;
    const Vec3 q = cross(s, e1);
    const double v = dot(direction, q) * inv;
    if (v < 0 || u + v > 1) return 0;
    const double d = dot(e2, q) * inv;
    return d > 0 ? d : 0;
}

// Per-thread scratch for the weights: bounces run on every tracing thread, and allocating per
// bounce would cost more than the weights.
std::vector<double>& weight_scratch() {
    thread_local std::vector<double> weights;
    return weights;
}

}  // namespace

PortalBounce::PortalBounce(const Portals& portals) : portals_(portals) {
    for (const PortalTriangle& t : portals.triangles()) {
        const Vec3 centre = (t.a + t.b + t.c) / 3.0;
        centre_x_.push_back(centre.x);
        centre_y_.push_back(centre.y);
        centre_z_.push_back(centre.z);
        normal_x_.push_back(t.normal.x);
        normal_y_.push_back(t.normal.y);
        normal_z_.push_back(t.normal.z);
        area_.push_back(t.area);
        double r2 = 0;
        for (Vec3 corner : {t.a, t.b, t.c})
            r2 = std::max(r2, dot(corner - centre, corner - centre));
        bound_radius2_.push_back(r2 * (1 + 1e-6));
        outdoor_side_.push_back(t.outdoor_side);
    }
}

double PortalBounce::choice_weights(Vec3 x, Vec3 side, std::vector<double>& weights) const {
    const std::size_t n = area_.size();
    weights.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double dx = centre_x_[k] - x.x, dy = centre_y_[k] - x.y, dz = centre_z_[k] - x.z;
        const double d2 = dx * dx + dy * dy + dz * dz;
        const double facing = side.x * dx + side.y * dy + side.z * dz;
        const double along_normal = normal_x_[k] * dx + normal_y_[k] * dy + normal_z_[k] * dz;
        const double w = area_[k] * std::abs(along_normal) / (d2 * std::sqrt(d2));
        // x is on the outdoor side where the normal, signed by it, points back at x.
        const bool outdoors = outdoor_side_[k] * along_normal <= 0;
        weights[k] = facing > 0 && outdoors ? w : 0.0;
    }
    double total = 0;
    for (double w : weights) total += w;
    return total;
}

double PortalBounce::portal_pdf(Vec3 x, Vec3 direction, const std::vector<double>& weights,
                                double total) const {
    const auto& triangles = portals_.triangles();
    double pdf = 0;
    for (std::size_t k = 0; k < triangles.size(); ++k) {
        if (weights[k] == 0) continue;
        // Most lines pass wide of most triangles: their bounding spheres reject them first
        // (`direction` is unit; the slack on the radius and the distance covers rounding).
        const Vec3 to_centre{centre_x_[k] - x.x, centre_y_[k] - x.y, centre_z_[k] - x.z};
        const double along = dot(to_centre, direction), distance2 = dot(to_centre, to_centre);
        if (distance2 - along * along > bound_radius2_[k] + 1e-12 * distance2) continue;
        const PortalTriangle& t = triangles[k];
        const double d = distance_to(t, x, direction);
        if (d > 0)
            pdf += weights[k] / total * d * d / (t.area * std::abs(dot(t.normal, direction)));
    }
    return pdf;
}

double PortalBounce::mixture_pdf(Vec3 x, Vec3 side, Vec3 direction,
                                 const std::vector<double>& weights, double total) const {
    const double cosine = std::max(0.0, dot(direction, side)) / kPi;
    return (1 - kPortalShare) * cosine + kPortalShare * portal_pdf(x, direction, weights, total);
}

double PortalBounce::pdf(Vec3 x, Vec3 side, Vec3 direction) const {
    std::vector<double>& weights = weight_scratch();
    const double total = choice_weights(x, side, weights);
    if (total == 0) return std::max(0.0, dot(direction, side)) / kPi;
    return mixture_pdf(x, side, direction, weights, total);
}

PortalBounce::Draw PortalBounce::sample(Vec3 x, Vec3 side, Rng& rng) const {
    std::vector<double>& weights = weight_scratch();
    const double total = choice_weights(x, side, weights);
    if (total == 0) return {Frame(side).to_world(sample_cosine_hemisphere(rng)), 1.0};
    Vec3 direction;
    if (rng.uniform() < kPortalShare) {
        double pick = rng.uniform() * total;
        std::size_t t = 0;
        // The last triangle with weight takes what rounding leaves over.
        for (std::size_t k = 0; k < weights.size(); ++k) {
            if (weights[k] == 0) continue;
            t = k;
            if ((pick -= weights[k]) < 0) break;
        }
        direction = normalize(portals_.sample_point(t, rng.uniform(), rng.uniform()) - x);
    } else {
        direction = Frame(side).to_world(sample_cosine_hemisphere(rng));
    }
    const double cosine = dot(direction, side) / kPi;
    if (cosine <= 0) return {direction, 0.0};
    return {direction, cosine / mixture_pdf(x, side, direction, weights, total)};
}

}  // namespace fenestra
