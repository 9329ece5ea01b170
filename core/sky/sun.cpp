#include "sky/sun.h"

#include <stdexcept>
#include <string>

namespace fenestra {

Sun::Sun(double elevation, double azimuth, double illuminance, double diameter)
    : elevation_deg_(elevation),
      azimuth_deg_(azimuth),
      normal_illuminance_(illuminance),
      angular_diameter_deg_(diameter),
      frame_(direction_from_elevation_azimuth(radians(elevation), radians(azimuth))),
      cos_half_angle_(std::cos(radians(diameter / 2))) {
    if (!std::isfinite(elevation) || elevation <= 0 || elevation > 90)
        throw std::invalid_argument(
            "sun is below the horizon: elevation must be in (0, 90] "
            "degrees, got " +
            std::to_string(elevation));
    if (!std::isfinite(azimuth)) throw std::invalid_argument("sun azimuth must be finite");
    if (!std::isfinite(illuminance) || illuminance < 0)
        throw std::invalid_argument("sun normal illuminance must be finite and >= 0");
    if (!std::isfinite(diameter) || diameter <= 0 || diameter >= 90)
        throw std::invalid_argument("sun angular diameter must be in (0, 90) degrees");
}

}  // namespace fenestra
