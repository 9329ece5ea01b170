#pragma once
// How much each receiver counts in the feedback Σ_P w_P A_P² that a learning strategy gets.
// The article sums A_P² as it is (absolute variance), which lets the brightest pixels, a sun
// patch thousands of cd/m² bright, decide where every ray goes, and adds cd/m² to lux. Here
// every receiver counts by its relative variance, w_P = 1 / L_P², with L_P the current
// estimate (floored at a tenth of its group's mean, so black and not-yet-reached receivers
// stay bounded), and the sensors together count as much as the image: their weights are
// scaled so that their Σ w Var equals the image's. A pixel's relative variance is far above a
// sensor's (a sensor gathers light over a hemisphere), so counted pixel for pixel the house's
// sensors had a thousandth of the say.
#include <cstddef>
#include <vector>

namespace fenestra {

struct FeedbackWeights {
    std::vector<double> pixel, sensor;
    bool ready = false;  // some receiver has an estimate to weigh by

    // All zero, not ready: no feedback until there is an estimate to weigh it by.
    FeedbackWeights(std::size_t pixels, std::size_t sensors) : pixel(pixels), sensor(sensors) {}
    void clear();  // as constructed, in place
    // From the current estimates, luminance per pixel and illuminance per sensor, and the
    // variance of each per forward ray. Where either group has no variance yet, a sensor
    // counts as many pixels as there are per sensor.
    static FeedbackWeights relative(const std::vector<double>& luminance,
                                    const std::vector<double>& illuminance,
                                    const std::vector<double>& luminance_variance = {},
                                    const std::vector<double>& illuminance_variance = {});
    // The same, in place: a large film's fresh pages cost more than the pass over it.
    void set_relative(const std::vector<double>& luminance, const std::vector<double>& illuminance,
                      const std::vector<double>& luminance_variance,
                      const std::vector<double>& illuminance_variance);
};

}  // namespace fenestra
