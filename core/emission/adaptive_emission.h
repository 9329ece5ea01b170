#pragma once
// `adaptive`: Algorithm 2 of METHOD.md. Learns Q(x, v) = <Σ_P A_P²> over ray origin x
// direction v while rendering and emits daylight with density (7), p* ∝ g sqrt(Q), mixed with
// the base density (`uniform`) by a defensive fraction. Directions are cells of about 10° over
// the sky (one region for the sun); positions across each direction are a quadtree refined
// where the learned importance concentrates, under a memory bound. Q does not depend on how
// rays are emitted, so the estimates of all passes pool, and the density converges.
#include <tbb/enumerable_thread_specific.h>

#include <vector>

#include "emission/emission_strategy.h"
#include "emission/light_sources.h"
#include "emission/position_tree.h"
#include "emission/uniform_emission.h"

namespace fenestra {

class AdaptiveEmission : public EmissionStrategy {
  public:
    static constexpr double kDefaultDefensive = 0.2;
    struct Settings {
        int direction_theta = 9, direction_phi = 36;  // sky regions
        int initial_depth = 2;                        // 16 position cells per region to start
        int max_depth = 18;
        std::size_t memory_bytes = 64u << 20;
        double split_fraction = 0.01;  // a cell holding more of its region's mass splits
        double min_samples_to_split = 64;
    };

    AdaptiveEmission(const LightSources& sources, double defensive, Settings settings);
    std::string name() const override { return "adaptive"; }
    EmittedRay sample(Rng& rng) const override;
    double density(const EmittedRay& ray) const override;
    void feedback(const EmittedRay& ray, double sum_a2) override;
    void end_pass() override;
    std::vector<std::pair<std::string, double>> state() const override;

  private:
    struct Region {
        explicit Region(int initial_depth) : tree(initial_depth) {}
        PositionTree tree;
        std::vector<int> sky_cells;  // table cells of a sky region; empty for the sun
        Distribution1D sky_cell_choice;
        double radiance_integral = 0;               // G_r = ∫ g dω over the region
        std::vector<double> q_sum, q_count, value;  // per leaf: Σ A², samples, sqrt(mean)
        Distribution1D leaf_choice;                 // ∝ area × value
        double mass = 0;                            // G_r Σ area × value
        uint32_t first_leaf = 0;                    // global index of leaf 0, for feedback
    };
    static constexpr uint32_t kNoLeaf = 0xFFFFFFFF;

    // Region and leaf of a daylight ray; -1 when it has none.
    int region_of(const EmittedRay& ray) const;
    int leaf_of(const Region& r, const EmittedRay& ray) const;
    double adaptive_density(const EmittedRay& ray) const;  // per daylight ray
    EmittedRay sample_adaptive(Rng& rng) const;
    void assign_leaf(EmittedRay& ray) const;
    void rebuild();
    std::size_t memory_bytes() const;

    const LightSources& sources_;
    UniformEmission base_;
    double defensive_;
    Settings settings_;
    std::vector<Region> regions_;
    std::vector<int> region_of_sky_cell_;
    int sun_region_ = -1;
    Distribution1D region_choice_;
    double total_mass_ = 0;
    bool learned_ = false;
    uint32_t total_leaves_ = 0;
    tbb::enumerable_thread_specific<std::vector<double>>
        pending_;  // per thread: (Σ A², n) per leaf
};

}  // namespace fenestra
