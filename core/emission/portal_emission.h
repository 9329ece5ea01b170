#pragma once
// `portal`: Algorithm 1 of METHOD.md. Daylight is sent through the marked openings: the sun by
// a portal triangle chosen by its projected area, the sky by goniogram cells weighted with the
// flux through all portals (equations 2-3), then a triangle by (1) and a point on it, moved
// back outside the scene. Overlaps (two windows in line, both faces of a hull) are handled by
// rejection with probability 1 - 1/N (density 5). Every proposal counts as an emitted ray, so
// rejections cost rays, never bias. A fraction `defensive` of rays is emitted by `uniform`
// and every ray is weighted by the mixture density, so a wrong marking costs speed, not light.
// A scene that marks nothing can have its glass panes stand in for the portals.
#include <memory>
#include <vector>

#include "emission/emission_strategy.h"
#include "emission/light_sources.h"
#include "emission/portals.h"
#include "emission/uniform_emission.h"

namespace fenestra {

class PortalEmission : public EmissionStrategy {
  public:
    static constexpr double kDefaultDefensive = 0.1;

    // `openings`: the marked portals, or the glass panes standing in for them
    // (openings_for in emission_factory.h); without any, this is `uniform`.
    PortalEmission(const LightSources& sources, double defensive,
                   std::shared_ptr<const Portals> openings);
    std::string name() const override { return "portal"; }
    EmittedRay sample(Rng& rng) const override;
    // Without portals this is `uniform`, batches included (the same rays for the same seed).
    int batch_size() const override { return use_uniform_only_ ? uniform_.batch_size() : 1; }
    void sample_batch(Rng& rng, EmittedRay* rays, int n) const override {
        if (use_uniform_only_) return uniform_.sample_batch(rng, rays, n);
        EmissionStrategy::sample_batch(rng, rays, n);
    }
    double density(const EmittedRay& ray) const override;
    // The same for a ray whose line is known to cross `crossings` portal triangles, for
    // mixtures that have counted them already. Only whether the count is 0 matters, and not
    // at all for an emitting surface's ray.
    double density(const EmittedRay& ray, int crossings) const;
    std::vector<std::string> warnings() const override { return warnings_; }
    const Portals* portals() const { return portals_.get(); }

    // The pieces of the sky sampling, for tests of equations (2)-(3).
    const Distribution1D& sky_cells() const { return sky_cells_; }
    double sky_cell_bound(int cell) const { return cell_bound_[cell]; }
    bool sky_cell_is_cut(int cell) const { return cell_cut_[cell]; }

  private:
    struct Proposal {
        EmittedRay ray;     // radiance black when rejected
        int crossings = 1;  // N(x, v) of an accepted daylight ray
    };
    Proposal propose_through_portals(Rng& rng) const;
    // Density of the portal proposals alone, per proposal (rejections included).
    double portal_density(const EmittedRay& ray, int crossings) const;
    void build_sky_table();

    const LightSources& sources_;
    UniformEmission uniform_;
    std::shared_ptr<const Portals> portals_;
    double defensive_;
    bool use_uniform_only_ = false;
    Distribution1D source_choice_;    // sky, sun, surfaces through the portals
    Distribution1D sky_cells_;        // W_ij = Σ_t S_t ∫_cell |v·n_t| g(v) dω
    std::vector<double> cell_bound_;  // M_ij >= A(v) g(v) over the cell
    std::vector<char> cell_cut_;      // some portal plane cuts the cell: W_ij by quadrature
    std::vector<std::string> warnings_;
};

}  // namespace fenestra
