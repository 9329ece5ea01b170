#pragma once
// The sky's flux through each portal plane, per sky cell: ∫_cell g(v) |v·n_p| dω, the
// integrals of equation (2). Where the plane misses the cell it is |F_ij·n_p|, F_ij =
// ∫_cell v g dω (three numbers per cell, one dot product per plane); where the plane cuts the
// cell, direct integration split along the cut.
#include <vector>

#include "emission/portals.h"
#include "sky/sky.h"

namespace fenestra {

struct PortalSkyFlux {
    PortalSkyFlux(const Sky& sky, const Portals& portals);

    double flux(int cell, int plane) const { return flux_[cell * planes_ + plane]; }
    bool cut(int cell) const { return cut_[cell]; }
    // Largest |v·n_p| over the cell: |centre·n| plus the cell's angular radius.
    double max_cosine(int cell, int plane) const { return max_cos_[cell * planes_ + plane]; }

  private:
    int planes_;
    std::vector<double> flux_, max_cos_;
    std::vector<char> cut_;
};

}  // namespace fenestra
