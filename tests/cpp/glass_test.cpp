// thin_glass(): two parallel Fresnel surfaces with absorption in between. Checked against
// published values for 6 mm clear float glass, against an independent implementation written
// out here, and against the wrong shortcut (averaging s and p before the slab formula).
#include "scene/glass.h"

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>

namespace fenestra {
namespace {

constexpr double kIor = 1.52, kTau = 0.96;  // clear float glass, 6 mm
const double kPiHere = std::acos(-1.0);

double cos_deg(double deg) {
    return std::cos(deg * kPiHere / 180.0);
}

// Independent reference: a slab of two identical interfaces with single-surface reflectance
// r and one-pass internal transmittance t, summing all inter-reflections (geometric series).
struct Slab {
    double r, t;
};
Slab slab_series(double r, double t) {
    const double denom = 1.0 - r * r * t * t;
    return {r + (1 - r) * (1 - r) * r * t * t / denom, (1 - r) * (1 - r) * t / denom};
}

struct Reference {
    double rs, rp, tau;  // single-surface reflectances, one-pass transmittance
};
Reference interfaces(double cos_i, double n, double transmissivity) {
    const double sin_i = std::sqrt(1 - cos_i * cos_i);
    const double sin_t = sin_i / n;  // Snell
    const double cos_t = std::sqrt(1 - sin_t * sin_t);
    const double rs = std::pow((cos_i - n * cos_t) / (cos_i + n * cos_t), 2);
    const double rp = std::pow((cos_t - n * cos_i) / (cos_t + n * cos_i), 2);
    // Internal transmissivity is per normal thickness; the refracted path is 1/cos_t longer.
    return {rs, rp, std::pow(transmissivity, 1 / cos_t)};
}

// The right way: each polarization through the slab separately, then the average.
GlassResponse reference_glass(double cos_i, double n, double transmissivity) {
    const Reference f = interfaces(cos_i, n, transmissivity);
    const Slab s = slab_series(f.rs, f.tau), p = slab_series(f.rp, f.tau);
    return {0.5 * (s.r + p.r), 0.5 * (s.t + p.t)};
}

// The shortcut the code must not take: average rs and rp first, one slab for both.
GlassResponse averaged_first(double cos_i, double n, double transmissivity) {
    const Reference f = interfaces(cos_i, n, transmissivity);
    const Slab a = slab_series(0.5 * (f.rs + f.rp), f.tau);
    return {a.r, a.t};
}

// The figures for 6 mm clear float (n = 1.52, internal transmissivity 0.96): 0.881 at
// normal incidence and 0.801 at 60 degrees, to 3 decimals. The exact values are 0.88146 and
// 0.80152, so the figures are the first three decimals (0.80152 would round to 0.802).
TEST(ThinGlass, ClearFloatAtNormalAnd60Degrees) {
    const double t0 = thin_glass(1.0, kIor, kTau).transmittance;
    const double t60 = thin_glass(cos_deg(60), kIor, kTau).transmittance;
    EXPECT_EQ(std::floor(t0 * 1000), 881) << t0;
    EXPECT_EQ(std::floor(t60 * 1000), 801) << t60;
    // Normal incidence in closed form: r = ((n-1)/(n+1))^2, T = (1-r)^2 tau / (1 - r^2 tau^2).
    const double r = std::pow((kIor - 1) / (kIor + 1), 2);
    EXPECT_NEAR(t0, (1 - r) * (1 - r) * kTau / (1 - r * r * kTau * kTau), 1e-14);
}

// Energy: reflection plus transmission never exceeds what came in, at any angle.
TEST(ThinGlass, ReflectancePlusTransmittanceAtMostOne) {
    for (double tau : {0.5, 0.9, 0.96, 1.0})
        for (double ior : {1.0, 1.33, 1.52, 2.4})
            for (int k = 0; k <= 899; ++k) {
                const double c = cos_deg(0.1 * k);
                const GlassResponse g = thin_glass(c, ior, tau);
                EXPECT_GE(g.reflectance, 0.0)
                    << "ior " << ior << " tau " << tau << " deg " << 0.1 * k;
                EXPECT_GE(g.transmittance, 0.0)
                    << "ior " << ior << " tau " << tau << " deg " << 0.1 * k;
                EXPECT_LE(g.reflectance + g.transmittance, 1.0 + 1e-12)
                    << "ior " << ior << " tau " << tau << " deg " << 0.1 * k;
            }
}

// Transmission falls monotonically with incidence angle and vanishes at grazing incidence.
TEST(ThinGlass, TransmittanceVanishesAtGrazing) {
    double previous = 2.0;
    for (int deg = 0; deg <= 89; ++deg) {
        const double t = thin_glass(cos_deg(deg), kIor, kTau).transmittance;
        EXPECT_LT(t, previous) << deg << " degrees";
        previous = t;
    }
    EXPECT_LT(thin_glass(cos_deg(89.9), kIor, kTau).transmittance, 2e-3);
    EXPECT_LT(thin_glass(1e-6, kIor, kTau).transmittance, 1e-4);
    EXPECT_LT(thin_glass(1e-9, kIor, kTau).transmittance, 1e-6);
    EXPECT_GT(thin_glass(1e-6, kIor, kTau).reflectance, 0.999);
}

// Without absorption nothing is lost: R + T = 1 at every angle.
TEST(ThinGlass, NoAbsorptionConservesEnergy) {
    for (double ior : {1.2, 1.52, 2.0})
        for (int k = 0; k <= 89; ++k) {
            const GlassResponse g = thin_glass(cos_deg(k), ior, 1.0);
            EXPECT_NEAR(g.reflectance + g.transmittance, 1.0, 1e-12)
                << "ior " << ior << " deg " << k;
        }
}

// Exactly grazing (cos_incidence 0 or within rounding of it) must still give numbers, also for
// an index-1 pane (an invisible aperture face), whose two interfaces reflect nothing.
TEST(ThinGlass, FiniteAtExactlyGrazingIncidence) {
    for (double ior : {1.0, 1.0 + 1e-12, 1.52})
        for (double tau : {0.96, 1.0})
            for (double c : {0.0, 1e-12, 1e-9, 5e-9, cos_deg(90)}) {
                const GlassResponse g = thin_glass(c, ior, tau);
                EXPECT_TRUE(std::isfinite(g.reflectance) && std::isfinite(g.transmittance))
                    << "ior " << ior << " tau " << tau << " cos " << c << ": R " << g.reflectance
                    << " T " << g.transmittance;
                EXPECT_LE(g.reflectance + g.transmittance, 1.0 + 1e-12)
                    << "ior " << ior << " tau " << tau << " cos " << c;
            }
}

// An index of 1 is no interface at all: everything passes, minus absorption.
TEST(ThinGlass, IndexOneIsJustAbsorption) {
    EXPECT_NEAR(thin_glass(1.0, 1.0, 1.0).transmittance, 1.0, 1e-12);
    EXPECT_NEAR(thin_glass(1.0, 1.0, 0.9).transmittance, 0.9, 1e-12);
    EXPECT_NEAR(thin_glass(1.0, 1.0, 0.9).reflectance, 0.0, 1e-12);
}

// The pane is symmetric: hitting it from the back (negative cosine) gives the same response.
TEST(ThinGlass, BothSidesAlike) {
    for (double deg : {0.0, 30.0, 60.0, 80.0}) {
        const GlassResponse front = thin_glass(cos_deg(deg), kIor, kTau);
        const GlassResponse back = thin_glass(-cos_deg(deg), kIor, kTau);
        EXPECT_DOUBLE_EQ(front.transmittance, back.transmittance) << deg;
        EXPECT_DOUBLE_EQ(front.reflectance, back.reflectance) << deg;
    }
}

// Agrees with the independent implementation above at several angles and glasses.
TEST(ThinGlass, MatchesIndependentImplementation) {
    for (double tau : {0.8, 0.96, 1.0})
        for (double ior : {1.33, 1.52, 1.9})
            for (double deg : {0.0, 10.0, 30.0, 45.0, 60.0, 70.0, 75.0, 80.0, 85.0, 89.0}) {
                const GlassResponse want = reference_glass(cos_deg(deg), ior, tau);
                const GlassResponse got = thin_glass(cos_deg(deg), ior, tau);
                EXPECT_NEAR(got.transmittance, want.transmittance, 1e-12)
                    << "ior " << ior << " tau " << tau << " deg " << deg;
                EXPECT_NEAR(got.reflectance, want.reflectance, 1e-12)
                    << "ior " << ior << " tau " << tau << " deg " << deg;
            }
}

// Averaging rs and rp before the slab formula is measurably wrong (the issue quotes 1.5% at
// 60 degrees and 4% at 75); the code must match the per-polarization result instead.
TEST(ThinGlass, PolarizationsAreNotAveragedFirst) {
    struct Case {
        double deg, min_relative_difference;
    };
    for (Case c : {Case{60, 0.01}, Case{75, 0.03}}) {
        const double right = reference_glass(cos_deg(c.deg), kIor, kTau).transmittance;
        const double wrong = averaged_first(cos_deg(c.deg), kIor, kTau).transmittance;
        ASSERT_GT((right - wrong) / right, c.min_relative_difference) << c.deg << " degrees";
        const double got = thin_glass(cos_deg(c.deg), kIor, kTau).transmittance;
        EXPECT_NEAR(got, right, 1e-12) << c.deg << " degrees";
        EXPECT_GT(std::abs(got - wrong) / right, c.min_relative_difference) << c.deg << " degrees";
    }
}

}  // namespace
}  // namespace fenestra
