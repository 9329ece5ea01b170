#include "session/session.h"

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <stdexcept>

#include "emission/emission_factory.h"

namespace fenestra {
namespace {

// How often, in rays or pixels, workers look at the stop flag: well under 0.2 s of work.
constexpr int kStopCheckInterval = 64;
// And in rays traced: a split ray's paths can trace many (up to LightTracer::kMaxPaths paths).
constexpr uint64_t kStopCheckTraced = 1 << 14;
// A path that reaches a receiver splits when it carries more than this many times the median
// flux that last pass's useful rays were emitted with (LightTracer::set_split_flux). Rays of
// `uniform` all carry about the same, so only a mixture's heavy rays split.
constexpr double kSplitAboveMedian = 4;

// Chunks per thread, so that the others take over the rest of a pass when the host holds one
// thread back (with a chunk per thread, the pass waited for it: 4% slower beside another
// process on a 2-core machine), and the threads end a pass close together (8 read ~1% faster
// than 4 on the daylit room's forward rays, 16 no faster than 8).
constexpr int kChunksPerThread = 8;
// A learning strategy's first passes draw from a density that has not found the light yet,
// and their rays through it are heavy (inner room, `adaptive`: passes 1-9 held 14-60% of a
// seed's Σ y² in the region): pass k weighs min(1, (k + 1) / kWarmUpPasses) in the film.
// Fixed in advance, the weights keep the film unbiased.
constexpr int kWarmUpPasses = 16;

Receivers make_receivers(const Scene& scene, std::optional<Camera> camera,
                         std::optional<Sensors> sensors) {
    Receivers r;
    r.camera = std::move(camera);
    if (sensors) {
        r.sensors = std::move(*sensors);
        // Sensors usually sit on a surface; lift them so their rays do not find it.
        for (std::size_t s = 0; s < r.sensors.size(); ++s)
            r.sensors.points[s] += r.sensors.normals[s] * (4 * scene.epsilon());
    }
    return r;
}

// More threads than the machine runs at once would only be arena slots TBB leaves empty (and
// it warns on stderr): the arena gets the cores, and the session says so.
int arena_threads(int threads) {
    if (threads < 0) throw std::invalid_argument("threads must be >= 0 (0: all cores)");
    return threads == 0 ? tbb::task_arena::automatic
                        : std::min(threads, tbb::info::default_concurrency());
}

using Clock = std::chrono::steady_clock;

}  // namespace

Session::Session(const SceneDesc& scene, std::optional<Camera> camera,
                 std::optional<Sensors> sensors, SessionOptions options)
    : desc_(scene),
      options_(std::move(options)),
      scene_(desc_),
      receivers_(make_receivers(scene_, camera ? camera : desc_.camera,
                                sensors ? sensors : desc_.sensors)),
      sources_(scene_, desc_.sky, desc_.sun),
      openings_(openings_for(options_.emission, scene_, options_.aim_at_glass)),
      strategy_(make_emission(options_.emission, sources_, options_.defensive, openings_)),
      guide_(options_.guiding ? std::optional<BounceGuide>(std::in_place, scene_.lo(), scene_.hi(),
                                                           BounceGuide::Settings{})
                              : std::nullopt),
      importance_(options_.learned_roulette
                      ? std::optional<PathImportance>(std::in_place, scene_.lo(), scene_.hi(),
                                                      PathImportance::Settings{})
                      : std::nullopt),
      tracer_(scene_, receivers_, guide_ ? &*guide_ : nullptr, aimed_at()),
      direct_light_(sources_, receivers_, options_.sky_samples),
      arena_(arena_threads(options_.threads)),
      feedback_weights_(0, 0) {  // sized, like the film, by reset_results()
    if (options_.rays_per_pass == 0) throw std::invalid_argument("rays_per_pass must be positive");
    if (options_.sky_samples <= 0) throw std::invalid_argument("sky_samples must be positive");
    if (options_.direct_passes <= 0) throw std::invalid_argument("direct_passes must be positive");
    if (!receivers_.camera && receivers_.sensors.size() == 0)
        throw std::invalid_argument("session needs a camera or sensors to measure with");
    warnings_ = desc_.warnings;
    if (options_.threads > arena_.max_concurrency())
        warnings_.push_back("threads=" + std::to_string(options_.threads) + ": this machine runs " +
                            std::to_string(arena_.max_concurrency()) +
                            " at once, so the session uses that many");
    if (sources_.total_flux() <= 0)
        warnings_.push_back("scene has no light: no sky, no sun and no emitting surface");
    if (importance_) tracer_.set_importance(&*importance_);
    // On a tagged scene the glass never stands in; only the portal strategies aim at the tags.
    if (options_.aim_at_glass && !aimed_at() && !glass_can_be_portals(scene_))
        warnings_.push_back(
            "aim_at_glass: the scene's glass has more than " + std::to_string(kMaxGlassPanes) +
            " triangles; " +
            (has_portal_faces(scene_)
                 ? "bounces outside are not aimed at it (emission 'portal' or "
                   "'portal+adaptive' aims them at the tagged portals)"
                 : "it does not stand in for portals (tag the windows as portals instead)"));
    reset_results();
}

Session::~Session() = default;

void Session::restart(std::optional<Camera> camera) {
    std::lock_guard<std::mutex> lock(results_mutex_);
    if (run_start_) throw std::logic_error("restart() while run() is under way: cancel it first");
    if (camera) receivers_.camera = std::move(camera);
    reset_results();
}

// The chunks' buffers too: a restarted session must repeat a fresh one.
void Session::reset_results() {
    const std::size_t pixels = receivers_.pixel_count(), sensors_n = receivers_.sensors.size();
    const int chunks = kChunksPerThread * arena_.max_concurrency();
    if (forward_.pixel_sq.size() == pixels && forward_.sensor_sum.size() == sensors_n) {
        // The same film (a new view): zeroed in place. A restart at 1920 x 1080 took
        // 235-376 ms rebuilding the film-sized buffers; zeroing them, 7-9 ms.
        forward_.clear();
        direct_.clear();
        feedback_weights_.clear();
    } else {
        // Fresh buffers: assigned into, the old ones kept their capacity (a session shrunk
        // from 1920 x 1080 to 320 x 240 held ~400 MB more than a fresh one).
        forward_ = Tally(pixels, sensors_n);
        direct_ = Tally(pixels, sensors_n);
        feedback_weights_ = FeedbackWeights(pixels, sensors_n);
        weight_inputs_ = WeightInputs{};
    }
    // Empty between passes (drained, or cleared by a discarded pass): cleared again, keeping
    // the lists' capacity from view to view.
    if (chunk_samples_.size() == std::size_t(chunks) &&
        direct_stage_.sensor_sum.size() == sensors_n) {
        for (PendingSamples& p : chunk_samples_) p.clear();
        direct_stage_.clear();
    } else {
        chunk_samples_.assign(chunks, PendingSamples(sensors_n));
        direct_stage_ = PendingSamples(sensors_n);
    }
    chunk_scratch_.assign(chunks, RayScratch(sensors_n, options_.guiding || importance_));
    chunk_guide_records_.assign(chunks, {});
    chunk_importance_.assign(chunks, {});
    chunk_feedback_.assign(chunks, {});
    chunk_useful_flux_.assign(chunks, {});
    direct_rows_.assign(height(), {});
    rays_ = weights_rays_ = 0;
    forward_count_ = {};
    direct_samples_ = passes_ = 0;
    seconds_ = 0;
    useful_per_pass_.clear();
}

bool Session::run(int passes, double seconds) {
    const auto start = Clock::now();
    {
        std::lock_guard<std::mutex> lock(results_mutex_);
        run_start_ = start;
    }
    const bool timed = seconds >= 0;
    if (passes < 0 && !timed) passes = 1;
    auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
    // However run() ends, an exception too: the session is not left running (restart() would
    // refuse it for good).
    auto end_run = [&] {
        std::lock_guard<std::mutex> lock(results_mutex_);
        seconds_ += elapsed();
        run_start_.reset();
    };
    int done = 0;
    bool cancelled = false;
    try {
        while (passes < 0 || done < passes) {
            if (timed && elapsed() >= seconds) break;
            // At the deadline the pass under way is abandoned, this run's first too: finished,
            // a pass of 2^25 rays held a 1 s budget to 134 s.
            auto stop = [&] { return cancel_requested_.load() || (timed && elapsed() >= seconds); };
            if (!run_pass(stop)) {
                cancelled = cancel_requested_.load();
                break;
            }
            ++done;
        }
    } catch (...) {
        end_run();
        throw;
    }
    // A cancel is consumed by the run it stopped (or that started after it).
    cancelled = cancel_requested_.exchange(false) || cancelled;
    end_run();
    return !cancelled;
}

// The pass's forward rays, chunk by chunk, into the chunks' buffers; `aborted` once stopped.
void Session::trace_forward(uint64_t n, uint64_t pass_seed, bool learns, bool learns_importance,
                            std::atomic<bool>& aborted, const std::function<bool()>& stop) {
    const int chunks = static_cast<int>(chunk_samples_.size());
    arena_.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<int>(0, chunks, 1),
            [&](const tbb::blocked_range<int>& range) {
                for (int c = range.begin(); c != range.end(); ++c) {
                    PendingSamples& samples = chunk_samples_[c];  // empty: drained or cleared
                    RayScratch& scratch = chunk_scratch_[c];
                    std::vector<BounceGuide::Record>* records =
                        guide_ ? &chunk_guide_records_[c] : nullptr;
                    PathImportance::Feedback* importance =
                        importance_ ? &chunk_importance_[c] : nullptr;
                    std::vector<RayFeedback>& feedback = chunk_feedback_[c];
                    std::vector<double>& useful_flux = chunk_useful_flux_[c];
                    std::vector<EmittedRay> batch(strategy_->batch_size());
                    std::vector<Hit> first_hits(batch.size());
                    Rng rng(pass_seed, static_cast<uint64_t>(c));
                    const uint64_t end = n * (c + 1) / chunks;
                    uint64_t next_check = 0, next_traced_check = kStopCheckTraced;
                    auto stopped = [&] {
                        if (aborted || stop()) aborted = true;
                        return aborted.load();
                    };
                    for (uint64_t i = n * c / chunks; i < end; i += batch.size()) {
                        if (i >= next_check) {
                            if (stopped()) return;
                            next_check = i + kStopCheckInterval;
                        }
                        const int m = static_cast<int>(std::min<uint64_t>(batch.size(), end - i));
                        strategy_->sample_batch(rng, batch.data(), m);
                        tracer_.first_hits(batch.data(), m, first_hits.data());
                        for (int k = 0; k < m; ++k) {
                            const EmittedRay& ray = batch[k];
                            // Most daylight rays leave the scene at once (or were rejected):
                            // they add nothing and draw nothing, so tracing them is skipped.
                            if (ray.source != Source::Surface &&
                                (ray.flux.is_black() || !first_hits[k].found)) {
                                if (!ray.flux.is_black()) {
                                    ++samples.traced;  // its first segment
                                    if (learns_importance) importance->traced_sum += 1;
                                }
                                if (learns)
                                    feedback.push_back({ray.cell,
                                                        ray.first_part_probability,
                                                        ray.second_cells,
                                                        {0.0, 0.0, ray.flux.is_black() ? 0 : 1}});
                                continue;
                            }
                            tracer_.trace(ray, rng, scratch, &first_hits[k]);
                            const int traced = scratch.traced();
                            samples.traced += traced;
                            const uint64_t useful_before = samples.useful;
                            const double sum_sq =
                                scratch.fold_into(samples, feedback_weights_, records, importance);
                            const double g_over_p = ray.flux_luminance();
                            if (samples.useful > useful_before) useful_flux.push_back(g_over_p);
                            if (learns)
                                feedback.push_back(
                                    {ray.cell,
                                     ray.first_part_probability,
                                     ray.second_cells,
                                     {g_over_p > 0 ? sum_sq / (g_over_p * g_over_p) : 0.0, sum_sq,
                                      traced}});
                            if (samples.traced >= next_traced_check) {
                                if (stopped()) return;
                                next_traced_check = samples.traced + kStopCheckTraced;
                            }
                        }
                    }
                }
            },
            tbb::simple_partitioner());
    });
}

// The pass's direct light at the receivers, into the rows and the stage (empty here). Most
// pixels see no sky, sun or emitter: only the others are kept, by row, and added in row
// order. Every sensor is written.
void Session::gather_direct_light(uint64_t pass_seed, std::atomic<bool>& aborted,
                                  const std::function<bool()>& stop) {
    const uint64_t direct_seed = mix_seed(pass_seed, 0xD1EC7);
    const int w = width(), h = height();
    arena_.execute([&] {
        tbb::parallel_for(0, h, [&](int y) {
            if (aborted || stop()) {
                aborted = true;
                return;
            }
            for (int x0 = 0; x0 < w; x0 += Scene::kPacket) {
                const int n = std::min(Scene::kPacket, w - x0);
                Rgb values[Scene::kPacket];
                direct_light_.camera_samples(x0, y, n, direct_seed, values);
                for (int k = 0; k < n; ++k) {
                    const Rgb v = values[k];
                    if (v.r == 0 && v.g == 0 && v.b == 0) continue;
                    direct_rows_[y].push_back(
                        PendingSamples::sample(static_cast<uint32_t>(y * w + x0 + k), v, false));
                }
            }
        });
        tbb::parallel_for(std::size_t(0), sensor_count(), [&](std::size_t s) {
            if (aborted || stop()) {
                aborted = true;
                return;
            }
            Rng rng(direct_seed, (1ULL << 40) + s);
            double e = direct_light_.sensor_sample(s, rng);
            direct_stage_.sensor_sum[s] = e;
            direct_stage_.sensor_sq[s] = e * e;
        });
    });
}

// A discarded pass leaves the chunks' buffers and the direct stage empty, as a finished one
// does: the next pass relies on it.
void Session::discard_pass() {
    for (PendingSamples& p : chunk_samples_) p.clear();
    direct_stage_.clear();
    for (auto& row : direct_rows_) row.clear();
    for (auto& r : chunk_guide_records_) r.clear();
    for (auto& f : chunk_importance_) f.clear();
    for (auto& f : chunk_feedback_) f.clear();
    for (auto& f : chunk_useful_flux_) f.clear();
}

bool Session::run_pass(const std::function<bool()>& stop) {
    const uint64_t n = sources_.total_flux() > 0 ? options_.rays_per_pass : 0;
    const uint64_t pass_seed = mix_seed(options_.seed, static_cast<uint64_t>(passes_));
    const double weight = pass_weight();
    // Every ray, zero or not: learned means count the rays that missed. None before there
    // are weights: its zeros would only dilute them.
    const bool learns = strategy_->learns() && feedback_weights_.ready;
    const bool learns_importance = importance_ && feedback_weights_.ready;
    const bool gather_direct = direct_samples_ < options_.direct_passes;
    std::atomic<bool> aborted{false};
    try {
        trace_forward(n, pass_seed, learns, learns_importance, aborted, stop);
        if (!aborted && gather_direct) gather_direct_light(pass_seed, aborted, stop);
    } catch (...) {  // out of memory in a chunk: part of its rays' samples are there
        discard_pass();
        throw;
    }
    if (aborted) {
        discard_pass();
        return false;
    }

    std::lock_guard<std::mutex> lock(results_mutex_);
    uint64_t useful = 0;
    for (const PendingSamples& p : chunk_samples_) useful += p.useful;
    rays_ += n;
    forward_count_.add(static_cast<double>(n), weight);
    ++passes_;
    useful_per_pass_.push_back(n ? static_cast<double>(useful) / n : 0.0);
    // Each update below reads its own chunk buffers and writes its own state, in chunk order
    // (the same sums whatever the scheduling): run side by side, so that the serial work
    // between passes does not hold the other threads idle.
    arena_.execute([&] {
        tbb::task_group updates;
        updates.run([&] {
            for (PendingSamples& p : chunk_samples_) forward_.drain(p, weight);
            if (gather_direct) {
                for (auto& row : direct_rows_) {
                    direct_.add(row);
                    row.clear();
                }
                direct_.drain(direct_stage_);
                ++direct_samples_;
            }
            if ((strategy_->learns() || guide_ || importance_) && weights_due())
                make_feedback_weights();
        });
        updates.run([&] {
            for (auto& chunk : chunk_feedback_) {
                EmittedRay ray;
                for (const RayFeedback& f : chunk) {
                    ray.cell = f.cell;
                    ray.first_part_probability = f.first_part_probability;
                    ray.second_cells = f.second_cells;
                    strategy_->feedback(ray, f.outcome);
                }
                chunk.clear();
            }
            strategy_->end_pass();
        });
        updates.run([&] { update_split_flux(); });
        if (guide_)
            updates.run([&] {
                std::vector<const std::vector<BounceGuide::Record>*> records;
                for (const auto& r : chunk_guide_records_) records.push_back(&r);
                guide_->update(records);
                for (auto& r : chunk_guide_records_) r.clear();
            });
        if (importance_)
            updates.run([&] {
                std::vector<const PathImportance::Feedback*> feedback;
                for (const auto& f : chunk_importance_) feedback.push_back(&f);
                // Only passes whose rays had weights to measure by say what a ray adds.
                if (learns_importance) importance_->update(feedback, static_cast<double>(n));
                for (auto& f : chunk_importance_) f.clear();
            });
        updates.wait();
    });
    return true;
}

void Session::make_feedback_weights() {
    weights_rays_ = rays_;
    WeightInputs& in = weight_inputs_;
    in.luminance.resize(receivers_.pixel_count());
    in.illuminance.resize(sensor_count());
    // What the forward rays can change: the variance of one ray's sample.
    in.luminance_variance.resize(in.luminance.size());
    in.illuminance_variance.resize(in.illuminance.size());
    // On the threads the other updates leave free (run_pass calls this in the arena).
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, in.luminance.size(), 8192),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t p = range.begin(); p != range.end(); ++p) {
                              in.luminance[p] = pixel_mean(p).luminance();
                              in.luminance_variance[p] =
                                  variance_per_sample(forward_.pixel_sums(p), forward_count_);
                          }
                      });
    for (std::size_t s = 0; s < in.illuminance.size(); ++s) {
        in.illuminance[s] = sensor_estimate(s).mean;
        in.illuminance_variance[s] = variance_per_sample(forward_.sensor_sums(s), forward_count_);
    }
    feedback_weights_.set_relative(in.luminance, in.illuminance, in.luminance_variance,
                                   in.illuminance_variance);
}

double Session::pass_weight() const {
    if (!strategy_->learns()) return 1.0;
    return std::min(1.0, (passes_ + 1.0) / kWarmUpPasses);
}

bool Session::weights_due() const {
    // Making them is a pass over the film, ~13 ns a pixel against ~160 ns an emitted ray (one
    // thread, daylit room): made again once the rays since cover the receivers twice, which
    // keeps it to a few percent of their time, or have grown by an eighth (a large film, whose
    // estimates still move); not after passes that emitted nothing (a scene without light).
    const uint64_t since = rays_ - weights_rays_;
    const uint64_t receivers = receivers_.pixel_count() + sensor_count();
    return since > 0 && (since >= 2 * receivers || 8 * since >= weights_rays_);
}

void Session::update_split_flux() {
    std::vector<double> flux;
    for (auto& chunk : chunk_useful_flux_) {
        flux.insert(flux.end(), chunk.begin(), chunk.end());
        chunk.clear();
    }
    if (flux.empty()) return;  // nothing to measure by: the last value stands
    auto median = flux.begin() + flux.size() / 2;
    std::nth_element(flux.begin(), median, flux.end());
    tracer_.set_split_flux(kSplitAboveMedian * *median);
}

FrameImage Session::frame() const {
    std::lock_guard<std::mutex> lock(results_mutex_);
    FrameImage f;
    read_film(&f, nullptr);
    return f;
}

void Session::read_film(FrameImage* f, std::vector<float>* err) const {
    const std::size_t pixels = receivers_.pixel_count();
    if (f) {
        f->width = width();
        f->height = height();
        f->rgb.resize(3 * pixels);
        f->luminance.resize(pixels);
    }
    if (err) err->resize(pixels);
    // One root per pixel and no division for the error: viewers and the command line ask for
    // it after every pass, and with three roots and six divisions it cost a fifth of a pass's
    // time on the daylit room.
    const double inv_forward = forward_count_.weight > 0 ? 1.0 / forward_count_.weight : 0.0,
                 inv_direct = direct_samples_ ? 1.0 / direct_samples_ : 0.0;
    for (std::size_t p = 0; p < pixels; ++p) {
        if (f) {
            const Rgb v = pixel_mean(p);
            f->rgb[3 * p] = static_cast<float>(v.r);
            f->rgb[3 * p + 1] = static_cast<float>(v.g);
            f->rgb[3 * p + 2] = static_cast<float>(v.b);
            f->luminance[p] = static_cast<float>(v.luminance());
        }
        if (err)
            (*err)[p] = static_cast<float>(std::sqrt(
                variance_of_mean(forward_.pixel_sums(p), inv_forward, forward_count_.weight_sq) +
                variance_of_mean(direct_.pixel_sums(p), inv_direct, direct_samples_)));
    }
}

Rgb Session::pixel_mean(std::size_t p) const {
    const double fwd = forward_count_.weight > 0 ? 1.0 / forward_count_.weight : 0.0,
                 dir = direct_samples_ ? 1.0 / direct_samples_ : 0.0;
    return forward_.pixel(p) * fwd + direct_.pixel(p) * dir;
}

Estimate Session::sensor_estimate(std::size_t s) const {
    const double direct = direct_samples_;
    const Estimate f = estimate(forward_.sensor_sums(s), forward_count_),
                   d = estimate(direct_.sensor_sums(s), {direct, direct});
    return {f.mean + d.mean, std::sqrt(f.error * f.error + d.error * d.error)};
}

std::vector<float> Session::luminance_error() const {
    std::lock_guard<std::mutex> lock(results_mutex_);
    std::vector<float> err;
    read_film(nullptr, &err);
    return err;
}

std::vector<float> Session::ray_entries() const {
    std::lock_guard<std::mutex> lock(results_mutex_);
    return ray_entries_locked();
}

std::vector<float> Session::ray_entries_locked() const {
    std::vector<float> out(receivers_.pixel_count());
    const double per_ray = rays_ ? 1.0 / rays_ : 0.0;
    for (std::size_t p = 0; p < out.size(); ++p)
        out[p] = static_cast<float>(forward_.entries[p] * per_ray);
    return out;
}

std::vector<double> Session::illuminance() const {
    std::lock_guard<std::mutex> lock(results_mutex_);
    std::vector<double> e(sensor_count());
    for (std::size_t s = 0; s < e.size(); ++s) e[s] = sensor_estimate(s).mean;
    return e;
}

std::vector<double> Session::illuminance_error() const {
    std::lock_guard<std::mutex> lock(results_mutex_);
    std::vector<double> e(sensor_count());
    for (std::size_t s = 0; s < e.size(); ++s) e[s] = sensor_estimate(s).error;
    return e;
}

void Session::record_rays(std::vector<std::vector<RayRecord>>* log) {
    if (log) log->resize(chunk_samples_.size());
    scene_.set_ray_log(log);
}

SessionStats Session::stats() const {
    std::lock_guard<std::mutex> lock(results_mutex_);
    return stats_locked();
}

SessionSnapshot Session::snapshot() const {
    std::lock_guard<std::mutex> lock(results_mutex_);
    SessionSnapshot s;
    read_film(&s.frame, &s.luminance_error);
    s.ray_entries = ray_entries_locked();
    s.stats = stats_locked();
    return s;
}

SessionStats Session::stats_locked() const {
    SessionStats s;
    s.passes = passes_;
    s.rays_emitted = rays_;
    s.rays_traced = forward_.traced;
    // A run under way counts up to now, so a caller polling during run() sees live figures.
    s.seconds = seconds_;
    if (run_start_) s.seconds += std::chrono::duration<double>(Clock::now() - *run_start_).count();
    s.rays_per_second = s.seconds > 0 ? rays_ / s.seconds : 0.0;
    uint64_t useful = forward_.useful;
    s.useful_fraction = rays_ ? static_cast<double>(useful) / rays_ : 0.0;
    s.threads = arena_.max_concurrency();
    s.emission = strategy_->name();
    s.useful_fraction_per_pass = useful_per_pass_;
    s.warnings = warnings_;
    for (const auto& w : strategy_->warnings()) s.warnings.push_back(w);
    s.emission_state = strategy_->state();
    if (guide_)
        for (auto [name, value] :
             {std::pair<const char*, double>{"guide_cells_with_data", guide_->cells_with_data()},
              {"guide_cells_guiding", guide_->guiding_cells()},
              {"guide_memory_bytes", guide_->memory_bytes()}})
            s.emission_state.emplace_back(name, value);
    if (importance_)
        for (auto [name, value] : {std::pair<const char*, double>{"roulette_slots_learned",
                                                                  importance_->slots_learned()},
                                   {"roulette_memory_bytes", importance_->memory_bytes()}})
            s.emission_state.emplace_back(name, value);
    // The openings the tracer aims at, when they are the glass.
    if (const Portals* aimed = aimed_at(); aimed && aimed->source() == PortalSource::GlassPanes)
        s.emission_state.emplace_back("glass_triangles_aimed_at",
                                      static_cast<double>(aimed->triangles().size()));
    return s;
}

}  // namespace fenestra
