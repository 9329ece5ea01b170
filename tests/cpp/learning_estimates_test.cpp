// The estimates learning rests on: shrunk leaf means (PositionTree::shrunk_means), what a
// split does to them, a mixture's rays counted by their part's probability, and the relative
// feedback weights (FeedbackWeights::relative), against hand-computed values, and the
// feedback of a split ray (RayScratch::set_copies).
#include <gtest/gtest.h>

#include <cmath>

#include "emission/learned_density.h"
#include "emission/position_tree.h"
#include "film/feedback_weights.h"
#include "film/tally.h"

namespace fenestra {
namespace {

TEST(ShrunkMeans, NoPseudoSamplesGiveEachLeafItsOwnMean) {
    PositionTree tree(1);  // four leaves under the root
    const std::vector<double> sums = {4, 0, 9, 1}, counts = {2, 5, 3, 1};
    const std::vector<double> m = tree.shrunk_means(sums, counts, 0.0, 123.0);
    EXPECT_DOUBLE_EQ(m[0], 2.0);
    EXPECT_DOUBLE_EQ(m[1], 0.0);
    EXPECT_DOUBLE_EQ(m[2], 3.0);
    EXPECT_DOUBLE_EQ(m[3], 1.0);
}

TEST(ShrunkMeans, SparseLeavesLeanOnTheirParentAndAnEmptyOneTakesIt) {
    PositionTree tree(1);
    tree.split(0);  // leaf 0 becomes four: leaves 0, 4, 5, 6 share a parent
    const std::vector<double> sums = {8, 0, 0, 0, 0, 0, 0}, counts = {4, 4, 4, 4, 0, 4, 4};
    const double k = 4, prior = 1;
    const std::vector<double> m = tree.shrunk_means(sums, counts, k, prior);
    // Root: 8 over 24 samples, with 4 pseudo-samples of the prior 1.
    const double root = (8 + k * prior) / (24 + k);
    // The split node: 8 over 12 samples, shrunk toward the root.
    const double node = (8 + k * root) / (12 + k);
    EXPECT_DOUBLE_EQ(m[0], (8 + k * node) / (4 + k));
    EXPECT_DOUBLE_EQ(m[4], node);  // no samples of its own
    EXPECT_DOUBLE_EQ(m[5], (0 + k * node) / (4 + k));
    EXPECT_DOUBLE_EQ(m[1], (0 + k * root) / (4 + k));  // a leaf straight under the root
    EXPECT_GT(m[1], 0.0);                              // zeros so far, but not written off
}

TEST(ShrunkMeans, ASplitLeafsSamplesStayWithItsNodeAndItsChildrenStartFromItsMean) {
    PositionTree tree(1);
    tree.split(0, 8, 12);  // leaf 0 held 12 samples summing to 8; leaves 0, 4, 5, 6 are new
    const std::vector<double> sums = {2, 0, 0, 0, 0, 0, 0}, counts = {2, 4, 4, 4, 0, 0, 0};
    const double k = 4, prior = 1;
    const std::vector<double> m = tree.shrunk_means(sums, counts, k, prior);
    const double root = (8 + 2 + k * prior) / (12 + 2 + 12 + k);
    const double node = (8 + 2 + k * root) / (12 + 2 + k);
    EXPECT_DOUBLE_EQ(m[0], (2 + k * node) / (2 + k));
    EXPECT_DOUBLE_EQ(m[4], node);  // a new, empty child: the parent's mean
    EXPECT_DOUBLE_EQ(m[1], (0 + k * root) / (4 + k));
    EXPECT_DOUBLE_EQ(tree.held_sum(), 8);
    EXPECT_DOUBLE_EQ(tree.held_count(), 12);
}

// Bin b's leaf (i, j) of the 4 x 4 it starts with (initial depth 2), by its centre.
uint32_t start_leaf(const LearnedDensity& density, int bin, int i, int j) {
    return density.leaf(bin, -0.75 + 0.5 * i, -0.75 + 0.5 * j);
}

// The fraction of n draws that land in bin 0.
double share_of_bin0(const LearnedDensity& density, Rng& rng, int n) {
    int in_bin0 = 0;
    for (int k = 0; k < n; ++k) in_bin0 += density.sample(rng).bin == 0;
    return static_cast<double>(in_bin0) / n;
}

// Two bins of equal weight, without pseudo-samples, and 1000 records in each of their 16
// starting leaves: Q 1 everywhere in bin 1; in bin 0, 16 in its corner leaf and `elsewhere`
// in the others.
LearnedDensity two_bins(double elsewhere) {
    LearnedDensity::Settings settings;
    settings.prior_samples = 0;
    LearnedDensity density({1.0, 1.0}, settings);
    for (int bin = 0; bin < 2; ++bin)
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) {
                const uint32_t leaf = start_leaf(density, bin, i, j);
                const double q = bin == 1 ? 1.0 : (i == 0 && j == 0 ? 16.0 : elsewhere);
                for (int r = 0; r < 1000; ++r) density.record(leaf, q);
            }
    return density;
}

TEST(LearnedDensity, BinsShareAsEquationSevenAndKeepItWhenLeavesSplit) {
    // Two bins of equal weight and equal mean Q over their area: bin 0's all in one of its 16
    // leaves (16 there), bin 1's spread evenly (1 everywhere). (7) gives every leaf
    // w x area x sqrt(<Q>), so bin 0 has (1/16) sqrt(16) against bin 1's 1: a share of 0.2,
    // before the leaves split and after. (Its Q pooled over its samples would give it 0.5.)
    LearnedDensity density = two_bins(0.0);
    Rng rng(1, 2);
    const int n = 200000;
    auto expect_share = [&] {
        EXPECT_NEAR(share_of_bin0(density, rng, n), 0.2, 4 * std::sqrt(0.2 * 0.8 / n));
    };
    density.update();  // learns the values that decide the splits
    expect_share();
    const std::size_t leaves = density.leaf_count();
    density.update();
    ASSERT_GT(density.leaf_count(), leaves);
    ASSERT_TRUE(density.learned());  // the samples the split leaves held still count
    expect_share();
}

TEST(LearnedDensity, ItsDensityIsTheOneItDrawsWith) {
    // Learned as above, with Q 0.25 in bin 0's other leaves, then split. Over the quarter
    // x, y < 0 of bin 0 (a union of leaves) and over all of bin 1, the share of draws that
    // land there against the density integrated there by uniform points; and the density
    // integrates to 1 over both bins.
    LearnedDensity density = two_bins(0.25);
    density.update();
    const std::size_t leaves = density.leaf_count();
    density.update();
    ASSERT_GT(density.leaf_count(), leaves);

    Rng rng(3, 4);
    const int n = 400000;
    int drawn_quarter = 0, drawn_bin1 = 0;
    for (int k = 0; k < n; ++k) {
        const LearnedDensity::Draw d = density.sample(rng);
        drawn_quarter += d.bin == 0 && d.x < 0 && d.y < 0;
        drawn_bin1 += d.bin == 1;
    }
    // Means and variances of density x the square's area 4 at uniform points.
    double quarter = 0, quarter_sq = 0, bin1 = 0, bin1_sq = 0, total = 0, total_sq = 0;
    for (int k = 0; k < n; ++k) {
        const double x = 2 * rng.uniform() - 1, y = 2 * rng.uniform() - 1;
        const double in0 = 4 * density.density(0, density.leaf(0, x, y)),
                     in1 = 4 * density.density(1, density.leaf(1, x, y));
        const double q = x < 0 && y < 0 ? in0 : 0.0;
        quarter += q / n;
        quarter_sq += q * q / n;
        bin1 += in1 / n;
        bin1_sq += in1 * in1 / n;
        total += (in0 + in1) / n;
        total_sq += (in0 + in1) * (in0 + in1) / n;
    }
    auto expect_agree = [&](double drawn, double mean, double mean_sq) {
        const double p = drawn / n;
        const double sigma = std::sqrt(p * (1 - p) / n + (mean_sq - mean * mean) / n);
        EXPECT_NEAR(p, mean, 4 * sigma);
    };
    expect_agree(drawn_quarter, quarter, quarter_sq);
    expect_agree(drawn_bin1, bin1, bin1_sq);
    EXPECT_NEAR(total, 1.0, 4 * std::sqrt((total_sq - total * total) / n));
}

TEST(LearnedDensity, AMixturesRaysCountedAsTheirPartsProbabilityGiveTheMeanOverALeaf) {
    // Bin 0's rays come from a mixture: half from this density (uniform over a leaf), half
    // from another part that draws only the left half of each leaf, where Q is 1 (0 on the
    // right). Per unit of the leaf's area the mixture's density is 3/2 on the left and 1/2 on
    // the right, so three rays land left for one right, and this part drew a left ray with
    // probability (1/2) / (3/2) = 1/3, a right one with 1. Counted so, the leaf's mean is the
    // mean over its area, 1/2, as in bin 1 (Q = 1/2 everywhere, its own rays): equal shares.
    // Counted as whole rays, bin 0's mean would read 3/4 and its share 0.55.
    LearnedDensity::Settings settings;
    settings.prior_samples = 0;
    LearnedDensity density({1.0, 1.0}, settings);
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            for (int r = 0; r < 100; ++r) {
                const uint32_t mixed = start_leaf(density, 0, i, j);
                for (int left = 0; left < 3; ++left) density.record(mixed, 1.0, 1.0 / 3.0);
                density.record(mixed, 0.0, 1.0);
                const uint32_t own = start_leaf(density, 1, i, j);
                for (int k = 0; k < 4; ++k) density.record(own, 0.5);
            }
    density.update();
    Rng rng(3, 4);
    const int n = 200000;
    EXPECT_NEAR(share_of_bin0(density, rng, n), 0.5, 4 * std::sqrt(0.25 / n));
}

TEST(FeedbackWeights, StartAtZeroSoNothingIsLearnedBeforeAnEstimate) {
    const FeedbackWeights w(3, 2);
    EXPECT_FALSE(w.ready);
    EXPECT_EQ(w.pixel, std::vector<double>(3, 0.0));
    EXPECT_EQ(w.sensor, std::vector<double>(2, 0.0));
    const FeedbackWeights dark = FeedbackWeights::relative({0, 0}, {0});
    EXPECT_FALSE(dark.ready);
    EXPECT_EQ(dark.pixel, std::vector<double>(2, 0.0));
    EXPECT_EQ(dark.sensor, std::vector<double>(1, 0.0));
}

TEST(FeedbackWeights, InverseSquaresFlooredAtATenthOfTheMeanEachSensorAsNOverMPixels) {
    // Mean luminance 100, floor 10; mean illuminance 400, floor 40; 4 pixels, 2 sensors.
    const FeedbackWeights w = FeedbackWeights::relative({200, 100, 0, 100}, {700, 100});
    EXPECT_TRUE(w.ready);
    EXPECT_DOUBLE_EQ(w.pixel[0], 1.0 / (200.0 * 200.0));
    EXPECT_DOUBLE_EQ(w.pixel[1], 1.0 / (100.0 * 100.0));
    EXPECT_DOUBLE_EQ(w.pixel[2], 1.0 / (10.0 * 10.0));
    EXPECT_DOUBLE_EQ(w.sensor[0], 2.0 / (700.0 * 700.0));
    EXPECT_DOUBLE_EQ(w.sensor[1], 2.0 / (100.0 * 100.0));
    const FeedbackWeights sensors_only = FeedbackWeights::relative({}, {50, 50});
    EXPECT_DOUBLE_EQ(sensors_only.sensor[0], 1.0 / 2500.0);
}

TEST(FeedbackWeights, SensorsTogetherWeighAsMuchVarianceAsTheImage) {
    // Unscaled, the image's Σ w Var is 400/200² + 100/100² + 1/10² = 0.03 and the sensors'
    // 4900/700² + 100/100² = 0.02: the sensors' weights are scaled by 1.5.
    const FeedbackWeights w =
        FeedbackWeights::relative({200, 100, 0, 100}, {700, 100}, {400, 100, 1, 0}, {4900, 100});
    EXPECT_DOUBLE_EQ(w.pixel[0], 1.0 / (200.0 * 200.0));  // the image's weights stay
    EXPECT_DOUBLE_EQ(w.pixel[2], 1.0 / (10.0 * 10.0));
    EXPECT_DOUBLE_EQ(w.sensor[0], 1.5 / (700.0 * 700.0));
    EXPECT_DOUBLE_EQ(w.sensor[1], 1.5 / (100.0 * 100.0));
    // Sensors not reached yet have no variance to balance: each counts as the image's pixels
    // per sensor.
    const FeedbackWeights unreached =
        FeedbackWeights::relative({200, 100, 0, 100}, {700, 100}, {400, 100, 1, 0}, {0, 0});
    EXPECT_DOUBLE_EQ(unreached.sensor[1], 2.0 / (100.0 * 100.0));
    // Nor does an image no forward ray has reached yet.
    const FeedbackWeights dark_image =
        FeedbackWeights::relative({200, 100, 0, 100}, {700, 100}, {0, 0, 0, 0}, {4900, 100});
    EXPECT_DOUBLE_EQ(dark_image.sensor[1], 2.0 / (100.0 * 100.0));
}

// Four copies of a split path, a quarter of its flux each, landing on four pixels and a sensor:
// the film gets their values, while the feedback counts each copy's samples at twice (√4) their
// value, so that the copies' Σ w y² is on average what the unsplit path would have fed back.
TEST(RayScratchFeedback, CopiesFeedBackWhatTheUnsplitPathWould) {
    FeedbackWeights weights(4, 1);
    weights.pixel = {1, 1, 1, 1};
    weights.sensor = {2};
    PendingSamples samples(1);
    RayScratch scratch(1, false);
    scratch.add_pixel(0, Rgb(3.0));  // before the split: counted as it is
    scratch.set_copies(4);
    for (int p = 0; p < 4; ++p) scratch.add_pixel(p, Rgb(0.25));
    scratch.add_sensor(0, 0.5);
    const double q = scratch.fold_into(samples, weights);
    // Pixel 0: (3 + 2 x 0.25)²; pixels 1-3: (2 x 0.25)² each; the sensor: 2 x (2 x 0.5)².
    EXPECT_NEAR(q, 3.5 * 3.5 + 3 * 0.25 + 2 * 1.0, 1e-12);
    Tally tally(4, 1);
    tally.drain(samples);
    EXPECT_NEAR(tally.pixel_sq[0], 3.25 * 3.25, 1e-12);  // the film keeps the true values
    EXPECT_NEAR(tally.pixel_sq[1], 0.0625, 1e-12);
    EXPECT_NEAR(tally.sensor_sq[0], 0.25, 1e-12);
    // The next ray starts unsplit.
    scratch.add_pixel(2, Rgb(1.0));
    EXPECT_NEAR(scratch.fold_into(samples, weights), 1.0, 1e-12);
}

// Every copy reaches the same sensor: the feedback is the mean over the copies of what each,
// carrying the whole path's flux after the light the path brought before the split, would
// have fed back. The square of the copies' scaled sum was that times nearly `copies`.
TEST(RayScratchFeedback, CopiesThatReachOneSensorFeedBackWhatTheUnsplitPathWould) {
    FeedbackWeights weights(0, 1);
    weights.sensor = {1};
    PendingSamples samples(1);
    RayScratch scratch(1, false);
    scratch.add_sensor(0, 0.5);  // before the split
    scratch.set_copies(4);
    for (const double lux : {0.25, 0.25, 0.1, 0.4}) scratch.add_sensor(0, lux);
    // (1/4) Σ_k (0.5 + 4 y_k)²: copies standing for paths that brought 1, 1, 0.4 and 1.6.
    const double unsplit = (1.5 * 1.5 + 1.5 * 1.5 + 0.9 * 0.9 + 2.1 * 2.1) / 4;
    EXPECT_NEAR(scratch.fold_into(samples, weights), unsplit, 1e-12);
    EXPECT_NEAR(samples.sensor_sq[0], 1.5 * 1.5, 1e-12);  // the film keeps the true value
}

}  // namespace
}  // namespace fenestra
