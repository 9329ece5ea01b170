// Splitting a path into copies that share its flux (LightTracer::set_split_flux) must leave every
// sensor's expected reading as it was, and lower its variance per emitted ray: the copies'
// later bounces are independent.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "film/feedback_weights.h"
#include "film/tally.h"
#include "math/rng.h"
#include "math/sampling.h"
#include "scene/scene.h"
#include "test_quad.h"
#include "transport/light_tracer.h"

namespace fenestra {
namespace {

// A closed 4 x 4 x 3 m room of reflectance 0.7: paths bounce many times and meet the sensors
// (one per wall, floor and ceiling) at every vertex.
SceneDesc closed_room() {
    SceneDesc d;
    const Material wall = Material::diffuse(Rgb(0.7));
    quad(d, "floor", {0, 0, 0}, {4, 0, 0}, {0, 4, 0}, wall);
    quad(d, "ceiling", {0, 0, 3}, {4, 0, 0}, {0, 4, 0}, wall);
    quad(d, "south", {0, 0, 0}, {4, 0, 0}, {0, 0, 3}, wall);
    quad(d, "north", {0, 4, 0}, {4, 0, 0}, {0, 0, 3}, wall);
    quad(d, "west", {0, 0, 0}, {0, 4, 0}, {0, 0, 3}, wall);
    quad(d, "east", {4, 0, 0}, {0, 4, 0}, {0, 0, 3}, wall);
    return d;
}

struct Readings {
    std::vector<double> mean, variance;  // per sensor, per emitted ray
    double traced = 0;                   // rays traced per emitted ray
};

Readings trace_rays(const LightTracer& tracer, const Receivers& receivers, int n, uint64_t seed) {
    const std::size_t sensors = receivers.sensors.size();
    PendingSamples samples(sensors);
    RayScratch scratch(sensors, false);
    const FeedbackWeights weights(0, sensors);
    Rng rng(seed, 1);
    double traced = 0;
    for (int i = 0; i < n; ++i) {
        EmittedRay ray;  // isotropic from a point near the middle of the room
        ray.origin = {1.7, 2.2, 1.4};
        const Vec3 d = sample_disk(rng);
        const double z = 2 * rng.uniform() - 1, r = std::sqrt(1 - z * z) / std::hypot(d.x, d.y);
        ray.direction = {d.x * r, d.y * r, z};
        ray.flux = Rgb(1.0);
        tracer.trace(ray, rng, scratch);
        traced += scratch.traced();
        scratch.fold_into(samples, weights);
    }
    Readings out;
    out.traced = traced / n;
    for (std::size_t s = 0; s < sensors; ++s) {
        const double m = samples.sensor_sum[s] / n;
        out.mean.push_back(m);
        out.variance.push_back(samples.sensor_sq[s] / n - m * m);
    }
    return out;
}

// One sensor on each wall, the floor and the ceiling of the closed room.
Receivers wall_sensors() {
    Receivers receivers;
    const double lift = 1e-3;
    receivers.sensors =
        Sensors({{2, 2, lift},
                 {2, 2, 3 - lift},
                 {1, lift, 1.5},
                 {3, 4 - lift, 1},
                 {lift, 3, 2},
                 {4 - lift, 1, 0.5}},
                {{0, 0, 1}, {0, 0, -1}, {0, 1, 0}, {0, -1, 0}, {1, 0, 0}, {-1, 0, 0}});
    return receivers;
}

TEST(PathSplitting, KeepsEverySensorsMeanAndLowersItsVariance) {
    const Scene scene(closed_room());
    const Receivers receivers = wall_sensors();
    const LightTracer plain(scene, receivers);
    LightTracer split(scene, receivers);
    // The first vertex reflects 0.7: it goes on as 18 copies of 0.039 each, which do not split
    // again (their flux only falls).
    split.set_split_flux(0.04);

    const int n = 20000;
    const Readings a = trace_rays(plain, receivers, n, 11), b = trace_rays(split, receivers, n, 12);
    for (std::size_t s = 0; s < a.mean.size(); ++s) {
        const double sigma = std::sqrt((a.variance[s] + b.variance[s]) / n);
        EXPECT_NEAR(b.mean[s], a.mean[s], 4 * sigma) << "sensor " << s;
        // The first vertex's own connection keeps its variance; what the 18 copies bring after
        // it has an eighteenth of its own.
        EXPECT_LT(b.variance[s], 0.7 * a.variance[s]) << "sensor " << s;
    }
}

// Asked for more copies than a ray may make, a path goes on as the most it may (kMaxPaths in
// all), its copies split no further, and the readings keep their means.
TEST(PathSplitting, MoreCopiesThanARayMayMakeKeepEverySensorsMean) {
    const Scene scene(closed_room());
    const Receivers receivers = wall_sensors();
    const LightTracer plain(scene, receivers);
    LightTracer split(scene, receivers);
    // 0.7 leaving the first vertex asks for 1.5 kMaxPaths; each copy's next vertex asks for 2.
    split.set_split_flux(0.7 / (1.5 * LightTracer::kMaxPaths));
    const int n = 400;
    const Readings a = trace_rays(plain, receivers, 50 * n, 31),
                   b = trace_rays(split, receivers, n, 32);
    for (std::size_t s = 0; s < a.mean.size(); ++s) {
        const double sigma = std::sqrt(a.variance[s] / (50 * n) + b.variance[s] / n);
        EXPECT_NEAR(b.mean[s], a.mean[s], 4 * sigma) << "sensor " << s;
    }
    // kMaxPaths copies, each tracing what a path from the first vertex on does: less than
    // kMaxPaths whole rays. Copies that split again would trace more.
    EXPECT_GT(b.traced, LightTracer::kMaxPaths * a.traced / 2);
    EXPECT_LT(b.traced, LightTracer::kMaxPaths * a.traced);
}

// A path importance over the whole room (one cell) whose every slot asks for `per_flux` copies
// per unit flux leaving a vertex.
PathImportance learned_everywhere(const Scene& scene, double per_flux) {
    PathImportance importance(scene.lo(), scene.hi(), PathImportance::Settings{1, 1});
    PathImportance::Feedback pass;
    for (uint32_t slot = 0; slot < 6; ++slot) pass.records.push_back({slot, 1.0f, 1.0f, 1.0f});
    pass.moment_sum = 1 / (per_flux * per_flux);
    pass.traced_sum = 1;
    importance.update({&pass}, 1);
    return importance;
}

TEST(PathSplitting, LearnedRouletteAndSplittingKeepEverySensorsMean) {
    const Scene scene(closed_room());
    const Receivers receivers = wall_sensors();
    const LightTracer plain(scene, receivers);
    // 4 / 0.7: the first vertex (0.7 leaving it) goes on as 4 copies, whose next vertices
    // survive with probability 0.7. 0.05: every vertex plays roulette, its survivors carrying
    // at most what the ray was emitted with.
    for (double per_flux : {4 / 0.7, 0.05}) {
        const PathImportance importance = learned_everywhere(scene, per_flux);
        ASSERT_NEAR(importance.copies_per_flux(0), per_flux, 1e-6 * per_flux);
        LightTracer learned(scene, receivers);
        learned.set_importance(&importance);
        const int n = 20000;
        const Readings a = trace_rays(plain, receivers, n, 21),
                       b = trace_rays(learned, receivers, n, 22);
        for (std::size_t s = 0; s < a.mean.size(); ++s) {
            const double sigma = std::sqrt((a.variance[s] + b.variance[s]) / n);
            EXPECT_NEAR(b.mean[s], a.mean[s], 4 * sigma) << "sensor " << s << ", " << per_flux;
        }
        // Surviving 0.7 per vertex, where plain roulette waits until the flux is down to 0.1
        // (measured 0.34x); split into 4 at the first vertex, 1.46x.
        if (per_flux < 1) {
            EXPECT_LT(b.traced, 0.7 * a.traced);
        } else {
            EXPECT_GT(b.traced, 1.2 * a.traced);
        }
    }
}

}  // namespace
}  // namespace fenestra
