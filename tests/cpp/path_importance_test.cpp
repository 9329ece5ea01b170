// PathImportance's arithmetic (what a slot learns and the copies it asks for) and the records
// RayScratch gives it: what each vertex of a split path had after it. The tracer's use of it
// is checked in path_splitting_test.cpp.
#include "transport/path_importance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "film/feedback_weights.h"
#include "film/tally.h"

namespace fenestra {
namespace {

TEST(PathImportance, SlotsSeparateTheFacesOfAWallAndNotNearbyPoints) {
    const PathImportance importance({0, 0, 0}, {4, 4, 4}, PathImportance::Settings{64, 1});
    const Vec3 x{1.01, 2.0, 2.0};
    // One cell is 1 m: the two faces of a wall at x = 1.01 share it and face apart.
    EXPECT_NE(importance.slot_of(x, {1, 0, 0}), importance.slot_of(x, {-1, 0, 0}));
    EXPECT_EQ(importance.slot_of(x, {1, 0, 0}), importance.slot_of({1.2, 2.1, 2.3}, {0.9, 0.3, 0}));
    EXPECT_NE(importance.slot_of(x, {0, 0, 1}), importance.slot_of(x, {0, 0, -1}));
    EXPECT_NE(importance.slot_of(x, {1, 0, 0}), importance.slot_of({3.5, 2, 2}, {1, 0, 0}));
}

TEST(PathImportance, AsksForCopiesBySecondMomentPerRayTracedAgainstAnEmittedRays) {
    PathImportance importance({0, 0, 0}, {1, 1, 1}, PathImportance::Settings{1, 2});
    const uint32_t slot = importance.slot_of({0.5, 0.5, 0.5}, {0, 0, 1});
    const uint32_t other = importance.slot_of({0.5, 0.5, 0.5}, {0, 0, -1});
    PathImportance::Feedback pass;
    // Per unit flux²: second moments 8 / 4 = 2 and 3 / 1 = 3; rays traced 3 and 5.
    pass.records = {{slot, 2.0f, 8.0f, 3.0f}, {slot, 1.0f, 3.0f, 5.0f}, {other, 1.0f, 1.0f, 1.0f}};
    pass.moment_sum = 40;  // over 10 rays: V = 4
    pass.traced_sum = 90;  // T = 9
    importance.update({&pass}, 10);
    // sqrt((M / C) / (V / T)) with M = (2 + 3) / 2, C = (3 + 5) / 2.
    EXPECT_NEAR(importance.copies_per_flux(slot), std::sqrt((2.5 / 4.0) / (4.0 / 9.0)), 1e-6);
    // One record is too few to decide on.
    EXPECT_LT(importance.copies_per_flux(other), 0);
    EXPECT_EQ(importance.slots_learned(), 1u);
    // The emitted rays' means are the mean over passes: a second pass with V = 1, T = 9.
    PathImportance::Feedback second;
    second.moment_sum = 10;
    second.traced_sum = 90;
    importance.update({&second}, 10);
    EXPECT_NEAR(importance.copies_per_flux(slot), std::sqrt((2.5 / 4.0) / (2.5 / 9.0)), 1e-6);
}

TEST(PathImportance, RecordsHoldWhatEveryLaterVertexOfASplitPathAdded) {
    const FeedbackWeights weights = FeedbackWeights::relative({1.0, 1.0, 1.0, 1.0}, {1.0});
    ASSERT_TRUE(weights.ready);
    const double wp = weights.pixel[0], ws = weights.sensor[0];
    RayScratch scratch(1, true);
    PendingSamples samples(1);
    // Vertex 0 splits into copies that reach vertices 1 and 3; vertex 2 follows vertex 1.
    scratch.count_traced();  // the emitted segment: no vertex's
    EXPECT_EQ(scratch.begin_vertex(-1, 10, 2.0), 0);
    scratch.add_pixel(0, Rgb(1.0));
    scratch.count_traced();  // its connection
    scratch.count_traced();  // the segment to vertex 1
    EXPECT_EQ(scratch.begin_vertex(0, 11, 1.0), 1);
    scratch.add_pixel(1, Rgb(3.0));
    scratch.count_traced();  // the segment to vertex 2
    EXPECT_EQ(scratch.begin_vertex(1, RayScratch::kNoSlot, 0.5), 2);
    scratch.add_sensor(0, 2.0);
    scratch.resume_at(0);    // the second copy leaves vertex 0
    scratch.count_traced();  // the segment to vertex 3
    EXPECT_EQ(scratch.begin_vertex(0, 13, 1.0), 3);
    scratch.add_pixel(2, Rgb(0.5));
    PathImportance::Feedback feedback;
    scratch.fold_into(samples, weights, nullptr, &feedback);
    ASSERT_EQ(feedback.records.size(), 3u);  // vertex 2 has no slot
    const PathImportance::Record &r0 = feedback.records[0], &r1 = feedback.records[1],
                                 &r3 = feedback.records[2];
    EXPECT_EQ(r0.slot, 10u);
    EXPECT_FLOAT_EQ(r0.flux, 2.0f);
    EXPECT_FLOAT_EQ(r0.later_moment, static_cast<float>(wp * 9.0 + ws * 4.0 + wp * 0.25));
    EXPECT_FLOAT_EQ(r0.later_traced, 4.0f);  // its own and those of every vertex after it
    EXPECT_EQ(r1.slot, 11u);
    EXPECT_FLOAT_EQ(r1.later_moment, static_cast<float>(ws * 4.0));
    EXPECT_FLOAT_EQ(r1.later_traced, 1.0f);
    EXPECT_EQ(r3.slot, 13u);
    EXPECT_FLOAT_EQ(r3.later_moment, 0.0f);
    EXPECT_FLOAT_EQ(r3.later_traced, 0.0f);
    // An emitted ray's own: the second moment of all it added, and all it traced.
    EXPECT_DOUBLE_EQ(feedback.moment_sum, wp * (1.0 + 9.0 + 0.25) + ws * 4.0);
    EXPECT_DOUBLE_EQ(feedback.traced_sum, 5.0);
}

}  // namespace
}  // namespace fenestra
