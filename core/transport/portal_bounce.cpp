#include "transport/portal_bounce.h"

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

}  // namespace

double PortalBounce::choice_weight(const PortalTriangle& t, Vec3 x, Vec3 side) const {
    const Vec3 to_centre = (t.a + t.b + t.c) / 3.0 - x;
    if (dot(side, to_centre) <= 0) return 0;
    const double d2 = dot(to_centre, to_centre);
    return t.area * std::abs(dot(t.normal, to_centre)) / (d2 * std::sqrt(d2));
}

double PortalBounce::total_weight(Vec3 x, Vec3 side) const {
    double total = 0;
    for (const PortalTriangle& t : portals_.triangles()) total += choice_weight(t, x, side);
    return total;
}

double PortalBounce::portal_pdf(Vec3 x, Vec3 side, Vec3 direction, double total) const {
    double pdf = 0;
    for (const PortalTriangle& t : portals_.triangles()) {
        const double w = choice_weight(t, x, side);
        if (w == 0) continue;
        const double d = distance_to(t, x, direction);
        if (d > 0) pdf += w / total * d * d / (t.area * std::abs(dot(t.normal, direction)));
    }
    return pdf;
}

double PortalBounce::mixture_pdf(Vec3 x, Vec3 side, Vec3 direction, double total) const {
    const double cosine = std::max(0.0, dot(direction, side)) / kPi;
    return (1 - kPortalShare) * cosine + kPortalShare * portal_pdf(x, side, direction, total);
}

double PortalBounce::pdf(Vec3 x, Vec3 side, Vec3 direction) const {
    const double total = total_weight(x, side);
    if (total == 0) return std::max(0.0, dot(direction, side)) / kPi;
    return mixture_pdf(x, side, direction, total);
}

PortalBounce::Draw PortalBounce::sample(Vec3 x, Vec3 side, Rng& rng) const {
    const double total = total_weight(x, side);
    if (total == 0) return {Frame(side).to_world(sample_cosine_hemisphere(rng)), 1.0};
    Vec3 direction;
    if (rng.uniform() < kPortalShare) {
        const auto& triangles = portals_.triangles();
        double pick = rng.uniform() * total;
        std::size_t t = 0;
        // The last triangle with weight takes what rounding leaves over.
        for (std::size_t k = 0; k < triangles.size(); ++k) {
            const double w = choice_weight(triangles[k], x, side);
            if (w == 0) continue;
            t = k;
            if ((pick -= w) < 0) break;
        }
        direction = normalize(portals_.sample_point(t, rng.uniform(), rng.uniform()) - x);
    } else {
        direction = Frame(side).to_world(sample_cosine_hemisphere(rng));
    }
    const double cosine = dot(direction, side) / kPi;
    if (cosine <= 0) return {direction, 0.0};
    return {direction, cosine / mixture_pdf(x, side, direction, total)};
}

}  // namespace fenestra
