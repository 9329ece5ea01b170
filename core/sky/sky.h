#pragma once
// The sky as a goniogram: luminance tabulated at (zenith angle, azimuth) nodes and bilinearly
// interpolated inside each cell. The lower hemisphere is black: the ground is geometry.
#include <string>
#include <vector>

#include "math/distribution.h"
#include "math/vec3.h"

namespace fenestra {

class Sky {
  public:
    // theta_deg: zenith angles, ascending, from 0 to 90. phi_deg: azimuths clockwise from
    // north, ascending, from 0 to below 360 (a final 360 column is accepted if it repeats the
    // first). luminance: row-major (theta, phi), cd/m², finite and non-negative.
    static Sky table(std::vector<double> theta_deg, std::vector<double> phi_deg,
                     std::vector<double> luminance, std::string description = "table");
    static Sky uniform(double luminance);
    // CIE standard general skies 1..15 (ISO 15469) and the traditional overcast sky (16),
    // scaled to exactly one of a horizontal illuminance or a zenith luminance (the other <= 0).
    static Sky cie(int sky_type, double sun_elevation_deg, double sun_azimuth_deg,
                   double horizontal_illuminance, double zenith_luminance);

    // Luminance seen looking in world direction v (unit, pointing toward the sky).
    double luminance(Vec3 v) const;
    // Unobstructed illuminance on a plane with unit normal n, integrated over the table.
    double illuminance(Vec3 n) const;
    double horizontal_illuminance() const { return illuminance({0, 0, 1}); }

    // Cells of the grid, for sampling.
    int theta_cells() const { return static_cast<int>(theta_.size()) - 1; }
    int phi_cells() const { return static_cast<int>(phi_.size()); }
    int cell_count() const { return theta_cells() * phi_cells(); }
    int cell_of(Vec3 v) const;  // -1 below the horizon
    double cell_solid_angle(int cell) const;
    // A cell's central direction, the largest angle from it to any point of the cell, and
    // the largest luminance in it (bilinear: at a corner).
    struct CellShape {
        Vec3 centre;
        double radius = 0, max_luminance = 0;
    };
    CellShape cell_shape(int cell) const;
    // Direction uniform in solid angle inside a cell, from two uniform numbers, with the
    // luminance there (found without searching the grid again).
    struct Direction {
        Vec3 v;
        double luminance;
    };
    Direction sample_in_cell(int cell, double u1, double u2) const;
    // Integral over a cell of luminance times a weight w(v) (Gauss-Legendre), for tables of
    // cell fluxes such as L, L cos, or the flux vectors of portal sampling.
    template <class Weight>
    double integrate_cell(int cell, Weight w) const;
    // ∫_cell L |v·n| dω, split where the plane of n crosses the cell so that the kink of |v·n|
    // falls between quadrature panels: accurate to ~1e-9 where plain quadrature is ~4% off.
    double cell_flux_through(int cell, Vec3 n) const;
    // ∫ L dω over each cell: the emission table of every strategy that follows the sky.
    const std::vector<double>& cell_flux() const { return cell_flux_; }
    double total_radiance_integral() const { return total_; }  // ∫ L dω over the hemisphere

    const std::vector<double>& theta_deg() const { return theta_deg_; }
    const std::vector<double>& phi_deg() const { return phi_deg_; }
    const std::vector<double>& values() const { return values_; }
    const std::string& description() const { return description_; }

  private:
    Sky(std::vector<double> theta_deg, std::vector<double> phi_deg, std::vector<double> values,
        std::string description);
    double node(int i, int j) const { return values_[i * phi_.size() + j]; }
    // The column after j, wrapping at 360 degrees.
    int next_phi(int j) const { return j + 1 < phi_cells() ? j + 1 : 0; }
    double phi_end(int j) const;
    double bilinear(double theta, double phi) const;
    double bilinear_in_cell(int i, int j, double theta, double phi) const;
    int theta_index(double theta) const;
    int phi_index(double phi) const;
    // θ − θ_i for a direction in row i, from its cos θ and sin θ.
    double angle_past_row(int i, double cos_theta, double sin_theta) const;
    static constexpr double kSeriesRowWidth = 0.05;   // radians
    static constexpr double kSeriesCellWidth = 0.05;  // radians, in azimuth
    void scale(double factor);

    std::vector<double> theta_deg_, phi_deg_, values_;
    std::vector<double> theta_, phi_;            // radians
    std::vector<double> cos_theta_, sin_theta_;  // of theta_
    std::vector<double> sin_phi_, cos_phi_;      // of phi_
    std::vector<double> inv_theta_width_;        // 1 / (theta_[i+1] - theta_[i])
    // Grid steps when the nodes are evenly spaced (as CIE tables are), else 0: then a cell is
    // found by division instead of a search.
    double theta_step_ = 0, phi_step_ = 0;
    std::vector<double> cell_flux_;
    double total_ = 0;
    std::string description_;
};

// Gauss-Legendre points on [0, 1]: enough for bilinear luminance times smooth weights.
struct GaussLegendre4 {
    static constexpr double x[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281,
                                    0.9305681557970263};
    static constexpr double w[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731,
                                    0.1739274225687269};
};

template <class Weight>
double Sky::integrate_cell(int cell, Weight weight) const {
    // Sub-cells of at most kMaxQuadratureStep, so that weights with a kink such as
    // max(0, n·v) stay accurate on coarse tables (a uniform sky is one cell).
    constexpr double kMaxQuadratureStep = 2.0 * kPi / 180.0;
    int i = cell / phi_cells(), j = cell % phi_cells();
    const double t0 = theta_[i], p0 = phi_[j];
    const int nt = static_cast<int>(std::ceil((theta_[i + 1] - t0) / kMaxQuadratureStep - 1e-9));
    const int np = static_cast<int>(std::ceil((phi_end(j) - p0) / kMaxQuadratureStep - 1e-9));
    const double dt = (theta_[i + 1] - t0) / nt, dp = (phi_end(j) - p0) / np;
    double sum = 0;
    for (int si = 0; si < nt; ++si)
        for (int a = 0; a < 4; ++a) {
            double t = t0 + dt * (si + GaussLegendre4::x[a]);
            double st = std::sin(t), ct = std::cos(t);
            for (int sj = 0; sj < np; ++sj)
                for (int b = 0; b < 4; ++b) {
                    double p = p0 + dp * (sj + GaussLegendre4::x[b]);
                    Vec3 v{st * std::sin(p), st * std::cos(p), ct};
                    sum += GaussLegendre4::w[a] * GaussLegendre4::w[b] *
                           bilinear_in_cell(i, j, t, p) * weight(v) * st;
                }
        }
    return sum * dt * dp;
}

}  // namespace fenestra
