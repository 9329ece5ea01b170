// The sky goniogram: illuminance integrals against closed forms, the CIE scaling, the black
// lower hemisphere, the azimuth convention (clockwise from north, +x east, +y north), and the
// validation of user tables.
#include "sky/sky.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "sky/sun.h"

namespace fenestra {
namespace {

// Unit vector at elevation `el` above the horizon and azimuth `az` clockwise from north.
Vec3 dir(double el_deg, double az_deg) {
    const double e = radians(el_deg), a = radians(az_deg);
    return {std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
}

// A uniform sky of luminance L gives E = pi L on a horizontal plane.
TEST(Sky, UniformHorizontalIlluminanceIsPiL) {
    for (double L : {1.0, 1000.0, 3183.1}) {
        const Sky sky = Sky::uniform(L);
        EXPECT_NEAR(sky.horizontal_illuminance(), kPi * L, 1e-9 * kPi * L) << L;
        EXPECT_DOUBLE_EQ(sky.luminance(dir(45, 123)), L);
    }
}

// A plane tilted by beta from horizontal under a uniform sky (no ground): E = pi L (1 + cos
// beta) / 2, so pi L / 2 on any vertical plane, whatever it faces.
TEST(Sky, UniformTiltedIlluminance) {
    const double L = 1000;
    const Sky sky = Sky::uniform(L);
    for (Vec3 n : {Vec3{1, 0, 0}, Vec3{0, -1, 0}, Vec3{0.6, -0.8, 0}, Vec3{-0.28, 0.96, 0}})
        EXPECT_NEAR(sky.illuminance(n), kPi * L / 2, 1e-4 * kPi * L / 2)
            << n.x << " " << n.y << " " << n.z;
    for (double beta : {30.0, 45.0, 120.0}) {
        const Vec3 n{std::sin(radians(beta)) * 0.6, -std::sin(radians(beta)) * 0.8,
                     std::cos(radians(beta))};
        const double want = kPi * L * (1 + std::cos(radians(beta))) / 2;
        EXPECT_NEAR(sky.illuminance(n), want, 1e-4 * want) << "tilt " << beta;
    }
}

// Traditional CIE overcast, L = Lz (1 + 2 cos z) / 3: E_h = 7 pi Lz / 9. The tolerance is the
// tabulation error of the 1-degree grid.
TEST(Sky, CieOvercastType16FromZenithLuminance) {
    const double lz = 2500;
    const Sky sky = Sky::cie(16, 30, 180, 0, lz);
    EXPECT_NEAR(sky.horizontal_illuminance(), 7 * kPi * lz / 9, 1e-4 * 7 * kPi * lz / 9);
    EXPECT_NEAR(sky.luminance({0, 0, 1}), lz, 1e-9 * lz);
    EXPECT_NEAR(sky.luminance(dir(30, 77)), lz * (1 + 2 * std::sin(radians(30))) / 3, 1e-3 * lz);
}

// Scaling by horizontal illuminance gives that illuminance, for every standard sky type.
TEST(Sky, CieScaledByHorizontalIlluminance) {
    for (int type = 1; type <= 16; ++type) {
        const Sky sky = Sky::cie(type, 40, 200, 10000, 0);
        EXPECT_NEAR(sky.horizontal_illuminance(), 10000, 1e-9 * 10000) << "type " << type;
    }
    EXPECT_NEAR(Sky::cie(12, 40, 200, 10000, 0).horizontal_illuminance(), 10000, 1e-9 * 10000);
}

// The ground is geometry, so the sky is black at and below the horizon.
TEST(Sky, BlackBelowTheHorizon) {
    const Sky skies[] = {Sky::uniform(1000), Sky::cie(12, 40, 200, 10000, 0),
                         Sky::cie(16, 40, 200, 10000, 0)};
    for (const Sky& sky : skies) {
        EXPECT_GT(sky.luminance(dir(1, 200)), 0) << sky.description();
        EXPECT_EQ(sky.luminance(dir(0, 200)), 0) << sky.description();
        EXPECT_EQ(sky.luminance(dir(-5, 200)), 0) << sky.description();
        EXPECT_EQ(sky.luminance(dir(-45, 20)), 0) << sky.description();
        EXPECT_EQ(sky.luminance({0, 0, -1}), 0) << sky.description();
        EXPECT_EQ(sky.illuminance({0, 0, -1}), 0) << sky.description();
    }
}

// Azimuth clockwise from north: a clear sky (type 12) with the sun at azimuth 90 is brighter
// toward the east (+x) than toward the west (-x) at the same elevation, and brightest near the
// sun.
TEST(Sky, AzimuthConventionEastIsPlusX) {
    const Sky sky = Sky::cie(12, 30, 90, 10000, 0);
    const double east = sky.luminance(normalize(Vec3{1, 0, std::tan(radians(35))}));
    const double west = sky.luminance(normalize(Vec3{-1, 0, std::tan(radians(35))}));
    const double north = sky.luminance(dir(35, 0)), south = sky.luminance(dir(35, 180));
    EXPECT_GT(east, 2 * west);
    EXPECT_GT(east, north);
    EXPECT_GT(east, south);
    EXPECT_NEAR(north, south, 1e-3 * north);  // symmetric about the sun's vertical plane
    EXPECT_NEAR(sky.luminance(dir(35, 90)), east, 1e-9 * east);
    // A sun due south: the north sky is the dark side.
    const Sky south_sun = Sky::cie(12, 30, 180, 10000, 0);
    EXPECT_GT(south_sun.luminance(dir(45, 180)), 2 * south_sun.luminance(dir(45, 0)));
    // Illuminance on a plane facing the sun exceeds that on the opposite plane.
    EXPECT_GT(sky.illuminance({1, 0, 0}), sky.illuminance({-1, 0, 0}));
}

// The sun uses the same convention: due south at 60 degrees is (0, -cos 60, sin 60).
TEST(Sky, SunDirectionConvention) {
    const Vec3 s = Sun(60, 180, 80000, 0.53).direction();
    EXPECT_NEAR(s.x, 0, 1e-12);
    EXPECT_NEAR(s.y, -std::cos(radians(60)), 1e-12);
    EXPECT_NEAR(s.z, std::sin(radians(60)), 1e-12);
    const Vec3 e = Sun(30, 90, 80000, 0.53).direction();
    EXPECT_NEAR(e.x, std::cos(radians(30)), 1e-12);
    EXPECT_NEAR(e.y, 0, 1e-12);
}

// A table reads back at its nodes, and interpolates bilinearly between them.
TEST(Sky, TableInterpolates) {
    // theta 0, 45, 90; phi 0, 180.
    const Sky sky = Sky::table({0, 45, 90}, {0, 180}, {100, 100, 200, 400, 300, 500});
    EXPECT_NEAR(sky.luminance(dir(45, 0)), 200, 1e-9);
    EXPECT_NEAR(sky.luminance(dir(45, 180)), 400, 1e-9);
    EXPECT_NEAR(sky.luminance(dir(45, 90)), 300, 1e-9);
    EXPECT_NEAR(sky.luminance(dir(45, 270)), 300, 1e-9);  // wraps from 180 back to 360 = 0
}

// A draw inside a cell carries the luminance the table gives its direction: on fine rows
// (the series for θ - θ_i and φ - φ_j) and on coarse ones (acos, sincos_turns).
TEST(Sky, DrawInCellCarriesTheTableLuminance) {
    const Sky fine = Sky::cie(12, 35, 235, 15000, 0);
    const Sky coarse = Sky::table({0, 30, 60, 90}, {0, 120, 240},
                                  {500, 500, 500, 300, 800, 200, 100, 900, 400, 50, 700, 600});
    // Rows of 2.8°, just under the series' limit, alternating 1 and 1000 cd/m²: the luminance
    // follows θ - θ_i steeply, so every term of the series counts (and the 1000:1 contrast
    // leaves rounding of ~1e-12 relative where the table is dim).
    std::vector<double> theta, steep;
    for (int i = 0; i <= 32; ++i) {
        theta.push_back(90.0 * i / 32);
        steep.insert(steep.end(), {i % 2 ? 1000.0 : 1.0, i % 2 ? 1000.0 : 1.0});
    }
    const Sky edge = Sky::table(theta, {0, 180}, steep);
    // Columns of 2.8°, just under the azimuth series' limit.
    std::vector<double> phi, around;
    for (int j = 0; j < 128; ++j) phi.push_back(360.0 * j / 128);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 128; ++j) around.push_back(j % 2 ? 1000.0 : 1.0 + i);
    const Sky edge_phi = Sky::table({0, 45, 90}, phi, around);
    for (const auto& [sky, tolerance] :
         {std::pair{&fine, 1e-12}, {&coarse, 1e-12}, {&edge, 1e-11}, {&edge_phi, 1e-11}}) {
        for (int k = 0; k < 20000; ++k) {
            const int cell = (k * 7919) % sky->cell_count();
            const double u1 = (k % 101 + 0.5) / 101, u2 = (k % 97 + 0.5) / 97;
            const Sky::Direction d = sky->sample_in_cell(cell, u1, u2);
            ASSERT_EQ(sky->cell_of(d.v), cell);
            ASSERT_NEAR(d.luminance, sky->luminance(d.v), tolerance * sky->luminance(d.v))
                << "cell " << cell;
            // The direction (u1, u2) name, to rounding: uniform in cos θ and in φ over the cell.
            const int i = cell / sky->phi_cells(), j = cell % sky->phi_cells();
            const double c0 = std::cos(radians(sky->theta_deg()[i])),
                         c1 = std::cos(radians(sky->theta_deg()[i + 1]));
            const double p0 = radians(sky->phi_deg()[j]),
                         p1 = j + 1 < sky->phi_cells() ? radians(sky->phi_deg()[j + 1]) : 2 * kPi;
            const double ct = c0 + (c1 - c0) * u1, st = std::sqrt(1 - ct * ct),
                         p = p0 + (p1 - p0) * u2;
            ASSERT_LT(length(d.v - Vec3{st * std::sin(p), st * std::cos(p), ct}), 1e-15)
                << "cell " << cell;
        }
    }
}

// Negative or non-finite luminances and inconsistent shapes are refused.
TEST(Sky, TableRejectsBadInput) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    // Values.
    EXPECT_THROW(Sky::table({0, 90}, {0}, {1, -1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, 90}, {0}, {nan, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, 90}, {0}, {1, inf}), std::invalid_argument);
    // Shapes: luminance not len(theta) x len(phi).
    EXPECT_THROW(Sky::table({0, 90}, {0, 180}, {1, 1, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, 90}, {0}, {1, 1, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, 90}, {0}, {}), std::invalid_argument);
    // Theta must run from 0 to 90, strictly ascending, at least two values.
    EXPECT_THROW(Sky::table({0, 80}, {0}, {1, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({10, 90}, {0}, {1, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, 100}, {0}, {1, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({90, 0}, {0}, {1, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, 45, 45, 90}, {0}, {1, 1, 1, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0}, {0}, {1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, nan, 90}, {0}, {1, 1, 1}), std::invalid_argument);
    // Phi from 0, ascending, below 360 (a closing 360 column only if it repeats phi = 0).
    EXPECT_THROW(Sky::table({0, 90}, {}, {}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, 90}, {10, 180}, {1, 1, 1, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, 90}, {0, 180, 90}, {1, 1, 1, 1, 1, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, 90}, {0, 400}, {1, 1, 1, 1}), std::invalid_argument);
    EXPECT_THROW(Sky::table({0, 90}, {0, 360}, {1, 2, 1, 1}), std::invalid_argument);
    EXPECT_NO_THROW(Sky::table({0, 90}, {0, 180, 360}, {1, 2, 1, 3, 4, 3}));
    // And the other constructors.
    EXPECT_THROW(Sky::uniform(-1), std::invalid_argument);
    EXPECT_THROW(Sky::uniform(nan), std::invalid_argument);
    EXPECT_THROW(Sky::cie(0, 40, 200, 10000, 0), std::invalid_argument);
    EXPECT_THROW(Sky::cie(17, 40, 200, 10000, 0), std::invalid_argument);
    EXPECT_THROW(Sky::cie(12, 40, 200, 0, 0), std::invalid_argument);
    EXPECT_THROW(Sky::cie(12, 40, 200, 10000, 3000), std::invalid_argument);
    EXPECT_THROW(Sky::cie(12, -5, 200, 10000, 0), std::invalid_argument);
}

// Non-finite CIE parameters must be refused too, rather than yield an infinite or NaN sky.
TEST(Sky, CieRejectsNonFiniteParameters) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_THROW(Sky::cie(12, 40, 200, inf, 0), std::invalid_argument);
    EXPECT_THROW(Sky::cie(16, 40, 200, 0, inf), std::invalid_argument);
    EXPECT_THROW(Sky::cie(12, 40, nan, 10000, 0), std::invalid_argument);
    EXPECT_THROW(Sky::cie(12, 40, inf, 10000, 0), std::invalid_argument);
}

}  // namespace
}  // namespace fenestra
