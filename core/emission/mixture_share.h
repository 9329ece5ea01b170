#pragma once
// Chooses the share of a two-part mixture from the rays it draws. With share a, a ray of
// density m_a = a p_1 + (1 - a) p_2, with squared contribution y² (Σ_P w_P y_P²) and cost c,
// stands under another share b for a second moment of y² m_a / m_b and a cost of c m_b / m_a:
// both unbiased while drawing with a, so the same rays tell how every other share would have
// done. Summed over all passes for a grid of shares, the share with the least second moment
// times cost (the work to reach a given error) becomes the next pass's. The parts' own
// densities do not depend on the share, so what each part learns stays valid, and every share
// is unbiased. The cost is counted, not timed, so that a seed gives one result on any machine.
#include <cstddef>
#include <vector>

namespace fenestra {

class MixtureShare {
  public:
    // Shares from `lowest` to `highest` in steps of `step`, starting at `lowest`.
    MixtureShare(double lowest, double highest, double step);

    double share() const { return share_; }
    // Every ray drawn with share(), traced or not: `first_part` = a p_1 / m_a, the probability
    // that part 1 drew a ray on its line; `second_moment` = y²; its cost.
    void record(double first_part, double second_moment, double cost);
    // Between passes: the share with the least estimated work so far.
    void update();

    std::size_t candidates() const { return candidates_.size(); }
    double candidate(std::size_t k) const { return candidates_[k].share; }
    // Σ y² m_a / m_b and Σ c m_b / m_a over the rays recorded, for share b = candidate(k).
    double second_moment(std::size_t k) const { return candidates_[k].second_moment; }
    double cost(std::size_t k) const { return candidates_[k].cost; }

  private:
    struct Candidate {
        double share, second_moment = 0, cost = 0;
    };
    double share_;
    std::vector<Candidate> candidates_;
};

}  // namespace fenestra
