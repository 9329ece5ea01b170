#include "emission/portal_adaptive_emission.h"

#include <algorithm>
#include <utility>

#include "emission/portal_sky_flux.h"

namespace fenestra {
namespace {

// Half the memory bound each for the two learned parts.
LearnedDensity::Settings half_memory() {
    LearnedDensity::Settings s;
    s.memory_bytes /= 2;
    return s;
}

// Fewer leaves to start with when there are many bins, so the start fits the memory bound.
LearnedDensity::Settings settings_for(std::size_t bins) {
    LearnedDensity::Settings s = half_memory();
    while (s.initial_depth > 0 &&
           bins * (std::size_t(1) << (2 * s.initial_depth)) * 128 > s.memory_bytes / 4)
        --s.initial_depth;
    return s;
}

}  // namespace

PortalAdaptiveEmission::PortalAdaptiveEmission(const LightSources& sources, double defensive,
                                               std::shared_ptr<const Portals> openings)
    : sources_(sources),
      portal_(sources, PortalEmission::kDefaultDefensive, std::move(openings)),
      defensive_(defensive),
      triangles_(portal_.portals()->triangles().size()),
      regions_(sources, AdaptiveEmission::kThetaRegions, AdaptiveEmission::kPhiRegions) {
    const Portals& portals = *portal_.portals();
    if (portals.empty()) {
        adaptive_ =
            std::make_unique<AdaptiveEmission>(sources, AdaptiveEmission::kDefaultDefensive);
        return;
    }
    adaptive_ = std::make_unique<AdaptiveEmission>(sources, AdaptiveEmission::kDefaultDefensive,
                                                   half_memory());
    const auto& planes = portals.planes();
    const std::size_t np = planes.size();
    region_flux_.assign(regions_.count() * np, 0.0);
    region_bound_.assign(regions_.count() * np, 0.0);
    if (const auto& sky = sources_.sky()) {
        const PortalSkyFlux through(*sky, portals);
        for (int r = 0; r < regions_.count(); ++r)
            for (int c : regions_.sky_cells(r))
                for (std::size_t p = 0; p < np; ++p) {
                    region_flux_[r * np + p] += through.flux(c, static_cast<int>(p));
                    region_bound_[r * np + p] = std::max(
                        region_bound_[r * np + p], through.max_cosine(c, static_cast<int>(p)));
                }
    }
    // A bin's prior weight: the daylight flux through its triangle from its region.
    std::vector<double> weights(regions_.count() * triangles_);
    for (int r = 0; r < regions_.count(); ++r)
        for (std::size_t t = 0; t < triangles_; ++t) {
            const PortalTriangle& tri = portals.triangles()[t];
            weights[bin(r, t)] =
                tri.area * (r == regions_.sun_region()
                                ? sources_.sun()->normal_illuminance() *
                                      std::abs(dot(sources_.sun()->direction(), tri.normal))
                                : region_flux_[r * np + tri.plane]);
        }
    learned_ = std::make_unique<LearnedDensity>(weights, settings_for(weights.size()));
}

double PortalAdaptiveEmission::learned_density(const EmittedRay& ray,
                                               const std::vector<PortalCrossing>& crossings,
                                               const Leaves& leaves) const {
    if (crossings.empty() || !learned_->learned()) return 0.0;
    const Vec3 v = -ray.direction;
    const int r = regions_.region_of(ray.source, v);
    if (r < 0) return 0.0;
    const Portals& portals = *portal_.portals();
    // Σ over the crossed triangles of what proposing through each gives, then 1/N: per
    // triangle P(bin) p(v | bin) p(point | bin) / |v·n_t|, where the learned density per unit
    // area of the square [-1,1]² (area 4) is 4 / S_t per unit area of the triangle.
    double sum = 0;
    for (std::size_t k = 0; k < crossings.size(); ++k) {
        const PortalCrossing& c = crossings[k];
        const PortalTriangle& tri = portals.triangles()[c.triangle];
        const double cos_t = std::abs(dot(v, tri.normal));
        if (cos_t <= 0) continue;
        const int b = bin(r, c.triangle);
        const uint32_t leaf =
            k < leaves.size() ? leaves[k] : learned_->leaf(b, 2 * c.u1 - 1, 2 * c.u2 - 1);
        const double learned = learned_->density(b, leaf);
        if (learned == 0) continue;
        const double direction = r == regions_.sun_region()
                                     ? regions_.density(r, v)
                                     : ray.radiance.luminance() * cos_t /
                                           region_flux_[r * portals.planes().size() + tri.plane];
        sum += direction * learned * 4.0 / (tri.area * cos_t);
    }
    return sum / static_cast<double>(crossings.size());
}

double PortalAdaptiveEmission::through_portals_density(const EmittedRay& ray,
                                                       const std::vector<PortalCrossing>& crossings,
                                                       const Leaves& leaves) const {
    const double portal = portal_.density(ray, static_cast<int>(crossings.size()));
    if (!learned_->learned() || ray.source == Source::Surface) return portal;
    return defensive_ * portal + (1 - defensive_) * learned_density(ray, crossings, leaves);
}

double PortalAdaptiveEmission::mixture(const EmittedRay& ray, double adaptive_density,
                                       const std::vector<PortalCrossing>& crossings,
                                       const Leaves& leaves) const {
    const double a = adaptive_share_.share();
    return a * adaptive_density + (1 - a) * through_portals_density(ray, crossings, leaves);
}

void PortalAdaptiveEmission::weigh(EmittedRay& ray, double adaptive_density,
                                   const std::vector<PortalCrossing>& crossings) const {
    ray.second_cells = through_portals_leaves(ray, crossings);
    const double m = mixture(ray, adaptive_density, crossings, ray.second_cells);
    ray.flux = m > 0 ? ray.radiance / m : Rgb();
    ray.first_part_probability =
        m > 0 ? static_cast<float>(adaptive_share_.share() * adaptive_density / m) : 0.0f;
}

double PortalAdaptiveEmission::density(const EmittedRay& ray) const {
    if (portal_.portals()->empty()) return adaptive_->density(ray);
    std::vector<PortalCrossing> crossings;
    portal_.portals()->crossings(ray.origin, ray.direction, &crossings);
    return mixture(ray, adaptive_->density(ray), crossings, through_portals_leaves(ray, crossings));
}

EmittedRay PortalAdaptiveEmission::propose_learned(Rng& rng) const {
    const Portals& portals = *portal_.portals();
    const LearnedDensity::Draw d = learned_->sample(rng);
    const int r = d.bin / static_cast<int>(triangles_);
    const std::size_t t = d.bin % triangles_;
    const PortalTriangle& tri = portals.triangles()[t];
    EmittedRay ray;
    Vec3 v;
    if (r == regions_.sun_region()) {
        ray.source = Source::Sun;
        const DirectionRegions::Draw dir = regions_.sample(r, rng);
        v = dir.v;
        ray.radiance = Rgb(dir.luminance);
    } else {
        ray.source = Source::Sky;
        // g |v·n_t| in the region, by rejection repeated until accepted.
        const double bound = region_bound_[r * portals.planes().size() + tri.plane];
        DirectionRegions::Draw dir;
        do {
            dir = regions_.sample(r, rng);
        } while (rng.uniform() * bound >= std::abs(dot(dir.v, tri.normal)));
        v = dir.v;
        ray.radiance = Rgb(dir.luminance);
    }
    const Vec3 x = portals.sample_point(t, 0.5 * (d.x + 1), 0.5 * (d.y + 1));
    ray.origin = x + v * (dot(sources_.scene().center() - x, v) + 2 * sources_.disk_radius());
    ray.direction = -v;
    return ray;
}

EmittedRay PortalAdaptiveEmission::sample(Rng& rng) const {
    if (portal_.portals()->empty()) return adaptive_->sample(rng);
    if (rng.uniform() >= adaptive_share_.share()) return sample_through_portals(rng);
    auto [ray, adaptive_density] = adaptive_->draw(rng);
    std::vector<PortalCrossing> crossings;
    portal_.portals()->crossings(ray.origin, ray.direction, &crossings);
    weigh(ray, adaptive_density, crossings);
    return ray;
}

PortalAdaptiveEmission::Leaves PortalAdaptiveEmission::through_portals_leaves(
    const EmittedRay& ray, const std::vector<PortalCrossing>& crossings) const {
    Leaves leaves{LearnedDensity::kNoLeaf, LearnedDensity::kNoLeaf};
    if (ray.source == Source::Surface) return leaves;
    const int r = regions_.region_of(ray.source, -ray.direction);
    if (r < 0) return leaves;
    for (std::size_t k = 0; k < std::min(leaves.size(), crossings.size()); ++k) {
        const PortalCrossing& c = crossings[k];
        leaves[k] = learned_->leaf(bin(r, c.triangle), 2 * c.u1 - 1, 2 * c.u2 - 1);
    }
    return leaves;
}

EmittedRay PortalAdaptiveEmission::sample_through_portals(Rng& rng) const {
    const bool learned_proposal = learned_->learned() && rng.uniform() >= defensive_;
    EmittedRay ray = learned_proposal ? propose_learned(rng) : portal_.sample(rng);
    ray.cell = LearnedDensity::kNoLeaf;       // `uniform`'s draws carry their sky cell there
    if (ray.radiance.is_black()) return ray;  // a rejected proposal
    std::vector<PortalCrossing> crossings;
    const int n = portal_.portals()->crossings(ray.origin, ray.direction, &crossings);
    // A learned proposal through N portals is kept with probability 1/N (density 5).
    if (ray.source != Source::Surface && learned_proposal && (n == 0 || rng.uniform() * n >= 1.0)) {
        ray.radiance = Rgb();
        return ray;
    }
    const AdaptiveEmission::Located adaptive = adaptive_->locate(ray);
    ray.cell = adaptive.leaf;
    weigh(ray, adaptive.density, crossings);
    return ray;
}

// Each learned part learns from every ray, counted as the probability that the part drew it:
// the rays of the other parts teach it what they found where it rarely draws.
void PortalAdaptiveEmission::feedback(const EmittedRay& ray, const RayOutcome& outcome) {
    if (portal_.portals()->empty()) return adaptive_->feedback(ray, outcome);
    adaptive_share_.record(ray.first_part_probability, outcome.sum_y2, kDrawCost + outcome.traced);
    adaptive_->feedback(ray, outcome, ray.first_part_probability);
    for (uint32_t leaf : ray.second_cells)
        learned_->record(leaf, outcome.sum_a2, 1.0 - ray.first_part_probability);
}

void PortalAdaptiveEmission::end_pass() {
    adaptive_->end_pass();
    if (learned_) learned_->update();
    adaptive_share_.update();
}

std::vector<std::string> PortalAdaptiveEmission::warnings() const {
    if (!portal_.portals()->empty()) return portal_.warnings();
    // The portals' own warnings say why tagged faces made none (an opening without a hull).
    std::vector<std::string> w = portal_.portals()->warnings();
    w.push_back(
        "emission 'portal+adaptive': the scene has no portal faces (and no glass panes "
        "standing in for them); learning over the whole scene ('adaptive') instead");
    return w;
}

std::vector<std::pair<std::string, double>> PortalAdaptiveEmission::state() const {
    auto state = adaptive_->state();
    if (!learned_) return state;
    // The two learned parts together.
    const std::vector<std::pair<std::string, double>> through_portals = {
        {"cells", static_cast<double>(learned_->leaf_count())},
        {"cells_with_data", static_cast<double>(learned_->leaves_with_data())},
        {"memory_bytes", static_cast<double>(learned_->memory_bytes())},
        {"memory_bound_bytes", static_cast<double>(learned_->settings().memory_bytes)}};
    for (auto& [name, value] : state) {
        for (const auto& [other, add] : through_portals)
            if (name == other) value += add;
        if (name == "learned") value = value > 0 || learned_->learned() ? 1.0 : 0.0;
    }
    state.emplace_back("adaptive_share", adaptive_share_.share());
    return state;
}

}  // namespace fenestra
