#include "scene/glass.h"

#include <algorithm>
#include <cmath>

namespace fenestra {
namespace {

GlassResponse slab(double r, double tau) {
    if (r >= 1.0) return {1.0, 0.0};  // grazing: total reflection, and 0/0 below
    double denom = 1.0 - r * r * tau * tau;
    return {r + (1 - r) * (1 - r) * tau * tau * r / denom, (1 - r) * (1 - r) * tau / denom};
}

}  // namespace

GlassResponse thin_glass(double cos_incidence, double ior, double transmissivity) {
    double ci = std::clamp(std::abs(cos_incidence), 1e-9, 1.0);
    double si2 = 1.0 - ci * ci;
    double ct = std::sqrt(std::max(0.0, 1.0 - si2 / (ior * ior)));
    double rs = (ci - ior * ct) / (ci + ior * ct);
    double rp = (ior * ci - ct) / (ior * ci + ct);
    double tau = std::pow(transmissivity, 1.0 / ct);
    GlassResponse s = slab(rs * rs, tau), p = slab(rp * rp, tau);
    return {0.5 * (s.reflectance + p.reflectance), 0.5 * (s.transmittance + p.transmittance)};
}

}  // namespace fenestra
