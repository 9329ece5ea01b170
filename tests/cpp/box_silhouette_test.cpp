// The silhouette of a box: its area against the share of a covering disk's lines that meet the
// box, and its samples against points uniform on that disk that meet the box (two samplers that
// must agree), for directions on every side.
#include "emission/box_silhouette.h"

#include <gtest/gtest.h>

#include <cmath>

#include "math/frame.h"
#include "math/rng.h"
#include "math/sampling.h"

namespace fenestra {
namespace {

const Vec3 kLo{-1, 2, 0}, kHi{3, 2.5, 1.5};  // flat in y, as a facade; one corner at the origin
const Vec3 kCentre = (kLo + kHi) * 0.5;

std::vector<Vec3> directions() {
    std::vector<Vec3> v = {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}};
    Rng rng(3, 1);
    for (int k = 0; k < 6; ++k) {
        const double z = 2 * rng.uniform() - 1, phi = 2 * std::acos(-1.0) * rng.uniform();
        const double r = std::sqrt(1 - z * z);
        v.push_back({r * std::cos(phi), r * std::sin(phi), z});
    }
    return v;
}

TEST(BoxSilhouette, AlongAnAxisTheAreaIsTheFacesArea) {
    const BoxSilhouette box(kLo, kHi, 0.0);
    EXPECT_DOUBLE_EQ(box.area({0, 0, 1}), 4.0 * 0.5);
    EXPECT_DOUBLE_EQ(box.area({0, -1, 0}), 4.0 * 1.5);
    EXPECT_DOUBLE_EQ(box.area({1, 0, 0}), 0.5 * 1.5);
    const BoxSilhouette grown(kLo, kHi, 0.1);
    EXPECT_DOUBLE_EQ(grown.area({0, 0, -1}), 4.2 * 0.7);
}

TEST(BoxSilhouette, AreaAndSamplesAgreeWithLinesOfACoveringDisk) {
    const BoxSilhouette box(kLo, kHi, 0.0);
    const double radius = 0.5 * length(kHi - kLo) * 1.01;
    const double disk_area = std::acos(-1.0) * radius * radius;
    for (Vec3 v : directions()) {
        const Frame frame(v);
        // Points uniform on the disk whose lines meet the box, and samples of the silhouette,
        // each as coordinates across v; the share with s > 0 and with s + t > 0.3 compared.
        Rng rng(11, 2);
        const int n = 200000;
        int met = 0, disk_s = 0, disk_st = 0;
        for (int k = 0; k < n; ++k) {
            const Vec3 d = sample_disk(rng) * radius;
            const Vec3 p = kCentre + frame.s * d.x + frame.t * d.y;
            if (!box.meets(p, v)) continue;
            ++met;
            disk_s += d.x > 0;
            disk_st += d.x + d.y > 0.3;
        }
        const double share = static_cast<double>(met) / n;
        const double sigma = disk_area * std::sqrt(share * (1 - share) / n);
        EXPECT_NEAR(box.area(v), disk_area * share, 4 * sigma) << v.x << " " << v.y << " " << v.z;

        int drawn_s = 0, drawn_st = 0;
        for (int k = 0; k < n; ++k) {
            const Vec3 p = box.sample(v, rng.uniform(), rng.uniform(), rng.uniform());
            ASSERT_TRUE(box.meets(p, v));
            // On the box's surface, on a face turned toward v.
            const Vec3 lo = p - kLo, hi = kHi - p;
            ASSERT_GE(std::min({lo.x, lo.y, lo.z, hi.x, hi.y, hi.z}), -1e-12);
            ASSERT_LE(std::min({std::abs(lo.x), std::abs(lo.y), std::abs(lo.z), std::abs(hi.x),
                                std::abs(hi.y), std::abs(hi.z)}),
                      1e-12);
            // A step toward the source leaves the box: the face is turned toward it.
            const Vec3 o = p + v * 1e-6, olo = o - kLo, ohi = kHi - o;
            ASSERT_LT(std::min({olo.x, olo.y, olo.z, ohi.x, ohi.y, ohi.z}), 0)
                << "the point lies on a face turned away";
            const Vec3 q = frame.to_local(p - kCentre);
            drawn_s += q.x > 0;
            drawn_st += q.x + q.y > 0.3;
        }
        for (auto [disk, drawn] : {std::pair{disk_s, drawn_s}, std::pair{disk_st, drawn_st}}) {
            const double a = static_cast<double>(disk) / met, b = static_cast<double>(drawn) / n;
            const double s = std::sqrt(a * (1 - a) / met + b * (1 - b) / n);
            EXPECT_NEAR(a, b, 4 * s) << v.x << " " << v.y << " " << v.z;
        }
    }
}

TEST(BoxSilhouette, LinesBesideTheBoxDoNotMeetIt) {
    const BoxSilhouette box(kLo, kHi, 0.0);
    EXPECT_FALSE(box.meets({0, 0, 10}, {1, 0, 0}));      // parallel, above
    EXPECT_FALSE(box.meets({-5, 2.2, 0.5}, {0, 0, 1}));  // parallel, beside
    EXPECT_TRUE(box.meets({-5, 2.2, 0.5}, {1, 0, 0}));   // through it
    EXPECT_FALSE(box.meets({5, 5, 5}, {0.6, 0.8, 0}));   // past it
}

}  // namespace
}  // namespace fenestra
