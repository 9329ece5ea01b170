#pragma once
// Discrete distribution by Walker's alias method (Vose's construction): a sample is one
// table entry and one comparison, where an inverse CDF searches. For large tables drawn from
// at random, such as the sky cells every forward ray chooses from. The map from u to the
// index is not monotone, so stratifying u does not stratify the bins: Distribution1D does.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fenestra {

class AliasTable {
  public:
    AliasTable() = default;
    // Weights must be finite and non-negative; an all-zero table gives an empty distribution.
    explicit AliasTable(const std::vector<double>& weights);

    bool empty() const { return total_ <= 0; }
    std::size_t size() const { return pmf_.size(); }
    double total() const { return total_; }
    // The probability the table draws i with (its float thresholds make it differ from the
    // weight's share by ~1e-7 relative): estimators divide by this one, so stay exact.
    double pmf(std::size_t i) const { return pmf_[i]; }
    // Index for u in [0,1); a bin of zero weight is never returned.
    std::size_t sample(double u) const {
        const double scaled = u * bins_.size();
        const std::size_t i = std::min(static_cast<std::size_t>(scaled), bins_.size() - 1);
        const Bin& b = bins_[i];
        return scaled - static_cast<double>(i) < b.keep ? i : b.alias;
    }

  private:
    // Bin i is kept with probability `keep`, else it hands over to `alias`. Eight bytes, so
    // that a sky table of 16k cells stays in cache between the rays that draw from it.
    struct Bin {
        float keep = 1;
        uint32_t alias = 0;
    };
    std::vector<Bin> bins_;
    std::vector<double> pmf_;
    double total_ = 0;
};

}  // namespace fenestra
