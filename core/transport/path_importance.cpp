#include "transport/path_importance.h"

#include <algorithm>
#include <cmath>

namespace fenestra {

PathImportance::PathImportance(Vec3 lo, Vec3 hi, Settings settings)
    : settings_(settings),
      grid_(lo, hi, settings.max_cells),
      sums_(6 * grid_.cell_count()),
      factor_(sums_.size(), -1.0f) {}

uint32_t PathImportance::slot_of(Vec3 x, Vec3 side) const {
    const double ax = std::abs(side.x), ay = std::abs(side.y), az = std::abs(side.z);
    const int axis = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
    const double along = axis == 0 ? side.x : (axis == 1 ? side.y : side.z);
    return static_cast<uint32_t>(6 * grid_.cell_of(x) + 2 * axis + (along < 0 ? 1 : 0));
}

void PathImportance::update(const std::vector<const Feedback*>& feedback, double rays) {
    ++updates_;
    double moment = 0, traced = 0;
    for (const Feedback* f : feedback) {
        moment += f->moment_sum;
        traced += f->traced_sum;
        for (const Record& r : f->records) {
            const double m = static_cast<double>(r.later_moment) / (double(r.flux) * r.flux);
            if (!std::isfinite(m) || !(r.flux > 0)) continue;
            Sums& sums = sums_[r.slot];
            sums.moment += m;
            sums.traced += r.later_traced;
            sums.count += 1;
            if (sums.update != updates_) {
                sums.update = updates_;
                touched_.push_back(r.slot);
            }
        }
    }
    for (uint32_t slot : touched_) {
        const Sums& sums = sums_[slot];
        // Every record traced at least its own connection: C >= 1 keeps the root finite.
        if (sums.count >= settings_.min_samples)
            factor_[slot] =
                static_cast<float>(std::sqrt(sums.moment / std::max(sums.count, sums.traced)));
    }
    touched_.clear();
    if (!(rays > 0)) return;
    moment_per_ray_ += moment / rays;
    traced_per_ray_ += traced / rays;
    scale_ = moment_per_ray_ > 0 ? std::sqrt(traced_per_ray_ / moment_per_ray_) : 0.0;
}

std::size_t PathImportance::slots_learned() const {
    return static_cast<std::size_t>(
        std::count_if(factor_.begin(), factor_.end(), [](float r) { return r >= 0; }));
}

std::size_t PathImportance::memory_bytes() const {
    return sizeof(*this) + sums_.capacity() * sizeof(Sums) + factor_.capacity() * sizeof(float) +
           touched_.capacity() * sizeof(uint32_t);
}

}  // namespace fenestra
