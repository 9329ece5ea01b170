// Forward-ray throughput of the engine against raw Embree on the same rays and threads.
//
// Sessions with the same seed trace identical rays: one records every ray it casts, the others
// are timed. The recorded rays are replayed through rtcIntersect1 / rtcOccluded1 alone, on a
// task arena of the same size, each replay right after a timed session. The ratio of the two rates
// is what the engine's shading, sampling, connections and film cost on top of tracing.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include "io/scene_file.h"
#include "session/session.h"

using namespace fenestra;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

double replay(RTCScene scene, const std::vector<RayRecord>& rays, int threads) {
    tbb::task_arena arena(threads);
    auto start = Clock::now();
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), 4096), [&](auto range) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            for (std::size_t i = range.begin(); i != range.end(); ++i) {
                const RayRecord& r = rays[i];
                RTCRayHit rh{};
                rh.ray.org_x = r.origin[0];
                rh.ray.org_y = r.origin[1];
                rh.ray.org_z = r.origin[2];
                rh.ray.dir_x = r.direction[0];
                rh.ray.dir_y = r.direction[1];
                rh.ray.dir_z = r.direction[2];
                rh.ray.tnear = r.tnear;
                rh.ray.tfar = r.tfar;
                rh.ray.mask = r.mask;
                rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                if (r.occlusion)
                    rtcOccluded1(scene, &ctx, &rh.ray);
                else
                    rtcIntersect1(scene, &ctx, &rh);
            }
        });
    });
    return seconds_since(start);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(
            stderr,
            "usage: %s SCENE.fenestra.json [threads] [passes] [rays_per_pass] [direct_passes]\n",
            argv[0]);
        return 2;
    }
    SceneDesc desc = load_scene(argv[1]);
    SessionOptions options;
    options.threads = argc > 2 ? std::stoi(argv[2]) : 0;
    const int passes = argc > 3 ? std::stoi(argv[3]) : 20;
    options.rays_per_pass = argc > 4 ? std::stoull(argv[4]) : (1u << 17);
    // Direct light every pass by default; fewer passes isolate the forward rays.
    options.direct_passes = argc > 5 ? std::stoi(argv[5]) : passes;

    Session recorded(desc, std::nullopt, std::nullopt, options);
    std::vector<std::vector<RayRecord>> log;
    recorded.record_rays(&log);
    recorded.run(passes, -1);
    recorded.record_rays(nullptr);
    std::vector<RayRecord> rays;
    for (auto& slot : log) rays.insert(rays.end(), slot.begin(), slot.end());
    std::size_t occlusion = 0;
    for (const RayRecord& r : rays) occlusion += r.occlusion;
    Scene raw_scene(desc);

    // On a shared machine the least disturbed of several runs is the fairest figure; engine
    // and raw runs alternate, so that both see the same spells of load from other work.
    const int repeats = 9;
    double engine_seconds = 1e300, raw_seconds = 1e300;
    std::string pair_ratios;  // raw / engine of each alternation: how much the load moved it
    SessionStats engine_stats;
    for (int k = 0; k < repeats; ++k) {
        Session timed(desc, std::nullopt, std::nullopt, options);
        auto start = Clock::now();
        timed.run(passes, -1);
        const double engine = seconds_since(start);
        engine_stats = timed.stats();
        const double raw = replay(raw_scene.embree_scene(), rays, engine_stats.threads);
        engine_seconds = std::min(engine_seconds, engine);
        raw_seconds = std::min(raw_seconds, raw);
        pair_ratios += (k ? ", " : "") + std::to_string(raw / engine);
    }
    const int threads = engine_stats.threads;

    const double engine_rate = rays.size() / engine_seconds, raw_rate = rays.size() / raw_seconds;
    std::printf(
        "{\"scene\": \"%s\", \"threads\": %d, \"passes\": %d, \"rays_emitted\": %llu, "
        "\"rays_traced\": %zu, \"occlusion_rays\": %zu, \"engine_seconds\": %.4f, "
        "\"raw_seconds\": %.4f, \"engine_rays_per_second\": %.4g, \"raw_rays_per_second\": %.4g, "
        "\"ratio\": %.4f, \"pair_ratios\": [%s]}\n",
        argv[1], threads, passes, static_cast<unsigned long long>(engine_stats.rays_emitted),
        rays.size(), occlusion, engine_seconds, raw_seconds, engine_rate, raw_rate,
        engine_rate / raw_rate, pair_ratios.c_str());
    return 0;
}
