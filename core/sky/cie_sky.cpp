// CIE standard general skies (ISO 15469 / CIE S 011) and the traditional overcast sky, as
// tables. Parameters: shared/CIE_SKIES.md, checked against the CIE 171 tables.
#include <sstream>
#include <stdexcept>

#include "math/frame.h"
#include "sky/sky.h"

namespace fenestra {
namespace {

struct CieParameters {
    double a, b, c, d, e;
};

constexpr CieParameters kCieSkies[15] = {
    {4.0, -0.70, 0, -1.0, 0.00},   {4.0, -0.70, 2, -1.5, 0.15},   {1.1, -0.80, 0, -1.0, 0.00},
    {1.1, -0.80, 2, -1.5, 0.15},   {0.0, -1.00, 0, -1.0, 0.00},   {0.0, -1.00, 2, -1.5, 0.15},
    {0.0, -1.00, 5, -2.5, 0.30},   {0.0, -1.00, 10, -3.0, 0.45},  {-1.0, -0.55, 2, -1.5, 0.15},
    {-1.0, -0.55, 5, -2.5, 0.30},  {-1.0, -0.55, 10, -3.0, 0.45}, {-1.0, -0.32, 10, -3.0, 0.45},
    {-1.0, -0.32, 16, -3.0, 0.30}, {-1.0, -0.15, 16, -3.0, 0.30}, {-1.0, -0.15, 24, -2.8, 0.15},
};

double gradation(const CieParameters& p, double cos_z) {
    return cos_z <= 0 ? 1.0 : 1.0 + p.a * std::exp(p.b / cos_z);
}

double indicatrix(const CieParameters& p, double chi) {
    double c = std::cos(chi);
    return 1.0 + p.c * (std::exp(p.d * chi) - std::exp(p.d * kPi / 2)) + p.e * c * c;
}

// Luminance relative to the zenith.
double relative_luminance(int type, Vec3 v, Vec3 sun) {
    if (type == 16) return (1.0 + 2.0 * v.z) / 3.0;
    const CieParameters& p = kCieSkies[type - 1];
    double chi = std::acos(std::clamp(dot(v, sun), -1.0, 1.0));
    double zs = std::acos(std::clamp(sun.z, -1.0, 1.0));
    return indicatrix(p, chi) * gradation(p, v.z) / (indicatrix(p, zs) * gradation(p, 1.0));
}

// Grid steps: the circumsolar peak of the clear skies is resolved to 0.1% by bilinear
// interpolation at 1 degree in zenith angle and 2 in azimuth.
constexpr int kThetaSteps = 90, kPhiSteps = 180;

}  // namespace

Sky Sky::cie(int sky_type, double sun_elevation_deg, double sun_azimuth_deg,
             double horizontal_illuminance, double zenith_luminance) {
    if (sky_type < 1 || sky_type > 16)
        throw std::invalid_argument(
            "CIE sky type must be 1..15 (ISO 15469) or 16 (traditional "
            "overcast), got " +
            std::to_string(sky_type));
    if (!std::isfinite(horizontal_illuminance) || !std::isfinite(zenith_luminance))
        throw std::invalid_argument(
            "CIE sky horizontal_illuminance and zenith_luminance must be finite");
    if (!std::isfinite(sun_azimuth_deg))
        throw std::invalid_argument("CIE sky sun azimuth must be finite");
    bool by_illuminance = horizontal_illuminance > 0, by_zenith = zenith_luminance > 0;
    if (by_illuminance == by_zenith)
        throw std::invalid_argument(
            "CIE sky needs exactly one of horizontal_illuminance or "
            "zenith_luminance, positive");
    if (!std::isfinite(sun_elevation_deg) || sun_elevation_deg < 0 || sun_elevation_deg > 90)
        throw std::invalid_argument("CIE sky sun elevation must be in [0, 90] degrees, got " +
                                    std::to_string(sun_elevation_deg));
    Vec3 sun =
        direction_from_elevation_azimuth(radians(sun_elevation_deg), radians(sun_azimuth_deg));
    std::vector<double> theta, phi, values;
    for (int i = 0; i <= kThetaSteps; ++i) theta.push_back(90.0 * i / kThetaSteps);
    for (int j = 0; j < kPhiSteps; ++j) phi.push_back(360.0 * j / kPhiSteps);
    for (double t : theta)
        for (double p : phi) {
            Vec3 v{std::sin(radians(t)) * std::sin(radians(p)),
                   std::sin(radians(t)) * std::cos(radians(p)), std::cos(radians(t))};
            values.push_back(relative_luminance(sky_type, v, sun));
        }
    std::ostringstream s;
    s << "CIE type " << sky_type << ", sun " << sun_elevation_deg << " deg elevation, "
      << sun_azimuth_deg << " deg azimuth";
    Sky sky(std::move(theta), std::move(phi), std::move(values), s.str());
    // Scale the table as tabulated, so its own integral is exactly the requested value.
    sky.scale(by_zenith ? zenith_luminance : horizontal_illuminance / sky.horizontal_illuminance());
    return sky;
}

}  // namespace fenestra
