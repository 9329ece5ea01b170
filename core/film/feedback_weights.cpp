#include "film/feedback_weights.h"

#include <algorithm>
#include <numeric>

namespace fenestra {
namespace {

constexpr double kFloorOfMean = 0.1;

// w = 1 / max(v, floor)² per value; all zero while nothing has been estimated.
void inverse_squares(const std::vector<double>& values, std::vector<double>& w) {
    w.assign(values.size(), 0.0);
    if (values.empty()) return;
    const double mean =
        std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
    if (!(mean > 0)) return;
    const double floor = kFloorOfMean * mean;
    for (std::size_t i = 0; i < values.size(); ++i) {
        const double v = std::max(values[i], floor);
        w[i] = 1 / (v * v);
    }
}

// Σ w Var over a group; 0 without variances (not given, or not one per receiver).
double weighted_variance(const std::vector<double>& w, const std::vector<double>& variance) {
    if (variance.size() != w.size()) return 0.0;
    return std::inner_product(w.begin(), w.end(), variance.begin(), 0.0);
}

}  // namespace

void FeedbackWeights::clear() {
    std::fill(pixel.begin(), pixel.end(), 0.0);
    std::fill(sensor.begin(), sensor.end(), 0.0);
    ready = false;
}

FeedbackWeights FeedbackWeights::relative(const std::vector<double>& luminance,
                                          const std::vector<double>& illuminance,
                                          const std::vector<double>& luminance_variance,
                                          const std::vector<double>& illuminance_variance) {
    FeedbackWeights w(0, 0);
    w.set_relative(luminance, illuminance, luminance_variance, illuminance_variance);
    return w;
}

void FeedbackWeights::set_relative(const std::vector<double>& luminance,
                                   const std::vector<double>& illuminance,
                                   const std::vector<double>& luminance_variance,
                                   const std::vector<double>& illuminance_variance) {
    inverse_squares(luminance, pixel);
    inverse_squares(illuminance, sensor);
    const double image = weighted_variance(pixel, luminance_variance),
                 sensors = weighted_variance(sensor, illuminance_variance);
    double sensor_scale = 1.0;
    if (image > 0 && sensors > 0)
        sensor_scale = image / sensors;
    else if (!luminance.empty())
        sensor_scale = static_cast<double>(luminance.size()) /
                       static_cast<double>(std::max<std::size_t>(1, illuminance.size()));
    for (double& x : sensor) x *= sensor_scale;
    const auto positive = [](const std::vector<double>& v) {
        return std::any_of(v.begin(), v.end(), [](double x) { return x > 0; });
    };
    ready = positive(pixel) || positive(sensor);
}

}  // namespace fenestra
