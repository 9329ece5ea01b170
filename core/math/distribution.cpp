#include "math/distribution.h"

#include <algorithm>

namespace fenestra {

Distribution1D::Distribution1D(const std::vector<double>& weights)
    : pmf_(weights.size()), cdf_(weights.size() + 1, 0.0) {
    for (std::size_t i = 0; i < weights.size(); ++i) cdf_[i + 1] = cdf_[i] + weights[i];
    total_ = cdf_.back();
    if (total_ <= 0) return;
    for (std::size_t i = 0; i < weights.size(); ++i) {
        pmf_[i] = weights[i] / total_;
        cdf_[i + 1] /= total_;
    }
    cdf_.back() = 1.0;
    guide_.resize(pmf_.size());
    std::size_t i = 0;
    for (std::size_t k = 0; k < guide_.size(); ++k) {
        const double u = static_cast<double>(k) / guide_.size();
        while (i + 1 < pmf_.size() && cdf_[i + 1] <= u) ++i;
        guide_[k] = static_cast<uint32_t>(i);
    }
}

std::size_t Distribution1D::sample(double u, double* remapped) const {
    std::size_t i =
        guide_[std::min(static_cast<std::size_t>(u * guide_.size()), guide_.size() - 1)];
    while (i + 1 < pmf_.size() && cdf_[i + 1] <= u) ++i;
    // Empty bins are skipped above; only trailing ones can still be reached at u near 1.
    while (pmf_[i] == 0 && i > 0) --i;
    if (remapped) *remapped = std::clamp((u - cdf_[i]) / pmf_[i], 0.0, 0x1.fffffffffffffp-1);
    return i;
}

}  // namespace fenestra
