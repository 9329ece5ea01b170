#pragma once
// Guided diffuse bounces, past METHOD.md (whose learned density covers emission only). Light
// that reaches an inner room through the gap under its door, or a wall from a sun patch, has
// left each diffuse bounce in a few directions; no emission density can aim there. Where a
// forward ray leaves a diffuse surface (outdoors under portals, PortalBounce aims it instead),
// its direction is drawn from a mix of the cosine density and a learned one, piecewise
// constant over equal-solid-angle direction bins in each cell of a grid over the scene. As for
// emission (density 7), a bin's share is ∝ sqrt(<V>): V is the squared weighted contribution of the
// rest of the path per unit flux leaving the bounce, times the density its direction was drawn
// with, i.e. with the bounce's own weight divided out, so V does not depend on how this bounce's
// direction is drawn and every pass pools (its mean still follows how the later bounces are
// guided). The cosine share keeps every direction possible, so any learned state is unbiased.
#include <cstdint>
#include <vector>

#include "math/cell_grid.h"
#include "math/rng.h"
#include "math/vec3.h"

namespace fenestra {

class BounceGuide {
  public:
    struct Settings {
        int max_cells = 32768;                 // grid cells over the scene's box
        int z_bins = 8, phi_bins = 16;         // direction bins over the sphere: 128 of ~0.1 sr
        std::size_t memory_bytes = 32u << 20;  // learned tables beyond this are not made
        double guided_share = 0.5;             // of a learned cell's bounces
        double min_samples = 256;              // a cell guides once it has this many
    };
    // One sampled bounce's feedback: its (cell, bin) and V.
    struct Record {
        uint32_t slot;
        float value;
    };

    BounceGuide(Vec3 lo, Vec3 hi, Settings settings);

    struct Draw {
        Vec3 direction;
        double pdf;     // per solid angle, of the mix; 0 only exactly along the surface
        uint32_t slot;  // for Record
    };
    // A direction leaving x on the side of unit normal `side`.
    Draw sample(Vec3 x, Vec3 side, Rng& rng) const;

    // Between passes: adds the records (in the given order, so results do not depend on
    // scheduling) and rebuilds the sampling tables.
    void update(const std::vector<const std::vector<Record>*>& records);

    std::size_t cell_count() const { return table_of_cell_.size(); }
    std::size_t cells_with_data() const { return tables_.size(); }
    std::size_t guiding_cells() const;
    std::size_t memory_bytes() const;

  private:
    int bin_of(Vec3 v) const;
    double bin_solid_angle() const { return 4 * kPi / bins_; }

    struct Table {
        std::vector<double> sum, count;  // per bin: Σ V, samples
        std::vector<double> cdf;         // bins + 1 entries; empty until the cell guides
    };
    Settings settings_;
    CellGrid grid_;
    int bins_;
    std::vector<int32_t> table_of_cell_;  // -1: no data yet
    std::vector<Table> tables_;
    std::size_t max_tables_;
};

}  // namespace fenestra
