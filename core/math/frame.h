#pragma once
#include "math/vec3.h"

namespace fenestra {

// Orthonormal basis around a unit normal (Duff et al. 2017, branchless).
struct Frame {
    Vec3 s, t, n;
    explicit Frame(Vec3 normal) : n(normal) {
        double sign = std::copysign(1.0, n.z);
        double a = -1.0 / (sign + n.z);
        double b = n.x * n.y * a;
        s = {1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x};
        t = {b, sign + n.y * n.y * a, -n.y};
    }
    Vec3 to_world(Vec3 v) const { return s * v.x + t * v.y + n * v.z; }
    Vec3 to_local(Vec3 v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
};

// World direction for an elevation above the horizon and an azimuth clockwise from north
// (+y north, +x east, +z up): the vector points from the scene toward the sky.
inline Vec3 direction_from_elevation_azimuth(double elevation_rad, double azimuth_rad) {
    double c = std::cos(elevation_rad);
    return {c * std::sin(azimuth_rad), c * std::cos(azimuth_rad), std::sin(elevation_rad)};
}

}  // namespace fenestra
