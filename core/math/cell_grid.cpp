#include "math/cell_grid.h"

#include <algorithm>
#include <cmath>

namespace fenestra {

CellGrid::CellGrid(Vec3 lo, Vec3 hi, int max_cells) : lo_(lo) {
    const Vec3 extent = hi - lo;
    auto along = [](double e, double cell) {
        return std::max(1, static_cast<int>(std::ceil(e / cell)));
    };
    auto cells = [&](double cell) {
        return static_cast<long long>(along(extent.x, cell)) * along(extent.y, cell) *
               along(extent.z, cell);
    };
    // Start where every axis surely fits, shrink.
    const double longest = std::max({extent.x, extent.y, extent.z, 1e-6});
    cell_size_ = longest / std::max(1.0, std::floor(std::cbrt(max_cells)));
    while (cells(cell_size_) > max_cells) cell_size_ *= 1.02;  // rounding up
    while (cell_size_ > 1e-3 * longest && cells(cell_size_ / 1.02) <= max_cells) cell_size_ /= 1.02;
    nx_ = along(extent.x, cell_size_);
    ny_ = along(extent.y, cell_size_);
    nz_ = along(extent.z, cell_size_);
}

int CellGrid::cell_of(Vec3 x) const {
    auto index = [&](double v, double lo, int n) {
        return std::clamp(static_cast<int>((v - lo) / cell_size_), 0, n - 1);
    };
    return (index(x.z, lo_.z, nz_) * ny_ + index(x.y, lo_.y, ny_)) * nx_ + index(x.x, lo_.x, nx_);
}

}  // namespace fenestra
