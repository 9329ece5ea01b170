#pragma once
// Per-pixel and per-sensor sums of independent samples and of their squares: the film's
// estimate and its estimated error come from these.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "film/feedback_weights.h"
#include "film/pending_samples.h"
#include "math/vec3.h"
#include "transport/bounce_guide.h"
#include "transport/path_importance.h"

namespace fenestra {

// How many samples a sum holds: Σ w and Σ w² over their weights (n and n when all are 1).
// The weighted mean is Σ w y / Σ w; its variance Σ w² σ² / (Σ w)².
struct SampleCount {
    double weight = 0, weight_sq = 0;
    void add(double n, double w) {
        weight += n * w;
        weight_sq += n * w * w;
    }
};
// A weighted sum of samples y: Σ w y, Σ w² y and Σ w² y² (with all w = 1: the sum twice, then
// the sum of squares). Σ w² (y - mean)², the estimate of Σ w² σ², expands to these.
struct WeightedSums {
    double sum = 0, sum_w2 = 0, sum_sq = 0;
};
// Mean and standard error of the mean.
struct Estimate {
    double mean = 0, error = 0;
};
Estimate estimate(WeightedSums sums, SampleCount count);
// The variance of one sample of weight 1: the error of the mean is
// sqrt(this x weight_sq) / weight.
double variance_per_sample(WeightedSums sums, SampleCount count);
// Σ w² (y - mean)², expanded over the sums.
inline double weighted_spread(WeightedSums s, double mean, double weight_sq) {
    return std::max(0.0, s.sum_sq - mean * (2 * s.sum_w2 - mean * weight_sq));
}
// The variance of the mean, from 1 / weight (0 for none) and weight_sq: no division, for a
// loop over a whole film.
inline double variance_of_mean(WeightedSums s, double inv_weight, double weight_sq) {
    return weighted_spread(s, s.sum * inv_weight, weight_sq) * inv_weight * inv_weight;
}

// The film's sums: forward rays, and direct light.
struct Tally {
    // Weighted (drain's weight w): w RGB, 3 per pixel; w² Y and w² Y², per pixel.
    std::vector<double> pixel_rgb, pixel_w2y, pixel_sq;
    std::vector<double> sensor_sum, sensor_w2, sensor_sq;  // w E, w² E, w² E²
    // Per pixel, the forward rays whose first diffuse vertex it sees (a count, exact in a
    // double): where emitted rays enter the visible scene, i.e. what a strategy has learned.
    std::vector<double> entries;
    uint64_t useful = 0;  // samples that added anything
    uint64_t traced = 0;  // rays traced: forward segments, shadow rays to the receivers

    Tally() = default;
    Tally(std::size_t pixels, std::size_t sensors)
        : pixel_rgb(3 * pixels),
          pixel_w2y(pixels),
          pixel_sq(pixels),
          sensor_sum(sensors),
          sensor_w2(sensors),
          sensor_sq(sensors),
          entries(pixels) {}
    void clear();
    // Adds the samples in their order, each times `weight` (its square times weight²).
    void add(const std::vector<PendingSamples::Pixel>& samples, double weight = 1);
    // Adds a chunk's samples (pixels, sensors, counts), weighted so, and empties it.
    void drain(PendingSamples& samples, double weight = 1);
    Rgb pixel(std::size_t i) const {
        return {pixel_rgb[3 * i], pixel_rgb[3 * i + 1], pixel_rgb[3 * i + 2]};
    }
    // A pixel's luminance, a sensor's illuminance.
    WeightedSums pixel_sums(std::size_t i) const;
    WeightedSums sensor_sums(std::size_t s) const {
        return {sensor_sum[s], sensor_w2[s], sensor_sq[s]};
    }
};

// What one forward ray adds. A ray may reach a pixel or sensor more than once; its samples
// must be summed before squaring, so contributions wait here until the ray ends.
class alignas(64) RayScratch {
  public:
    // `by_vertex`: guided bounces or path importance learn what came after each vertex, so
    // sensor samples are kept by vertex too.
    RayScratch(std::size_t sensors, bool by_vertex)
        : sensor_value_(sensors, 0.0),
          sensor_unsplit_(sensors, 0.0),
          sensor_split_sq_(sensors, 0.0),
          by_vertex_(by_vertex) {}
    static constexpr uint32_t kNoSlot = 0xFFFFFFFF;
    // Each diffuse vertex opens with this, so that guided bounces and path importance learn
    // what came after them: the vertex the path left before it (-1: the source), for path
    // importance its slot and the flux luminance leaving it, and the guided bounce that led
    // here (-1: none). Returns the vertex's number.
    int begin_vertex(int parent, uint32_t importance_slot = kNoSlot, double flux = 0,
                     int arrived_by = -1) {
        vertex_ = static_cast<int>(vertices_.size());
        vertices_.push_back({parent, importance_slot, static_cast<float>(flux), 0});
        if (arrived_by >= 0) bounces_[arrived_by].child = vertex_;
        return vertex_;
    }
    // Every segment or shadow ray the ray's path traces counts one: what the ray cost.
    void count_traced() {
        ++traced_;
        if (vertex_ >= 0) ++vertices_[vertex_].traced;
    }
    // A split copy goes on from vertex `v`: what it traces next is that vertex's.
    void resume_at(int v) { vertex_ = v; }
    int traced() const { return traced_; }
    void add_pixel(int pixel, Rgb value) {
        pixels_.push_back({pixel, vertex_, value, feedback_scale_});
    }
    // The samples that follow come from one of `copies` copies of a split path: the feedback
    // counts each as sqrt(copies) times its value, so Σ w y² estimates what the unsplit path
    // would have fed back. Splitting lowers the ray's own second moment; fed back as it is, it
    // starved the leaves the learned density neglects, which only heavy (split) rays find
    // (inner room, 20 s, 4 seeds: adaptive's RMS 1.5 unsplit, 4.0 split; so fed back, 2.1
    // against 1.6 over 8 seeds, one of them heavy). A sensor's split samples are squared one
    // by one: every copy reaches the same sensors, and the square of their scaled sum fed back
    // up to `copies` times what the unsplit path would (a pixel's copies land on different
    // pixels, so its sum is kept).
    void set_copies(double copies) { feedback_scale_ = std::sqrt(copies); }
    void add_sensor(int sensor, double lux);
    // The pixel that sees the ray's first diffuse vertex (it also got that vertex's add_pixel).
    void set_entry(int pixel) { entry_ = pixel; }
    // A bounce drawn by BounceGuide: its slot, the luminance of the flux leaving the vertex
    // before the direction's weight, and the density it was drawn with. Returns its number for
    // the begin_vertex where it lands: a split path's copies each learn from their own bounce.
    int add_guided_bounce(uint32_t slot, double flux, double pdf) {
        bounces_.push_back({slot, -1, pdf / flux});
        return static_cast<int>(bounces_.size()) - 1;
    }
    // Adds the ray's samples to `out` and clears; returns Σ w_P y_P² over the receivers it reached
    // (with split copies' samples scaled as set_copies says).
    // With `guide_records`, appends each guided bounce's feedback: Σ w y² of what the vertex it
    // reached and those after it added (per vertex, cross terms left out) times (pdf / flux)².
    // With `importance`, appends each diffuse vertex's record and adds the ray's own Σ w y²
    // and rays traced to the pass's sums.
    double fold_into(PendingSamples& out, const FeedbackWeights& weights,
                     std::vector<BounceGuide::Record>* guide_records = nullptr,
                     PathImportance::Feedback* importance = nullptr);

  private:
    // subtree_[v] holds what vertex v itself added; leaves there what v and the vertices after
    // it added, and in later_[v] what those after it added.
    void sum_later();
    // Each vertex's own Σ w y² into subtree_, then sum_later().
    void sum_later_moments(const FeedbackWeights& weights);
    void record_bounces(const FeedbackWeights& weights, std::vector<BounceGuide::Record>& out);
    // `summed`: record_bounces has just made the sums it needs.
    void record_importance(const FeedbackWeights& weights, bool summed,
                           PathImportance::Feedback& out);

    struct PixelSample {
        int pixel, vertex;
        Rgb value;
        double feedback_scale;
    };
    struct SensorSample {
        int sensor, vertex;
        double lux;
    };
    struct Bounce {
        uint32_t slot;
        int child;  // the diffuse vertex it reached, -1: none (yet)
        double pdf_per_flux;
    };
    std::vector<PixelSample> pixels_;
    std::vector<double> sensor_value_;
    // For fold_into's Σ w y²: per sensor, Σ lux before any split and Σ (feedback_scale x lux)²
    // after one.
    std::vector<double> sensor_unsplit_, sensor_split_sq_;
    std::vector<int> sensors_touched_;
    std::vector<SensorSample> sensor_samples_;  // by vertex, for record_bounces
    struct Vertex {
        int parent;
        uint32_t importance_slot;
        float flux;
        int traced;  // rays traced from it: its connections and the segments that leave it
    };
    bool by_vertex_;
    std::vector<Vertex> vertices_;
    std::vector<Bounce> bounces_;
    std::vector<double> later_, subtree_;  // per vertex, scratch for sum_later
    int entry_ = -1, vertex_ = -1, traced_ = 0;
    double feedback_scale_ = 1;
};

}  // namespace fenestra
