#pragma once
// The sun: a disc of uniform luminance and given angular diameter.
#include "math/frame.h"

namespace fenestra {

struct Sun {
    double elevation_deg = 45, azimuth_deg = 180;
    double normal_illuminance = 0;  // lux on a plane facing the sun
    double angular_diameter_deg = 0.53;

    Sun() = default;
    Sun(double elevation_deg, double azimuth_deg, double normal_illuminance,
        double angular_diameter_deg);

    Vec3 direction() const {
        return direction_from_elevation_azimuth(radians(elevation_deg), radians(azimuth_deg));
    }
    double cos_half_angle() const { return std::cos(radians(angular_diameter_deg / 2)); }
    double solid_angle() const { return 2 * kPi * (1 - cos_half_angle()); }
    double luminance() const { return normal_illuminance / solid_angle(); }
    bool contains(Vec3 v) const { return dot(v, direction()) >= cos_half_angle(); }
    // Direction uniform in solid angle over the disc.
    Vec3 sample(double u1, double u2) const;
};

}  // namespace fenestra
