// The bounce aimed at the portals (transport/portal_bounce.h) against exact references: a point
// on the ground facing up under two overlapping windows, so that some directions cross both
// and the density must sum over them. The weights must reproduce the cosine density's
// integrals: 1 over the hemisphere and each window's form factor (closed form for a rectangle
// over a corner) over the directions through it. Means are compared within 4 of their
// estimated standard errors; seeds are fixed.
#include "transport/portal_bounce.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "emission/portals.h"
#include "math/frame.h"
#include "math/sampling.h"
#include "scene/scene.h"
#include "scene/scene_desc.h"

namespace fenestra {
namespace {

struct Window {
    Vec3 corner, e1, e2;  // axis-aligned, horizontal
};

// Under the centre of A, a 2 x 2 m window 1 m up; B is 2 x 2 m at 2 m, half over A.
const Window kA{{-1, -1, 1}, {2, 0, 0}, {0, 2, 0}};
const Window kB{{0, -1, 2}, {2, 0, 0}, {0, 2, 0}};
const Vec3 kPoint{0, 0, 0}, kUp{0, 0, 1};

SceneDesc two_windows() {
    SceneDesc desc;
    int k = 0;
    for (const Window& w : {kA, kB}) {
        std::vector<double> v;
        for (Vec3 p : {w.corner, w.corner + w.e1, w.corner + w.e1 + w.e2, w.corner + w.e2})
            v.insert(v.end(), {p.x, p.y, p.z});
        const auto tag = static_cast<int64_t>(PortalTag::Window);
        desc.add_mesh("window" + std::to_string(k++), v, {0, 1, 2, 0, 2, 3},
                      Material::glass(1.52, 1.0), {tag, tag});
    }
    return desc;
}

// Form factor from a point facing up to a horizontal rectangle over it with a corner straight
// above, sides a and b, at height h.
double corner_form_factor(double a, double b, double h) {
    const double x = a / h, y = b / h, sx = std::sqrt(1 + x * x), sy = std::sqrt(1 + y * y);
    return (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2 * kPi);
}

// Form factor of window w from kPoint: the signed sum over the four corner rectangles.
double form_factor(const Window& w) {
    const double h = w.corner.z, x0 = w.corner.x, x1 = x0 + w.e1.x, y0 = w.corner.y,
                 y1 = y0 + w.e2.y;
    auto part = [h](double x, double y) {
        return std::copysign(1.0, x) * std::copysign(1.0, y) *
               corner_form_factor(std::abs(x), std::abs(y), h);
    };
    return part(x1, y1) - part(x0, y1) - part(x1, y0) + part(x0, y0);
}

bool through(const Window& w, Vec3 d) {
    if (d.z <= 0) return false;
    const double s = w.corner.z / d.z, x = d.x * s, y = d.y * s;
    return x >= w.corner.x && x <= w.corner.x + w.e1.x && y >= w.corner.y &&
           y <= w.corner.y + w.e2.y;
}

struct Mean {
    double sum = 0, sum2 = 0;
    int n = 0;
    void add(double v) {
        sum += v;
        sum2 += v * v;
        ++n;
    }
    double mean() const { return sum / n; }
    double error() const { return std::sqrt((sum2 / n - mean() * mean()) / (n - 1)); }
};

class PortalBounceTest : public ::testing::Test {
  protected:
    PortalBounceTest() : scene_(two_windows()), portals_(scene_), bounce_(portals_) {}
    Scene scene_;
    Portals portals_;
    PortalBounce bounce_;
};

TEST_F(PortalBounceTest, WeightsReproduceTheCosineIntegrals) {
    Rng rng(7, 1);
    Mean all, a, b, both;
    int aimed = 0;
    const int n = 400000;
    for (int i = 0; i < n; ++i) {
        const PortalBounce::Draw d = bounce_.sample(kPoint, kUp, rng);
        all.add(d.weight);
        a.add(through(kA, d.direction) ? d.weight : 0);
        b.add(through(kB, d.direction) ? d.weight : 0);
        both.add(through(kA, d.direction) && through(kB, d.direction) ? d.weight : 0);
        aimed += through(kA, d.direction) || through(kB, d.direction);
    }
    EXPECT_NEAR(all.mean(), 1.0, 4 * all.error());
    EXPECT_NEAR(a.mean(), form_factor(kA), 4 * a.error());
    EXPECT_NEAR(b.mean(), form_factor(kB), 4 * b.error());
    EXPECT_GT(both.mean(), 0.05);  // the overlap is sampled: the density sums over windows
    // Half the draws aim at a window, and the cosine half finds one ~60% of the time.
    EXPECT_GT(aimed, 0.75 * n);
}

// A vertical window that straddles the surface's plane (part of it behind the surface, where
// aimed draws carry nothing) and a window wholly below it (choice weight 0): the weighted
// estimate of the straddling window's form factor agrees with plain cosine sampling's.
TEST(PortalBounce, AWindowStraddlingTheSurfaceAgreesWithCosineSampling) {
    SceneDesc desc;
    const auto tag = static_cast<int64_t>(PortalTag::Window);
    desc.add_mesh("straddling", {1, -1, -0.5, 1, 1, -0.5, 1, 1, 1.5, 1, -1, 1.5},
                  {0, 1, 2, 0, 2, 3}, Material::glass(1.52, 1.0), {tag, tag});
    desc.add_mesh("below", {-1, -1, -1, 1, -1, -1, 1, 1, -1, -1, 1, -1}, {0, 1, 2, 0, 2, 3},
                  Material::glass(1.52, 1.0), {tag, tag});
    const Scene scene(desc);
    const Portals portals(scene);
    const PortalBounce bounce(portals);
    auto through = [](Vec3 d) {
        if (d.x <= 0 || d.z <= 0) return false;
        const double y = d.y / d.x, z = d.z / d.x;
        return y >= -1 && y <= 1 && z <= 1.5;
    };
    Rng rng(13, 4);
    Mean aimed, cosine, all;
    const Frame frame(kUp);
    for (int i = 0; i < 400000; ++i) {
        const PortalBounce::Draw d = bounce.sample(kPoint, kUp, rng);
        all.add(d.weight);
        aimed.add(through(d.direction) ? d.weight : 0);
        cosine.add(through(frame.to_world(sample_cosine_hemisphere(rng))) ? 1 : 0);
    }
    EXPECT_NEAR(all.mean(), 1.0, 4 * all.error());
    EXPECT_NEAR(aimed.mean(), cosine.mean(), 4 * std::hypot(aimed.error(), cosine.error()));
    EXPECT_GT(aimed.mean(), 0.1);  // the window is large in view: a check with power
}

TEST_F(PortalBounceTest, DensityIsNormalised) {
    // ∫ pdf dω = 1, estimated with cosine-distributed directions.
    Rng rng(11, 2);
    Mean m;
    const Frame frame(kUp);
    for (int i = 0; i < 400000; ++i) {
        const Vec3 d = frame.to_world(sample_cosine_hemisphere(rng));
        m.add(bounce_.pdf(kPoint, kUp, d) / (d.z / kPi));
    }
    EXPECT_NEAR(m.mean(), 1.0, 4 * m.error());
}

TEST_F(PortalBounceTest, AFaceTurnedAwayBouncesByTheCosine) {
    Rng rng(3, 3);
    const Vec3 down{0, 0, -1};
    for (int i = 0; i < 1000; ++i) {
        const PortalBounce::Draw d = bounce_.sample(kPoint, down, rng);
        ASSERT_EQ(d.weight, 1.0);
        ASSERT_LT(d.direction.z, 0);
        ASSERT_DOUBLE_EQ(bounce_.pdf(kPoint, down, d.direction), -d.direction.z / kPi);
    }
}

TEST_F(PortalBounceTest, SegmentsCrossAPortalOnlyWhenTheyReachIt) {
    EXPECT_FALSE(bounce_.crosses(kPoint, kUp, 0.9));
    EXPECT_TRUE(bounce_.crosses(kPoint, kUp, 1.1));
    EXPECT_FALSE(bounce_.crosses(kPoint, Vec3{0, 0, -1}, 10));
    EXPECT_FALSE(bounce_.crosses({5, 0, 0}, kUp, 10));  // beside both windows
}

}  // namespace
}  // namespace fenestra
