#pragma once
// How forward rays are emitted. Each strategy is one file behind this interface: `uniform`
// here, `portal` and `adaptive` next. A strategy samples rays, evaluates its density for any
// ray (so strategies can be mixed), and learns from per-ray feedback.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "emission/emitted_ray.h"
#include "math/rng.h"

namespace fenestra {

// What a traced ray tells a learning strategy.
struct RayOutcome {
    // Σ_P A_P² over pixels and sensors, A_P the ray's contribution under the source's own
    // density (g/p divided out).
    double sum_a2 = 0;
    double sum_y2 = 0;  // Σ_P w_P y_P² of the ray's own contributions y_P = (g/p) A_P
    int traced = 0;     // segments and shadow rays its path traced, the first one included
};

class EmissionStrategy {
  public:
    virtual ~EmissionStrategy() = default;
    virtual std::string name() const = 0;
    virtual EmittedRay sample(Rng& rng) const = 0;
    // The session draws batch_size() rays at a time, then traces them. A batch has the
    // distribution of as many sample() calls, in any order: a strategy may group its rays by
    // source, so that the branches of the sampling code predict.
    virtual int batch_size() const { return 1; }
    virtual void sample_batch(Rng& rng, EmittedRay* rays, int n) const {
        for (int i = 0; i < n; ++i) rays[i] = sample(rng);
    }
    // Density of `ray` under this strategy, in the measure the sources use (projected area
    // times solid angle); 0 where the strategy cannot produce it.
    virtual double density(const EmittedRay& ray) const = 0;
    // What one ray did, called between passes, ray by ray in a fixed order (so that learned
    // sums do not depend on scheduling), with the ray's `cell`, `second_cells` and
    // `first_part_probability`: what a strategy marks a ray with for its feedback.
    virtual void feedback(const EmittedRay& /*ray*/, const RayOutcome& /*outcome*/) {}
    // Whether feedback is used at all, so the session can skip weighing it.
    virtual bool learns() const { return false; }
    // Between passes, with no tracing under way: rebuild whatever was learned.
    virtual void end_pass() {}
    virtual std::vector<std::string> warnings() const { return {}; }
    // What the strategy has learned, for stats(): named numbers.
    virtual std::vector<std::pair<std::string, double>> state() const { return {}; }
};

}  // namespace fenestra
