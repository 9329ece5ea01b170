#include "emission/portal_emission.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "emission/portal_sky_flux.h"
#include "math/sampling.h"

namespace fenestra {

PortalEmission::PortalEmission(const LightSources& sources, double defensive,
                               std::shared_ptr<const Portals> openings)
    : sources_(sources), uniform_(sources), portals_(std::move(openings)), defensive_(defensive) {
    if (!portals_) throw std::logic_error("portal emission made without its openings");
    // The glass standing in for portals is no warning: it is how an untagged scene renders
    // under the CLI's and add-on's default (stats' glass_triangles_aimed_at says so).
    warnings_ = portals_->warnings();
    if (portals_->empty()) {
        use_uniform_only_ = true;
        warnings_.push_back(
            "emission 'portal': the scene has no portal faces (tags 1 window, 2 door, "
            "3 opening); emitting with 'uniform' instead");
        return;
    }
    build_sky_table();
    const double sun_flux = sources_.sun()
                                ? sources_.sun()->normal_illuminance() *
                                      portals_->projected_area(sources_.sun()->direction())
                                : 0.0;
    source_choice_ = Distribution1D({sky_cells_.total(), sun_flux, sources_.surface_flux()});
    if (source_choice_.empty()) use_uniform_only_ = true;
}

void PortalEmission::build_sky_table() {
    if (!sources_.sky()) return;
    const Sky& sky = *sources_.sky();
    const PortalSkyFlux through(sky, *portals_);
    const auto& planes = portals_->planes();
    const int cells = sky.cell_count();
    std::vector<double> weights(cells);
    cell_bound_.resize(cells);
    cell_cut_.resize(cells);
    for (int c = 0; c < cells; ++c) {
        double w = 0, a_max = 0;
        for (std::size_t p = 0; p < planes.size(); ++p) {
            w += planes[p].area * through.flux(c, static_cast<int>(p));  // W_ij
            a_max += planes[p].area * through.max_cosine(c, static_cast<int>(p));
        }
        weights[c] = w;
        cell_cut_[c] = through.cut(c);
        // A(v) <= Σ S_p max|v·n_p|; the bilinear luminance peaks at a corner.
        cell_bound_[c] = sky.cell_shape(c).max_luminance * a_max;
    }
    sky_cells_ = Distribution1D(weights);
}

PortalEmission::Proposal PortalEmission::propose_through_portals(Rng& rng) const {
    const auto source = static_cast<Source>(source_choice_.sample(rng.uniform()));
    if (source == Source::Surface) return {sources_.sample_surface(rng, 1.0), 1};
    Proposal proposal;
    EmittedRay& ray = proposal.ray;
    ray.source = source;
    Vec3 v;
    if (source == Source::Sky) {
        const Sky& sky = *sources_.sky();
        const int cell = static_cast<int>(sky_cells_.sample(rng.uniform()));
        // Rejection inside the cell, repeated until accepted, realises density (3) ∝ A(v) g(v);
        // with the cell chosen by W (2), the direction density is A(v) g(v) / ΣW.
        Sky::Direction d;
        do {
            d = sky.sample_in_cell(cell, rng.uniform(), rng.uniform());
        } while (rng.uniform() * cell_bound_[cell] >= portals_->projected_area(d.v) * d.luminance);
        v = d.v;
        ray.cell = static_cast<uint32_t>(cell);
        ray.radiance = Rgb(d.luminance);
    } else {
        v = sources_.sun()->sample(sample_disk(rng));
        ray.radiance = Rgb(sources_.sun()->luminance());
    }
    const double a_of_v = portals_->projected_area(v);
    const std::size_t t = portals_->choose_triangle(v, a_of_v, rng.uniform());
    const Vec3 x = portals_->sample_point(t, rng.uniform(), rng.uniform());
    // Back along the light, outside the scene: what stands between source and portal still
    // casts its shadow.
    ray.origin = x + v * (dot(sources_.scene().center() - x, v) + 2 * sources_.disk_radius());
    ray.direction = -v;
    // A line through N portal triangles was proposed N times over. N = 0 is a numerical miss
    // at the edge of the triangle it was drawn on: density() gives it no portal density, so
    // it is rejected too.
    proposal.crossings = portals_->crossings(ray.origin, ray.direction);
    if (proposal.crossings == 0 || rng.uniform() * proposal.crossings >= 1.0) ray.radiance = Rgb();
    return proposal;
}

double PortalEmission::portal_density(const EmittedRay& ray, int crossings) const {
    if (ray.source == Source::Surface) return sources_.surface_density(ray, source_choice_.pmf(2));
    if (crossings <= 0) return 0.0;
    const Vec3 v = -ray.direction;
    if (ray.source == Source::Sky) {
        const Sky& sky = *sources_.sky();
        const int cell = sky.cell_of(v);
        if (cell < 0 || sky_cells_.pmf(cell) == 0) return 0.0;
        // Direction A(v) g(v) / ΣW, then triangle and point 1 / A(v); overlaps accepted 1/N.
        return source_choice_.pmf(0) * ray.radiance.luminance() / sky_cells_.total();
    }
    const Sun& sun = *sources_.sun();
    const double a_of_v = portals_->projected_area(v);
    if (!sun.contains(v) || a_of_v <= 0) return 0.0;
    return source_choice_.pmf(1) / (sun.solid_angle() * a_of_v);
}

double PortalEmission::density(const EmittedRay& ray) const {
    if (use_uniform_only_) return uniform_.density(ray);
    return density(
        ray, ray.source == Source::Surface ? 1 : portals_->crossings(ray.origin, ray.direction));
}

double PortalEmission::density(const EmittedRay& ray, int crossings) const {
    if (use_uniform_only_) return uniform_.density(ray);
    return defensive_ * uniform_.density(ray) + (1 - defensive_) * portal_density(ray, crossings);
}

EmittedRay PortalEmission::sample(Rng& rng) const {
    if (use_uniform_only_) return uniform_.sample(rng);
    EmittedRay ray;
    int n = 0;
    if (rng.uniform() < defensive_) {
        ray = uniform_.sample(rng);
        n = ray.source == Source::Surface ? 1 : portals_->crossings(ray.origin, ray.direction);
    } else {
        Proposal proposal = propose_through_portals(rng);
        if (proposal.ray.radiance.is_black()) return proposal.ray;  // rejected: carries nothing
        ray = proposal.ray;
        n = proposal.crossings;
    }
    const double m = density(ray, n);
    ray.flux = m > 0 ? ray.radiance / m : Rgb();
    return ray;
}

}  // namespace fenestra
