// MixtureShare against exact values: a two-part mixture on [0, 1] whose second moment and
// cost under every share are known in closed form. The estimates from rays drawn with one
// share, and then with the share it chose, must match every share's within 4σ of their
// estimated error, and the share chosen must be the grid's exact optimum.
#include "emission/mixture_share.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "math/rng.h"

namespace fenestra {
namespace {

// Part 1 covers [0, 0.5) only, with density 2, where the integrand is 10; part 2 is uniform
// and alone carries [0.5, 1], where the integrand is 1. So the best share for the second
// moment, J(b) = 50 / (1 + b) + 0.5 / (1 - b), is inside (0, 1): 9/11.
double g(double x) {
    return x < 0.5 ? 10.0 : 1.0;
}
double p1(double x) {
    return x < 0.5 ? 2.0 : 0.0;
}
double exact_second_moment(double b) {
    return 50 / (1 + b) + 0.5 / (1 - b);
}

// A ray at x costs 1, or `far` on [0.5, 1]: its mean under share b is 0.5 (1 + b) + far 0.5 (1 -
// b).
double exact_cost(double b, double far) {
    return 0.5 * (1 + b) + far * 0.5 * (1 - b);
}

struct Sums {
    double sum = 0, sum_sq = 0;
    void add(double v) { sum += v, sum_sq += v * v; }
    double sigma(double n) const { return std::sqrt((sum_sq / n - sum * sum / (n * n)) / n); }
};

// Draws 2 x 200 000 rays, updating the share between the halves; returns the share chosen.
double run(double far) {
    MixtureShare mix(0.5, 0.9, 0.1);
    std::vector<Sums> moments(mix.candidates()), costs(mix.candidates());
    Rng rng(11, 2);
    const int n = 200000;
    for (int half = 0; half < 2; ++half) {
        const double a = mix.share();
        for (int i = 0; i < n; ++i) {
            const double x = rng.uniform() < a ? 0.5 * rng.uniform() : rng.uniform();
            const double m = a * p1(x) + (1 - a), y = g(x) / m, cost = x < 0.5 ? 1.0 : far;
            mix.record(a * p1(x) / m, y * y, cost);
            for (std::size_t k = 0; k < mix.candidates(); ++k) {
                const double b = mix.candidate(k), ratio = (b * p1(x) + (1 - b)) / m;
                moments[k].add(y * y / ratio);
                costs[k].add(cost * ratio);
            }
        }
        mix.update();
    }
    std::size_t best = 0;
    for (std::size_t k = 0; k < mix.candidates(); ++k) {
        const double b = mix.candidate(k);
        EXPECT_NEAR(mix.second_moment(k) / (2 * n), exact_second_moment(b),
                    4 * moments[k].sigma(2 * n))
            << b;
        EXPECT_NEAR(mix.cost(k) / (2 * n), exact_cost(b, far), 4 * costs[k].sigma(2 * n)) << b;
        auto work = [&](std::size_t j) {
            return exact_second_moment(mix.candidate(j)) * exact_cost(mix.candidate(j), far);
        };
        if (work(k) < work(best)) best = k;
    }
    EXPECT_DOUBLE_EQ(mix.share(), mix.candidate(best));
    return mix.share();
}

TEST(MixtureShare, EstimatesEveryShareAndChoosesTheLeastWork) {
    // Equal costs: the least second moment, 0.8 (J 30.3 against 31.1 and 31.3).
    EXPECT_NEAR(run(1.0), 0.8, 1e-12);
    // Part 2's rays five times dearer: 0.9 (work 37.6 against 42.4).
    EXPECT_NEAR(run(5.0), 0.9, 1e-12);
}

TEST(MixtureShare, KeepsItsShareUntilARayAddsSomething) {
    MixtureShare mix(0.5, 0.9, 0.1);
    mix.record(0.7, 0.0, 1.0);
    mix.update();
    EXPECT_DOUBLE_EQ(mix.share(), 0.5);
    EXPECT_THROW(MixtureShare(0.0, 0.9, 0.1), std::invalid_argument);
    EXPECT_THROW(MixtureShare(0.5, 1.0, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace fenestra
