// Sampling building blocks: the alias table draws each bin with its probability and never an
// empty one; sine and cosine in turns agree with libm; the sun disc is sampled uniformly.
#include "math/sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "math/alias_table.h"
#include "math/rng.h"
#include "math/trig.h"
#include "sky/sun.h"

namespace fenestra {
namespace {

TEST(AliasTable, DrawsEachBinWithItsProbability) {
    const std::vector<double> w{0, 3, 0.5, 0, 10, 1e-3, 2, 0, 7, 0.25, 0};
    const AliasTable table(w);
    double total = 0;
    for (double x : w) total += x;
    EXPECT_DOUBLE_EQ(table.total(), total);
    std::vector<double> count(w.size());
    Rng rng(7, 1);
    const int n = 4'000'000;
    for (int k = 0; k < n; ++k) ++count[table.sample(rng.uniform())];
    for (std::size_t i = 0; i < w.size(); ++i) {
        EXPECT_NEAR(table.pmf(i), w[i] / total, 1e-6 * w[i] / total) << i;
        if (w[i] == 0) {
            EXPECT_EQ(count[i], 0) << "empty bin " << i << " was drawn";
            continue;
        }
        const double p = table.pmf(i), sigma = std::sqrt(n * p * (1 - p));
        EXPECT_NEAR(count[i], n * p, 5 * sigma) << i;
    }
}

TEST(AliasTable, EdgesOfTheUnitInterval) {
    const AliasTable table({0, 1, 0, 0});
    for (double u : {0.0, 0.25, 0.5, 0.75, 0x1.fffffffffffffp-1}) EXPECT_EQ(table.sample(u), 1u);
    EXPECT_TRUE(AliasTable({0, 0}).empty());
}

// Against libm in long double, since 2π·t in double is itself off by up to 6e-16.
TEST(Trig, SinCosTurnsMatchesLibm) {
    const long double two_pi = 6.283185307179586476925286766559L;
    Rng rng(3, 4);
    for (int k = 0; k < 200000; ++k) {
        const double t = k < 1000 ? k / 1000.0 : 3 * rng.uniform();
        const SinCos sc = sincos_turns(t);
        EXPECT_NEAR(sc.sin, static_cast<double>(std::sin(two_pi * t)), 3e-16) << t;
        EXPECT_NEAR(sc.cos, static_cast<double>(std::cos(two_pi * t)), 3e-16) << t;
    }
}

// Uniform in solid angle over the disc, drawn from two uniforms and from a unit-disk point:
// cos θ from the sun's centre is uniform on [cos α, 1], and the azimuth around it is uniform.
TEST(Sun, SamplesItsDiscUniformly) {
    const Sun sun(35, 220, 70000, 5.0);
    const Frame f(sun.direction());
    for (const bool from_disk_point : {false, true}) {
        Rng rng(11, 2);
        const int n = 200000, bins = 8;
        std::vector<int> by_cos(bins), by_azimuth(bins);
        for (int k = 0; k < n; ++k) {
            const Vec3 v = from_disk_point ? sun.sample(sample_disk(rng))
                                           : sun.sample(rng.uniform(), rng.uniform());
            ASSERT_NEAR(length(v), 1, 1e-12);
            ASSERT_TRUE(sun.contains(v));
            const Vec3 l = f.to_local(v);
            const double c = (l.z - sun.cos_half_angle()) / (1 - sun.cos_half_angle());
            ++by_cos[std::min(bins - 1, static_cast<int>(c * bins))];
            const double a = std::atan2(l.y, l.x) / (2 * kPi) + 0.5;
            ++by_azimuth[std::min(bins - 1, static_cast<int>(a * bins))];
        }
        const double mean = double(n) / bins, sigma = std::sqrt(mean);
        for (int b = 0; b < bins; ++b) {
            EXPECT_NEAR(by_cos[b], mean, 5 * sigma) << b << " from_disk_point " << from_disk_point;
            EXPECT_NEAR(by_azimuth[b], mean, 5 * sigma)
                << b << " from_disk_point " << from_disk_point;
        }
    }
}

}  // namespace
}  // namespace fenestra
