#pragma once
// What part of a pass added, sample by sample, until the pass ends and it is drained into the
// film's sums. A pass reaches few pixels (~5 k of the daylit room's 77 k for 131 k rays), so a
// list of its samples is far smaller, and quicker to write and to add, than a film-sized
// buffer per chunk was (8 of them on 2 threads, 24 MB at 320 x 240).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "math/vec3.h"

namespace fenestra {

// Cache-line aligned: each tracing thread writes its own chunk's samples and scratch, and
// neighbours in a vector must not share a line (false sharing held two threads to one's speed).
class alignas(64) PendingSamples {
  public:
    // Independent samples at a pixel: their sum, the sum of their luminances squared, and how
    // many were forward rays whose first diffuse vertex is seen from it.
    struct Pixel {
        uint32_t pixel;
        uint32_t entries;
        Rgb value;
        double square;
    };
    // A list this long is merged pixel by pixel, and again each time it doubles: a very large
    // pass (2^25 rays) would otherwise list more than 1 GB over its chunks; merged, a chunk
    // holds at most twice the pixels it reached.
    static constexpr std::size_t kMergeAt = std::size_t{1} << 16;

    PendingSamples() = default;
    explicit PendingSamples(std::size_t sensors, std::size_t merge_at = kMergeAt)
        : sensor_sum(sensors), sensor_sq(sensors), first_merge_at_(merge_at), merge_at_(merge_at) {}

    // One independent sample: a forward ray's contributions to the pixel, summed (see
    // RayScratch), or the pixel's direct light in one pass.
    static Pixel sample(uint32_t pixel, Rgb value, bool entry) {
        return {pixel, entry ? 1u : 0u, value, value.luminance() * value.luminance()};
    }
    void add(uint32_t pixel, Rgb value, bool entry) {
        pixels_.push_back(sample(pixel, value, entry));
        if (pixels_.size() >= merge_at_) merge();
    }
    const std::vector<Pixel>& pixels() const { return pixels_; }
    void clear_pixels() {
        pixels_.clear();
        merge_at_ = first_merge_at_;
    }
    // The pixels, the sensors and the counts.
    void clear();

    std::vector<double> sensor_sum, sensor_sq;  // one sample per sensor and ray, squared
    uint64_t useful = 0;                        // samples that added anything
    uint64_t traced = 0;  // rays traced: forward segments, shadow rays to the receivers

  private:
    void merge();

    std::vector<Pixel> pixels_;
    std::size_t first_merge_at_ = kMergeAt, merge_at_ = kMergeAt;
};

}  // namespace fenestra
