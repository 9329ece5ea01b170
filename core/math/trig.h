#pragma once
// Sine and cosine of angles given in turns, inlined: the sampling warps call them once per
// ray, where libm's sincos costs several times the rest of the warp.
#include <cstdint>

#include "math/vec3.h"

namespace fenestra {

struct SinCos {
    double sin, cos;
};

// sin and cos of 2π·t for t in [0, 2^50), to within 2 ulps: the quadrant comes off exactly
// in turns, and Taylor series to x^15 and x^16 are exact to double precision on
// [-π/4, π/4].
inline SinCos sincos_turns(double t) {
    const double q = 4 * t;
    const auto k = static_cast<int64_t>(q + 0.5);
    const double x = (q - static_cast<double>(k)) * (kPi / 2), x2 = x * x;
    // Horner in x² over the Taylor coefficients (-1)^i / (2i+1)! and (-1)^i / (2i)!.
    constexpr double kSin[] = {
        1.0,          -1.0 / 6,        1.0 / 120,        -1.0 / 5040,
        1.0 / 362880, -1.0 / 39916800, 1.0 / 6227020800, -1.0 / 1307674368000};
    constexpr double kCos[] = {1.0,
                               -1.0 / 2,
                               1.0 / 24,
                               -1.0 / 720,
                               1.0 / 40320,
                               -1.0 / 3628800,
                               1.0 / 479001600,
                               -1.0 / 87178291200,
                               1.0 / 20922789888000};
    double s = kSin[7], c = kCos[8];
    for (int i = 6; i >= 0; --i) s = s * x2 + kSin[i];
    for (int i = 7; i >= 0; --i) c = c * x2 + kCos[i];
    s *= x;
    // Quadrant k: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s); selects, not branches, as
    // k is random.
    const bool odd = k & 1;
    const double sign_s = (k & 2) ? -1.0 : 1.0, sign_c = ((k + 1) & 2) ? -1.0 : 1.0;
    return {(odd ? c : s) * sign_s, (odd ? s : c) * sign_c};
}

}  // namespace fenestra
