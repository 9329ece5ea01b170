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
}

std::size_t Distribution1D::sample(double u, double* remapped) const {
    auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
    std::size_t i =
        std::min<std::size_t>(std::max<std::ptrdiff_t>(it - cdf_.begin() - 1, 0), pmf_.size() - 1);
    // upper_bound skips empty bins inside the table; only trailing ones can be reached.
    while (pmf_[i] == 0 && i > 0) --i;
    if (remapped) *remapped = std::clamp((u - cdf_[i]) / pmf_[i], 0.0, 0x1.fffffffffffffp-1);
    return i;
}

}  // namespace fenestra
