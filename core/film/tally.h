#pragma once
// Per-pixel and per-sensor sums of independent samples and of their squares: the film's
// estimate and its estimated error come from these.
#include <cstdint>
#include <utility>
#include <vector>

#include "film/feedback_weights.h"
#include "math/vec3.h"

namespace fenestra {

// Cache-line aligned: each tracing thread writes its own chunk's tally and scratch, and
// neighbours in a vector must not share a line (false sharing held two threads to one's speed).
struct alignas(64) Tally {
    std::vector<double> pixel_rgb, pixel_sq;  // 3 per pixel; Y² per pixel
    std::vector<double> sensor_sum, sensor_sq;
    // Per pixel, the forward rays whose first diffuse vertex it sees (a count, exact in a
    // double): where emitted rays enter the visible scene, i.e. what a strategy has learned.
    std::vector<double> entries;
    uint64_t useful = 0;  // samples that added anything
    // Pixels RayScratch::fold_into wrote since the last drain (a pixel may repeat): a pass of
    // forward rays reaches few of them, so merging visits those and not the whole film.
    std::vector<uint32_t> touched;

    Tally() = default;
    Tally(std::size_t pixels, std::size_t sensors)
        : pixel_rgb(3 * pixels),
          pixel_sq(pixels),
          sensor_sum(sensors),
          sensor_sq(sensors),
          entries(pixels) {}
    void clear();
    void add(const Tally& other);
    // Adds a tally filled by fold_into and clears it, visiting only its touched pixels: the
    // same sums as add() then clear().
    void drain(Tally& other);
    Rgb pixel(std::size_t i) const {
        return {pixel_rgb[3 * i], pixel_rgb[3 * i + 1], pixel_rgb[3 * i + 2]};
    }
};

// Mean and standard error of the mean from n samples' sum and sum of squares.
struct Estimate {
    double mean = 0, error = 0;
};
Estimate estimate(double sum, double sum_sq, double n);

// What one forward ray adds. A ray may reach a pixel or sensor more than once; its samples
// must be summed before squaring, so contributions wait here until the ray ends.
class alignas(64) RayScratch {
  public:
    explicit RayScratch(std::size_t sensors) : sensor_value_(sensors, 0.0) {}
    void add_pixel(int pixel, Rgb value) { pixels_.emplace_back(pixel, value); }
    void add_sensor(int sensor, double lux);
    // The pixel that sees the ray's first diffuse vertex (it also got that vertex's add_pixel).
    void set_entry(int pixel) { entry_ = pixel; }
    // Folds the ray into `tally` and clears; returns Σ w_P y_P² over the receivers it reached.
    double fold_into(Tally& tally, const FeedbackWeights& weights);

  private:
    std::vector<std::pair<int, Rgb>> pixels_;
    std::vector<double> sensor_value_;
    std::vector<int> sensors_touched_;
    int entry_ = -1;
};

}  // namespace fenestra
