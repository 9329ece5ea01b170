#include "emission/mixture_share.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fenestra {

MixtureShare::MixtureShare(double lowest, double highest, double step) : share_(lowest) {
    if (!(lowest > 0 && highest < 1 && lowest <= highest && step > 0))
        throw std::invalid_argument("mixture shares must lie in (0, 1)");
    const int n = static_cast<int>(std::round((highest - lowest) / step));
    for (int k = 0; k <= n; ++k) candidates_.push_back({lowest + k * step});
}

void MixtureShare::record(double first_part, double second_moment, double cost) {
    const double a = share_, f = std::clamp(first_part, 0.0, 1.0);
    for (Candidate& c : candidates_) {
        const double b = c.share, ratio = b / a * f + (1 - b) / (1 - a) * (1 - f);  // m_b / m_a
        c.second_moment += second_moment / ratio;
        c.cost += cost * ratio;
    }
}

void MixtureShare::update() {
    auto work = [](const Candidate& c) { return c.second_moment * c.cost; };
    const auto best =
        std::min_element(candidates_.begin(), candidates_.end(),
                         [&](const auto& x, const auto& y) { return work(x) < work(y); });
    if (work(*best) > 0) share_ = best->share;
}

}  // namespace fenestra
