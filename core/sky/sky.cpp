#include "sky/sky.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "math/trig.h"

namespace fenestra {
namespace {

constexpr double kTwoPi = 2 * kPi;

// Azimuth clockwise from north in [0, 2π) of a direction; atan2 gives (-π, π], so one
// turn added to the negative half is all the wrapping needed (fmod cost as much as atan2).
double azimuth(Vec3 v) {
    const double phi = std::atan2(v.x, v.y);
    return phi < 0 ? phi + kTwoPi : phi;
}

// Index of the interval [nodes[i], nodes[i+1]) containing x, for ascending nodes.
int interval(const std::vector<double>& nodes, double x) {
    auto it = std::upper_bound(nodes.begin(), nodes.end(), x);
    return std::clamp(static_cast<int>(it - nodes.begin()) - 1, 0,
                      static_cast<int>(nodes.size()) - 2);
}

}  // namespace

Sky Sky::table(std::vector<double> theta_deg, std::vector<double> phi_deg,
               std::vector<double> luminance, std::string description) {
    if (theta_deg.size() < 2)
        throw std::invalid_argument("sky table needs at least 2 theta values");
    if (phi_deg.empty()) throw std::invalid_argument("sky table needs at least 1 phi value");
    if (luminance.size() != theta_deg.size() * phi_deg.size()) {
        std::ostringstream s;
        s << "sky table luminance has " << luminance.size() << " values, expected len(theta) x "
          << "len(phi) = " << theta_deg.size() << " x " << phi_deg.size();
        throw std::invalid_argument(s.str());
    }
    if (theta_deg.front() != 0.0 || theta_deg.back() != 90.0)
        throw std::invalid_argument("sky table theta (zenith angle) must run from 0 to 90 degrees");
    for (std::size_t i = 1; i < theta_deg.size(); ++i)
        if (!(theta_deg[i] > theta_deg[i - 1]))
            throw std::invalid_argument("sky table theta must be strictly ascending");
    if (phi_deg.front() != 0.0)
        throw std::invalid_argument("sky table phi must start at 0 degrees");
    for (std::size_t j = 1; j < phi_deg.size(); ++j)
        if (!(phi_deg[j] > phi_deg[j - 1]))
            throw std::invalid_argument("sky table phi must be strictly ascending");
    for (double v : luminance)
        if (!std::isfinite(v) || v < 0)
            throw std::invalid_argument(
                "sky table luminance must be finite and non-negative, got " + std::to_string(v));
    if (phi_deg.size() > 1 && phi_deg.back() == 360.0) {
        // A closing 360 column must repeat the first; it is then dropped (the grid wraps).
        std::size_t n = phi_deg.size();
        std::vector<double> trimmed;
        for (std::size_t i = 0; i < theta_deg.size(); ++i) {
            if (luminance[i * n] != luminance[i * n + n - 1])
                throw std::invalid_argument("sky table column at phi=360 must equal phi=0");
            trimmed.insert(trimmed.end(), luminance.begin() + i * n,
                           luminance.begin() + i * n + n - 1);
        }
        phi_deg.pop_back();
        luminance = std::move(trimmed);
    }
    if (phi_deg.back() >= 360.0) throw std::invalid_argument("sky table phi must be below 360");
    return Sky(std::move(theta_deg), std::move(phi_deg), std::move(luminance),
               std::move(description));
}

Sky Sky::uniform(double luminance) {
    if (!std::isfinite(luminance) || luminance < 0)
        throw std::invalid_argument("uniform sky luminance must be finite and non-negative");
    // As fine a grid as the CIE skies: sampling then follows cos θ at sensors and is
    // stratified, instead of drawing from one cell the size of the hemisphere.
    std::vector<double> theta, phi;
    for (int i = 0; i <= 90; ++i) theta.push_back(i);
    for (int j = 0; j < 180; ++j) phi.push_back(2.0 * j);
    std::vector<double> values(theta.size() * phi.size(), luminance);
    std::ostringstream s;
    s << "uniform " << luminance << " cd/m2";
    return Sky(std::move(theta), std::move(phi), std::move(values), s.str());
}

Sky::Sky(std::vector<double> theta_deg, std::vector<double> phi_deg, std::vector<double> values,
         std::string description)
    : theta_deg_(std::move(theta_deg)),
      phi_deg_(std::move(phi_deg)),
      values_(std::move(values)),
      description_(std::move(description)) {
    for (double t : theta_deg_) {
        theta_.push_back(radians(t));
        cos_theta_.push_back(std::cos(theta_.back()));
        sin_theta_.push_back(std::sin(theta_.back()));
    }
    for (double p : phi_deg_) {
        phi_.push_back(radians(p));
        sin_phi_.push_back(std::sin(phi_.back()));
        cos_phi_.push_back(std::cos(phi_.back()));
    }
    for (std::size_t i = 0; i + 1 < theta_.size(); ++i)
        inv_theta_width_.push_back(1 / (theta_[i + 1] - theta_[i]));
    auto even_step = [](const std::vector<double>& nodes, double end) {
        const double step = (end - nodes.front()) / (nodes.size() - (end == nodes.back() ? 1 : 0));
        for (std::size_t i = 0; i < nodes.size(); ++i)
            if (std::abs(nodes[i] - (nodes.front() + i * step)) > 1e-12) return 0.0;
        return step;
    };
    theta_step_ = even_step(theta_, theta_.back());
    phi_step_ = even_step(phi_, kTwoPi);
    cell_flux_.resize(cell_count());
    total_ = 0;
    for (int c = 0; c < cell_count(); ++c) {
        cell_flux_[c] = integrate_cell(c, [](Vec3) { return 1.0; });
        total_ += cell_flux_[c];
    }
}

void Sky::scale(double factor) {
    for (double& v : values_) v *= factor;
    for (double& f : cell_flux_) f *= factor;
    total_ *= factor;
}

double Sky::phi_end(int j) const {
    return j + 1 < static_cast<int>(phi_.size()) ? phi_[j + 1] : kTwoPi;
}

int Sky::theta_index(double theta) const {
    if (theta_step_ > 0)
        return std::clamp(static_cast<int>(theta / theta_step_), 0, theta_cells() - 1);
    return interval(theta_, theta);
}

int Sky::phi_index(double phi) const {
    if (phi_step_ > 0) return std::clamp(static_cast<int>(phi / phi_step_), 0, phi_cells() - 1);
    return std::clamp(
        static_cast<int>(std::upper_bound(phi_.begin(), phi_.end(), phi) - phi_.begin()) - 1, 0,
        phi_cells() - 1);
}

double Sky::bilinear_in_cell(int i, int j, double theta, double phi) const {
    double ft = std::clamp((theta - theta_[i]) / (theta_[i + 1] - theta_[i]), 0.0, 1.0);
    double fp = std::clamp((phi - phi_[j]) / (phi_end(j) - phi_[j]), 0.0, 1.0);
    const int j1 = next_phi(j);
    double a = node(i, j) * (1 - fp) + node(i, j1) * fp;
    double b = node(i + 1, j) * (1 - fp) + node(i + 1, j1) * fp;
    return a * (1 - ft) + b * ft;
}

double Sky::bilinear(double theta, double phi) const {
    return bilinear_in_cell(theta_index(theta), phi_index(phi), theta, phi);
}

double Sky::luminance(Vec3 v) const {
    if (v.z <= 0) return 0.0;
    return bilinear(std::acos(std::min(1.0, v.z)), azimuth(v));
}

double Sky::illuminance(Vec3 n) const {
    double e = 0;
    for (int c = 0; c < cell_count(); ++c)
        e += integrate_cell(c, [n](Vec3 v) { return std::max(0.0, dot(v, n)); });
    return e;
}

int Sky::cell_of(Vec3 v) const {
    if (v.z <= 0) return -1;
    return theta_index(std::acos(std::min(1.0, v.z))) * phi_cells() + phi_index(azimuth(v));
}

double Sky::cell_solid_angle(int cell) const {
    int i = cell / phi_cells(), j = cell % phi_cells();
    return (cos_theta_[i] - cos_theta_[i + 1]) * (phi_end(j) - phi_[j]);
}

double Sky::cell_flux_through(int cell, Vec3 n) const {
    constexpr double kMaxStep = 2.0 * kPi / 180.0;
    const int i = cell / phi_cells(), j = cell % phi_cells();
    const double t0 = theta_[i], p0 = phi_[j], p1 = phi_end(j);
    const int nt = static_cast<int>(std::ceil((theta_[i + 1] - t0) / kMaxStep - 1e-9));
    const double dt = (theta_[i + 1] - t0) / nt;
    // v·n = r sin θ sin(φ + ψ) + n_z cos θ; its zeros in φ along each θ line split the panels.
    const double r = std::hypot(n.x, n.y), psi = std::atan2(n.y, n.x);
    double sum = 0;
    for (int si = 0; si < nt; ++si)
        for (int a = 0; a < 4; ++a) {
            const double t = t0 + dt * (si + GaussLegendre4::x[a]);
            const double st = std::sin(t), ct = std::cos(t);
            std::vector<double> cuts{p0, p1};
            if (r * st > 0) {
                const double c = -n.z * ct / (r * st);
                if (std::abs(c) <= 1)
                    for (double root : {std::asin(c) - psi, kPi - std::asin(c) - psi})
                        for (double k = -2; k <= 2; ++k) {
                            const double phi = root + 2 * kPi * k;
                            if (phi > p0 && phi < p1) cuts.push_back(phi);
                        }
            }
            std::sort(cuts.begin(), cuts.end());
            double line = 0;
            for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
                const double a0 = cuts[k], a1 = cuts[k + 1];
                const int np =
                    std::max(1, static_cast<int>(std::ceil((a1 - a0) / kMaxStep - 1e-9)));
                const double dp = (a1 - a0) / np;
                for (int sj = 0; sj < np; ++sj)
                    for (int b = 0; b < 4; ++b) {
                        const double p = a0 + dp * (sj + GaussLegendre4::x[b]);
                        const Vec3 v{st * std::sin(p), st * std::cos(p), ct};
                        line += GaussLegendre4::w[b] * dp * bilinear_in_cell(i, j, t, p) *
                                std::abs(dot(v, n));
                    }
            }
            sum += GaussLegendre4::w[a] * dt * line * st;
        }
    return sum;
}

Sky::CellShape Sky::cell_shape(int cell) const {
    const int i = cell / phi_cells(), j = cell % phi_cells();
    auto dir = [](double t, double p) {
        return Vec3{std::sin(t) * std::sin(p), std::sin(t) * std::cos(p), std::cos(t)};
    };
    const double t0 = theta_[i], t1 = theta_[i + 1], p0 = phi_[j], p1 = phi_end(j);
    CellShape shape;
    shape.centre = dir(0.5 * (t0 + t1), 0.5 * (p0 + p1));
    // Corners, edge midpoints, and the edge points nearest the equator bound the angle; a
    // 10% margin covers the arcs between these samples.
    double min_cos = 1;
    for (double t : {t0, 0.5 * (t0 + t1), t1})
        for (double p : {p0, 0.5 * (p0 + p1), p1})
            min_cos = std::min(min_cos, dot(dir(t, p), shape.centre));
    shape.radius = 1.1 * std::acos(std::clamp(min_cos, -1.0, 1.0));
    shape.max_luminance =
        std::max({node(i, j), node(i, next_phi(j)), node(i + 1, j), node(i + 1, next_phi(j))});
    return shape;
}

// θ − θ_i = asin(sin θ cos θ_i − cos θ sin θ_i): on rows narrower than kSeriesRowWidth its
// series to x⁹ is within 1e-15 of it and several times cheaper than acos.
double Sky::angle_past_row(int i, double cos_theta, double sin_theta) const {
    if (theta_[i + 1] - theta_[i] > kSeriesRowWidth) return std::acos(cos_theta) - theta_[i];
    const double x = sin_theta * cos_theta_[i] - cos_theta * sin_theta_[i], x2 = x * x;
    return x * (1 + x2 * (1.0 / 6 + x2 * (3.0 / 40 + x2 * (5.0 / 112 + x2 * (35.0 / 1152)))));
}

Sky::Direction Sky::sample_in_cell(int cell, double u1, double u2) const {
    const int i = cell / phi_cells(), j = cell - i * phi_cells(), j1 = next_phi(j);
    // The corner values first: their loads (often cache misses in a large table) then
    // overlap the arithmetic below.
    const double l00 = node(i, j), l01 = node(i, j1), l10 = node(i + 1, j), l11 = node(i + 1, j1);
    const double c0 = cos_theta_[i], c1 = cos_theta_[i + 1];
    const double ct = c0 + (c1 - c0) * u1;
    const double st = std::sqrt(std::max(0.0, 1 - ct * ct));
    const double width = phi_end(j) - phi_[j], offset = width * u2;
    SinCos sc;
    if (width <= kSeriesCellWidth) {
        // sin and cos of phi_j + offset by angle addition, the offset's by series to x⁷ and
        // x⁸ (within 1e-17 below kSeriesCellWidth): about half the work of sincos_turns.
        const double x2 = offset * offset;
        const double s = offset * (1 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040))));
        const double c =
            1 + x2 * (-1.0 / 2 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320))));
        sc = {sin_phi_[j] * c + cos_phi_[j] * s, cos_phi_[j] * c - sin_phi_[j] * s};
    } else {
        sc = sincos_turns((phi_[j] + offset) * (1 / kTwoPi));
    }
    // Bilinear as bilinear_in_cell, with the azimuth fraction known to be u2.
    const double ft = std::clamp(angle_past_row(i, ct, st) * inv_theta_width_[i], 0.0, 1.0);
    const double a = l00 * (1 - u2) + l01 * u2, b = l10 * (1 - u2) + l11 * u2;
    return {{st * sc.sin, st * sc.cos, ct}, a * (1 - ft) + b * ft};
}

}  // namespace fenestra
