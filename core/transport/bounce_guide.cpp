#include "transport/bounce_guide.h"

#include <algorithm>
#include <cmath>

#include "math/frame.h"
#include "math/sampling.h"

namespace fenestra {
namespace {

// Pseudo-samples of the cell's mean in the mean of every bin that bounces have tried, so that a
// bin's first few zeros do not write it off. Bins never tried (behind a one-sided surface, or
// grazing) get no guided mass: the cosine share still reaches them.
constexpr double kPriorSamples = 4;

std::size_t table_bytes(int bins) {
    return (3 * static_cast<std::size_t>(bins) + 1) * sizeof(double);
}

}  // namespace

BounceGuide::BounceGuide(Vec3 lo, Vec3 hi, Settings settings)
    : settings_(settings),
      grid_(lo, hi, settings.max_cells),
      bins_(settings.z_bins * settings.phi_bins) {
    table_of_cell_.assign(grid_.cell_count(), -1);
    // Tables for as many cells as the memory bound leaves room for, reserved up front.
    const std::size_t fixed = sizeof(*this) + table_of_cell_.size() * sizeof(int32_t);
    const std::size_t per_table = sizeof(Table) + table_bytes(bins_);
    max_tables_ = settings_.memory_bytes > fixed ? (settings_.memory_bytes - fixed) / per_table : 0;
    tables_.reserve(max_tables_);
}

int BounceGuide::bin_of(Vec3 v) const {
    const int zb =
        std::clamp(static_cast<int>((v.z + 1) * 0.5 * settings_.z_bins), 0, settings_.z_bins - 1);
    const double phi = std::atan2(v.y, v.x) + kPi;  // [0, 2π]
    const int pb = std::clamp(static_cast<int>(phi / (2 * kPi) * settings_.phi_bins), 0,
                              settings_.phi_bins - 1);
    return zb * settings_.phi_bins + pb;
}

BounceGuide::Draw BounceGuide::sample(Vec3 x, Vec3 side, Rng& rng) const {
    const int cell = grid_.cell_of(x);
    const int t = table_of_cell_[cell];
    const std::vector<double>* cdf = t >= 0 && !tables_[t].cdf.empty() ? &tables_[t].cdf : nullptr;
    const double share = cdf ? settings_.guided_share : 0.0;
    Vec3 v;
    if (cdf && rng.uniform() < share) {
        const double u = rng.uniform();
        int b = static_cast<int>(std::upper_bound(cdf->begin() + 1, cdf->end(), u) -
                                 (cdf->begin() + 1));
        while (b >= bins_ || (*cdf)[b + 1] == (*cdf)[b]) --b;  // u rounded up to 1
        // Uniform in the bin: z and the azimuth are each uniform in equal-area bins.
        const int zb = b / settings_.phi_bins, pb = b % settings_.phi_bins;
        const double z = -1 + 2 * (zb + rng.uniform()) / settings_.z_bins;
        const double phi = 2 * kPi * (pb + rng.uniform()) / settings_.phi_bins - kPi;
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        v = {r * std::cos(phi), r * std::sin(phi), z};
        // Folded onto the side the ray leaves from: a cell holding both faces of a wall
        // learns both, and no draw is lost inside it.
        if (dot(v, side) < 0) v = v - side * (2 * dot(v, side));
    } else {
        v = Frame(side).to_world(sample_cosine_hemisphere(rng));
    }
    const int b = bin_of(v);
    double pdf = (1 - share) * std::max(0.0, dot(v, side)) / kPi;
    if (cdf) {
        // The guided draws reach v directly or folded from its mirror image.
        const int mirror = bin_of(v - side * (2 * dot(v, side)));
        const double mass = ((*cdf)[b + 1] - (*cdf)[b]) + ((*cdf)[mirror + 1] - (*cdf)[mirror]);
        pdf += share * mass / bin_solid_angle();
    }
    return {v, pdf, static_cast<uint32_t>(cell) * static_cast<uint32_t>(bins_) + b};
}

void BounceGuide::update(const std::vector<const std::vector<Record>*>& records) {
    for (const std::vector<Record>* list : records)
        for (const Record& r : *list) {
            const int cell = static_cast<int>(r.slot / bins_), b = static_cast<int>(r.slot % bins_);
            int& t = table_of_cell_[cell];
            if (t < 0) {
                if (tables_.size() >= max_tables_) continue;
                t = static_cast<int>(tables_.size());
                tables_.push_back(
                    {std::vector<double>(bins_, 0.0), std::vector<double>(bins_, 0.0), {}});
            }
            if (!std::isfinite(r.value)) continue;
            tables_[t].sum[b] += r.value;
            tables_[t].count[b] += 1;
        }
    for (Table& table : tables_) {
        double sum = 0, count = 0;
        for (int b = 0; b < bins_; ++b) {
            sum += table.sum[b];
            count += table.count[b];
        }
        table.cdf.clear();
        // No light has come back through this cell yet: nothing to aim at.
        if (count < settings_.min_samples || sum <= 0) continue;
        const double mean = sum / count;
        table.cdf.assign(bins_ + 1, 0.0);
        for (int b = 0; b < bins_; ++b)
            table.cdf[b + 1] =
                table.cdf[b] + (table.count[b] > 0
                                    ? std::sqrt((table.sum[b] + kPriorSamples * mean) /
                                                (table.count[b] + kPriorSamples))
                                    : 0.0);
        const double total = table.cdf[bins_];
        for (double& c : table.cdf) c /= total;
        table.cdf[bins_] = 1.0;
    }
}

std::size_t BounceGuide::guiding_cells() const {
    return static_cast<std::size_t>(std::count_if(tables_.begin(), tables_.end(),
                                                  [](const Table& t) { return !t.cdf.empty(); }));
}

std::size_t BounceGuide::memory_bytes() const {
    return sizeof(*this) + table_of_cell_.capacity() * sizeof(int32_t) +
           tables_.capacity() * sizeof(Table) + tables_.size() * table_bytes(bins_);
}

}  // namespace fenestra
