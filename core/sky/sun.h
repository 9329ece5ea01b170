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
    // Direction uniform in solid angle over the disc, from a point uniform on the unit disk:
    // its radius² is the fraction of the disc's solid angle inside the direction, so no
    // trigonometry. Inline: every sun ray calls it.
    Vec3 sample(Vec3 unit_disk_point) const {
        const double x = unit_disk_point.x, y = unit_disk_point.y;
        const double ct = 1 - (x * x + y * y) * (1 - cos_half_angle_);
        const double st_over_r = std::sqrt((1 - cos_half_angle_) * (1 + ct));
        return frame_.to_world({x * st_over_r, y * st_over_r, ct});
    }
    // The same from two uniforms, u1 the radius² and u2 the turn (for stratified draws).
    Vec3 sample(double u1, double u2) const {
        const SinCos p = sincos_turns(u2);
        const double r = std::sqrt(u1);
        return sample(Vec3{r * p.cos, r * p.sin, 0});
    }

  private:
    double elevation_deg_, azimuth_deg_, normal_illuminance_, angular_diameter_deg_;
    Frame frame_;
    double cos_half_angle_;
};

}  // namespace fenestra
