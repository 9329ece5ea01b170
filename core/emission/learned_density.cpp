#include "emission/learned_density.h"

#include <algorithm>
#include <cmath>

namespace fenestra {
namespace {

// Bytes a leaf costs: its tree leaf, 4/3 nodes and node index (32 + 32 + 4), learned sums and
// value (24), sampling table (24) and bin index (4).
constexpr std::size_t kLeafBytes = 68 + 24 + 24 + 4;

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
    const double in_bin = b.leaf_choice.total();
    return in_bin > 0 ? bin_choice_.pmf(bin) * b.value[leaf - b.first_leaf] / in_bin : 0.0;
}

LearnedDensity::Draw LearnedDensity::sample(Rng& rng) const {
    const int bin = static_cast<int>(bin_choice_.sample(rng.uniform()));
    const Bin& b = bins_[bin];
    const int l = static_cast<int>(b.leaf_choice.sample(rng.uniform()));
    const PositionTree::Leaf& leaf = b.tree.leaf(l);
    return {bin, b.first_leaf + static_cast<uint32_t>(l), leaf.x0 + leaf.size * rng.uniform(),
            leaf.y0 + leaf.size * rng.uniform()};
}

void LearnedDensity::record(uint32_t leaf, double q, double weight) {
    if (leaf == kNoLeaf || weight <= 0) return;
    Bin& b = bins_[bin_of_leaf_[leaf]];
    b.q_sum[leaf - b.first_leaf] += weight * q;
    b.count[leaf - b.first_leaf] += weight;
}

void LearnedDensity::update() {
    const std::size_t max_leaves = settings_.memory_bytes / kLeafBytes;
    std::size_t leaves = total_leaves_;
    for (Bin& b : bins_) {
        const double bin_mass = b.leaf_choice.total();
        const int n = b.tree.leaf_count();
        for (int l = 0; l < n && leaves + 3 <= max_leaves; ++l) {
            const PositionTree::Leaf& leaf = b.tree.leaf(l);
            if (leaf.depth >= settings_.max_depth || b.count[l] < settings_.min_samples_to_split ||
                leaf.size * leaf.size * b.value[l] <= settings_.split_fraction * bin_mass)
                continue;
            // The children start empty, each shrunk toward the parent's mean until its own
            // samples outweigh it; the parent's node keeps the samples for its own mean and
            // its ancestors'. (The parent's sums shared out instead would hold children the light
            // misses at its mean for good: Q pools over every pass.)
            b.tree.split(l, b.q_sum[l], b.count[l]);
            b.q_sum[l] = b.count[l] = 0;
            for (std::vector<double>* v : {&b.q_sum, &b.count}) v->insert(v->end(), 3, 0.0);
            leaves += 3;
        }
    }
    rebuild();
}

void LearnedDensity::rebuild() {
    double all_q = 0, all_count = 0;
    for (const Bin& b : bins_) {
        all_q += b.tree.held_sum();
        all_count += b.tree.held_count();
        for (std::size_t l = 0; l < b.count.size(); ++l) {
            all_q += b.q_sum[l];
            all_count += b.count[l];
        }
    }
    const double k = settings_.prior_samples;
    const double mean_q = all_count > 0 ? all_q / all_count : 0.0;
    std::vector<double> masses;
    uint32_t first = 0;
    bin_of_leaf_.clear();
    for (std::size_t i = 0; i < bins_.size(); ++i) {
        Bin& b = bins_[i];
        const int n = b.tree.leaf_count();
        for (std::vector<double>* v : {&b.q_sum, &b.count}) v->resize(n, 0.0);
        b.value = b.tree.shrunk_means(b.q_sum, b.count, k, mean_q);
        for (double& v : b.value) v = std::sqrt(v);
        std::vector<double> w(n);
        for (int l = 0; l < n; ++l) w[l] = b.tree.leaf(l).size * b.tree.leaf(l).size * b.value[l];
        b.leaf_choice = Distribution1D(w);
        masses.push_back(b.weight * b.leaf_choice.total());
        b.first_leaf = first;
        first += static_cast<uint32_t>(n);
        bin_of_leaf_.insert(bin_of_leaf_.end(), n, static_cast<int>(i));
    }
    total_leaves_ = first;
    bin_choice_ = Distribution1D(masses);
}

std::size_t LearnedDensity::leaves_with_data() const {
    std::size_t n = 0;
    for (const Bin& b : bins_)
        for (double c : b.count) n += c > 0;
    return n;
}

std::size_t LearnedDensity::memory_bytes() const {
    std::size_t bytes = sizeof(*this) + bin_of_leaf_.capacity() * sizeof(int);
    for (const Bin& b : bins_)
        bytes += sizeof(Bin) + b.tree.bytes() +
                 (b.q_sum.capacity() + b.count.capacity() + b.value.capacity()) * sizeof(double) +
                 3 * b.tree.leaf_count() * sizeof(double);
    return bytes;
}

}  // namespace fenestra
