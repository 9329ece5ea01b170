#pragma once
// Discrete distribution by inverse CDF, the building block of every tabulated density.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fenestra {

class Distribution1D {
  public:
    Distribution1D() = default;
    // Weights must be finite and non-negative; an all-zero table gives an empty distribution.
    explicit Distribution1D(const std::vector<double>& weights);

    bool empty() const { return total_ <= 0; }
    std::size_t size() const { return pmf_.size(); }
    double total() const { return total_; }
    double pmf(std::size_t i) const { return pmf_[i]; }
    // Where bin i starts: sample(u) is the bin with cdf(i) <= u < cdf(i + 1).
    double cdf(std::size_t i) const { return cdf_[i]; }
    // Index for u in [0,1); `remapped` receives u rescaled to [0,1) inside the chosen bin.
    std::size_t sample(double u, double* remapped = nullptr) const;

  private:
    std::vector<double> pmf_, cdf_;
    // guide_[k]: the bin holding u = k / guide_.size(); sampling starts there, so inverse-CDF
    // lookup takes a step or two instead of a binary search through a large table.
    std::vector<uint32_t> guide_;
    double total_ = 0;
};

}  // namespace fenestra
