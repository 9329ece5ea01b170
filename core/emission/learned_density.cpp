#include "emission/learned_density.h"

#include <algorithm>
#include <cmath>

namespace fenestra {
namespace {

// Bytes a leaf costs: tree node and leaf, learned sums, sampling table and bin index, and
// pending sums for two threads.
constexpr std::size_t kLeafBytes = 24 + 24 + 24 + 4 + 32;

}  // namespace

LearnedDensity::LearnedDensity(std::vector<double> bin_weights, Settings settings)
    : settings_(settings) {
    bins_.reserve(bin_weights.size());
    for (double w : bin_weights) bins_.emplace_back(settings_.initial_depth, w);
    rebuild();
}

uint32_t LearnedDensity::leaf(int bin, double x, double y) const {
    const int l = bins_[bin].tree.find(x, y);
    return l < 0 ? kNoLeaf : bins_[bin].first_leaf + static_cast<uint32_t>(l);
}

double LearnedDensity::density(int bin, uint32_t leaf) const {
    if (!learned() || leaf == kNoLeaf) return 0.0;
    const Bin& b = bins_[bin];
    return b.weight * b.value[leaf - b.first_leaf] / total_mass_;
}

LearnedDensity::Draw LearnedDensity::sample(Rng& rng) const {
    const int bin = static_cast<int>(bin_choice_.sample(rng.uniform()));
    const Bin& b = bins_[bin];
    const int l = static_cast<int>(b.leaf_choice.sample(rng.uniform()));
    const PositionTree::Leaf& leaf = b.tree.leaf(l);
    return {bin, b.first_leaf + static_cast<uint32_t>(l), leaf.x0 + leaf.size * rng.uniform(),
            leaf.y0 + leaf.size * rng.uniform()};
}

void LearnedDensity::record(uint32_t leaf, double q) {
    if (leaf == kNoLeaf) return;
    std::vector<double>& pending = pending_.local();
    if (pending.size() < 2 * static_cast<std::size_t>(total_leaves_))
        pending.resize(2 * total_leaves_, 0.0);
    pending[2 * leaf] += q;
    pending[2 * leaf + 1] += 1;
}

void LearnedDensity::update() {
    for (std::vector<double>& pending : pending_) {
        const std::size_t n = std::min<std::size_t>(pending.size() / 2, total_leaves_);
        for (std::size_t g = 0; g < n; ++g) {
            Bin& b = bins_[bin_of_leaf_[g]];
            b.q_sum[g - b.first_leaf] += pending[2 * g];
            b.q_count[g - b.first_leaf] += pending[2 * g + 1];
        }
        std::fill(pending.begin(), pending.end(), 0.0);
    }
    const std::size_t max_leaves = settings_.memory_bytes / kLeafBytes;
    std::size_t leaves = total_leaves_;
    for (Bin& b : bins_) {
        double bin_mass = 0;
        for (int l = 0; l < b.tree.leaf_count(); ++l)
            bin_mass += b.tree.leaf(l).size * b.tree.leaf(l).size * b.value[l];
        const int n = b.tree.leaf_count();
        for (int l = 0; l < n && leaves + 3 <= max_leaves; ++l) {
            const PositionTree::Leaf& leaf = b.tree.leaf(l);
            if (leaf.depth >= settings_.max_depth ||
                b.q_count[l] < settings_.min_samples_to_split ||
                leaf.size * leaf.size * b.value[l] <= settings_.split_fraction * bin_mass)
                continue;
            b.tree.split(l);
            // The four children start from the parent's estimate.
            const double sum = b.q_sum[l] / 4, count = b.q_count[l] / 4;
            b.q_sum[l] = sum;
            b.q_count[l] = count;
            b.q_sum.insert(b.q_sum.end(), 3, sum);
            b.q_count.insert(b.q_count.end(), 3, count);
            leaves += 3;
        }
    }
    rebuild();
}

void LearnedDensity::rebuild() {
    std::vector<double> masses;
    uint32_t first = 0;
    bin_of_leaf_.clear();
    for (std::size_t i = 0; i < bins_.size(); ++i) {
        Bin& b = bins_[i];
        const int n = b.tree.leaf_count();
        b.q_sum.resize(n, 0.0);
        b.q_count.resize(n, 0.0);
        b.value.assign(n, 0.0);
        std::vector<double> w(n);
        for (int l = 0; l < n; ++l) {
            if (b.q_count[l] > 0) b.value[l] = std::sqrt(b.q_sum[l] / b.q_count[l]);
            w[l] = b.tree.leaf(l).size * b.tree.leaf(l).size * b.value[l];
        }
        b.leaf_choice = Distribution1D(w);
        masses.push_back(b.weight * b.leaf_choice.total());
        b.first_leaf = first;
        first += static_cast<uint32_t>(n);
        bin_of_leaf_.insert(bin_of_leaf_.end(), n, static_cast<int>(i));
    }
    total_leaves_ = first;
    bin_choice_ = Distribution1D(masses);
    total_mass_ = bin_choice_.total();
}

std::size_t LearnedDensity::leaves_with_data() const {
    std::size_t n = 0;
    for (const Bin& b : bins_)
        for (double c : b.q_count) n += c > 0;
    return n;
}

std::size_t LearnedDensity::memory_bytes() const {
    std::size_t bytes = sizeof(*this) + bin_of_leaf_.capacity() * sizeof(int);
    for (const Bin& b : bins_)
        bytes += sizeof(Bin) + b.tree.bytes() +
                 (b.q_sum.capacity() + b.q_count.capacity() + b.value.capacity()) * sizeof(double) +
                 3 * b.tree.leaf_count() * sizeof(double);
    for (const auto& pending : pending_) bytes += pending.capacity() * sizeof(double);
    return bytes;
}

}  // namespace fenestra
