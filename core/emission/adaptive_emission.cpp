#include "emission/adaptive_emission.h"

#include "math/frame.h"

namespace fenestra {
namespace {

std::vector<double> region_weights(const DirectionRegions& regions) {
    std::vector<double> w;
    for (int r = 0; r < regions.count(); ++r) w.push_back(regions.radiance_integral(r));
    return w;
}

// The openings' box grown by `margin`, within the scene's box (so its silhouette lies within
// the disk, as the scene box's does); none without openings.
std::optional<BoxSilhouette> openings_box(const Portals* openings, const Scene& scene,
                                          double margin, double slack) {
    if (!openings || openings->empty()) return std::nullopt;
    Vec3 lo = scene.hi(), hi = scene.lo();
    for (const PortalTriangle& t : openings->triangles())
        for (Vec3 p : {t.a, t.b, t.c}) {
            lo = min(lo, p);
            hi = max(hi, p);
        }
    const Vec3 m{margin, margin, margin};
    return BoxSilhouette(max(lo - m, scene.lo()), min(hi + m, scene.hi()), slack);
}

}  // namespace

AdaptiveEmission::AdaptiveEmission(const LightSources& sources, double defensive,
                                   LearnedDensity::Settings settings, const Portals* openings)
    : sources_(sources),
      base_(sources),
      // Grown by 1e-4 R: its corners stay inside the disk (radius 1.001 R around the centre).
      silhouette_(sources.scene().lo(), sources.scene().hi(), 1e-4 * sources.scene().radius()),
      openings_box_(openings_box(openings, sources.scene(), kOpeningsMargin,
                                 1e-4 * sources.scene().radius())),
      defensive_(defensive),
      regions_(sources, kThetaRegions, kPhiRegions),
      learned_(region_weights(regions_), settings) {}

std::pair<double, double> AdaptiveEmission::square_point(const EmittedRay& ray) const {
    const Frame frame(-ray.direction);
    const Vec3 offset = ray.origin - sources_.scene().center();
    const double inv = 1.0 / sources_.disk_radius();
    return {dot(offset, frame.s) * inv, dot(offset, frame.t) * inv};
}

double AdaptiveEmission::defensive_density(const EmittedRay& ray) const {
    return defensive_density(ray.origin, -ray.direction, base_.density(ray));
}

double AdaptiveEmission::defensive_density(Vec3 point, Vec3 v, double uniform_density) const {
    const double per_area = uniform_density * sources_.disk_area();
    const double share = openings_share();
    double p = silhouette_.meets(point, v) ? (1 - share) * per_area / silhouette_.area(v) : 0.0;
    if (openings_box_ && openings_box_->meets(point, v))
        p += share * per_area / openings_box_->area(v);
    return p;
}

double AdaptiveEmission::mixture(double base, int region, uint32_t leaf, double direction) const {
    if (!learned_.learned()) return base;
    const double daylight =
        base_.source_probability(Source::Sky) + base_.source_probability(Source::Sun);
    // p(v | region) x the learned density of (region, point) per unit area of the square,
    // whose unit area stands for R².
    const double radius = sources_.disk_radius();
    const double learned =
        region < 0 ? 0.0 : direction * learned_.density(region, leaf) / (radius * radius);
    return defensive_ * base + (1 - defensive_) * daylight * learned;
}

double AdaptiveEmission::density(const EmittedRay& ray) const {
    return locate(ray).density;
}

AdaptiveEmission::Located AdaptiveEmission::locate(const EmittedRay& ray) const {
    if (ray.source == Source::Surface) return {LearnedDensity::kNoLeaf, base_.density(ray)};
    const double defensive = defensive_density(ray);
    const Vec3 v = -ray.direction;
    const int r = regions_.region_of(ray.source, v);
    if (r < 0)
        return {LearnedDensity::kNoLeaf, mixture(defensive, r, LearnedDensity::kNoLeaf, 0.0)};
    const auto [x, y] = square_point(ray);
    const uint32_t leaf = learned_.leaf(r, x, y);
    return {leaf, mixture(defensive, r, leaf, regions_.density(r, v))};
}

// What density() would look up, each part knows from its own draw: the base its sky cell,
// the learned part its region and leaf.
AdaptiveEmission::Drawn AdaptiveEmission::draw(Rng& rng) const {
    EmittedRay ray;
    const double p_sky = base_.source_probability(Source::Sky),
                 p_sun = base_.source_probability(Source::Sun);
    const double u = rng.uniform();
    int region;
    double base, direction;
    if (learned_.learned() && u < p_sky + p_sun && rng.uniform() >= defensive_) {
        const LearnedDensity::Draw d = learned_.sample(rng);
        const DirectionRegions::Draw dir = regions_.sample(d.bin, rng);
        ray.source = d.bin == regions_.sun_region() ? Source::Sun : Source::Sky;
        ray.radiance = Rgb(dir.luminance);
        const Frame frame(dir.v);
        const double radius = sources_.disk_radius();
        ray.origin = sources_.scene().center() + (frame.s * d.x + frame.t * d.y) * radius +
                     dir.v * (2 * radius);
        ray.direction = -dir.v;
        ray.cell = d.leaf;
        region = d.bin;
        base =
            defensive_density(ray.origin, dir.v, base_.daylight_density(ray.source, dir.sky_cell));
        direction = regions_.density_in(region, dir.luminance);
    } else {
        ray = base_.sample_source(u >= p_sky + p_sun ? Source::Surface
                                  : u < p_sky        ? Source::Sky
                                                     : Source::Sun,
                                  rng);
        if (ray.source == Source::Surface) {
            ray.cell = LearnedDensity::kNoLeaf;
            return {ray, base_.density(ray)};
        }
        // `uniform`'s direction, its origin moved onto a silhouette, in the disk's plane.
        const Vec3 v = -ray.direction;
        const bool near_openings = openings_box_ && rng.uniform() < kOpeningsShare;
        const double u0 = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
        const Vec3 p = (near_openings ? *openings_box_ : silhouette_).sample(v, u0, u1, u2);
        ray.origin = p + v * (2 * sources_.disk_radius() - dot(p - sources_.scene().center(), v));
        const int sky_cell = static_cast<int>(ray.cell);
        region = ray.source == Source::Sun ? regions_.sun_region()
                                           : regions_.region_of_sky_cell(sky_cell);
        const auto [x, y] = square_point(ray);
        ray.cell = learned_.leaf(region, x, y);
        base = defensive_density(ray.origin, v, base_.daylight_density(ray.source, sky_cell));
        direction = regions_.density_in(region, ray.radiance.luminance());
    }
    return {ray, mixture(base, region, ray.cell, direction)};
}

EmittedRay AdaptiveEmission::sample(Rng& rng) const {
    Drawn d = draw(rng);
    if (d.ray.source != Source::Surface)
        d.ray.flux = d.density > 0 ? d.ray.radiance / d.density : Rgb();
    return d.ray;
}

std::vector<std::pair<std::string, double>> AdaptiveEmission::state() const {
    return {{"cells", static_cast<double>(learned_.leaf_count())},
            {"cells_with_data", static_cast<double>(learned_.leaves_with_data())},
            {"memory_bytes", static_cast<double>(learned_.memory_bytes())},
            {"memory_bound_bytes", static_cast<double>(learned_.settings().memory_bytes)},
            {"learned", learned_.learned() ? 1.0 : 0.0}};
}

}  // namespace fenestra
