#include "film/tally.h"

#include <algorithm>
#include <cmath>

namespace fenestra {

void Tally::clear() {
    for (auto* v :
         {&pixel_rgb, &pixel_w2y, &pixel_sq, &sensor_sum, &sensor_w2, &sensor_sq, &entries})
        std::fill(v->begin(), v->end(), 0.0);
    useful = traced = 0;
}

void Tally::add(const std::vector<PendingSamples::Pixel>& samples, double weight) {
    const double weight_sq = weight * weight;
    for (const PendingSamples::Pixel& sample : samples) {
        const uint32_t p = sample.pixel;
        pixel_rgb[3 * p] += weight * sample.value.r;
        pixel_rgb[3 * p + 1] += weight * sample.value.g;
        pixel_rgb[3 * p + 2] += weight * sample.value.b;
        pixel_w2y[p] += weight_sq * sample.value.luminance();
        pixel_sq[p] += weight_sq * sample.square;
        entries[p] += sample.entries;
    }
}

void Tally::drain(PendingSamples& samples, double weight) {
    add(samples.pixels(), weight);
    samples.clear_pixels();
    // Zeroed as they are added: one walk over the sensors, on the serial path between passes.
    for (std::size_t s = 0; s < sensor_sum.size(); ++s) {
        sensor_sum[s] += weight * samples.sensor_sum[s];
        sensor_w2[s] += weight * weight * samples.sensor_sum[s];
        sensor_sq[s] += weight * weight * samples.sensor_sq[s];
        samples.sensor_sum[s] = samples.sensor_sq[s] = 0.0;
    }
    useful += samples.useful;
    traced += samples.traced;
    samples.useful = samples.traced = 0;
}

WeightedSums Tally::pixel_sums(std::size_t i) const {
    return {pixel(i).luminance(), pixel_w2y[i], pixel_sq[i]};
}

Estimate estimate(WeightedSums sums, SampleCount count) {
    if (count.weight <= 0) return {};
    return {sums.sum / count.weight,
            std::sqrt(variance_per_sample(sums, count) * count.weight_sq) / count.weight};
}

double variance_per_sample(WeightedSums sums, SampleCount count) {
    if (count.weight <= 0 || count.weight_sq <= 0) return 0.0;
    return weighted_spread(sums, sums.sum / count.weight, count.weight_sq) / count.weight_sq;
}

void RayScratch::add_sensor(int sensor, double lux) {
    if (!(lux > 0)) return;
    if (sensor_value_[sensor] == 0.0) sensors_touched_.push_back(sensor);
    sensor_value_[sensor] += lux;
    if (feedback_scale_ == 1.0)
        sensor_unsplit_[sensor] += lux;
    else
        sensor_split_sq_[sensor] += feedback_scale_ * feedback_scale_ * lux * lux;
    if (by_vertex_) sensor_samples_.push_back({sensor, vertex_, lux});
}

void RayScratch::sum_later() {
    const std::size_t n = vertices_.size();
    later_.assign(n, 0.0);
    // A vertex comes after the one its path left: one sweep from the last back.
    for (std::size_t v = n; v-- > 0;) {
        subtree_[v] += later_[v];
        if (vertices_[v].parent >= 0) later_[vertices_[v].parent] += subtree_[v];
    }
}

void RayScratch::sum_later_moments(const FeedbackWeights& weights) {
    // An emitting surface's own light at the sensors (vertex -1) follows no vertex.
    subtree_.assign(vertices_.size(), 0.0);
    for (const PixelSample& s : pixels_) {
        const double y = s.value.luminance();
        if (s.vertex >= 0) subtree_[s.vertex] += weights.pixel[s.pixel] * y * y;
    }
    for (const SensorSample& s : sensor_samples_)
        if (s.vertex >= 0) subtree_[s.vertex] += weights.sensor[s.sensor] * s.lux * s.lux;
    sum_later();
}

void RayScratch::record_bounces(const FeedbackWeights& weights,
                                std::vector<BounceGuide::Record>& out) {
    sum_later_moments(weights);
    for (const Bounce& b : bounces_) {
        const double v = b.child < 0 ? 0.0 : subtree_[b.child] * b.pdf_per_flux * b.pdf_per_flux;
        if (std::isfinite(v)) out.push_back({b.slot, static_cast<float>(std::min(v, 1e38))});
    }
}

void RayScratch::record_importance(const FeedbackWeights& weights, bool summed,
                                   PathImportance::Feedback& out) {
    // Most rays add nothing: every vertex of theirs had nothing after it.
    const bool added = !pixels_.empty() || !sensor_samples_.empty();
    if (added && !summed) sum_later_moments(weights);
    // Each vertex's count becomes its own and those of every vertex after it.
    for (std::size_t v = vertices_.size(); v-- > 0;)
        if (vertices_[v].parent >= 0) vertices_[vertices_[v].parent].traced += vertices_[v].traced;
    for (std::size_t v = 0; v < vertices_.size(); ++v) {
        const Vertex& x = vertices_[v];
        if (x.importance_slot != kNoSlot)
            out.records.push_back({x.importance_slot, x.flux,
                                   added ? static_cast<float>(later_[v]) : 0.0f,
                                   static_cast<float>(x.traced)});
    }
    out.traced_sum += traced_;
}

double RayScratch::fold_into(PendingSamples& out, const FeedbackWeights& weights,
                             std::vector<BounceGuide::Record>* guide_records,
                             PathImportance::Feedback* importance) {
    const bool learns_bounces = guide_records && weights.ready && !bounces_.empty();
    if (learns_bounces) record_bounces(weights, *guide_records);
    const bool learns_importance = importance && weights.ready;
    if (learns_importance) record_importance(weights, learns_bounces, *importance);
    bounces_.clear();
    vertices_.clear();
    sensor_samples_.clear();
    vertex_ = -1;
    traced_ = 0;
    feedback_scale_ = 1;
    if (pixels_.empty() && sensors_touched_.empty()) return 0.0;
    double sum_sq = 0, moment = 0;  // with and without set_copies' scaling
    std::sort(pixels_.begin(), pixels_.end(),
              [](const auto& a, const auto& b) { return a.pixel < b.pixel; });
    for (std::size_t i = 0; i < pixels_.size();) {
        int p = pixels_[i].pixel;
        Rgb v;
        double y_feedback = 0;
        for (; i < pixels_.size() && pixels_[i].pixel == p; ++i) {
            v += pixels_[i].value;
            y_feedback += pixels_[i].feedback_scale * pixels_[i].value.luminance();
        }
        // The entry pixel is among pixels_: connect_to_camera added to it.
        out.add(static_cast<uint32_t>(p), v, p == entry_);
        const double y = v.luminance();
        sum_sq += weights.pixel[p] * y_feedback * y_feedback;
        moment += weights.pixel[p] * y * y;
    }
    for (int s : sensors_touched_) {
        double e = sensor_value_[s];
        out.sensor_sum[s] += e;
        out.sensor_sq[s] += e * e;
        // With u the light before any split: (1/c) Σ_k (u + c y_k)² over the copies' samples.
        const double u = sensor_unsplit_[s];
        sum_sq += weights.sensor[s] * (u * u + 2 * u * (e - u) + sensor_split_sq_[s]);
        moment += weights.sensor[s] * e * e;
        sensor_value_[s] = sensor_unsplit_[s] = sensor_split_sq_[s] = 0.0;
    }
    entry_ = -1;
    pixels_.clear();
    sensors_touched_.clear();
    ++out.useful;
    if (learns_importance) importance->moment_sum += moment;
    return sum_sq;
}

}  // namespace fenestra
