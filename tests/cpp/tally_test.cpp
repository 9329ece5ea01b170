// A pass's samples wait in PendingSamples, one per ray and pixel, and reach the film's Tally
// when it is drained: a ray's contributions to a pixel are one sample (summed, then squared),
// two rays' are two.
#include "film/tally.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "film/feedback_weights.h"

namespace fenestra {
namespace {

TEST(Tally, DrainAddsEachRaysSamplesAndTheirSquaresThenEmptiesThem) {
    const FeedbackWeights weights(3, 2);
    RayScratch scratch(2, false);
    PendingSamples samples(2);
    // First ray: twice at pixel 2, whose view of its first vertex is its entry, and pixel 0.
    scratch.add_pixel(2, Rgb(1.0, 2.0, 3.0));
    scratch.add_pixel(0, Rgb(0.5));
    scratch.add_pixel(2, Rgb(1.0));
    scratch.set_entry(2);
    scratch.add_sensor(1, 4.0);
    scratch.fold_into(samples, weights);
    // Second ray: pixel 2 again, no entry; sensor 1 twice.
    scratch.add_pixel(2, Rgb(0.25));
    scratch.add_sensor(1, 1.0);
    scratch.add_sensor(1, 2.0);
    scratch.fold_into(samples, weights);
    // A ray that reached nothing is no sample.
    scratch.fold_into(samples, weights);
    samples.traced = 5;
    ASSERT_EQ(samples.pixels().size(), 3u);
    EXPECT_EQ(samples.useful, 2u);

    Tally film(3, 2);
    film.drain(samples);
    EXPECT_TRUE(samples.pixels().empty());
    EXPECT_EQ(samples.useful + samples.traced, 0u);
    EXPECT_EQ(samples.sensor_sum[1], 0.0);
    const Rgb first(2.0, 3.0, 4.0), second(0.25);
    EXPECT_DOUBLE_EQ(film.pixel(2).r, first.r + second.r);
    EXPECT_DOUBLE_EQ(film.pixel(2).b, first.b + second.b);
    EXPECT_DOUBLE_EQ(film.pixel_sq[2], first.luminance() * first.luminance() +
                                           second.luminance() * second.luminance());
    EXPECT_DOUBLE_EQ(film.pixel_sq[0], 0.25);
    EXPECT_EQ(film.pixel_sq[1], 0.0);
    EXPECT_EQ(film.entries[2], 1.0);
    EXPECT_EQ(film.entries[0], 0.0);
    EXPECT_DOUBLE_EQ(film.sensor_sum[1], 7.0);
    EXPECT_DOUBLE_EQ(film.sensor_sq[1], 4.0 * 4.0 + 3.0 * 3.0);
    EXPECT_EQ(film.sensor_sum[0], 0.0);
    EXPECT_EQ(film.useful, 2u);
    EXPECT_EQ(film.traced, 5u);

    // Drained again, the film adds to what it holds.
    scratch.add_pixel(0, Rgb(0.5));
    scratch.fold_into(samples, weights);
    film.drain(samples);
    EXPECT_DOUBLE_EQ(film.pixel(0).g, 1.0);
    EXPECT_DOUBLE_EQ(film.pixel_sq[0], 0.5);
    EXPECT_EQ(film.useful, 3u);
}

// Passes drained with weights w give the weighted mean Σ w y / Σ w and, for its error, the
// estimate Σ w² (y - mean)² / (Σ w)², at pixels and sensors; all weights 1 give the plain ones.
TEST(Tally, WeightedPassesGiveTheWeightedMeanAndItsError) {
    const FeedbackWeights weights(1, 1);
    RayScratch scratch(1, false);
    PendingSamples samples(1);
    Tally film(1, 1);
    SampleCount count;
    const std::vector<std::pair<double, std::vector<double>>> passes = {{0.25, {1.0, 3.0}},
                                                                        {1.0, {2.0, 4.0, 6.0}}};
    for (const auto& [w, ys] : passes) {
        for (double y : ys) {
            scratch.add_pixel(0, Rgb(y));
            scratch.add_sensor(0, y);
            scratch.fold_into(samples, weights);
        }
        film.drain(samples, w);
        count.add(static_cast<double>(ys.size()), w);
    }
    double wy = 0, w_sum = 0, w2_sum = 0;
    for (const auto& [w, ys] : passes)
        for (double y : ys) {
            wy += w * y;
            w_sum += w;
            w2_sum += w * w;
        }
    const double mean = wy / w_sum;
    double spread = 0;
    for (const auto& [w, ys] : passes)
        for (double y : ys) spread += w * w * (y - mean) * (y - mean);
    EXPECT_DOUBLE_EQ(count.weight, w_sum);
    EXPECT_DOUBLE_EQ(count.weight_sq, w2_sum);
    for (const Estimate e :
         {estimate(film.pixel_sums(0), count), estimate(film.sensor_sums(0), count)}) {
        EXPECT_DOUBLE_EQ(e.mean, mean);
        EXPECT_NEAR(e.error, std::sqrt(spread) / w_sum, 1e-12);
    }
    EXPECT_NEAR(variance_of_mean(film.pixel_sums(0), 1.0 / w_sum, w2_sum), spread / (w_sum * w_sum),
                1e-12);
    // Unweighted: the mean of the five and the usual standard error.
    Tally plain(1, 1);
    for (const auto& [w, ys] : passes)
        for (double y : ys) {
            scratch.add_sensor(0, y);
            scratch.fold_into(samples, weights);
        }
    plain.drain(samples);
    const Estimate e = estimate(plain.sensor_sums(0), {5.0, 5.0});
    const double ys[] = {1.0, 3.0, 2.0, 4.0, 6.0};
    double m = 0, var = 0;
    for (double y : ys) m += y / 5;
    for (double y : ys) var += (y - m) * (y - m) / 5;
    EXPECT_DOUBLE_EQ(e.mean, m);
    EXPECT_NEAR(e.error, std::sqrt(var / 5), 1e-12);
}

// A long list is merged pixel by pixel as it grows: the film gets the same sums, squares and
// entries, and the list stays within twice the pixels it reached.
TEST(Tally, MergedSamplesAddUpToTheSameFilm) {
    const FeedbackWeights weights(5, 0);
    RayScratch scratch(0, false);
    PendingSamples listed(0, std::size_t{1} << 20), merged(0, 4);
    std::size_t longest = 0;
    for (int ray = 0; ray < 200; ++ray) {
        const int p = (ray * 7) % 5;
        const Rgb v(0.1 * ray, 1.0, 1.0 / (ray + 1));
        for (PendingSamples* out : {&listed, &merged}) {
            scratch.add_pixel(p, v);
            if (ray % 3 == 0) scratch.set_entry(p);
            scratch.fold_into(*out, weights);
        }
        longest = std::max(longest, merged.pixels().size());
    }
    EXPECT_EQ(listed.pixels().size(), 200u);
    EXPECT_LE(longest, 10u);
    Tally a(5, 0), b(5, 0);
    a.drain(listed);
    b.drain(merged);
    for (int p = 0; p < 5; ++p) {
        EXPECT_NEAR(b.pixel(p).r, a.pixel(p).r, 1e-12 * a.pixel(p).r) << p;
        EXPECT_NEAR(b.pixel(p).b, a.pixel(p).b, 1e-12 * a.pixel(p).b) << p;
        EXPECT_NEAR(b.pixel_sq[p], a.pixel_sq[p], 1e-12 * a.pixel_sq[p]) << p;
        EXPECT_EQ(b.entries[p], a.entries[p]) << p;
    }
    EXPECT_EQ(b.useful, 200u);
    // Emptied, the merged list starts over from its first threshold.
    EXPECT_TRUE(merged.pixels().empty());
}

}  // namespace
}  // namespace fenestra
