#pragma once
// A progressive render: passes of forward rays on all cores, plus the light gathered from the
// receiving side, accumulated into the film and the sensors. Results can be read while a
// pass runs in another thread; snapshot() reads several of one moment.
#include <tbb/task_arena.h>

#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "emission/emission_strategy.h"
#include "emission/light_sources.h"
#include "film/feedback_weights.h"
#include "film/tally.h"
#include "io/image_output.h"
#include "scene/scene.h"
#include "transport/direct_light.h"
#include "transport/light_tracer.h"
#include "transport/receivers.h"

namespace fenestra {

struct SessionOptions {
    std::string emission = "uniform";
    std::optional<double> defensive;
    uint64_t seed = 0;
    int threads = 0;  // 0: all cores
    uint64_t rays_per_pass = 1 << 16;
    int sky_samples = 1024;  // sky directions per sensor per direct pass
    int direct_passes = 64;  // passes that also gather direct light, then it is done
    bool guiding = false;    // learn where diffuse bounces should go (BounceGuide)
    // Learn which paths to end and which to split (PathImportance), guided or not.
    bool learned_roulette = true;
    // The scene's glass panes (at most kMaxGlassPanes triangles) as openings: where no face
    // is tagged a portal the portal strategies emit through them, and under `uniform` and
    // `adaptive`, tagged or not, a path's first diffuse bounce, if it has met no glass yet,
    // aims in part at them (PortalBounce), as bounces outside aim at marked portals.
    bool aim_at_glass = true;
};

struct SessionStats {
    int passes = 0;
    uint64_t rays_emitted = 0, rays_traced = 0;
    double seconds = 0, rays_per_second = 0, useful_fraction = 0;
    int threads = 0;
    std::string emission;
    std::vector<double> useful_fraction_per_pass;
    std::vector<std::string> warnings;
    std::vector<std::pair<std::string, double>> emission_state;  // what the strategy learned
};

// The film's estimates and the session's figures read together, under one lock: a reader
// beside run() gets an image, its error, its ray entries and the pass count of the same passes.
struct SessionSnapshot {
    FrameImage frame;
    std::vector<float> luminance_error, ray_entries;
    SessionStats stats;
};

class Session {
  public:
    Session(const SceneDesc& scene, std::optional<Camera> camera, std::optional<Sensors> sensors,
            SessionOptions options);
    ~Session();

    // Blocking. Runs until `passes` more passes are done or `seconds` have passed (either may
    // be unset, < 0; with neither, one pass), or until cancel(). A pass interrupted by cancel
    // or by the time limit is discarded, so a time shorter than a pass gives none. Returns
    // false when cancelled.
    bool run(int passes, double seconds);
    // Thread-safe: the run under way, or the next one if none is (a cancel just before run()
    // starts is not lost), returns within a fraction of a second.
    void cancel() { cancel_requested_ = true; }
    // Starts the render over, with a new camera when given (the viewport after a view change),
    // keeping the traced scene and what the emission strategy and the bounce guide learned.
    // Not during run().
    void restart(std::optional<Camera> camera);

    int width() const { return receivers_.camera ? receivers_.camera->width : 0; }
    int height() const { return receivers_.camera ? receivers_.camera->height : 0; }
    std::size_t sensor_count() const { return receivers_.sensors.size(); }
    FrameImage frame() const;                    // absolute cd/m²
    std::vector<float> luminance_error() const;  // standard error of Y per pixel
    std::vector<double> illuminance() const;     // lux per sensor
    std::vector<double> illuminance_error() const;
    // Per pixel, the fraction of emitted rays whose first diffuse vertex it sees: where rays
    // enter the visible scene (a count of rays, not weighted by what they carry).
    std::vector<float> ray_entries() const;
    SessionStats stats() const;
    SessionSnapshot snapshot() const;  // frame(), luminance_error(), ray_entries(), stats()

    // Benchmarks only: records every ray the passes trace, one vector per thread slot.
    void record_rays(std::vector<std::vector<RayRecord>>* log);

  private:
    // What the tracer's bounces outside aim at; null for none.
    const Portals* aimed_at() const {
        return openings_ && !openings_->empty() ? openings_.get() : nullptr;
    }
    bool run_pass(const std::function<bool()>& stop);
    void trace_forward(uint64_t n, uint64_t pass_seed, bool learns, bool learns_importance,
                       std::atomic<bool>& aborted, const std::function<bool()>& stop);
    void gather_direct_light(uint64_t pass_seed, std::atomic<bool>& aborted,
                             const std::function<bool()>& stop);
    void discard_pass();
    // Empty sums sized for the current receivers, and empty chunk buffers.
    void reset_results();
    // Whether the feedback weights are to be made again from the estimates after this pass.
    bool weights_due() const;
    double pass_weight() const;  // the next pass's samples' weight in the film
    // The feedback weights from the current estimates; the caller holds results_mutex_ and
    // runs in arena_.
    void make_feedback_weights();
    // The flux above which paths split (LightTracer::set_split_flux), from the last pass.
    void update_split_flux();
    // The current estimates; the caller holds results_mutex_.
    Rgb pixel_mean(std::size_t p) const;
    // The frame and the luminance error, either may be null, in one pass over the film;
    // the caller holds results_mutex_.
    void read_film(FrameImage* frame, std::vector<float>* luminance_error) const;
    // ray_entries() and stats(); the caller holds results_mutex_.
    std::vector<float> ray_entries_locked() const;
    SessionStats stats_locked() const;
    // Forward plus direct light at sensor s: mean and standard error.
    Estimate sensor_estimate(std::size_t s) const;

    SceneDesc desc_;
    SessionOptions options_;
    Scene scene_;
    Receivers receivers_;
    LightSources sources_;
    // openings_for the emission; before strategy_ and tracer_, which keep it (PortalBounce
    // by reference).
    std::shared_ptr<const Portals> openings_;
    std::unique_ptr<EmissionStrategy> strategy_;
    std::optional<BounceGuide> guide_;
    std::optional<PathImportance> importance_;
    LightTracer tracer_;
    DirectLight direct_light_;
    tbb::task_arena arena_;

    // Per-chunk staging for the pass under way; a chunk is a fixed share of the rays with its
    // own random stream, so results depend on the seed and thread count only.
    std::vector<PendingSamples> chunk_samples_;
    std::vector<RayScratch> chunk_scratch_;
    std::vector<std::vector<BounceGuide::Record>> chunk_guide_records_;
    std::vector<PathImportance::Feedback> chunk_importance_;
    // One ray's feedback for the emission strategy, given to it after the pass.
    struct RayFeedback {
        uint32_t cell;
        float first_part_probability;
        std::array<uint32_t, 2> second_cells;
        RayOutcome outcome;
    };
    std::vector<std::vector<RayFeedback>> chunk_feedback_;
    std::vector<std::vector<double>> chunk_useful_flux_;  // emitted flux of the rays that reached
                                                          // a receiver, for the split flux
    FeedbackWeights feedback_weights_;
    uint64_t weights_rays_ = 0;  // rays_ when feedback_weights_ were last made
    // What they are made from, kept between passes: a large film's fresh pages cost more
    // than the pass over it.
    struct WeightInputs {
        std::vector<double> luminance, illuminance, luminance_variance, illuminance_variance;
    } weight_inputs_;
    // A pass's direct light: at the sensors, and per image row at the pixels that see light.
    PendingSamples direct_stage_;
    std::vector<std::vector<PendingSamples::Pixel>> direct_rows_;

    mutable std::mutex results_mutex_;
    Tally forward_, direct_;  // forward rays; direct light (one sample per pass)
    uint64_t rays_ = 0;
    SampleCount forward_count_;  // the film's forward rays, weighted by pass_weight()
    int direct_samples_ = 0;
    int passes_ = 0;
    double seconds_ = 0;  // of finished runs
    std::optional<std::chrono::steady_clock::time_point> run_start_;
    std::vector<double> useful_per_pass_;
    std::vector<std::string> warnings_;
    std::atomic<bool> cancel_requested_{false};
};

}  // namespace fenestra
