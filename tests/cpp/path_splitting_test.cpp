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
};

Readings trace_rays(const LightTracer& tracer, const Receivers& receivers, int n, uint64_t seed) {
    const std::size_t sensors = receivers.sensors.size();
    Tally tally(0, sensors);
    RayScratch scratch(sensors, false);
    const FeedbackWeights weights(0, sensors);
    Rng rng(seed, 1);
    for (int i = 0; i < n; ++i) {
        EmittedRay ray;  // isotropic from a point near the middle of the room
        ray.origin = {1.7, 2.2, 1.4};
        const Vec3 d = sample_disk(rng);
        const double z = 2 * rng.uniform() - 1, r = std::sqrt(1 - z * z) / std::hypot(d.x, d.y);
        ray.direction = {d.x * r, d.y * r, z};
        ray.flux = Rgb(1.0);
        tracer.trace(ray, rng, scratch);
        scratch.fold_into(tally, weights);
    }
    Readings out;
    for (std::size_t s = 0; s < sensors; ++s) {
        const double m = tally.sensor_sum[s] / n;
        out.mean.push_back(m);
        out.variance.push_back(tally.sensor_sq[s] / n - m * m);
    }
    return out;
}

TEST(PathSplitting, KeepsEverySensorsMeanAndLowersItsVariance) {
    const Scene scene(closed_room());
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
    const LightTracer plain(scene, receivers);
    LightTracer split(scene, receivers);
    // The first vertex reflects 0.7: it goes on as 16 copies of 0.044 each, which do not split
    // again (their flux only falls).
    split.set_split_flux(0.04);

    const int n = 20000;
    const Readings a = trace_rays(plain, receivers, n, 11), b = trace_rays(split, receivers, n, 12);
    for (std::size_t s = 0; s < a.mean.size(); ++s) {
        const double sigma = std::sqrt((a.variance[s] + b.variance[s]) / n);
        EXPECT_NEAR(b.mean[s], a.mean[s], 4 * sigma) << "sensor " << s;
        // The first vertex's own connection keeps its variance; what the 16 copies bring after
        // it has a sixteenth of its own (measured: 0.55x in all).
        EXPECT_LT(b.variance[s], 0.7 * a.variance[s]) << "sensor " << s;
    }
}

}  // namespace
}  // namespace fenestra
