#pragma once
// What part of a pass added, sample by sample, until the pass ends and it is drained into the
// film's sums. A pass reaches few pixels (~5 k of the daylit room's 77 k for 131 k rays), so a
// list of its samples is far smaller, and quicker to write and to add, than a film-sized
// buffer per chunk was (8 of them on 2 threads, 24 MB at 320 x 240).
#include <algorithm>
#include <cstdint>
#include <vector>

#include "math/vec3.h"

namespace fenestra {

// Cache-line aligned: each tracing thread writes its own chunk's samples and scratch, and
// neighbours in a vector must not share a line (false sharing held two threads to one's speed).
struct alignas(64) PendingSamples {
    // One independent sample at a pixel: a forward ray's contributions there, summed (see
    // RayScratch), or a pixel's direct light in one pass.
    struct Pixel {
        uint32_t pixel;
        uint32_t entries;  // 1 where the forward ray's first diffuse vertex is seen from it
        Rgb value;
    };
    std::vector<Pixel> pixels;
    std::vector<double> sensor_sum, sensor_sq;  // one sample per sensor and ray, squared
    uint64_t useful = 0;                        // samples that added anything
    uint64_t traced = 0;  // rays traced: forward segments, shadow rays to the receivers

    PendingSamples() = default;
    explicit PendingSamples(std::size_t sensors) : sensor_sum(sensors), sensor_sq(sensors) {}
    void clear() {
        pixels.clear();
        std::fill(sensor_sum.begin(), sensor_sum.end(), 0.0);
        std::fill(sensor_sq.begin(), sensor_sq.end(), 0.0);
        useful = traced = 0;
    }
};

}  // namespace fenestra
