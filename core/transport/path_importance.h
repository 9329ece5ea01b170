#pragma once
// Learned Russian roulette and splitting, past METHOD.md (after Rath et al. 2022,
// "EARS: Efficiency-Aware Russian Roulette and Splitting"). A learned emission density decides
// where rays start; after a bounce, the path is left to chance: one that reaches a room the
// camera cannot see costs several bounces for nothing, one that lands on a sunlit floor the
// camera sees goes on as a single path. Here every diffuse vertex looks up, for its cell of
// the scene and facing, the second moment M of what the rest of a path added (Σ w_P y_P², as
// the emission feedback weighs it, per unit flux²) and the rays traced from it on (C). The path
// goes on as q = F sqrt((M / C) / (V / T)) copies: F is the flux leaving the vertex, V and T
// an emitted ray's mean second moment and rays traced. q < 1 is a survival probability (the
// tracer keeps it above zero, so any learned state is unbiased), q >= 1 a number of copies.
// M and C are recorded as the rest of the path went, after the vertex's own decision, so a
// slot learns EARS's q over the q it applied, which settles near the root of EARS's q: damped,
// and measured better than the full q (docs/ARCHITECTURE.md).
#include <cstdint>
#include <vector>

#include "math/cell_grid.h"
#include "math/vec3.h"

namespace fenestra {

class PathImportance {
  public:
    struct Settings {
        int max_cells = 1 << 16;  // grid cells over the scene's box, each with six facing slots
        double min_samples = 64;  // a slot decides once it has this many records
    };
    // One diffuse vertex's feedback: its slot, the flux luminance leaving it (before roulette),
    // the second moment of what the vertices after it added, and the rays traced from it on
    // (its own connections and everything after them).
    struct Record {
        uint32_t slot;
        float flux, later_moment, later_traced;
    };
    // What a pass's rays feed back, per tracing chunk.
    struct Feedback {
        std::vector<Record> records;
        double moment_sum = 0, traced_sum = 0;  // over the pass's rays
        void clear() {
            records.clear();
            moment_sum = traced_sum = 0;
        }
    };

    PathImportance(Vec3 lo, Vec3 hi, Settings settings);

    // The slot of a vertex at x that light leaves on the side of unit normal `side`: the cell
    // and the axis direction nearest `side` (the two faces of a wall face apart).
    uint32_t slot_of(Vec3 x, Vec3 side) const;
    // q per unit flux leaving a vertex in the slot; negative where the slot has not learned.
    double copies_per_flux(uint32_t slot) const {
        return factor_[slot] >= 0 && scale_ > 0 ? factor_[slot] * scale_ : -1.0;
    }

    // The slot's entry is read after the vertex's connections: fetched now, it is in cache by
    // then (a miss there was 2.4% of a daylit render's time).
    void prefetch([[maybe_unused]] uint32_t slot) const {
#if defined(__GNUC__)
        __builtin_prefetch(&factor_[slot]);
#endif
    }

    // Between passes: adds the pass's feedback (in the given order, so results do not depend
    // on scheduling) from `rays` emitted rays.
    void update(const std::vector<const Feedback*>& feedback, double rays);

    std::size_t slots_learned() const;
    std::size_t memory_bytes() const;

  private:
    Settings settings_;
    CellGrid grid_;
    struct Sums {
        double moment = 0, traced = 0, count = 0;  // Σ M per unit flux², Σ C, records
        uint32_t update = 0;                       // the last update that reached it
    };
    std::vector<Sums> sums_;         // per slot
    std::vector<float> factor_;      // per slot, sqrt(M / C); -1 until it has learned
    std::vector<uint32_t> touched_;  // slots the pass's records reached, for update
    double moment_per_ray_ = 0, traced_per_ray_ = 0;  // sums of the passes' means
    double scale_ = 0;                                // sqrt(T / V)
    uint32_t updates_ = 0;
};

}  // namespace fenestra
