#include "film/feedback_weights.h"

#include <algorithm>
#include <numeric>

namespace fenestra {
namespace {

constexpr double kFloorOfMean = 0.1;

// 1 / max(v, floor)² per value; all zero while nothing has been estimated.
std::vector<double> inverse_squares(const std::vector<double>& values) {
    std::vector<double> w(values.size(), 0.0);
    if (values.empty()) return w;
    const double mean =
        std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
    if (!(mean > 0)) return w;
    const double floor = kFloorOfMean * mean;
    for (std::size_t i = 0; i < values.size(); ++i) {
        const double v = std::max(values[i], floor);
        w[i] = 1 / (v * v);
    }
    return w;
}

// Σ w Var over a group; 0 without variances (not given, or not one per receiver).
double weighted_variance(const std::vector<double>& w, const std::vector<double>& variance) {
    if (variance.size() != w.size()) return 0.0;
    return std::inner_product(w.begin(), w.end(), variance.begin(), 0.0);
}

}  // namespace

FeedbackWeights FeedbackWeights::relative(const std::vector<double>& luminance,
                                          const std::vector<double>& illuminance,
                                          const std::vector<double>& luminance_variance,
                                          const std::vector<double>& illuminance_variance) {
    FeedbackWeights w(0, 0);
    w.pixel = inverse_squares(luminance);
    w.sensor = inverse_squares(illuminance);
    const double image = weighted_variance(w.pixel, luminance_variance),
                 sensors = weighted_variance(w.sensor, illuminance_variance);
    double sensor_scale = 1.0;
    if (image > 0 && sensors > 0)
        sensor_scale = image / sensors;
    else if (!luminance.empty())
        sensor_scale = static_cast<double>(luminance.size()) /
                       static_cast<double>(std::max<std::size_t>(1, illuminance.size()));
    for (double& x : w.sensor) x *= sensor_scale;
    const auto positive = [](const std::vector<double>& v) {
        return std::any_of(v.begin(), v.end(), [](double x) { return x > 0; });
    };
    w.ready = positive(w.pixel) || positive(w.sensor);
    return w;
}

}  // namespace fenestra
