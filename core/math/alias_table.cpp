#include "math/alias_table.h"

#include <algorithm>

namespace fenestra {

AliasTable::AliasTable(const std::vector<double>& weights) : pmf_(weights.size(), 0.0) {
    for (double w : weights) total_ += w;
    if (total_ <= 0) return;
    const std::size_t n = weights.size();
    bins_.resize(n);
    // Vose: pair each bin under the mean with one over it, which tops it up to the mean.
    std::vector<double> scaled(n);
    std::vector<std::size_t> small, large;
    for (std::size_t i = 0; i < n; ++i) {
        pmf_[i] = weights[i] / total_;
        scaled[i] = pmf_[i] * n;
        (scaled[i] < 1 ? small : large).push_back(i);
    }
    while (!small.empty() && !large.empty()) {
        const std::size_t s = small.back(), l = large.back();
        small.pop_back();
        bins_[s] = {static_cast<float>(scaled[s]), static_cast<uint32_t>(l)};
        scaled[l] -= 1 - scaled[s];
        if (scaled[l] < 1) {
            large.pop_back();
            small.push_back(l);
        }
    }
    // What is left is at the mean up to rounding, and keeps itself; a bin of zero weight
    // left here by rounding must still hand over.
    std::size_t heaviest = 0;
    for (std::size_t i = 1; i < n; ++i)
        if (pmf_[i] > pmf_[heaviest]) heaviest = i;
    for (const auto* rest : {&small, &large})
        for (std::size_t i : *rest)
            bins_[i] = pmf_[i] > 0 ? Bin{1.0f, static_cast<uint32_t>(i)}
                                   : Bin{0.0f, static_cast<uint32_t>(heaviest)};
    // The probabilities the rounded thresholds give.
    std::fill(pmf_.begin(), pmf_.end(), 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        pmf_[i] += bins_[i].keep / static_cast<double>(n);
        pmf_[bins_[i].alias] += (1.0 - bins_[i].keep) / static_cast<double>(n);
    }
}

}  // namespace fenestra
