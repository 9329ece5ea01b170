#pragma once
// Warps from the unit square to the domains the estimator samples.
#include "math/vec3.h"

namespace fenestra {

// Uniform on the unit disk (concentric map, Shirley & Chiu 1997); z = 0.
inline Vec3 sample_disk(double u1, double u2) {
    double a = 2 * u1 - 1, b = 2 * u2 - 1;
    if (a == 0 && b == 0) return {};
    double r, phi;
    if (std::abs(a) > std::abs(b)) {
        r = a;
        phi = (kPi / 4) * (b / a);
    } else {
        r = b;
        phi = kPi / 2 - (kPi / 4) * (a / b);
    }
    return {r * std::cos(phi), r * std::sin(phi), 0};
}

// Cosine-weighted on the hemisphere around +z (density cos θ / π).
inline Vec3 sample_cosine_hemisphere(double u1, double u2) {
    Vec3 d = sample_disk(u1, u2);
    return {d.x, d.y, std::sqrt(std::max(0.0, 1 - d.x * d.x - d.y * d.y))};
}

// Uniform barycentric coordinates on a triangle.
inline Vec3 sample_triangle(double u1, double u2) {
    double s = std::sqrt(u1);
    return {1 - s, u2 * s, s * (1 - u2)};
}

}  // namespace fenestra
