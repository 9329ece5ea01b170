#include "emission/adaptive_emission.h"

#include <algorithm>

#include "math/frame.h"

namespace fenestra {
namespace {

// Bytes a leaf costs: tree node and leaf, learned sums, sampling table, one pending pair per
// thread (counted for two threads and then per thread actually used).
constexpr std::size_t kLeafBytes = 24 + 32 + 24 + 24;

}  // namespace

AdaptiveEmission::AdaptiveEmission(const LightSources& sources, double defensive, Settings settings)
    : sources_(sources), base_(sources), defensive_(defensive), settings_(settings) {
    if (const auto& sky = sources_.sky()) {
        const int nt = settings_.direction_theta, np = settings_.direction_phi;
        regions_.reserve(nt * np + 1);
        for (int r = 0; r < nt * np; ++r) regions_.emplace_back(settings_.initial_depth);
        region_of_sky_cell_.resize(sky->cell_count());
        for (int c = 0; c < sky->cell_count(); ++c) {
            const Vec3 v = sky->cell_shape(c).centre;
            const double theta = std::acos(std::clamp(v.z, -1.0, 1.0));
            double phi = std::atan2(v.x, v.y);
            if (phi < 0) phi += 2 * kPi;
            const int i = std::min(nt - 1, static_cast<int>(theta / (kPi / 2) * nt));
            const int j = std::min(np - 1, static_cast<int>(phi / (2 * kPi) * np));
            region_of_sky_cell_[c] = i * np + j;
            regions_[i * np + j].sky_cells.push_back(c);
        }
        for (Region& r : regions_) {
            std::vector<double> w;
            for (int c : r.sky_cells) w.push_back(sky->cell_flux()[c]);
            r.sky_cell_choice = Distribution1D(w);
            r.radiance_integral = r.sky_cell_choice.total();
        }
    }
    if (const auto& sun = sources_.sun()) {
        sun_region_ = static_cast<int>(regions_.size());
        regions_.emplace_back(settings_.initial_depth);
        regions_.back().radiance_integral = sun->normal_illuminance();
    }
    rebuild();
}

int AdaptiveEmission::region_of(const EmittedRay& ray) const {
    if (ray.source == Source::Sun) return sun_region_;
    if (ray.source != Source::Sky) return -1;
    const int c = sources_.sky()->cell_of(-ray.direction);
    return c < 0 ? -1 : region_of_sky_cell_[c];
}

int AdaptiveEmission::leaf_of(const Region& r, const EmittedRay& ray) const {
    const Vec3 v = -ray.direction;
    const Frame frame(v);
    const Vec3 offset = ray.origin - sources_.scene().center();
    const double inv = 1.0 / sources_.disk_radius();
    return r.tree.find(dot(offset, frame.s) * inv, dot(offset, frame.t) * inv);
}

void AdaptiveEmission::assign_leaf(EmittedRay& ray) const {
    ray.cell = kNoLeaf;
    const int r = region_of(ray);
    if (r < 0) return;
    const int leaf = leaf_of(regions_[r], ray);
    if (leaf >= 0) ray.cell = regions_[r].first_leaf + static_cast<uint32_t>(leaf);
}

EmittedRay AdaptiveEmission::sample_adaptive(Rng& rng) const {
    const int r = static_cast<int>(region_choice_.sample(rng.uniform()));
    const Region& region = regions_[r];
    EmittedRay ray;
    Vec3 v;
    if (r == sun_region_) {
        ray.source = Source::Sun;
        v = sources_.sun()->sample(rng.uniform(), rng.uniform());
        ray.radiance = Rgb(sources_.sun()->luminance());
    } else {
        ray.source = Source::Sky;
        const int c = region.sky_cells[region.sky_cell_choice.sample(rng.uniform())];
        const Sky::Direction d = sources_.sky()->sample_in_cell(c, rng.uniform(), rng.uniform());
        v = d.v;
        ray.radiance = Rgb(d.luminance);
    }
    const int leaf = static_cast<int>(region.leaf_choice.sample(rng.uniform()));
    const PositionTree::Leaf& l = region.tree.leaf(leaf);
    const double x = l.x0 + l.size * rng.uniform(), y = l.y0 + l.size * rng.uniform();
    const Frame frame(v);
    const double radius = sources_.disk_radius();
    ray.origin =
        sources_.scene().center() + (frame.s * x + frame.t * y) * radius + v * (2 * radius);
    ray.direction = -v;
    ray.cell = region.first_leaf + static_cast<uint32_t>(leaf);
    return ray;
}

double AdaptiveEmission::adaptive_density(const EmittedRay& ray) const {
    if (!learned_) return 0.0;
    const int r = region_of(ray);
    if (r < 0) return 0.0;
    const Region& region = regions_[r];
    const int leaf = leaf_of(region, ray);
    if (leaf < 0 || region.value[leaf] == 0) return 0.0;
    const Vec3 v = -ray.direction;
    double direction_density;  // p(v | region)
    if (r == sun_region_) {
        if (!sources_.sun()->contains(v)) return 0.0;
        direction_density = 1.0 / sources_.sun()->solid_angle();
    } else {
        const Sky& sky = *sources_.sky();
        const int c = sky.cell_of(v);
        direction_density =
            sky.cell_flux()[c] / (region.radiance_integral * sky.cell_solid_angle(c));
    }
    // P(region) P(v | region) P(leaf | region) / leaf area; the leaf area is in units of R².
    const double radius = sources_.disk_radius();
    return direction_density * region.radiance_integral * region.value[leaf] /
           (total_mass_ * radius * radius);
}

double AdaptiveEmission::density(const EmittedRay& ray) const {
    if (!learned_ || ray.source == Source::Surface) return base_.density(ray);
    const double daylight =
        base_.source_probability(Source::Sky) + base_.source_probability(Source::Sun);
    return defensive_ * base_.density(ray) + (1 - defensive_) * daylight * adaptive_density(ray);
}

EmittedRay AdaptiveEmission::sample(Rng& rng) const {
    EmittedRay ray;
    if (!learned_) {
        ray = base_.sample(rng);
    } else {
        const double p_sky = base_.source_probability(Source::Sky),
                     p_sun = base_.source_probability(Source::Sun);
        const double u = rng.uniform();
        if (u >= p_sky + p_sun)
            ray = base_.sample_source(Source::Surface, rng);
        else if (rng.uniform() < defensive_)
            ray = base_.sample_source(u < p_sky ? Source::Sky : Source::Sun, rng);
        else
            ray = sample_adaptive(rng);
    }
    if (ray.source != Source::Surface) {
        assign_leaf(ray);
        const double m = density(ray);
        ray.flux = m > 0 ? ray.radiance / m : Rgb();
    } else {
        ray.cell = kNoLeaf;
    }
    return ray;
}

void AdaptiveEmission::feedback(const EmittedRay& ray, double sum_a2) {
    if (ray.cell == kNoLeaf) return;
    std::vector<double>& pending = pending_.local();
    if (pending.size() < 2 * static_cast<std::size_t>(total_leaves_))
        pending.resize(2 * total_leaves_, 0.0);
    pending[2 * ray.cell] += sum_a2;
    pending[2 * ray.cell + 1] += 1;
}

void AdaptiveEmission::end_pass() {
    for (std::vector<double>& pending : pending_) {
        for (Region& r : regions_)
            for (int l = 0; l < r.tree.leaf_count() && 2 * (r.first_leaf + l) + 1 < pending.size();
                 ++l) {
                r.q_sum[l] += pending[2 * (r.first_leaf + l)];
                r.q_count[l] += pending[2 * (r.first_leaf + l) + 1];
            }
        std::fill(pending.begin(), pending.end(), 0.0);
    }
    // Refine where the learned mass concentrates, within the memory bound.
    const std::size_t max_leaves = settings_.memory_bytes / kLeafBytes;
    for (Region& r : regions_) {
        double region_mass = 0;
        for (int l = 0; l < r.tree.leaf_count(); ++l) {
            const auto& leaf = r.tree.leaf(l);
            region_mass += leaf.size * leaf.size * r.value[l];
        }
        const int n = r.tree.leaf_count();
        for (int l = 0; l < n; ++l) {
            const auto& leaf = r.tree.leaf(l);
            if (total_leaves_ + 3 > max_leaves) break;
            if (leaf.depth >= settings_.max_depth ||
                r.q_count[l] < settings_.min_samples_to_split ||
                leaf.size * leaf.size * r.value[l] <= settings_.split_fraction * region_mass)
                continue;
            r.tree.split(l);
            // The four children start from the parent's estimate.
            const double sum = r.q_sum[l] / 4, count = r.q_count[l] / 4;
            r.q_sum[l] = sum;
            r.q_count[l] = count;
            r.q_sum.insert(r.q_sum.end(), 3, sum);
            r.q_count.insert(r.q_count.end(), 3, count);
            total_leaves_ += 3;
        }
    }
    rebuild();
}

void AdaptiveEmission::rebuild() {
    std::vector<double> masses;
    uint32_t first = 0;
    for (Region& r : regions_) {
        const int n = r.tree.leaf_count();
        r.q_sum.resize(n, 0.0);
        r.q_count.resize(n, 0.0);
        r.value.assign(n, 0.0);
        std::vector<double> w(n);
        for (int l = 0; l < n; ++l) {
            const auto& leaf = r.tree.leaf(l);
            if (r.q_count[l] > 0) r.value[l] = std::sqrt(r.q_sum[l] / r.q_count[l]);
            w[l] = leaf.size * leaf.size * r.value[l];
        }
        r.leaf_choice = Distribution1D(w);
        r.mass = r.radiance_integral * r.leaf_choice.total();
        masses.push_back(r.mass);
        r.first_leaf = first;
        first += static_cast<uint32_t>(n);
    }
    total_leaves_ = first;
    region_choice_ = Distribution1D(masses);
    total_mass_ = region_choice_.total();
    learned_ = total_mass_ > 0;
}

std::size_t AdaptiveEmission::memory_bytes() const {
    std::size_t bytes = sizeof(*this);
    for (const Region& r : regions_)
        bytes += r.tree.bytes() +
                 (r.q_sum.capacity() + r.q_count.capacity() + r.value.capacity()) * sizeof(double) +
                 3 * r.tree.leaf_count() * sizeof(double) + r.sky_cells.capacity() * sizeof(int) +
                 r.sky_cells.size() * 3 * sizeof(double);
    for (const auto& pending : pending_) bytes += pending.capacity() * sizeof(double);
    return bytes;
}

std::vector<std::pair<std::string, double>> AdaptiveEmission::state() const {
    double with_data = 0;
    for (const Region& r : regions_)
        for (double c : r.q_count) with_data += c > 0;
    return {{"cells", total_leaves_},
            {"cells_with_data", with_data},
            {"memory_bytes", static_cast<double>(memory_bytes())},
            {"memory_bound_bytes", static_cast<double>(settings_.memory_bytes)},
            {"learned", learned_ ? 1.0 : 0.0}};
}

}  // namespace fenestra
