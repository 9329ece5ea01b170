#include "film/feedback_weights.h"

#include <algorithm>
#include <numeric>

namespace fenestra {
namespace {

constexpr double kFloorOfMean = 0.1;

// 1 / max(v, floor)² per value, scaled by `scale`; all zero while nothing has been estimated.
std::vector<double> inverse_squares(const std::vector<double>& values, double scale) {
    std::vector<double> w(values.size(), 0.0);
    if (values.empty()) return w;
    const double mean =
        std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
    if (!(mean > 0)) return w;
    const double floor = kFloorOfMean * mean;
    for (std::size_t i = 0; i < values.size(); ++i) {
        const double v = std::max(values[i], floor);
        w[i] = scale / (v * v);
    }
    return w;
}

}  // namespace

FeedbackWeights FeedbackWeights::relative(const std::vector<double>& luminance,
                                          const std::vector<double>& illuminance) {
    FeedbackWeights w(0, 0);
    w.pixel = inverse_squares(luminance, 1.0);
    // n pixels against m sensors: each sensor counts as n / m pixels.
    const double sensor_scale =
        luminance.empty() ? 1.0
                          : static_cast<double>(luminance.size()) /
                                static_cast<double>(std::max<std::size_t>(1, illuminance.size()));
    w.sensor = inverse_squares(illuminance, sensor_scale);
    const auto positive = [](const std::vector<double>& v) {
        return std::any_of(v.begin(), v.end(), [](double x) { return x > 0; });
    };
    w.ready = positive(w.pixel) || positive(w.sensor);
    return w;
}

}  // namespace fenestra
