// Statistical tests of the portal strategy (Algorithm 1 of METHOD.md) against its own densities:
// the triangle choice (1), the sky-cell table and the direction density (2)-(3), the origins on
// the portals, the overlap rejection (5), the weight/density consistency and the flux carried
// through the portals. Every reference value is computed here independently (the test's own
// rectangles, brute-force quadrature over the sky with Sky::luminance); every statistic is
// compared with the chi-square (or normal) quantile at p = 1e-4, so a correct implementation
// fails a given check about once in 10^4 seeds. Seeds are fixed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "emission/emission_factory.h"
#include "emission/light_sources.h"
#include "emission/portal_emission.h"
#include "emission/portals.h"
#include "math/frame.h"
#include "math/rng.h"
#include "scene/scene.h"
#include "scene/scene_desc.h"
#include "sky/sky.h"
#include "sky/sun.h"
#include "transport/portal_bounce.h"

namespace fenestra {
namespace {

constexpr double kP = 1e-4;  // significance of every statistical check in this file

// ---------------------------------------------------------------------------------------------
// Statistics

// z with P(Z > z) = p for a standard normal Z (bisection on erfc; exact to double precision).
double normal_upper_quantile(double p) {
    double lo = 0, hi = 40;
    for (int k = 0; k < 200; ++k) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(mid / std::sqrt(2.0)) > p ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

// Upper p-quantile of chi-square with `dof` degrees of freedom: exact for 1 and 2 dof
// (z^2 at p/2 two-sided, and -2 ln p), Wilson-Hilferty above (relative error < 1e-3 for
// dof >= 3 at p = 1e-4, always on the conservative side by less than that).
double chi2_threshold(int dof, double p = kP) {
    if (dof <= 0) return 0;
    if (dof == 1) {
        const double z = normal_upper_quantile(p / 2);
        return z * z;
    }
    if (dof == 2) return -2 * std::log(p);
    const double z = normal_upper_quantile(p), k = dof;
    const double a = 1 - 2 / (9 * k) + z * std::sqrt(2 / (9 * k));
    return k * a * a * a;
}

struct ChiSquare {
    double stat = 0;
    int dof = 0;
    double threshold = 0;
    int pooled_bins = 0;
    std::string describe() const {
        std::ostringstream s;
        s << "chi2 = " << stat << " with " << dof << " dof, threshold(p=1e-4) = " << threshold
          << " (" << pooled_bins << " bins pooled)";
        return s.str();
    }
    bool passes() const { return stat <= threshold; }
};

// Pearson's statistic of counts against expected counts (same total). Bins expected below
// `min_expected` are pooled into one bin; a count where nothing is expected is infinite.
ChiSquare chi_square(const std::vector<double>& observed, const std::vector<double>& expected,
                     double min_expected = 20) {
    ChiSquare r;
    double pooled_o = 0, pooled_e = 0;
    int bins = 0;
    for (std::size_t i = 0; i < observed.size(); ++i) {
        if (expected[i] <= 0) {
            if (observed[i] > 0) r.stat = std::numeric_limits<double>::infinity();
            continue;
        }
        if (expected[i] < min_expected) {
            pooled_o += observed[i];
            pooled_e += expected[i];
            ++r.pooled_bins;
            continue;
        }
        const double d = observed[i] - expected[i];
        r.stat += d * d / expected[i];
        ++bins;
    }
    if (pooled_e > 0) {
        const double d = pooled_o - pooled_e;
        r.stat += d * d / pooled_e;
        ++bins;
    }
    r.dof = bins - 1;
    r.threshold = chi2_threshold(r.dof);
    return r;
}

// Running mean and its standard error.
struct Mean {
    double n = 0, sum = 0, sum2 = 0;
    void add(double x) {
        n += 1;
        sum += x;
        sum2 += x * x;
    }
    double mean() const { return sum / n; }
    double standard_error() const {
        const double m = mean();
        return std::sqrt(std::max(0.0, sum2 / n - m * m) / (n - 1));
    }
};

// Two-sided normal quantile at p = 1e-4.
double z_threshold() {
    return normal_upper_quantile(kP / 2);
}

// ---------------------------------------------------------------------------------------------
// Geometry: the test's own description of the portals

Vec3 dir(double elevation_deg, double azimuth_deg) {
    const double e = radians(elevation_deg), a = radians(azimuth_deg);
    return {std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
}

// A parallelogram p0 + a e1 + b e2, a, b in [0, 1] (e1 ⊥ e2 in every use here).
struct Rect {
    std::string name;
    Vec3 p0, e1, e2;
    PortalTag tag = PortalTag::Window;
    Vec3 normal() const { return normalize(cross(e1, e2)); }
    double area() const { return length(cross(e1, e2)); }
    // Where the ray o + s d (s > 0) crosses the rectangle's plane, in (a, b); false when it
    // runs parallel or the plane is behind.
    bool plane_coords(Vec3 o, Vec3 d, double* a, double* b) const {
        const Vec3 n = cross(e1, e2);
        const double dn = dot(d, n);
        if (dn == 0) return false;
        const double s = dot(p0 - o, n) / dn;
        if (s <= 0) return false;
        const Vec3 q = o + d * s - p0;
        *a = dot(q, e1) / dot(e1, e1);
        *b = dot(q, e2) / dot(e2, e2);
        return true;
    }
    bool crossed_by(Vec3 o, Vec3 d) const {
        double a, b;
        return plane_coords(o, d, &a, &b) && a >= 0 && a <= 1 && b >= 0 && b <= 1;
    }
};

// A(v) = Σ S |v·n| over the test's rectangles.
double projected_area(const std::vector<Rect>& rects, Vec3 v) {
    double a = 0;
    for (const Rect& r : rects) a += r.area() * std::abs(dot(v, r.normal()));
    return a;
}

// A vertical window of width w and height h whose outward normal points to azimuth `az`.
Rect vertical_window(const std::string& name, Vec3 corner, double az_deg, double w, double h) {
    const double a = radians(az_deg);
    return {name, corner, Vec3{std::cos(a), -std::sin(a), 0} * w, Vec3{0, 0, h}, PortalTag::Window};
}

// Windows of the "mixed" building: different sizes and orientations, a tilted roof light and
// a door; the skewed window's plane runs through the middle of the 2-degree azimuth cells.
std::vector<Rect> mixed_portals(bool with_skewed) {
    const double t = radians(30);
    std::vector<Rect> r = {
        {"south", {1, 0, 1}, {2, 0, 0}, {0, 0, 1.5}, PortalTag::Window},
        {"east", {6, 1, 1}, {0, 1, 0}, {0, 0, 1}, PortalTag::Window},
        {"roof", {2, 2, 3}, {1, 0, 0}, Vec3{0, std::cos(t), std::sin(t)} * 0.8, PortalTag::Window},
        {"door", {0, 3, 0}, {0, 0.9, 0}, {0, 0, 2.1}, PortalTag::Door},
    };
    if (with_skewed) r.push_back(vertical_window("skewed", {2, 5, 0.8}, 201, 1.2, 1.0));
    return r;
}

// The same five portals 100 m apart: a line through two of them is then rare (~1e-5 of the
// rays), so the accepted rays follow equations (2)-(3) rather than the overlap density (5).
std::vector<Rect> spread_portals() {
    std::vector<Rect> r = mixed_portals(true);
    const Vec3 offsets[5] = {{0, 0, 0}, {100, 0, 0}, {-100, 0, 0}, {0, 100, 0}, {0, -100, 0}};
    for (int k = 0; k < 5; ++k) r[k].p0 = r[k].p0 + offsets[k];
    return r;
}

void add_rect(SceneDesc& desc, const Rect& r, const Material& m) {
    std::vector<double> v;
    for (Vec3 p : {r.p0, r.p0 + r.e1, r.p0 + r.e1 + r.e2, r.p0 + r.e2})
        v.insert(v.end(), {p.x, p.y, p.z});
    const auto tag = static_cast<int64_t>(r.tag);
    desc.add_mesh(r.name, v, {0, 1, 2, 0, 2, 3}, m, {tag, tag});
}

struct World {
    std::vector<Rect> portals;
    std::unique_ptr<Scene> scene;
    std::unique_ptr<LightSources> sources;
    std::unique_ptr<PortalEmission> emission;
    const Sky& sky() const { return *sources->sky(); }
};

// Portals as glass, plus an optional floor (tag 0) that enlarges the bounding sphere.
World make_world(std::vector<Rect> portals, std::optional<Sky> sky, std::optional<Sun> sun,
                 double defensive, bool floor = true) {
    SceneDesc desc;
    for (const Rect& r : portals) add_rect(desc, r, Material::glass(1.52, 1.0));
    if (floor)
        add_rect(desc, {"floor", {-2, -2, 0}, {10, 0, 0}, {0, 10, 0}, PortalTag::None},
                 Material::diffuse(Rgb(0.3)));
    World w;
    w.portals = std::move(portals);
    w.scene = std::make_unique<Scene>(desc);
    w.sources = std::make_unique<LightSources>(*w.scene, sky, sun);
    w.emission = std::make_unique<PortalEmission>(*w.sources, defensive,
                                                  std::make_shared<const Portals>(*w.scene));
    return w;
}

// ---------------------------------------------------------------------------------------------
// Sky quadrature, independent of Sky::integrate_cell: midpoint rule on n x n sub-cells in θ
// and φ, with Sky::luminance.

struct CellBox {
    double c0, c1, p0, p1;  // cos θ at the top (zenith side) and bottom edges; φ range, rad
    double solid_angle() const { return (c0 - c1) * (p1 - p0); }
};

CellBox cell_box(const Sky& sky, int cell) {
    const int i = cell / sky.phi_cells(), j = cell % sky.phi_cells();
    const auto& th = sky.theta_deg();
    const auto& ph = sky.phi_deg();
    const double p1 = j + 1 < static_cast<int>(ph.size()) ? ph[j + 1] : 360.0;
    return {std::cos(radians(th[i])), std::cos(radians(th[i + 1])), radians(ph[j]), radians(p1)};
}

Vec3 sky_dir(double ct, double phi) {
    const double st = std::sqrt(std::max(0.0, 1 - ct * ct));
    return {st * std::sin(phi), st * std::cos(phi), ct};
}

// Point of the cell at fractions (fu, fp) of its solid-angle coordinates.
Vec3 cell_point(const CellBox& b, double fu, double fp) {
    return sky_dir(b.c0 + (b.c1 - b.c0) * fu, b.p0 + (b.p1 - b.p0) * fp);
}

template <class F>
double cell_midpoint(const Sky& sky, const CellBox& b, int n, F f) {
    // Midpoints in θ with the sin θ Jacobian: in cos θ, sin θ has a square-root singularity at
    // the zenith that slows the midpoint rule to ~1e-3 in the zenith cells.
    const double t0 = std::acos(b.c0), t1 = std::acos(b.c1);
    double sum = 0;
    for (int a = 0; a < n; ++a) {
        const double t = t0 + (t1 - t0) * (a + 0.5) / n;
        for (int c = 0; c < n; ++c) {
            const Vec3 v = sky_dir(std::cos(t), b.p0 + (b.p1 - b.p0) * (c + 0.5) / n);
            sum += f(v) * sky.luminance(v) * std::sin(t);
        }
    }
    return sum * (t1 - t0) * (b.p1 - b.p0) / (n * n);
}

// Does the plane with normal n pass through the cell's interior (v·n changes sign on a
// 17 x 17 lattice of the cell, edges included)?
bool plane_cuts_cell(const CellBox& b, Vec3 n) {
    double lo = 1, hi = -1;
    for (int a = 0; a <= 16; ++a)
        for (int c = 0; c <= 16; ++c) {
            const double d = dot(cell_point(b, a / 16.0, c / 16.0), n);
            lo = std::min(lo, d);
            hi = std::max(hi, d);
        }
    return lo < -1e-12 && hi > 1e-12;
}

// Points a side for the reference quadrature of a cell: 16 per 2 degrees of azimuth (so 16 on
// the CIE grid, 240 on 30-degree cells), at least 128 where a portal plane cuts the cell (the
// kink of |v·n| costs the midpoint rule at most ~1/n^2 there) and in the zenith row.
int reference_points(const CellBox& b, bool kink) {
    const int n = std::max(16, static_cast<int>(std::ceil(8 * degrees(b.p1 - b.p0) - 1e-9)));
    // At the zenith the integrand starts as θ², where the midpoint rule is off by 1/(4n²).
    const bool zenith = b.c0 == 1.0;
    return kink || zenith ? std::max(128, n) : n;
}

// W_c = Σ_t S_t ∫_cell |v·n_t| g dω, brute force.
struct BruteSky {
    std::vector<double> w;   // per cell
    std::vector<char> kink;  // the test's own "a portal plane crosses the cell"
    double total = 0;
};

BruteSky brute_cell_weights(const Sky& sky, const std::vector<Rect>& portals) {
    BruteSky r;
    r.w.resize(sky.cell_count());
    r.kink.resize(sky.cell_count());
    for (int c = 0; c < sky.cell_count(); ++c) {
        const CellBox b = cell_box(sky, c);
        for (const Rect& p : portals) r.kink[c] |= plane_cuts_cell(b, p.normal());
        r.w[c] = cell_midpoint(sky, b, reference_points(b, r.kink[c]),
                               [&](Vec3 v) { return projected_area(portals, v); });
        r.total += r.w[c];
    }
    return r;
}

// ∫ S_k |v·n_k| g dω over the sky for one rectangle.
double brute_flux_of(const Sky& sky, const Rect& rect) {
    double s = 0;
    for (int c = 0; c < sky.cell_count(); ++c) {
        const CellBox b = cell_box(sky, c);
        s += cell_midpoint(sky, b, reference_points(b, plane_cuts_cell(b, rect.normal())),
                           [&](Vec3 v) { return rect.area() * std::abs(dot(v, rect.normal())); });
    }
    return s;
}

Sky cie_sky() {
    return Sky::cie(12, 40, 160, 20000, 0);  // CIE clear sky, sun at 40° elevation, SSE
}

// A coarse user table (15° x 30° cells) with a strong, smooth gradient: cells large enough that
// the shape of A(v) g(v) inside one matters.
Sky coarse_sky() {
    std::vector<double> th, ph, lum;
    for (int i = 0; i <= 6; ++i) th.push_back(15.0 * i);
    for (int j = 0; j < 12; ++j) ph.push_back(30.0 * j);
    const Vec3 bright = dir(35, 150);
    for (double t : th)
        for (double p : ph) {
            const Vec3 v = dir(90 - t, p);
            lum.push_back(2000 * (1 + 0.9 * dot(v, bright)) * (1 + 0.5 * std::cos(radians(t))));
        }
    return Sky::table(th, ph, lum, "coarse test table");
}

std::string cell_name(const Sky& sky, int c) {
    const int i = c / sky.phi_cells(), j = c % sky.phi_cells();
    std::ostringstream s;
    s << "cell " << c << " (theta " << sky.theta_deg()[i] << ".." << sky.theta_deg()[i + 1]
      << ", phi " << sky.phi_deg()[j] << "..)";
    return s.str();
}

// ---------------------------------------------------------------------------------------------
// 1. Triangle choice, equation (1)

TEST(PortalSampling, TriangleChoiceFollowsProjectedArea) {
    const std::vector<Rect> rects = mixed_portals(true);
    const World w = make_world(rects, Sky::uniform(1000), std::nullopt, 0.0);
    const Portals& portals = *w.emission->portals();
    ASSERT_EQ(portals.triangles().size(), 2 * rects.size());
    // The portal triangles are ours: each quad's two triangles have its normal and half its area.
    double total = 0;
    for (const Rect& r : rects) total += r.area();
    EXPECT_NEAR(portals.total_area(), total, 1e-6 * total);

    const std::vector<Vec3> directions = {
        dir(30, 200), dir(60, 80), dir(0, 90), {0, 0, 1}, normalize(Vec3{-0.3, 0.2, -0.9})};
    Rng rng(11, 1);
    const int n = 200000;
    for (Vec3 v : directions) {
        const double a = portals.projected_area(v);
        ASSERT_NEAR(a, projected_area(rects, v), 1e-6 * projected_area(rects, v));
        std::vector<double> expected(portals.triangles().size()), observed(expected.size());
        for (std::size_t t = 0; t < expected.size(); ++t) {
            const PortalTriangle& p = portals.triangles()[t];
            const Vec3 c = cross(p.b - p.a, p.c - p.a);  // 2 S_t n_t, recomputed here
            expected[t] = 0.5 * std::abs(dot(v, c));     // S_t |v·n_t|
        }
        double sum = 0;
        for (double e : expected) sum += e;
        for (double& e : expected) e *= n / sum;
        for (int k = 0; k < n; ++k) observed[portals.choose_triangle(v, a, rng.uniform())] += 1;
        const ChiSquare chi = chi_square(observed, expected, 5);
        std::printf("    [triangle] v = (%.3f, %.3f, %.3f): %s\n", v.x, v.y, v.z,
                    chi.describe().c_str());
        EXPECT_TRUE(chi.passes()) << "v = (" << v.x << ", " << v.y << ", " << v.z
                                  << "): " << chi.describe();
        for (std::size_t t = 0; t < expected.size(); ++t) {
            if (expected[t] < 1e-9 * n) {
                EXPECT_EQ(observed[t], 0) << "triangle " << t << " faces edge-on, yet chosen";
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 2. The sky-cell table, equation (2)

// W_ij of the core (pmf x total) against the brute-force integral, per significant cell; the
// cut cells (direct integration) separately from the |F·n| shortcut.
void check_cell_weights(const World& w, double tolerance) {
    const Sky& sky = w.sky();
    const PortalEmission& em = *w.emission;
    const BruteSky brute = brute_cell_weights(sky, w.portals);
    const Distribution1D& cells = em.sky_cells();
    ASSERT_EQ(cells.size(), static_cast<std::size_t>(sky.cell_count()));
    EXPECT_NEAR(cells.total(), brute.total, 1e-4 * brute.total);

    const double significant = 1e-4 * brute.total / sky.cell_count();
    int cut = 0, cut_checked = 0, uncut_checked = 0, bad_cut = 0, bad_uncut = 0;
    int kinks = 0, kink_not_flagged = 0;
    double worst_cut = 0, worst_uncut = 0;
    int worst_cut_cell = -1, worst_uncut_cell = -1;
    for (int c = 0; c < sky.cell_count(); ++c) {
        const bool is_cut = em.sky_cell_is_cut(c);
        cut += is_cut;
        if (brute.kink[c]) {
            ++kinks;
            if (!is_cut) ++kink_not_flagged;  // |F·n| would then be wrong for this cell
        }
        if (brute.w[c] < significant) continue;
        const double core = cells.pmf(c) * cells.total();
        const double rel = std::abs(core - brute.w[c]) / brute.w[c];
        if (is_cut) {
            ++cut_checked;
            bad_cut += rel > tolerance;
            if (rel > worst_cut) worst_cut = rel, worst_cut_cell = c;
        } else {
            ++uncut_checked;
            bad_uncut += rel > tolerance;
            if (rel > worst_uncut) worst_uncut = rel, worst_uncut_cell = c;
        }
    }
    std::printf(
        "    [cells] %d cells, %d flagged cut (%d significant), %d cut by a portal plane in the "
        "test's lattice; worst relative error: uncut %.3g (%s), cut %.3g (%s)\n",
        sky.cell_count(), cut, cut_checked, kinks, worst_uncut,
        worst_uncut_cell >= 0 ? cell_name(sky, worst_uncut_cell).c_str() : "-", worst_cut,
        worst_cut_cell >= 0 ? cell_name(sky, worst_cut_cell).c_str() : "-");
    EXPECT_GT(cut_checked, 0) << "no significant cell is cut by a portal plane";
    EXPECT_EQ(kink_not_flagged, 0) << "cells a portal plane crosses but not flagged cut";
    EXPECT_EQ(bad_uncut, 0) << bad_uncut << " of " << uncut_checked
                            << " uncut cells (|F.n| shortcut) off by more than " << tolerance
                            << "; worst " << worst_uncut << " in "
                            << (worst_uncut_cell >= 0 ? cell_name(sky, worst_uncut_cell) : "-");
    EXPECT_EQ(bad_cut, 0) << bad_cut << " of " << cut_checked
                          << " cut cells (direct integration) off by more than " << tolerance
                          << "; worst " << worst_cut << " in "
                          << (worst_cut_cell >= 0 ? cell_name(sky, worst_cut_cell) : "-");
}

// The reference quadrature is good to ~1e-5 (~1e-4 in cut cells); 1e-3 is what a table of
// integrals should deliver.
constexpr double kCellTolerance = 1e-3;

TEST(PortalSampling, SkyCellWeightsMatchQuadratureMixedPortals) {
    check_cell_weights(make_world(mixed_portals(true), cie_sky(), std::nullopt, 0.0),
                       kCellTolerance);
}

// A single window whose plane runs through the middle of a column of cells: there the cut
// cell's weight is the cut integral alone.
TEST(PortalSampling, SkyCellWeightsMatchQuadratureSkewedWindowCutsCells) {
    check_cell_weights(make_world({vertical_window("skewed", {0, 0, 1}, 201, 1.5, 1.2)}, cie_sky(),
                                  std::nullopt, 0.0),
                       kCellTolerance);
}

// A tilted roof light alone under a coarse table: its plane crosses the large cells obliquely.
TEST(PortalSampling, SkyCellWeightsMatchQuadratureRoofLightCoarseTable) {
    const double t = radians(30);
    check_cell_weights(make_world({{"roof",
                                    {0, 0, 3},
                                    {1.2, 0, 0},
                                    Vec3{0, std::cos(t), std::sin(t)} * 0.9,
                                    PortalTag::Window}},
                                  coarse_sky(), std::nullopt, 0.0),
                       kCellTolerance);
}

// M_ij >= A(v) g(v) everywhere in the cell, or the in-cell rejection would clip the density.
TEST(PortalSampling, SkyCellBoundHolds) {
    for (bool coarse : {false, true}) {
        const World w =
            make_world(mixed_portals(true), coarse ? coarse_sky() : cie_sky(), std::nullopt, 0.0);
        const Sky& sky = w.sky();
        Rng rng(coarse ? 7 : 8, 3);
        int violations = 0, tested = 0;
        double worst = 0, tightest = 0;
        for (int k = 0; k < 300000; ++k) {
            const int c =
                std::min(sky.cell_count() - 1, static_cast<int>(rng.uniform() * sky.cell_count()));
            const CellBox b = cell_box(sky, c);
            // One in four on an edge or corner, where bilinear luminance and |v·n| peak.
            double fu = rng.uniform(), fp = rng.uniform();
            const int edge = k % 8;
            if (edge == 1) fu = 0;
            if (edge == 2) fu = 1;
            if (edge == 3) fp = 0, fu = std::round(fu);
            if (edge == 4) fp = 1;
            Vec3 v = cell_point(b, std::min(fu, 1 - 1e-12), std::min(fp, 1 - 1e-12));
            if (sky.cell_of(v) != c) continue;
            const double ag = projected_area(w.portals, v) * sky.luminance(v);
            const double bound = w.emission->sky_cell_bound(c);
            ++tested;
            tightest = std::max(tightest, ag / bound);
            if (ag > bound * (1 + 1e-12)) {
                ++violations;
                worst = std::max(worst, ag / bound);
            }
        }
        std::printf("    [bound] %s sky: %d directions, max A g / M = %.4f\n",
                    coarse ? "coarse" : "CIE", tested, tightest);
        EXPECT_GT(tested, 250000);
        EXPECT_EQ(violations, 0) << (coarse ? "coarse" : "CIE") << " sky: A g exceeds M by "
                                 << worst;
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Directions and origins of the emitted sky rays

struct SkyRun {
    std::vector<double> per_cell;                      // accepted rays by cell of -direction
    double proposals = 0, accepted = 0, multiple = 0;  // multiple: accepted, >= 2 portals crossed
    std::vector<EmittedRay> kept;                      // accepted rays in `watch` cells
};

SkyRun run_sky(const World& w, int n, uint64_t seed, const std::vector<int>& watch = {}) {
    const Sky& sky = w.sky();
    SkyRun r;
    r.per_cell.assign(sky.cell_count(), 0);
    Rng rng(seed, 5);
    for (int k = 0; k < n; ++k) {
        const EmittedRay ray = w.emission->sample(rng);
        r.proposals += 1;
        if (ray.flux.is_black()) continue;
        EXPECT_EQ(ray.source, Source::Sky);
        const int c = sky.cell_of(-ray.direction);
        if (c < 0) {
            ADD_FAILURE() << "an accepted sky ray comes from below the horizon";
            continue;
        }
        r.accepted += 1;
        r.per_cell[c] += 1;
        int crossed = 0;
        for (const Rect& p : w.portals) crossed += p.crossed_by(ray.origin, ray.direction);
        r.multiple += crossed > 1;
        if (std::find(watch.begin(), watch.end(), c) != watch.end()) r.kept.push_back(ray);
    }
    return r;
}

// Accepted directions follow equation (2): the cell of an accepted ray has probability
// P_ij ∝ W_ij (the table the core built, itself checked against quadrature above). The
// second statistic, printed for diagnosis, tests the law the core's single-shot rejection
// actually produces: P_ij a_ij / Σ P a with a_ij = W_ij / (Ω_ij M_ij), the acceptance in the cell.
void check_accepted_cells(const World& w, int n, uint64_t seed) {
    const Sky& sky = w.sky();
    const PortalEmission& em = *w.emission;
    const BruteSky brute = brute_cell_weights(sky, w.portals);
    const SkyRun run = run_sky(w, n, seed);
    std::vector<double> method(sky.cell_count()), actual(sky.cell_count());
    double actual_sum = 0;
    for (int c = 0; c < sky.cell_count(); ++c) {
        method[c] = em.sky_cells().pmf(c) * run.accepted;
        const double acceptance =
            em.sky_cells().pmf(c) > 0
                ? brute.w[c] / (sky.cell_solid_angle(c) * em.sky_cell_bound(c))
                : 0.0;
        actual[c] = em.sky_cells().pmf(c) * acceptance;
        actual_sum += actual[c];
    }
    for (double& a : actual) a *= run.accepted / actual_sum;
    const ChiSquare chi = chi_square(run.per_cell, method);
    const ChiSquare chi_actual = chi_square(run.per_cell, actual);
    // The same counts in 10 groups of cells of equal expected mass, ordered by the cell's
    // acceptance a_c (fixed before sampling: it depends on the tables only). Equation (2) says
    // every group gets its share whatever a_c is; this is the powerful direction when the
    // per-cell test has ~100 counts a cell.
    std::vector<int> order;
    for (int c = 0; c < sky.cell_count(); ++c)
        if (method[c] > 0) order.push_back(c);
    auto acceptance = [&](int c) { return actual[c] / method[c]; };
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return acceptance(a) < acceptance(b); });
    constexpr int kGroups = 10;
    std::vector<double> g_obs(kGroups), g_method(kGroups), g_actual(kGroups), g_low(kGroups, 2);
    double cum = 0;
    for (int c : order) {
        const int g = std::min(kGroups - 1, static_cast<int>(cum / run.accepted * kGroups));
        cum += method[c];
        g_obs[g] += run.per_cell[c];
        g_method[g] += method[c];
        g_actual[g] += actual[c];
        g_low[g] = std::min(g_low[g], acceptance(c) * actual_sum);
    }
    const ChiSquare grouped = chi_square(g_obs, g_method);
    const ChiSquare grouped_actual = chi_square(g_obs, g_actual);
    std::ostringstream groups;
    for (int g = 0; g < kGroups; ++g)
        groups << " [a>=" << g_low[g] << ": obs/eq2 " << g_obs[g] / g_method[g] << "]";
    std::printf(
        "    [cells] %.0f proposals, acceptance %.4f (single-shot rejection predicts %.4f), %.0f "
        "through 2 portals\n      per cell vs equation (2): %s; vs P*acceptance: %s\n"
        "      grouped by acceptance vs equation (2): %s; vs P*acceptance: %s\n     %s\n",
        run.proposals, run.accepted / run.proposals, actual_sum, run.multiple,
        chi.describe().c_str(), chi_actual.describe().c_str(), grouped.describe().c_str(),
        grouped_actual.describe().c_str(), groups.str().c_str());
    EXPECT_TRUE(chi.passes())
        << "accepted sky directions do not follow equation (2) (cells ∝ W_ij): " << chi.describe()
        << ". Against P_ij x (cell acceptance W_ij / (Omega_ij M_ij)), the "
        << "law of rejection without resampling in the cell: " << chi_actual.describe();
    EXPECT_TRUE(grouped.passes())
        << "accepted sky rays, cells grouped by their acceptance a_c, do not follow equation "
        << "(2): " << grouped.describe() << "; against P_ij a_ij: " << grouped_actual.describe()
        << ";" << groups.str();
}

TEST(PortalSampling, AcceptedSkyCellsFollowEquation2CieSky) {
    check_accepted_cells(make_world(spread_portals(), cie_sky(), std::nullopt, 0.0), 2000000, 21);
}

TEST(PortalSampling, AcceptedSkyCellsFollowEquation2CoarseTable) {
    check_accepted_cells(make_world(spread_portals(), coarse_sky(), std::nullopt, 0.0), 400000, 22);
}

// Equation (3): inside a cell, accepted directions have density ∝ A(v) g(v). Histogram over a
// 4 x 4 grid of equal-solid-angle sub-cells against brute-force ∫_sub A g / ∫_cell A g, for the
// heaviest cell, the heaviest cut cell and the heaviest zenith cell of the coarse table.
TEST(PortalSampling, DirectionInsideCellFollowsEquation3) {
    const World w = make_world(spread_portals(), coarse_sky(), std::nullopt, 0.0);
    const Sky& sky = w.sky();
    const PortalEmission& em = *w.emission;
    int heaviest = 0, heaviest_cut = -1, heaviest_zenith = 0;
    for (int c = 0; c < sky.cell_count(); ++c) {
        const double p = em.sky_cells().pmf(c);
        if (p > em.sky_cells().pmf(heaviest)) heaviest = c;
        if (em.sky_cell_is_cut(c) && plane_cuts_cell(cell_box(sky, c), w.portals[2].normal()) &&
            (heaviest_cut < 0 || p > em.sky_cells().pmf(heaviest_cut)))
            heaviest_cut = c;
        if (c < sky.phi_cells() && p > em.sky_cells().pmf(heaviest_zenith)) heaviest_zenith = c;
    }
    ASSERT_GE(heaviest_cut, 0);
    const std::vector<int> watch = {heaviest, heaviest_cut, heaviest_zenith};
    const SkyRun run = run_sky(w, 1000000, 41, watch);
    constexpr int kSub = 4;
    for (int c : watch) {
        const CellBox b = cell_box(sky, c);
        std::vector<double> expected(kSub * kSub), observed(kSub * kSub);
        double total = 0;
        for (int a = 0; a < kSub; ++a)
            for (int p = 0; p < kSub; ++p) {
                const CellBox s{
                    b.c0 + (b.c1 - b.c0) * a / kSub, b.c0 + (b.c1 - b.c0) * (a + 1) / kSub,
                    b.p0 + (b.p1 - b.p0) * p / kSub, b.p0 + (b.p1 - b.p0) * (p + 1) / kSub};
                expected[a * kSub + p] =
                    cell_midpoint(sky, s, 96, [&](Vec3 v) { return projected_area(w.portals, v); });
                total += expected[a * kSub + p];
            }
        double count = 0;
        for (const EmittedRay& ray : run.kept) {
            const Vec3 v = -ray.direction;
            if (sky.cell_of(v) != c) continue;
            const double fu = (b.c0 - v.z) / (b.c0 - b.c1);
            double phi = std::atan2(v.x, v.y);
            if (phi < 0) phi += 2 * kPi;
            const double fp = (phi - b.p0) / (b.p1 - b.p0);
            const int a = std::clamp(static_cast<int>(fu * kSub), 0, kSub - 1);
            const int p = std::clamp(static_cast<int>(fp * kSub), 0, kSub - 1);
            observed[a * kSub + p] += 1;
            count += 1;
        }
        for (double& e : expected) e *= count / total;
        const ChiSquare chi = chi_square(observed, expected);
        std::printf("    [in-cell] %s (%s): %.0f rays, %s; %.0f through 2 portals overall\n",
                    cell_name(sky, c).c_str(), em.sky_cell_is_cut(c) ? "cut" : "uncut", count,
                    chi.describe().c_str(), run.multiple);
        EXPECT_GT(count, 1000);
        EXPECT_TRUE(chi.passes()) << cell_name(sky, c) << ": " << chi.describe();
    }
}

// Origins: the accepted rays cross the window at points uniform over it, their origins lie
// outside the bounding sphere, and the line does cross a portal (the core's count and ours).
TEST(PortalSampling, OriginsUniformOnWindow) {
    const Rect window{"south", {1, 0, 1}, {2, 0, 0}, {0, 0, 1.2}, PortalTag::Window};
    const World w = make_world({window}, cie_sky(), Sun(35, 200, 80000), 0.0);
    const Scene& scene = *w.scene;
    constexpr int kA = 8, kB = 6;
    std::vector<double> sky_hist(kA * kB), sun_hist(kA * kB);
    double sky_n = 0, sun_n = 0;
    int outside = 0, not_inside_sphere = 0, core_misses = 0;
    Rng rng(51, 6);
    for (int k = 0; k < 400000; ++k) {
        const EmittedRay ray = w.emission->sample(rng);
        if (ray.flux.is_black()) continue;
        EXPECT_NEAR(length(ray.direction), 1.0, 1e-12);
        if (length(ray.origin - scene.center()) <= scene.radius()) ++not_inside_sphere;
        if (w.emission->portals()->crossings(ray.origin, ray.direction) < 1) ++core_misses;
        double a, b;
        if (!window.plane_coords(ray.origin, ray.direction, &a, &b) || a < -1e-9 || a > 1 + 1e-9 ||
            b < -1e-9 || b > 1 + 1e-9) {
            ++outside;
            continue;
        }
        const int bin = std::clamp(static_cast<int>(a * kA), 0, kA - 1) * kB +
                        std::clamp(static_cast<int>(b * kB), 0, kB - 1);
        if (ray.source == Source::Sky) {
            sky_hist[bin] += 1;
            sky_n += 1;
        } else {
            sun_hist[bin] += 1;
            sun_n += 1;
        }
    }
    EXPECT_EQ(outside, 0) << "accepted rays that miss the only window";
    EXPECT_EQ(not_inside_sphere, 0) << "origins inside the scene's bounding sphere";
    EXPECT_EQ(core_misses, 0) << "accepted rays whose line Portals::crossings says misses";
    EXPECT_GT(sky_n, 10000);
    EXPECT_GT(sun_n, 10000);
    for (auto [name, hist, n] :
         {std::tuple{"sky", &sky_hist, sky_n}, std::tuple{"sun", &sun_hist, sun_n}}) {
        const std::vector<double> uniform(kA * kB, n / (kA * kB));
        const ChiSquare chi = chi_square(*hist, uniform);
        std::printf("    [origin] %s: %.0f rays, %s\n", name, n, chi.describe().c_str());
        EXPECT_TRUE(chi.passes()) << name << " rays: " << chi.describe();
    }
}

// Two windows of different size and orientation, far apart (lines through both are ~1e-5 of
// the flux): the share of accepted rays through each is ∫ S_k |v·n_k| g dω / ∫ A g dω. Under
// the coarse table, where the cells are large enough for their acceptance to differ.
TEST(PortalSampling, WindowSharesFollowTheirFlux) {
    const std::vector<Rect> rects = {
        {"south", {1, 0, 1}, {2, 0, 0}, {0, 0, 1.5}, PortalTag::Window},
        {"east", {31, 1, 1}, {0, 1, 0}, {0, 0, 1}, PortalTag::Window}};
    const World w = make_world(rects, coarse_sky(), std::nullopt, 0.0, false);
    const Sky& sky = w.sky();
    // f: ∫ S_k |v·n_k| g dω by brute force. h, for diagnosis: the share the single-shot in-cell
    // rejection predicts, each cell's flux weighted by P_c / (Ω_c M_c) instead of 1 / ΣW.
    double f[2] = {0, 0}, h[2] = {0, 0};
    for (int c = 0; c < sky.cell_count(); ++c) {
        const CellBox b = cell_box(sky, c);
        const double pc = w.emission->sky_cells().pmf(c);
        for (int q = 0; q < 2; ++q) {
            const Vec3 n = rects[q].normal();
            const double fc =
                cell_midpoint(sky, b, reference_points(b, plane_cuts_cell(b, n)),
                              [&](Vec3 v) { return rects[q].area() * std::abs(dot(v, n)); });
            f[q] += fc;
            if (pc > 0) h[q] += pc / (sky.cell_solid_angle(c) * w.emission->sky_cell_bound(c)) * fc;
        }
    }
    const int n = 400000;
    std::vector<double> observed(2);
    double both = 0, none = 0, accepted = 0;
    Rng rng(61, 7);
    for (int k = 0; k < n; ++k) {
        const EmittedRay ray = w.emission->sample(rng);
        if (ray.flux.is_black()) continue;
        accepted += 1;
        const bool c0 = rects[0].crossed_by(ray.origin, ray.direction);
        const bool c1 = rects[1].crossed_by(ray.origin, ray.direction);
        both += c0 && c1;
        none += !c0 && !c1;
        if (c0 != c1) observed[c0 ? 0 : 1] += 1;
    }
    const double single = observed[0] + observed[1];
    const double share = f[0] / (f[0] + f[1]), single_shot = h[0] / (h[0] + h[1]);
    const ChiSquare chi = chi_square(observed, {single * share, single * (1 - share)});
    const ChiSquare chi_actual =
        chi_square(observed, {single * single_shot, single * (1 - single_shot)});
    std::printf(
        "    [shares] south %.6f (flux share %.6f, single-shot rejection predicts %.6f); %.0f "
        "through both\n      vs flux shares: %s; vs single-shot law: %s\n",
        observed[0] / single, share, single_shot, both, chi.describe().c_str(),
        chi_actual.describe().c_str());
    EXPECT_LT(both, 1e-4 * accepted);
    EXPECT_LE(none, 1e-6 * accepted) << "accepted rays crossing no window";
    EXPECT_TRUE(chi.passes()) << chi.describe() << "; south share " << observed[0] / single
                              << " vs its flux share " << share
                              << " (single-shot in-cell rejection predicts " << single_shot << ", "
                              << chi_actual.describe() << ")";
}

// ---------------------------------------------------------------------------------------------
// 4. Overlaps (density 5) and the density the weights use

// Two 1 m x 1 m windows facing the sun (30° elevation, due south), 3 m apart along the light,
// the back one shifted across by `shift` (fraction of its width).
std::vector<Rect> windows_in_line(Vec3 sun_dir, double shift) {
    const Vec3 e1{1, 0, 0};
    const Vec3 e2 = cross(sun_dir, e1);  // e1 x e2 = sun_dir: both windows face the sun
    const Rect front{"front", {-0.5, 0, 1}, e1, e2, PortalTag::Window};
    const Rect back{"back", front.p0 - sun_dir * 3 + e1 * shift, e1, e2, PortalTag::Window};
    return {front, back};
}

struct OverlapRun {
    double n2 = 0, n2_accepted = 0, n1 = 0, n1_accepted = 0, other = 0;
    std::vector<double> front_hist;
    double front_n = 0;
};

constexpr int kGrid = 8;

OverlapRun run_overlap(const World& w, int n, uint64_t seed) {
    OverlapRun r;
    r.front_hist.assign(kGrid * kGrid, 0);
    Rng rng(seed, 8);
    for (int k = 0; k < n; ++k) {
        const EmittedRay ray = w.emission->sample(rng);
        const bool accepted = !ray.flux.is_black();
        // Rejected sun proposals keep their origin and direction: count N ourselves.
        const int crossed = w.portals[0].crossed_by(ray.origin, ray.direction) +
                            w.portals[1].crossed_by(ray.origin, ray.direction);
        if (crossed == 2) {
            r.n2 += 1;
            r.n2_accepted += accepted;
        } else if (crossed == 1) {
            r.n1 += 1;
            r.n1_accepted += accepted;
        } else {
            r.other += 1;
        }
        double a, b;
        if (accepted && w.portals[0].plane_coords(ray.origin, ray.direction, &a, &b) && a >= 0 &&
            a <= 1 && b >= 0 && b <= 1) {
            r.front_hist[std::min(static_cast<int>(a * kGrid), kGrid - 1) * kGrid +
                         std::min(static_cast<int>(b * kGrid), kGrid - 1)] += 1;
            r.front_n += 1;
        }
    }
    return r;
}

// E over the sun disc (uniform in solid angle) of f(w), by a polar midpoint rule.
template <class F>
double sun_disc_mean(const Sun& sun, F f) {
    const Frame frame(sun.direction());
    const int nr = 200, np = 200;
    double sum = 0;
    for (int a = 0; a < nr; ++a)
        for (int b = 0; b < np; ++b) {
            const double ct = 1 - (a + 0.5) / nr * (1 - sun.cos_half_angle());
            const double st = std::sqrt(1 - ct * ct), p = 2 * kPi * (b + 0.5) / np;
            sum += f(frame.to_world({st * std::cos(p), st * std::sin(p), ct}));
        }
    return sum / (nr * np);
}

// Fraction of the front window whose line along w also crosses the back one (aligned pair).
double overlap_fraction(const std::vector<Rect>& rects, Vec3 w) {
    const Vec3 n = rects[0].normal();
    const Vec3 delta = (rects[1].p0 - rects[0].p0) -
                       w * (dot(rects[1].p0 - rects[0].p0, n) / dot(w, n));  // in the front plane
    const double dx = dot(delta, rects[0].e1), dy = dot(delta, normalize(rects[0].e2));
    return std::max(0.0, 1 - std::abs(dx)) * std::max(0.0, 1 - std::abs(dy));
}

TEST(PortalSampling, OverlapRejectionAlignedWindows) {
    const Sun sun(30, 180, 100000);
    const World w = make_world(windows_in_line(sun.direction(), 0), std::nullopt, sun, 0.0);
    const int n = 300000;
    const OverlapRun r = run_overlap(w, n, 71);
    // Overall acceptance E[1/N] = 1 - P(N = 2)/2, P(N = 2 | w) the overlap fraction.
    const double p2 = sun_disc_mean(sun, [&](Vec3 v) { return overlap_fraction(w.portals, v); });
    const double expect_accept = 1 - p2 / 2;
    const double accepted = r.n1_accepted + r.n2_accepted;
    const ChiSquare total =
        chi_square({accepted, n - accepted}, {n * expect_accept, n * (1 - expect_accept)});
    const ChiSquare half = chi_square({r.n2_accepted, r.n2 - r.n2_accepted}, {r.n2 / 2, r.n2 / 2});
    const std::vector<double> uniform(kGrid * kGrid, r.front_n / (kGrid * kGrid));
    const ChiSquare front = chi_square(r.front_hist, uniform);
    std::printf(
        "    [overlap] N=2: %.0f proposals, accepted %.5f; N=1: %.0f, accepted %.5f; overall "
        "%.5f (expected %.5f): %s; N=2 half: %s; front uniform: %s\n",
        r.n2, r.n2_accepted / r.n2, r.n1, r.n1_accepted / std::max(1.0, r.n1), accepted / n,
        expect_accept, total.describe().c_str(), half.describe().c_str(), front.describe().c_str());
    EXPECT_EQ(r.other, 0) << "proposals crossing neither window";
    EXPECT_GT(r.n2, 0.98 * n);
    EXPECT_EQ(r.n1_accepted, r.n1) << "lines through one window rejected";
    EXPECT_TRUE(half.passes()) << "acceptance among lines through both: " << half.describe();
    EXPECT_TRUE(total.passes()) << "overall acceptance: " << total.describe();
    EXPECT_TRUE(front.passes()) << "front-window crossings: " << front.describe();
}

// The back window shifted by half its width: without the rejection the overlapped half of the
// front window would receive twice the rays.
TEST(PortalSampling, OverlapRejectionOffsetWindowsUniformOnFront) {
    const Sun sun(30, 180, 100000);
    const World w = make_world(windows_in_line(sun.direction(), 0.5), std::nullopt, sun, 0.0);
    const OverlapRun r = run_overlap(w, 300000, 72);
    const std::vector<double> uniform(kGrid * kGrid, r.front_n / (kGrid * kGrid));
    const ChiSquare front = chi_square(r.front_hist, uniform);
    const ChiSquare half = chi_square({r.n2_accepted, r.n2 - r.n2_accepted}, {r.n2 / 2, r.n2 / 2});
    std::printf("    [overlap] offset: front uniform %s; N=2 half %s\n", front.describe().c_str(),
                half.describe().c_str());
    EXPECT_EQ(r.n1_accepted, r.n1);
    EXPECT_TRUE(front.passes()) << front.describe();
    EXPECT_TRUE(half.passes()) << half.describe();
}

// flux x density(ray) = g for every ray: the density reported is the one the weight used. Sky
// and sun rays, through a portal (emitted by the portals or by the defensive `uniform`) or
// missing them all (then necessarily from `uniform`, density = defensive x uniform's). The
// building stands `offset` metres from the world origin along x and y.
void check_weight_times_density(double offset, uint64_t seed) {
    std::vector<Rect> rects = mixed_portals(true);
    const Sun sun(30, 180, 100000);
    for (const Rect& r : windows_in_line(sun.direction(), 0.3)) {
        Rect moved = r;
        moved.p0 = r.p0 + Vec3{2, -3, 0};
        rects.push_back(moved);
    }
    for (Rect& r : rects) r.p0 = r.p0 + Vec3{offset, offset, 0};
    SceneDesc desc;
    for (const Rect& r : rects) add_rect(desc, r, Material::glass(1.52, 1.0));
    const Scene scene(desc);
    const LightSources sources(scene, cie_sky(), sun);
    const PortalEmission em(sources, 0.3, std::make_shared<const Portals>(scene));
    const Sky& sky = *sources.sky();
    int counts[2][2] = {{0, 0}, {0, 0}};  // [sky/sun][crosses a portal / misses them all]
    int bad = 0, bad_radiance = 0, core_misses = 0;
    double worst = 0;
    Rng rng(seed, 9);
    for (int k = 0; k < 200000; ++k) {
        const EmittedRay ray = em.sample(rng);
        if (ray.flux.is_black()) continue;
        const Vec3 v = -ray.direction;
        double g = 0;
        if (ray.source == Source::Sky)
            g = sky.luminance(v);
        else if (ray.source == Source::Sun)
            g = sun.contains(v) ? sun.luminance() : 0.0;
        bool crosses = false;
        for (const Rect& r : rects) crosses |= r.crossed_by(ray.origin, ray.direction);
        ++counts[ray.source == Source::Sky ? 0 : 1][crosses ? 0 : 1];
        if (std::abs(ray.radiance.luminance() - g) > 1e-9 * g) ++bad_radiance;
        const double rel =
            std::abs(ray.flux.luminance() * em.density(ray) - g) / std::max(g, 1e-300);
        if (rel > 1e-9) {
            ++bad;
            worst = std::max(worst, rel);
            core_misses += crosses && em.portals()->crossings(ray.origin, ray.direction) == 0;
        }
    }
    std::printf(
        "    [weight] offset %g m: sky through %d, sky missing %d, sun through %d, sun missing "
        "%d; flux x density != g: %d (%d where Portals::crossings finds 0 on a line through a "
        "portal)\n",
        offset, counts[0][0], counts[0][1], counts[1][0], counts[1][1], bad, core_misses);
    for (auto& row : counts)
        for (int c : row) EXPECT_GT(c, 100);
    EXPECT_EQ(bad_radiance, 0) << "rays whose radiance is not g(v)";
    EXPECT_EQ(bad, 0) << "rays with flux x density != g, worst relative error " << worst << "; "
                      << core_misses
                      << " of them cross a portal but Portals::crossings (float) counts 0, so "
                         "sample() weighted them with N = max(1, 0) while density() returns "
                         "the defensive part only";
}

TEST(PortalSampling, WeightTimesDensityIsRadiance) {
    check_weight_times_density(0, 81);
}

// The same building in site coordinates 10 km from the origin (floats there resolve 1 mm).
TEST(PortalSampling, WeightTimesDensityIsRadianceFarFromOrigin) {
    check_weight_times_density(1e4, 82);
}

// ---------------------------------------------------------------------------------------------
// 5. The flux through the portals

// Mean over all emitted rays (rejections as 0) of flux x 1{line crosses a portal}, by the
// test's own geometry.
Mean flux_through(const World& w, int n, uint64_t seed) {
    Mean m;
    Rng rng(seed, 10);
    for (int k = 0; k < n; ++k) {
        const EmittedRay ray = w.emission->sample(rng);
        bool crosses = false;
        if (!ray.flux.is_black())
            for (const Rect& r : w.portals) crosses |= r.crossed_by(ray.origin, ray.direction);
        m.add(crosses ? ray.flux.luminance() : 0.0);
    }
    return m;
}

void expect_mean(const Mean& m, double expected, const std::string& what) {
    const double z = (m.mean() - expected) / m.standard_error();
    std::printf("    [flux] %s: %.6g +- %.2g, expected %.6g (z = %.2f)\n", what.c_str(), m.mean(),
                m.standard_error(), expected, z);
    EXPECT_LT(std::abs(z), z_threshold()) << what << ": mean " << m.mean() << " +- "
                                          << m.standard_error() << ", expected " << expected;
}

// An open window marked by its reveals (tag 3, opening): the four faces of a 1 m x 1.2 m
// tunnel 0.3 m deep are replaced by their convex hull, a closed box, so every line through it
// crosses two hull triangles and is kept with probability 1/2 (density 5). The rays kept carry
// the sun's flux through the box, E x (area of the box projected along v) over the disc.
TEST(PortalSampling, OpeningHullHalvesAndCarriesTheFlux) {
    const double x0 = 0, x1 = 1, y0 = 0, y1 = 0.3, z0 = 1, z1 = 2.2;
    const std::vector<Rect> reveals = {
        {"bottom", {x0, y0, z0}, {x1 - x0, 0, 0}, {0, y1 - y0, 0}, PortalTag::Opening},
        {"top", {x0, y0, z1}, {x1 - x0, 0, 0}, {0, y1 - y0, 0}, PortalTag::Opening},
        {"left", {x0, y0, z0}, {0, y1 - y0, 0}, {0, 0, z1 - z0}, PortalTag::Opening},
        {"right", {x1, y0, z0}, {0, y1 - y0, 0}, {0, 0, z1 - z0}, PortalTag::Opening}};
    const Sun sun(30, 160, 100000);
    const World w = make_world(reveals, std::nullopt, sun, 0.0);
    const double sxz = (x1 - x0) * (z1 - z0), syz = (y1 - y0) * (z1 - z0),
                 sxy = (x1 - x0) * (y1 - y0);
    EXPECT_EQ(w.emission->portals()->triangles().size(), 12u)
        << "the hull of a box has 12 triangles";
    EXPECT_NEAR(w.emission->portals()->total_area(), 2 * (sxz + syz + sxy), 1e-5);
    auto box_projected = [&](Vec3 v) {
        return sxz * std::abs(v.y) + syz * std::abs(v.x) + sxy * std::abs(v.z);
    };
    auto crosses_box = [&](Vec3 o, Vec3 d) {  // slab test
        double lo = 0, hi = 1e300;
        const double a[3] = {x0, y0, z0}, b[3] = {x1, y1, z1};
        for (int k = 0; k < 3; ++k) {
            if (d[k] == 0) {
                if (o[k] < a[k] || o[k] > b[k]) return false;
                continue;
            }
            double t0 = (a[k] - o[k]) / d[k], t1 = (b[k] - o[k]) / d[k];
            if (t0 > t1) std::swap(t0, t1);
            lo = std::max(lo, t0);
            hi = std::min(hi, t1);
        }
        return lo <= hi;
    };
    const int n = 300000;
    Mean flux;
    double accepted = 0, missing = 0;
    Rng rng(95, 11);
    for (int k = 0; k < n; ++k) {
        const EmittedRay ray = w.emission->sample(rng);
        const bool kept = !ray.flux.is_black();
        const bool through = crosses_box(ray.origin, ray.direction);
        accepted += kept;
        missing += kept && !through;
        flux.add(kept && through ? ray.flux.luminance() : 0.0);
    }
    const ChiSquare half = chi_square({accepted, n - accepted}, {n / 2.0, n / 2.0});
    const double expected = sun.normal_illuminance() * sun_disc_mean(sun, box_projected);
    std::printf("    [hull] acceptance %.5f: %s; %.0f kept rays miss the box\n", accepted / n,
                half.describe().c_str(), missing);
    EXPECT_EQ(missing, 0);
    EXPECT_TRUE(half.passes()) << half.describe();
    expect_mean(flux, expected, "opening hull, sun");
}

// The portals that opening-tagged frames (diffuse, as reveals are) turn into.
struct Frames {
    std::unique_ptr<Scene> scene;
    std::unique_ptr<Portals> portals;
};

Frames frames(const std::vector<Rect>& rects) {
    SceneDesc desc;
    for (Rect r : rects) {
        r.tag = PortalTag::Opening;
        add_rect(desc, r, Material::diffuse(Rgb(0.5)));
    }
    Frames f;
    f.scene = std::make_unique<Scene>(desc);
    f.portals = std::make_unique<Portals>(*f.scene);
    return f;
}

// The four reveals of a tunnel through a wall: x0..x1 by z0..z1, y0..y1 deep.
std::vector<Rect> tunnel(double x0, double x1, double y0, double y1, double z0, double z1) {
    return {{"bottom", {x0, y0, z0}, {x1 - x0, 0, 0}, {0, y1 - y0, 0}},
            {"top", {x0, y0, z1}, {x1 - x0, 0, 0}, {0, y1 - y0, 0}},
            {"left", {x0, y0, z0}, {0, y1 - y0, 0}, {0, 0, z1 - z0}},
            {"right", {x1, y0, z0}, {0, y1 - y0, 0}, {0, 0, z1 - z0}}};
}

bool warns_of(const Portals& p, const std::string& what) {
    for (const auto& w : p.warnings())
        if (w.find(what) != std::string::npos) return true;
    return false;
}

// A flat frame (a ring of four strips in one plane, around a 1 x 1.2 m hole) is refused by
// qhull in 3-D; its hull is then the polygon it spans in its plane: the hole is covered.
TEST(PortalHulls, FlatFrameSpansItsAperture) {
    const Frames f = frames({{"bottom", {-0.1, 0, 0.9}, {1.2, 0, 0}, {0, 0, 0.1}},
                             {"top", {-0.1, 0, 2.2}, {1.2, 0, 0}, {0, 0, 0.1}},
                             {"left", {-0.1, 0, 1.0}, {0.1, 0, 0}, {0, 0, 1.2}},
                             {"right", {1.0, 0, 1.0}, {0.1, 0, 0}, {0, 0, 1.2}}});
    // Scene vertices are float32: areas are good to ~1e-7.
    EXPECT_NEAR(f.portals->total_area(), 1.2 * 1.4, 1e-6);
    EXPECT_NEAR(f.portals->projected_area({0, 1, 0}), 1.2 * 1.4, 1e-6);
    EXPECT_NEAR(f.portals->projected_area({1, 0, 0}), 0.0, 1e-12);
    EXPECT_TRUE(f.portals->warnings().empty());
    const Vec3 through_hole{0.5, -1, 1.6}, through_strip{-0.05, -1, 0.95};
    EXPECT_EQ(f.portals->crossings(through_hole, {0, 1, 0}), 1);
    EXPECT_EQ(f.portals->crossings(through_strip, {0, 1, 0}), 1);
}

// Two frames are two groups, each its own hull (a box of 12 triangles).
TEST(PortalHulls, SeparateFramesAreSeparateHulls) {
    std::vector<Rect> rects = tunnel(0, 1, 0, 0.3, 1, 2.2);
    for (const Rect& r : tunnel(3, 3.8, 0, 0.3, 0.5, 2.5)) rects.push_back(r);
    const Frames f = frames(rects);
    auto box_area = [](double w, double d, double h) { return 2 * (w * d + w * h + d * h); };
    EXPECT_EQ(f.portals->triangles().size(), 24u);
    EXPECT_NEAR(f.portals->total_area(), box_area(1, 0.3, 1.2) + box_area(0.8, 0.3, 2.0), 1e-6);
    EXPECT_NEAR(f.portals->projected_area({0, 1, 0}), 2 * (1 * 1.2 + 0.8 * 2.0), 1e-6);
    EXPECT_TRUE(f.portals->warnings().empty());
}

// A frame whose pieces share no corner is four groups, each a flat strip whose hull is itself:
// the aperture between them is not covered, and the marking says so.
TEST(PortalHulls, FrameOfUnweldedPiecesWarns) {
    std::vector<Rect> rects = tunnel(0, 1, 0, 0.3, 1, 2.2);
    for (Rect& r : rects) {  // each piece 1 cm short of the corners along its length
        const Vec3 along = r.e1.x != 0 ? r.e1 : r.e2;
        const Vec3 shrink = along * (0.01 / length(along));
        r.p0 = r.p0 + shrink;
        (r.e1.x != 0 ? r.e1 : r.e2) = along - shrink * 2;
    }
    const Frames f = frames(rects);
    EXPECT_NEAR(f.portals->projected_area({0, 1, 0}), 0.0, 1e-12) << "the hole is not covered";
    EXPECT_TRUE(warns_of(*f.portals, "spans no aperture"));
    const Frames welded = frames(tunnel(0, 1, 0, 0.3, 1, 2.2));
    EXPECT_FALSE(warns_of(*welded.portals, "spans no aperture"));
}

// A sun of half-angle α through one window: ∫_disc L S |v·n| dω = E S (v_sun·n) (1 + cos α)/2.
TEST(PortalSampling, MeanFluxThroughWindowSun) {
    const Rect window{"south", {1, 0, 1}, {2, 0, 0}, {0, 0, 1.5}, PortalTag::Window};
    const Sun sun(35, 200, 90000);
    const double expected = sun.normal_illuminance() * window.area() *
                            std::abs(dot(sun.direction(), window.normal())) *
                            (1 + sun.cos_half_angle()) / 2;
    for (double defensive : {0.0, 0.3}) {
        const World w = make_world({window}, std::nullopt, sun, defensive);
        expect_mean(flux_through(w, defensive > 0 ? 400000 : 100000, 91), expected,
                    "sun, defensive " + std::to_string(defensive));
    }
}

TEST(PortalSampling, MeanFluxThroughWindowSky) {
    const Rect window{"south", {1, 0, 1}, {2, 0, 0}, {0, 0, 1.5}, PortalTag::Window};
    for (double defensive : {0.0, 0.3}) {
        const World w = make_world({window}, cie_sky(), std::nullopt, defensive);
        const double expected = brute_flux_of(w.sky(), window);
        expect_mean(flux_through(w, 400000, 92), expected,
                    "sky, defensive " + std::to_string(defensive));
    }
}

// Two windows in line under the sun: the lines through either carry L ∫ (area of the union
// projected along v) dω, the union being 2 - overlap in front-window units.
TEST(PortalSampling, MeanFluxThroughOverlappingWindowsSun) {
    const Sun sun(30, 180, 100000);
    for (double defensive : {0.0, 0.3}) {
        const World w =
            make_world(windows_in_line(sun.direction(), 0), std::nullopt, sun, defensive);
        const Vec3 n = w.portals[0].normal();
        const double expected = sun.normal_illuminance() * sun_disc_mean(sun, [&](Vec3 v) {
                                    return (2 - overlap_fraction(w.portals, v)) *
                                           w.portals[0].area() * std::abs(dot(v, n));
                                });
        expect_mean(flux_through(w, 400000, 93), expected,
                    "overlapping windows, sun, defensive " + std::to_string(defensive));
    }
}

// A line through 20 panes in a row (a glazed corridor) crosses 20 portal triangles: the count
// and the list hold every one, each once, lowest triangle first, with the crossing's place on
// its triangle. (The list used to stop at 16, and `portal+adaptive` averaged its learned
// density over those alone.)
TEST(PortalSampling, CrossingsListEveryTriangleOnTheLine) {
    std::vector<Rect> panes;
    for (int k = 0; k < 20; ++k)
        panes.push_back({"pane" + std::to_string(k),
                         {0, 0.5 * k, 0.5},
                         {2, 0, 0},
                         {0, 0, 1},
                         PortalTag::Window});
    const World w = make_world(panes, cie_sky(), std::nullopt, 0.1);
    const Portals& portals = *w.emission->portals();
    std::vector<PortalCrossing> where;
    // Off the quads' diagonals, so the line meets one triangle of each.
    const int n = portals.crossings({0.7, -5, 0.8}, {0, 1, 0}, &where);
    EXPECT_EQ(n, 20);
    ASSERT_EQ(where.size(), 20u);
    for (std::size_t k = 0; k < where.size(); ++k) {
        if (k > 0) {
            EXPECT_LT(where[k - 1].triangle, where[k].triangle);
        }
        const Vec3 p = portals.sample_point(where[k].triangle, where[k].u1, where[k].u2);
        EXPECT_NEAR(p.x, 0.7, 1e-5);
        EXPECT_NEAR(p.z, 0.8, 1e-5);
    }
    EXPECT_EQ(portals.crossings({0.7, -5, 0.8}, {0, 1, 0}), 20);
}

// With no marking, the glass panes are the windows (Session's aim_at_glass): every glass
// triangle, tagged or not, and nothing else (no opening hulls); the face tags alone pick the
// marked faces.
TEST(PortalSources, GlassPanesAreTheWindowsWithoutTags) {
    SceneDesc desc;
    add_rect(desc, {"pane", {0, 0, 1}, {1.2, 0, 0}, {0, 0, 1.5}, PortalTag::None},
             Material::glass(1.52, 0.96));
    add_rect(desc, {"tagged_pane", {6, 0, 1}, {1, 0, 0}, {0, 0, 1}, PortalTag::Window},
             Material::glass(1.52, 0.96));
    add_rect(desc, {"door", {3, 0, 0}, {0.9, 0, 0}, {0, 0, 2.1}, PortalTag::Door},
             Material::diffuse(Rgb(0.5)));
    for (Rect r : tunnel(9, 10, 0, 0.3, 1, 2)) {
        r.tag = PortalTag::Opening;
        add_rect(desc, r, Material::diffuse(Rgb(0.5)));
    }
    add_rect(desc, {"wall", {0, 1, 0}, {5, 0, 0}, {0, 0, 3}, PortalTag::None},
             Material::diffuse(Rgb(0.5)));
    const Scene scene(desc);
    const Portals glass(scene, PortalSource::GlassPanes), tags(scene);
    EXPECT_EQ(glass.source(), PortalSource::GlassPanes);
    EXPECT_EQ(glass.triangles().size(), 4u);
    EXPECT_NEAR(glass.total_area(), 1.2 * 1.5 + 1.0, 1e-6);
    EXPECT_EQ(glass.crossings({0.6, -1, 1.7}, {0, 1, 0}), 1);
    EXPECT_EQ(glass.crossings({3.4, -1, 1.0}, {0, 1, 0}), 0) << "the door is no pane";
    EXPECT_EQ(glass.crossings({9.5, -1, 1.5}, {0, 1, 0}), 0) << "nor the opening";
    EXPECT_EQ(tags.source(), PortalSource::FaceTags);
    EXPECT_NEAR(tags.total_area(), 1.0 + 0.9 * 2.1 + 2 * (1 * 0.3 + 1 * 1 + 0.3 * 1), 1e-6);
}

// With aim_at_glass, the portal strategies emit through the panes of a scene that tags no
// face, and of no other: a tagged face, or more glass than windows have, leaves the tags. The
// other strategies' bounces aim at the panes, tagged or not, unless there is too much glass.
TEST(PortalSources, GlassStandsInForPortalsOnlyWhereNothingIsTagged) {
    using Openings = std::tuple<bool, PortalSource, std::size_t>;
    auto openings = [](const SceneDesc& desc, const std::string& emission, bool aim) {
        const Scene scene(desc);
        const std::shared_ptr<const Portals> p = openings_for(emission, scene, aim);
        return p ? Openings{true, p->source(), p->triangles().size()}
                 : Openings{false, PortalSource::FaceTags, 0};
    };
    const Openings none{false, PortalSource::FaceTags, 0}, no_tags{true, PortalSource::FaceTags, 0},
        panes{true, PortalSource::GlassPanes, 2};
    SceneDesc desc;
    add_rect(desc, {"pane", {0, 0, 1}, {1.2, 0, 0}, {0, 0, 1.5}, PortalTag::None},
             Material::glass(1.52, 0.96));
    add_rect(desc, {"floor", {-2, -2, 0}, {10, 0, 0}, {0, 10, 0}, PortalTag::None},
             Material::diffuse(Rgb(0.3)));
    EXPECT_FALSE(has_portal_faces(Scene(desc)));
    EXPECT_TRUE(glass_can_be_portals(Scene(desc)));
    for (const char* emission : {"portal", "portal+adaptive"}) {
        EXPECT_EQ(openings(desc, emission, true), panes);
        EXPECT_EQ(openings(desc, emission, false), no_tags);
    }
    for (const char* emission : {"uniform", "adaptive"}) {
        EXPECT_EQ(openings(desc, emission, true), panes);
        EXPECT_EQ(openings(desc, emission, false), none);
    }

    SceneDesc glazed = desc;  // 130 more panes: 262 glass triangles
    for (int i = 0; i < 130; ++i)
        add_rect(glazed, {"pane", {0.01 * i, 3, 1}, {0.01, 0, 0}, {0, 0, 1}, PortalTag::None},
                 Material::glass(1.52, 0.96));
    EXPECT_FALSE(glass_can_be_portals(Scene(glazed)));
    EXPECT_EQ(openings(glazed, "portal", true), no_tags);
    EXPECT_EQ(openings(glazed, "uniform", true), none);

    add_rect(desc, {"door", {3, 0, 0}, {0.9, 0, 0}, {0, 0, 2.1}, PortalTag::Door},
             Material::diffuse(Rgb(0.5)));
    EXPECT_TRUE(has_portal_faces(Scene(desc)));
    EXPECT_EQ(openings(desc, "portal", true), (Openings{true, PortalSource::FaceTags, 2}));
    EXPECT_EQ(openings(desc, "uniform", true), panes);
}

// A pane's outdoor side is the one that sees the sky: in the wall of a closed room, the side
// away from it, whichever way the pane's normal points; a pane out in the open sees as much
// sky either way. PortalBounce aims at a pane from its outdoor side only.
TEST(PortalSources, PanesAimFromTheirOutdoorSide) {
    for (bool flipped : {false, true}) {
        SceneDesc desc;
        // A 4 x 4 x 3 m room, x, y in [0, 4]; the south wall (y = 0) has a 2 x 1.5 m hole.
        for (Rect r : std::vector<Rect>{{"floor", {0, 0, 0}, {4, 0, 0}, {0, 4, 0}},
                                        {"ceiling", {0, 0, 3}, {4, 0, 0}, {0, 4, 0}},
                                        {"north", {0, 4, 0}, {4, 0, 0}, {0, 0, 3}},
                                        {"west", {0, 0, 0}, {0, 4, 0}, {0, 0, 3}},
                                        {"east", {4, 0, 0}, {0, 4, 0}, {0, 0, 3}},
                                        {"south_low", {0, 0, 0}, {4, 0, 0}, {0, 0, 1}},
                                        {"south_high", {0, 0, 2.5}, {4, 0, 0}, {0, 0, 0.5}},
                                        {"south_w", {0, 0, 1}, {1, 0, 0}, {0, 0, 1.5}},
                                        {"south_e", {3, 0, 1}, {1, 0, 0}, {0, 0, 1.5}}}) {
            r.tag = PortalTag::None;
            add_rect(desc, r, Material::diffuse(Rgb(0.5)));
        }
        Rect pane{"pane", {1, 0, 1}, {2, 0, 0}, {0, 0, 1.5}, PortalTag::None};
        if (flipped) pane = {"pane", {1, 0, 1}, {0, 0, 1.5}, {2, 0, 0}, PortalTag::None};
        add_rect(desc, pane, Material::glass(1.52, 0.96));
        add_rect(desc, {"free_pane", {100, 100, 1}, {1, 0, 0}, {0, 0, 1}, PortalTag::None},
                 Material::glass(1.52, 0.96));
        const Scene scene(desc);
        const Portals panes(scene, PortalSource::GlassPanes);
        ASSERT_EQ(panes.triangles().size(), 4u);
        for (int k = 0; k < 2; ++k) {
            const PortalTriangle& t = panes.triangles()[k];
            EXPECT_EQ(t.outdoor_side, t.normal.y < 0 ? 1 : -1) << "flipped " << flipped;
            EXPECT_EQ(panes.triangles()[k + 2].outdoor_side, 0);
        }
        // From the ground outside, the pane is a target; from the floor inside, only the
        // pane out in the open is.
        const PortalBounce bounce(panes);
        const Vec3 up{0, 0, 1};
        const Vec3 outside{2, -3, 0.01}, inside{2, 2, 0.01};
        EXPECT_GT(bounce.pdf(outside, up, normalize(Vec3{2, 0, 1.7} - outside)),
                  2 * std::max(0.0, dot(normalize(Vec3{2, 0, 1.7} - outside), up)) / kPi);
        const Vec3 to_pane = normalize(Vec3{2, 0, 1.7} - inside);
        const Vec3 to_free = normalize(Vec3{100.5, 100, 1.5} - inside);
        EXPECT_DOUBLE_EQ(bounce.pdf(inside, up, to_pane),
                         (1 - PortalBounce::kPortalShare) * dot(to_pane, up) / kPi +
                             PortalBounce::kPortalShare * 0.0)
            << "the pane seen from indoors is no target";
        EXPECT_GT(bounce.pdf(inside, up, to_free), dot(to_free, up) / kPi);
    }
}

}  // namespace
}  // namespace fenestra
