#include "film/pending_samples.h"

#include <algorithm>

namespace fenestra {

void PendingSamples::clear() {
    clear_pixels();
    std::fill(sensor_sum.begin(), sensor_sum.end(), 0.0);
    std::fill(sensor_sq.begin(), sensor_sq.end(), 0.0);
    useful = traced = 0;
}

// The same list gives the same order, so the sums stay the same for a seed and thread count.
void PendingSamples::merge() {
    std::sort(pixels_.begin(), pixels_.end(),
              [](const Pixel& a, const Pixel& b) { return a.pixel < b.pixel; });
    std::size_t kept = 0;
    for (std::size_t i = 0; i < pixels_.size(); ++kept) {
        Pixel merged = pixels_[i++];
        for (; i < pixels_.size() && pixels_[i].pixel == merged.pixel; ++i) {
            merged.entries += pixels_[i].entries;
            merged.value += pixels_[i].value;
            merged.square += pixels_[i].square;
        }
        pixels_[kept] = merged;
    }
    pixels_.resize(kept);
    merge_at_ = std::max(first_merge_at_, 2 * kept);
}

}  // namespace fenestra
