#pragma once
// A density learned from feedback Q = Σ_P A_P², piecewise constant over bins (each a quadtree
// over [-1, 1]²). Q does not depend on how rays are emitted, so the samples of all passes
// pool. Leaves split where the learned mass concentrates, under a memory bound. Shared by the
// adaptive strategies, which differ in what a bin is.
//
// Density (7) asks for p ∝ w sqrt(<Q>) cell by cell, and a cell is a bin's leaf: a leaf's share
// is w_b x area x sqrt(<Q>_l), so a bin's is the sum over its leaves. (A bin's share from its
// Q pooled over its samples instead is the mean Q where its rays went, not over its area: it
// gave a bin whose light is concentrated, the sun through one window, up to the inverse of
// that spot's share of the area more than (7), and starved bins whose light is spread, such
// as the low sky through the house's side windows.) Q is heavy-tailed and
// rare where the light is rare but matters, so every mean is shrunk toward its parent's
// (PositionTree::shrunk_means): a leaf whose few samples have not yet met that light inherits
// its neighbourhood's mean instead of reading 0. (A leaf share of area x <sqrt Q>, tried for
// robustness, undervalues a leaf whose light comes once in n rays by sqrt(n): on the tagged
// house it left portal+adaptive's region error twice as large.)
#include <utility>
#include <vector>

#include "emission/emitted_ray.h"
#include "emission/position_tree.h"
#include "math/distribution.h"
#include "math/rng.h"

namespace fenestra {

class LearnedDensity {
  public:
    struct Settings {
        int initial_depth = 2;  // 16 leaves per bin to start
        int max_depth = 18;
        std::size_t memory_bytes = 64u << 20;
        double split_fraction = 0.01;  // a leaf holding more of its bin's mass splits
        double min_samples_to_split = 64;
        // Pseudo-samples of the parent's mean in every estimate (PositionTree::shrunk_means):
        // how long a sparse leaf trusts its neighbourhood over its own zeros.
        double prior_samples = 16;
    };
    static constexpr uint32_t kNoLeaf = kNoCell;

    // bin_weights: the prior w_b of each bin (e.g. the flux it stands for).
    LearnedDensity(std::vector<double> bin_weights, Settings settings);

    bool learned() const { return bin_choice_.total() > 0; }
    // The leaf holding (x, y) in [-1, 1]² of bin b, as a global index; kNoLeaf outside.
    uint32_t leaf(int bin, double x, double y) const;
    // P(bin) value_l / Σ_l area_l value_l: the density per unit area of [-1,1]² given the
    // bin's weight, of a point in global leaf `leaf` of bin `bin`.
    double density(int bin, uint32_t leaf) const;

    struct Draw {
        int bin;
        uint32_t leaf;
        double x, y;
    };
    Draw sample(Rng& rng) const;

    // Between passes: adds one ray's Q to its leaf, as `weight` samples. A ray drawn by this
    // density is one; a mixture's ray counts as the probability that this part drew it, so
    // that in expectation a leaf's sums are those of the part's own draws.
    void record(uint32_t leaf, double q, double weight = 1.0);
    // Between passes, after the records: refines, rebuilds the sampling tables.
    void update();

    std::size_t leaf_count() const { return total_leaves_; }
    std::size_t leaves_with_data() const;
    std::size_t memory_bytes() const;
    const Settings& settings() const { return settings_; }

  private:
    struct Bin {
        explicit Bin(int depth, double w) : tree(depth), weight(w) {}
        PositionTree tree;
        double weight;
        std::vector<double> q_sum, count;  // per leaf: Σ Q, samples
        std::vector<double> value;         // per leaf: sqrt(shrunk <Q>)
        Distribution1D leaf_choice;        // ∝ area × value
        uint32_t first_leaf = 0;
    };
    void rebuild();

    Settings settings_;
    std::vector<Bin> bins_;
    std::vector<int> bin_of_leaf_;
    Distribution1D bin_choice_;
    uint32_t total_leaves_ = 0;
};

}  // namespace fenestra
