#include "emission/position_tree.h"

namespace fenestra {

PositionTree::PositionTree(int initial_depth) {
    nodes_.push_back({});
    nodes_[0].leaf = 0;
    leaves_.push_back({-1.0, -1.0, 2.0, 0});
    leaf_node_.push_back(0);
    for (int d = 0; d < initial_depth; ++d) {
        const int n = leaf_count();
        for (int i = 0; i < n; ++i)
            if (leaves_[i].depth == d) split(i);
    }
}

int PositionTree::find(double x, double y) const {
    if (!(x >= -1 && x < 1 && y >= -1 && y < 1)) return -1;
    int node = 0;
    double x0 = -1, y0 = -1, size = 2;
    while (nodes_[node].child >= 0) {
        size *= 0.5;
        const int right = x >= x0 + size, up = y >= y0 + size;
        x0 += right * size;
        y0 += up * size;
        node = nodes_[node].child + right + 2 * up;
    }
    return nodes_[node].leaf;
}

void PositionTree::split(int i, double held_sum, double held_count) {
    const Leaf parent = leaves_[i];
    const int node = leaf_node_[i];
    const int first = static_cast<int>(nodes_.size());
    nodes_[node].child = first;
    nodes_[node].leaf = -1;
    nodes_[node].held_sum = held_sum;
    nodes_[node].held_count = held_count;
    const double half = parent.size / 2;
    for (int k = 0; k < 4; ++k) {
        const int right = k & 1, up = k >> 1;
        const Leaf child{parent.x0 + right * half, parent.y0 + up * half, half, parent.depth + 1};
        const int index = k == 0 ? i : static_cast<int>(leaves_.size());
        if (k == 0) {
            leaves_[i] = child;
            leaf_node_[i] = first;
        } else {
            leaves_.push_back(child);
            leaf_node_.push_back(first + k);
        }
        nodes_.push_back({-1, index});
    }
}

double PositionTree::held_sum() const {
    double sum = 0;
    for (const Node& node : nodes_) sum += node.held_sum;
    return sum;
}

double PositionTree::held_count() const {
    double count = 0;
    for (const Node& node : nodes_) count += node.held_count;
    return count;
}

std::vector<double> PositionTree::shrunk_means(const std::vector<double>& sums,
                                               const std::vector<double>& counts, double k,
                                               double prior) const {
    // Children are appended after their parent, so a reverse sweep sums subtrees bottom-up
    // and a forward sweep shrinks top-down.
    const std::size_t n = nodes_.size();
    std::vector<double> s(n, 0.0), c(n, 0.0), mean(n, 0.0);
    for (std::size_t i = n; i-- > 0;) {
        const Node& node = nodes_[i];
        if (node.child < 0) {
            s[i] = sums[node.leaf];
            c[i] = counts[node.leaf];
        } else {
            s[i] = node.held_sum;
            c[i] = node.held_count;
            for (int j = 0; j < 4; ++j) {
                s[i] += s[node.child + j];
                c[i] += c[node.child + j];
            }
        }
    }
    const auto shrink = [k](double sum, double count, double toward) {
        return count + k > 0 ? (sum + k * toward) / (count + k) : toward;
    };
    mean[0] = shrink(s[0], c[0], prior);
    for (std::size_t i = 0; i < n; ++i)
        if (nodes_[i].child >= 0)
            for (int j = 0; j < 4; ++j) {
                const int ch = nodes_[i].child + j;
                mean[ch] = shrink(s[ch], c[ch], mean[i]);
            }
    std::vector<double> out(leaves_.size());
    for (std::size_t l = 0; l < leaves_.size(); ++l) out[l] = mean[leaf_node_[l]];
    return out;
}

}  // namespace fenestra
