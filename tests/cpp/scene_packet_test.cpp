// Packets of rays from one point (camera, sensor), and of rays from their own origins (a batch
// of emitted rays), against the same rays traced one at a time: the same surfaces, distances
// and glass transmittances, lane by lane. And shadow rays (an occlusion query past the glass,
// then the panes alone) against the closest-hit walk through every surface.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "film/feedback_weights.h"
#include "film/tally.h"
#include "math/rng.h"
#include "scene/scene.h"
#include "test_quad.h"
#include "transport/light_tracer.h"

namespace fenestra {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A floor, two stacked panes, a third pane overhead on its own, a blocker and open sky: every
// kind of walk (miss, glass then sky, glass then surface, blocked).
SceneDesc panes(bool with_glass) {
    SceneDesc d;
    const Material glass = with_glass ? Material::glass(1.52, 0.96) : Material::black();
    quad(d, "floor", {-4, -4, 0}, {8, 0, 0}, {0, 8, 0}, Material::diffuse(Rgb(0.3)));
    quad(d, "pane_a", {-1, 2, 0.5}, {2, 0, 0}, {0, 0, 1.5}, glass);
    quad(d, "pane_b", {-1, 2.1, 0.5}, {2, 0, 0}, {0, 0, 1.5}, glass);
    quad(d, "skylight", {-1, -1, 2.5}, {2, 0, 0}, {0, 2, 0}, glass);
    quad(d, "blocker", {2, -1, 0.2}, {0, 2, 0}, {0, 0, 2}, Material::diffuse(Rgb(0.5)));
    return d;
}

std::vector<Vec3> directions(int n, uint64_t seed) {
    Rng rng(seed, 1);
    std::vector<Vec3> dirs;
    for (int k = 0; k < n; ++k) {
        const double z = 1 - 2 * rng.uniform(), phi = 2 * std::acos(-1.0) * rng.uniform();
        const double r = std::sqrt(1 - z * z);
        dirs.push_back({r * std::cos(phi), r * std::sin(phi), z});
    }
    return dirs;
}

TEST(ScenePacket, ThroughGlassMatchesOneRayAtATime) {
    Scene scene(panes(true));
    const Vec3 o{0.1, 0.2, 1.0};
    int glass_then_more = 0;
    for (int n : {Scene::kPacket, 5, 1}) {
        for (uint64_t seed = 0; seed < 200; ++seed) {
            const std::vector<Vec3> dirs = directions(n, seed);
            Scene::ThroughGlass walks[Scene::kPacket];
            scene.trace_through_glass(o, dirs.data(), n, walks);
            for (int k = 0; k < n; ++k) {
                const Scene::ThroughGlass one = scene.trace_through_glass(o, dirs[k], kInf);
                ASSERT_EQ(walks[k].hit.found, one.hit.found);
                EXPECT_NEAR(walks[k].carried, one.carried, 1e-12);
                if (one.carried < 1 && one.carried > 0) ++glass_then_more;
                if (!one.hit.found) continue;
                EXPECT_EQ(walks[k].hit.triangle, one.hit.triangle);
                EXPECT_NEAR(length(walks[k].hit.point - one.hit.point), 0, 1e-5);
            }
        }
    }
    EXPECT_GT(glass_then_more, 100);  // the panes were crossed, not only missed
}

TEST(ScenePacket, ShadowRaysMatchTheWalkThroughEverySurface) {
    for (bool with_glass : {true, false}) {
        Scene scene(panes(with_glass));
        const Vec3 o{0.1, 0.2, 1.0};
        Rng rng(11, 4);
        int clear = 0, through_glass = 0, blocked = 0;
        for (const Vec3 d : directions(4000, 8)) {
            // Segments ending before, between and past the surfaces, and the open sky.
            const double distance = rng.uniform() < 0.2 ? kInf : 4 * rng.uniform();
            const double tfar = distance == kInf ? kInf : distance - scene.epsilon();
            const Scene::ThroughGlass walk = scene.trace_through_glass(o, d, tfar);
            const double expected = walk.hit.found ? 0.0 : walk.carried;
            const double t = scene.transmittance(o, d, distance);
            EXPECT_NEAR(t, expected, 1e-12) << "direction " << d.x << " " << d.y << " " << d.z;
            clear += t == 1;
            through_glass += t > 0 && t < 1;
            blocked += t == 0;
        }
        EXPECT_GT(clear, 500);
        EXPECT_GT(blocked, 500);
        if (with_glass) {
            EXPECT_GT(through_glass, 200);
        }
    }
}

TEST(ScenePacket, ShadowRaysFromOnePointMatchOneRayAtATime) {
    for (bool with_glass : {true, false}) {
        Scene scene(panes(with_glass));
        const Vec3 o{0.1, 0.2, 1.0};
        Rng rng(12, 5);
        int clear = 0, through_glass = 0, blocked = 0;
        for (int n : {Scene::kPacket, 5, 2, 1}) {
            for (uint64_t seed = 0; seed < 200; ++seed) {
                const std::vector<Vec3> dirs = directions(n, seed);
                // Segments ending before, between and past the surfaces, shorter than epsilon
                // (blocked, as for one ray), and the open sky.
                double distances[Scene::kPacket], t[Scene::kPacket];
                for (int k = 0; k < n; ++k) {
                    const double u = rng.uniform();
                    distances[k] =
                        u < 0.2 ? kInf : (u < 0.25 ? 0.5 * scene.epsilon() : 4 * rng.uniform());
                }
                scene.transmittance(o, dirs.data(), distances, n, t);
                for (int k = 0; k < n; ++k) {
                    const double one = scene.transmittance(o, dirs[k], distances[k]);
                    EXPECT_NEAR(t[k], one, 1e-12) << "lane " << k << " of " << n;
                    clear += one == 1;
                    through_glass += one > 0 && one < 1;
                    blocked += one == 0;
                }
            }
        }
        EXPECT_GT(clear, 500);
        EXPECT_GT(blocked, 500);
        if (with_glass) {
            EXPECT_GT(through_glass, 200);
        }
    }
}

TEST(ScenePacket, TransmittanceToSkyMatchesOneRayAtATime) {
    for (bool with_glass : {true, false}) {
        Scene scene(panes(with_glass));
        const Vec3 o{0.1, 0.2, 1.0};
        int clear = 0, blocked = 0;
        for (uint64_t seed = 0; seed < 200; ++seed) {
            const std::vector<Vec3> dirs = directions(Scene::kPacket - seed % 3, seed);
            const int n = static_cast<int>(dirs.size());
            double t[Scene::kPacket];
            scene.transmittance_to_sky(o, dirs.data(), n, t);
            for (int k = 0; k < n; ++k) {
                const double one = scene.transmittance(o, dirs[k], kInf);
                EXPECT_NEAR(t[k], one, 1e-12);
                clear += one == 1;
                blocked += one == 0;
            }
        }
        EXPECT_GT(clear, 100);
        EXPECT_GT(blocked, 100);
    }
}

TEST(ScenePacket, FirstHitsFromTheirOwnOriginsMatchOneRayAtATime) {
    Scene scene(panes(true));
    Rng rng(5, 2);
    int hits = 0, misses = 0;
    for (int n : {Scene::kPacket, 7, 2}) {
        for (uint64_t seed = 0; seed < 200; ++seed) {
            const std::vector<Vec3> dirs = directions(n, seed);
            std::vector<Vec3> origins;
            for (int k = 0; k < n; ++k)
                origins.push_back(
                    {6 * rng.uniform() - 3, 6 * rng.uniform() - 3, 3 * rng.uniform()});
            Hit packet[Scene::kPacket];
            scene.intersect(origins.data(), dirs.data(), n, packet);
            for (int k = 0; k < n; ++k) {
                const Hit one = scene.intersect(origins[k], dirs[k], 0, kInf);
                ASSERT_EQ(packet[k].found, one.found) << "lane " << k;
                if (!one.found) {
                    ++misses;
                    continue;
                }
                ++hits;
                EXPECT_EQ(packet[k].triangle, one.triangle);
                EXPECT_NEAR(packet[k].t, one.t, 1e-5 * one.t);
                EXPECT_NEAR(length(packet[k].point - one.point), 0, 1e-5);
            }
        }
    }
    EXPECT_GT(hits, 1000);
    EXPECT_GT(misses, 1000);
}

TEST(ScenePacket, TracerFirstHitsSkipRejectedRaysAndKeepTheOrder) {
    Scene scene(panes(true));
    const Receivers receivers;
    const LightTracer tracer(scene, receivers);
    Rng rng(9, 3);
    const int n = 6 * Scene::kPacket + 5;
    const std::vector<Vec3> dirs = directions(n, 42);
    std::vector<EmittedRay> rays(n);
    for (int i = 0; i < n; ++i) {
        rays[i].origin = {6 * rng.uniform() - 3, 6 * rng.uniform() - 3, 3 * rng.uniform()};
        rays[i].direction = dirs[i];
        rays[i].flux = i % 3 == 1 ? Rgb(0.0) : Rgb(1.0);  // every third a rejected proposal
    }
    std::vector<Hit> hits(n);
    tracer.first_hits(rays.data(), n, hits.data());
    int compared = 0;
    for (int i = 0; i < n; ++i) {
        if (i % 3 == 1) continue;
        const Hit one = scene.intersect(rays[i].origin, rays[i].direction, 0, kInf);
        ASSERT_EQ(hits[i].found, one.found) << "ray " << i;
        if (!one.found) continue;
        EXPECT_EQ(hits[i].triangle, one.triangle) << "ray " << i;
        ++compared;
    }
    EXPECT_GT(compared, 10) << "too few hits to compare";
    // A batch of one live ray is traced on its own.
    Hit single;
    tracer.first_hits(rays.data(), 1, &single);
    const Hit one = scene.intersect(rays[0].origin, rays[0].direction, 0, kInf);
    ASSERT_EQ(single.found, one.found);
    if (one.found) {
        EXPECT_EQ(single.triangle, one.triangle);
    }
}

// trace() given the first hit from first_hits() follows each ray as it would alone: the same
// random numbers give the same sensor readings (up to the packet's float rounding of t).
TEST(ScenePacket, TracerGivenItsFirstHitsReadsWhatItWouldAlone) {
    Scene scene(panes(true));
    Receivers receivers;
    receivers.sensors =
        Sensors({{0.3, 0.4, 0.01}, {-2, 1, 0.01}, {1, 3, 1}}, {{0, 0, 1}, {0, 0, 1}, {0, -1, 0}});
    const LightTracer tracer(scene, receivers);
    const int n = 4 * Scene::kPacket;
    std::vector<EmittedRay> rays(n);
    Rng draw(4, 2);
    const std::vector<Vec3> dirs = directions(n, 7);
    for (int i = 0; i < n; ++i) {
        rays[i].origin = {6 * draw.uniform() - 3, 6 * draw.uniform() - 3, 3 * draw.uniform()};
        rays[i].direction = dirs[i];
        rays[i].flux = Rgb(1.0);
    }
    std::vector<Hit> hits(n);
    tracer.first_hits(rays.data(), n, hits.data());
    const FeedbackWeights weights(0, receivers.sensors.size());
    PendingSamples given(receivers.sensors.size()), alone(receivers.sensors.size());
    RayScratch scratch(receivers.sensors.size(), false);
    for (int i = 0; i < n; ++i) {
        Rng a(11, i), b(11, i);
        tracer.trace(rays[i], a, scratch, &hits[i]);
        scratch.fold_into(given, weights);
        tracer.trace(rays[i], b, scratch);
        scratch.fold_into(alone, weights);
    }
    EXPECT_GT(given.useful, 10u) << "too few rays reached a sensor to compare";
    EXPECT_EQ(given.useful, alone.useful);
    for (std::size_t s = 0; s < receivers.sensors.size(); ++s)
        EXPECT_NEAR(given.sensor_sum[s], alone.sensor_sum[s], 1e-5 * alone.sensor_sum[s]) << s;
}

// A vertex facing more sensors than a packet holds: its shadow rays go out in several
// packets, and each sensor reads what one ray at a time gives it (clear, through glass or
// blocked), the sensors it does not face nothing.
TEST(ScenePacket, TracerConnectsToMoreSensorsThanAPacketHolds) {
    Scene scene(panes(true));
    std::vector<Vec3> points, normals;
    Rng place(5, 6);
    for (int k = 0; k < 3 * Scene::kPacket + 7; ++k) {
        points.push_back(
            {6 * place.uniform() - 3, 6 * place.uniform() - 3, 0.1 + 2.8 * place.uniform()});
        // Most face down toward the floor, some sideways (another group), a few away.
        normals.push_back(k % 5 == 0 ? Vec3{1, 0, 0}
                                     : (k % 7 == 0 ? Vec3{0, 0, 1} : Vec3{0, 0, -1}));
    }
    // Two seen from the patch below through glass: the stacked panes, the skylight.
    for (const Vec3 p : {Vec3{0, 3, 1.2}, Vec3{0, 0, 2.9}}) {
        points.push_back(p);
        normals.push_back({0, 0, -1});
    }
    Receivers receivers;
    receivers.sensors = Sensors(points, normals);
    const LightTracer tracer(scene, receivers);
    // An emitting patch of the floor, out from under the skylight: its ray leaves for the
    // open sky, so the sensors read its direct light alone.
    EmittedRay ray;
    ray.source = Source::Surface;
    ray.triangle = 0;                                 // the floor's first triangle
    ray.origin = {-3.5, -3.5, 10 * scene.epsilon()};  // lifted off the floor, as emitted
    ray.direction = {0, 0, 1};
    ray.flux = Rgb(2.0);
    RayScratch scratch(points.size(), false);
    PendingSamples samples(points.size());
    Rng rng(3, 1);
    tracer.trace(ray, rng, scratch);
    scratch.fold_into(samples, FeedbackWeights(0, points.size()));
    const Vec3 side{0, 0, 1};
    const double y = (ray.flux / std::acos(-1.0)).luminance();
    int lit = 0, through_glass = 0, unlit = 0;
    for (std::size_t s = 0; s < points.size(); ++s) {
        const Vec3 to_s = points[s] - ray.origin;
        const double proj_x = dot(side, to_s), proj_s = -dot(normals[s], to_s);
        double expected = 0;
        if (proj_x > 0 && proj_s > 0) {
            const double dist2 = dot(to_s, to_s), dist = std::sqrt(dist2);
            const double t = scene.transmittance(ray.origin, to_s / dist, dist);
            expected = y * t * proj_x * proj_s / (dist2 * dist2);
            through_glass += t > 0 && t < 1;
        }
        EXPECT_NEAR(samples.sensor_sum[s], expected, 1e-12 * expected) << "sensor " << s;
        (expected > 0 ? lit : unlit) += 1;
    }
    EXPECT_GT(lit, Scene::kPacket);  // more than one packet's worth
    EXPECT_GT(unlit, 3);             // facing away or blocked
    EXPECT_GE(through_glass, 2);
}

}  // namespace
}  // namespace fenestra
