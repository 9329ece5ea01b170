#pragma once
// A quadtree over the square [-1, 1]² of ray positions across a direction (in units of the
// disk radius), refined where learned importance concentrates, as in practical path guiding:
// a 2 cm gap in a 40 m scene is 11 levels down.
#include <cstdint>
#include <vector>

namespace fenestra {

class PositionTree {
  public:
    struct Leaf {
        double x0, y0, size;  // lower corner and side in the square's units
        int depth;
    };

    explicit PositionTree(int initial_depth);
    int leaf_count() const { return static_cast<int>(leaves_.size()); }
    const Leaf& leaf(int i) const { return leaves_[i]; }
    // The leaf holding (x, y) in [-1, 1]²; -1 outside.
    int find(double x, double y) const;
    // Splits leaf i into four; the new leaves are i (lower left) and three appended at the end.
    // The samples leaf i held (Σ Q, count) stay with its node: they still count in its mean
    // and its ancestors', while the four children start empty.
    void split(int i, double held_sum = 0, double held_count = 0);
    // Σ Q and count of the samples that split leaves left with their nodes.
    double held_sum() const;
    double held_count() const;
    // Per leaf, the mean of its samples shrunk toward its parent's, recursively from the root
    // (which is shrunk toward `prior`): (S + k m_parent) / (n + k) at every node, S and n
    // summed over the node's leaves and the samples held at the node and below it. A leaf with few
    // samples inherits its neighbourhood's mean instead of the zero it would read before its first
    // rare hit.
    std::vector<double> shrunk_means(const std::vector<double>& sums,
                                     const std::vector<double>& counts, double k,
                                     double prior) const;
    std::size_t bytes() const {
        return nodes_.capacity() * sizeof(Node) + leaves_.capacity() * sizeof(Leaf) +
               leaf_node_.capacity() * sizeof(int32_t);
    }

  private:
    struct Node {
        int32_t child = -1;  // first of four consecutive children, or -1 for a leaf
        int32_t leaf = -1;
        double held_sum = 0, held_count = 0;  // what it held as a leaf, before it split
    };
    std::vector<Node> nodes_;
    std::vector<Leaf> leaves_;
    std::vector<int32_t> leaf_node_;  // node of each leaf
};

}  // namespace fenestra
