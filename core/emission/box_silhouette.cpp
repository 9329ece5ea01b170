#include "emission/box_silhouette.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "math/box.h"

namespace fenestra {

BoxSilhouette::BoxSilhouette(Vec3 lo, Vec3 hi, double margin)
    : lo_(lo - Vec3{margin, margin, margin}), hi_(hi + Vec3{margin, margin, margin}) {
    const Vec3 e = hi_ - lo_;
    face_area_[0] = e.y * e.z;
    face_area_[1] = e.x * e.z;
    face_area_[2] = e.x * e.y;
    slack_ = 1e-9 * (e.x + e.y + e.z);
}

double BoxSilhouette::area(Vec3 v) const {
    return std::abs(v.x) * face_area_[0] + std::abs(v.y) * face_area_[1] +
           std::abs(v.z) * face_area_[2];
}

Vec3 BoxSilhouette::sample(Vec3 v, double u0, double u1, double u2) const {
    const double ax = std::abs(v.x) * face_area_[0], ay = std::abs(v.y) * face_area_[1];
    const double pick = u0 * (ax + ay + std::abs(v.z) * face_area_[2]);
    const int face = pick < ax ? 0 : pick < ax + ay ? 1 : 2;
    // The face turned toward the source, and the two axes across it.
    const int a = (face + 1) % 3, b = (face + 2) % 3;
    double p[3];
    p[face] = v[face] > 0 ? hi_[face] : lo_[face];
    p[a] = lo_[a] + u1 * (hi_[a] - lo_[a]);
    p[b] = lo_[b] + u2 * (hi_[b] - lo_[b]);
    return {p[0], p[1], p[2]};
}

bool BoxSilhouette::meets(Vec3 point, Vec3 v) const {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const Vec3 slack{slack_, slack_, slack_};
    return Box{lo_ - slack, hi_ + slack}.meets(point, v, -kInf, kInf);
}

}  // namespace fenestra
