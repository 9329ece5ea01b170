#pragma once
// Warps from the unit square to the domains the estimator samples.
#include "math/rng.h"
#include "math/vec3.h"

namespace fenestra {

// n points uniform on the unit disk, by rejection from the square: no trigonometry on the hot
// path (1.27 tries on average), and no branch per candidate (the rejected 21% mispredicted):
// each candidate is written, and kept by moving past it.
inline void sample_disk(Rng& rng, Vec3* points, int n) {
    for (int k = 0; k < n;) {
        const double a = 2 * rng.uniform() - 1, b = 2 * rng.uniform() - 1;
        points[k] = {a, b, 0};
        k += a * a + b * b < 1;
    }
}

inline Vec3 sample_disk(Rng& rng) {
    Vec3 point;
    sample_disk(rng, &point, 1);
    return point;
}

// Cosine-weighted on the hemisphere around +z (density cos θ / π), by Malley's method.
inline Vec3 sample_cosine_hemisphere(Rng& rng) {
    Vec3 d = sample_disk(rng);
    return {d.x, d.y, std::sqrt(std::max(0.0, 1 - d.x * d.x - d.y * d.y))};
}

// Uniform barycentric coordinates on a triangle.
inline Vec3 sample_triangle(double u1, double u2) {
    double s = std::sqrt(u1);
    return {1 - s, u2 * s, s * (1 - u2)};
}

}  // namespace fenestra
