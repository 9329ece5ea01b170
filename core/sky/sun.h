#pragma once
// The sun: a disc of uniform luminance and given angular diameter.
#include "math/frame.h"
#include "math/trig.h"

namespace fenestra {

class Sun {
  public:
    Sun(double elevation_deg, double azimuth_deg, double normal_illuminance,
        double angular_diameter_deg = 0.53);

    double elevation_deg() const { return elevation_deg_; }
    double azimuth_deg() const { return azimuth_deg_; }
    double normal_illuminance() const { return normal_illuminance_; }  // lux facing the sun
    double angular_diameter_deg() const { return angular_diameter_deg_; }

    Vec3 direction() const { return frame_.n; }
    double cos_half_angle() const { return cos_half_angle_; }
    double solid_angle() const { return 2 * kPi * (1 - cos_half_angle_); }
    double luminance() const { return normal_illuminance_ / solid_angle(); }
    bool contains(Vec3 v) const { return dot(v, frame_.n) >= cos_half_angle_; }
    // Direction uniform in solid angle over the disc. Inline: every sun ray calls it.
    Vec3 sample(double u1, double u2) const {
        const double ct = 1 - u1 * (1 - cos_half_angle_);
        const double st = std::sqrt(std::max(0.0, 1 - ct * ct));
        const SinCos p = sincos_turns(u2);
        return frame_.to_world({st * p.cos, st * p.sin, ct});
    }

  private:
    double elevation_deg_, azimuth_deg_, normal_illuminance_, angular_diameter_deg_;
    Frame frame_;
    double cos_half_angle_;
};

}  // namespace fenestra
