#include "emission/portal_sky_flux.h"

#include <algorithm>

namespace fenestra {

PortalSkyFlux::PortalSkyFlux(const Sky& sky, const Portals& portals)
    : planes_(static_cast<int>(portals.planes().size())) {
    const int cells = sky.cell_count();
    flux_.resize(static_cast<std::size_t>(cells) * planes_);
    max_cos_.resize(flux_.size());
    cut_.resize(cells);
    for (int c = 0; c < cells; ++c) {
        const Sky::CellShape shape = sky.cell_shape(c);
        const Vec3 f{sky.integrate_cell(c, [](Vec3 v) { return v.x; }),
                     sky.integrate_cell(c, [](Vec3 v) { return v.y; }),
                     sky.integrate_cell(c, [](Vec3 v) { return v.z; })};  // F_ij
        for (int p = 0; p < planes_; ++p) {
            const Vec3 n = portals.planes()[p].normal;
            const double c_dot = std::abs(dot(shape.centre, n));
            // |v·n| moves by at most the angle from the centre.
            max_cos_[c * planes_ + p] = std::min(1.0, c_dot + shape.radius);
            if (c_dot > std::sin(std::min(kPi / 2, shape.radius))) {
                flux_[c * planes_ + p] = std::abs(dot(f, n));  // the plane misses the cell
            } else {
                cut_[c] = 1;
                flux_[c * planes_ + p] = sky.cell_flux_through(c, n);
            }
        }
    }
}

}  // namespace fenestra
