#pragma once
// An axis-aligned box, and whether a stretch of a ray meets it.
#include <algorithm>

#include "math/vec3.h"

namespace fenestra {

struct Box {
    Vec3 lo, hi;
    // Whether o + t d for some t in [t0, t1] lies in the box (slabs: the ray's parameter
    // range inside each, intersected).
    bool meets(Vec3 o, Vec3 d, double t0, double t1) const {
        for (int i = 0; i < 3; ++i) {
            if (d[i] == 0) {
                if (o[i] < lo[i] || o[i] > hi[i]) return false;
                continue;
            }
            const double a = (lo[i] - o[i]) / d[i], b = (hi[i] - o[i]) / d[i];
            t0 = std::max(t0, std::min(a, b));
            t1 = std::min(t1, std::max(a, b));
        }
        return t0 <= t1;
    }
};

}  // namespace fenestra
