// BounceGuide's draws against its own density: after learning that one direction matters, the
// estimators ∫ f dω = E[f / pdf] must give the exact integrals over the hemisphere (2π for
// f = 1, π for f = cos), and the draws must fall in each direction bin as often as the density
// says. These are what keep guided bounces unbiased.
#include "transport/bounce_guide.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "film/tally.h"

namespace fenestra {
namespace {

constexpr double kPiTest = 3.14159265358979323846;

// A guide over the unit cube whose cells near the origin have learned that light leaves
// along `toward` (V large in that direction's bin, small elsewhere).
BounceGuide trained(Vec3 x, Vec3 side, Vec3 toward) {
    BounceGuide guide({0, 0, 0}, {1, 1, 1}, BounceGuide::Settings{});
    Rng rng(3, 1);
    std::vector<BounceGuide::Record> records;
    uint32_t toward_slot = 0;
    // Find the slot of `toward` by drawing until a cosine draw lands near it.
    for (int k = 0; k < 2000; ++k) {
        const BounceGuide::Draw d = guide.sample(x, side, rng);
        const bool hit = dot(d.direction, toward) > 0.99;
        if (hit) toward_slot = d.slot;
        records.push_back({d.slot, hit ? 100.0f : 0.01f});
    }
    for (int k = 0; k < 200; ++k) records.push_back({toward_slot, 100.0f});
    guide.update({&records});
    return guide;
}

// A tilted surface, so that folding a direction onto its side maps bins onto parts of others.
TEST(BounceGuide, DrawsMatchTheirDensity) {
    const Vec3 x{0.5, 0.5, 0.5}, side = normalize(Vec3{0.3, -0.5, 0.8});
    const Vec3 toward = normalize(Vec3{0.6, 0.2, 0.5});
    const BounceGuide guide = trained(x, side, toward);
    ASSERT_EQ(guide.guiding_cells(), 1u);

    Rng rng(5, 2);
    const int n = 400000;
    double s1 = 0, s1_sq = 0, sc = 0, sc_sq = 0;
    int near_toward = 0, behind = 0;
    for (int k = 0; k < n; ++k) {
        const BounceGuide::Draw d = guide.sample(x, side, rng);
        ASSERT_GT(d.pdf, 0.0);
        const double c = dot(d.direction, side);
        if (c <= 0) {
            ++behind;
            continue;
        }
        // √cos / pdf, not 1 / pdf: the mixture's cosine part makes 1 / pdf grow as 1 / cos
        // toward the horizon, so its variance diverges (logarithmically) and its z-score,
        // from the sample variance, read -2 to -4 for several of 24 seeds under either RNG.
        // √cos still weighs the directions near the horizon, with a finite variance.
        const double a = std::sqrt(c) / d.pdf, b = c / d.pdf;
        s1 += a;
        s1_sq += a * a;
        sc += b;
        sc_sq += b * b;
        near_toward += dot(d.direction, toward) > 0.99;
    }
    auto z = [n](double sum, double sum_sq, double exact) {
        const double mean = sum / n, var = sum_sq / n - mean * mean;
        return (mean - exact) / std::sqrt(var / n);
    };
    // ∫ √cos dω = 4π/3 and ∫ cos dω = π over the hemisphere.
    const double z_sqrt_cos = z(s1, s1_sq, 4 * kPiTest / 3), z_cos = z(sc, sc_sq, kPiTest);
    std::printf("    E[sqrt(cos)/pdf] z = %.2f, E[cos/pdf] z = %.2f, behind %.3f, near %.4f\n",
                z_sqrt_cos, z_cos, double(behind) / n, double(near_toward) / n);
    EXPECT_LT(std::abs(z_sqrt_cos), 4.0);
    EXPECT_LT(std::abs(z_cos), 4.0);
    EXPECT_EQ(behind, 0);
    // Learning concentrated the draws: more than twice what cosine sampling puts within
    // acos(0.99) (8.1°) of `toward`, the cap's solid angle times cos / π.
    const double cosine_share = 2 * kPiTest * (1 - 0.99) * dot(toward, side) / kPiTest;
    EXPECT_GT(double(near_toward) / n, 2 * cosine_share);
}

TEST(BounceGuide, UntrainedCellsDrawCosineWeighted) {
    BounceGuide guide({0, 0, 0}, {4, 2, 1}, BounceGuide::Settings{});
    Rng rng(1, 1);
    for (int k = 0; k < 1000; ++k) {
        const Vec3 side = normalize(Vec3{0.3, -0.4, 0.8});
        const BounceGuide::Draw d = guide.sample({1, 1, 0.5}, side, rng);
        const double c = dot(d.direction, side);
        ASSERT_GT(c, 0.0);
        ASSERT_NEAR(d.pdf, c / kPiTest, 1e-12);
    }
    EXPECT_EQ(guide.cells_with_data(), 0u);
}

TEST(BounceGuide, GridRespectsTheCellBoundAndTheTablesTheMemoryBound) {
    BounceGuide::Settings s;
    s.max_cells = 1000;
    s.memory_bytes = 64 * 1024;
    BounceGuide guide({-10, -10, 0}, {10, 10, 0.01}, s);  // flat: one layer of cells
    EXPECT_LE(guide.cell_count(), 1000u);
    EXPECT_GT(guide.cell_count(), 900u);  // and nearly all of them used
    Rng rng(2, 2);
    std::vector<BounceGuide::Record> records;
    for (int k = 0; k < 100000; ++k) {
        const Vec3 x{-10 + 20 * rng.uniform(), -10 + 20 * rng.uniform(), 0.005};
        records.push_back({guide.sample(x, {0, 0, 1}, rng).slot, 1.0f});
    }
    guide.update({&records});
    EXPECT_GT(guide.cells_with_data(), 10u);
    EXPECT_LE(guide.memory_bytes(), s.memory_bytes);
}

}  // namespace
}  // namespace fenestra

namespace fenestra {
namespace {

// RayScratch's feedback for guided bounces: a bounce learns what the vertex it reached and
// the vertices after it added (Σ w y² per vertex), times (pdf / flux)²; light at the vertex it
// left or before (an emitter's own light at the sensors, vertex -1) is not the bounce's doing.
TEST(BounceGuide, BounceFeedbackCountsOnlyLaterVertices) {
    FeedbackWeights weights = FeedbackWeights::relative({1.0, 1.0, 1.0}, {1.0});
    ASSERT_TRUE(weights.ready);
    const double wp = weights.pixel[0], ws = weights.sensor[0];
    RayScratch scratch(1, true);
    PendingSamples samples(1);
    scratch.add_sensor(0, 5.0);  // vertex -1
    scratch.begin_vertex(-1);    // 0
    scratch.add_pixel(0, Rgb(1.0));
    const int first = scratch.add_guided_bounce(7, 2.0, 0.5);
    scratch.begin_vertex(0, RayScratch::kNoSlot, 0, first);  // 1
    scratch.add_pixel(1, Rgb(3.0));
    scratch.add_sensor(0, 2.0);
    const int second = scratch.add_guided_bounce(9, 4.0, 1.0);
    scratch.begin_vertex(1, RayScratch::kNoSlot, 0, second);  // 2
    scratch.add_pixel(2, Rgb(0.5));
    std::vector<BounceGuide::Record> records;
    scratch.fold_into(samples, weights, &records);
    ASSERT_EQ(records.size(), 2u);
    const double after0 = wp * 9.0 + ws * 4.0 + wp * 0.25, after1 = wp * 0.25;
    EXPECT_EQ(records[0].slot, 7u);
    EXPECT_FLOAT_EQ(records[0].value, static_cast<float>(after0 * 0.25 * 0.25));
    EXPECT_EQ(records[1].slot, 9u);
    EXPECT_FLOAT_EQ(records[1].value, static_cast<float>(after1 * 0.25 * 0.25));
    // The next ray starts from vertex -1 again, with nothing left over; a bounce that reaches
    // no diffuse vertex learns zero.
    EXPECT_EQ(scratch.begin_vertex(-1), 0);
    scratch.add_guided_bounce(3, 1.0, 1.0);
    records.clear();
    scratch.fold_into(samples, weights, &records);
    ASSERT_EQ(records.size(), 1u);
    EXPECT_EQ(records[0].value, 0.0f);
}

// A path split at a vertex: each copy's bounce learns from its own branch only, not from what
// its sibling copies found, so the directions that found nothing read zero.
TEST(BounceGuide, SplitCopiesLearnFromTheirOwnBranch) {
    FeedbackWeights weights = FeedbackWeights::relative({1.0, 1.0, 1.0}, {});
    ASSERT_TRUE(weights.ready);
    const double wp = weights.pixel[0];
    RayScratch scratch(0, true);
    PendingSamples samples(0);
    scratch.begin_vertex(-1);  // 0, where the path splits into three copies
    const int lit = scratch.add_guided_bounce(1, 1.0, 2.0);
    const int dark = scratch.add_guided_bounce(2, 1.0, 2.0);
    scratch.add_guided_bounce(3, 1.0, 2.0);                // leaves the scene
    scratch.begin_vertex(0, RayScratch::kNoSlot, 0, lit);  // 1
    scratch.add_pixel(0, Rgb(3.0));
    const int on = scratch.add_guided_bounce(4, 1.0, 1.0);
    scratch.begin_vertex(1, RayScratch::kNoSlot, 0, on);  // 2
    scratch.add_pixel(1, Rgb(1.0));
    scratch.resume_at(0);
    scratch.begin_vertex(0, RayScratch::kNoSlot, 0, dark);  // 3: in view of nothing
    std::vector<BounceGuide::Record> records;
    scratch.fold_into(samples, weights, &records);
    ASSERT_EQ(records.size(), 4u);
    EXPECT_EQ(records[0].slot, 1u);
    EXPECT_FLOAT_EQ(records[0].value, static_cast<float>((wp * 9.0 + wp * 1.0) * 4.0));
    EXPECT_EQ(records[1].slot, 2u);
    EXPECT_EQ(records[1].value, 0.0f);
    EXPECT_EQ(records[2].slot, 3u);
    EXPECT_EQ(records[2].value, 0.0f);
    EXPECT_EQ(records[3].slot, 4u);
    EXPECT_FLOAT_EQ(records[3].value, static_cast<float>(wp * 1.0));
}

}  // namespace
}  // namespace fenestra
