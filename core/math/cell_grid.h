#pragma once
// Cubic cells over a box, as small as a bound on their number allows: what the learned caches
// over the scene (BounceGuide, PathImportance) index positions by.
#include <cstddef>

#include "math/vec3.h"

namespace fenestra {

class CellGrid {
  public:
    CellGrid(Vec3 lo, Vec3 hi, int max_cells);
    // The cell holding x; points outside the box go to the nearest cell.
    int cell_of(Vec3 x) const;
    std::size_t cell_count() const { return static_cast<std::size_t>(nx_) * ny_ * nz_; }

  private:
    Vec3 lo_;
    double cell_size_;
    int nx_, ny_, nz_;
};

}  // namespace fenestra
