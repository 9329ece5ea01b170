#pragma once
// Daylight directions in coarse regions for learning: the sky table's cells grouped into
// coarse regions (the sun one region of its own). Within a sky region a direction is
// drawn with density exactly g(v) / ∫_region g: a cell by its flux, then inside it by
// rejection against the cell's largest luminance.
#include <vector>

#include "emission/emitted_ray.h"
#include "emission/light_sources.h"

namespace fenestra {

class DirectionRegions {
  public:
    DirectionRegions(const LightSources& sources, int theta_regions, int phi_regions);

    int count() const { return static_cast<int>(regions_.size()); }
    int sun_region() const { return sun_region_; }
    // Region of a daylight direction (toward the source); -1 when none.
    int region_of(Source source, Vec3 toward_source) const;
    double radiance_integral(int r) const { return regions_[r].radiance_integral; }  // ∫_r g dω
    const std::vector<int>& sky_cells(int r) const { return regions_[r].sky_cells; }

    struct Draw {
        Vec3 v;
        double luminance;
        int sky_cell = -1;  // the sky table's cell holding v; -1 for the sun
    };
    Draw sample(int r, Rng& rng) const;
    // p(v | r) of sample(), per solid angle: g(v) / ∫_r g dω (the sun: uniform on its disc).
    double density(int r, Vec3 toward_source) const;
    // The same for a direction known to lie in r, from its luminance g(v): no lookups.
    double density_in(int r, double luminance) const;
    int region_of_sky_cell(int cell) const { return region_of_sky_cell_[cell]; }

  private:
    struct Region {
        std::vector<int> sky_cells;
        Distribution1D cell_choice;
        double radiance_integral = 0;
    };
    const LightSources& sources_;
    std::vector<Region> regions_;
    std::vector<int> region_of_sky_cell_;
    std::vector<double> cell_max_luminance_;
    int sun_region_ = -1;
};

}  // namespace fenestra
