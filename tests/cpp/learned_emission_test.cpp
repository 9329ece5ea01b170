// The learned strategies (adaptive, portal+adaptive) after training on synthetic feedback, and
// uniform's batches: every ray's weight times the density the strategy reports is the
// source's radiance, and the mean weight of rays through a window is the daylight flux
// through it, as for uniform's single draws. `adaptive` also learns from rays that another
// strategy drew, as a mixture's part does, and within `portal+adaptive` with its own weight.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "emission/adaptive_emission.h"
#include "emission/portal_adaptive_emission.h"
#include "emission/portal_emission.h"
#include "emission/uniform_emission.h"
#include "scene/scene.h"

namespace fenestra {
namespace {

// The parallelogram o, o + u, o + u + v, o + v as two triangles with portal tag `tag`.
void add_quad(SceneDesc& d, const std::string& name, Vec3 o, Vec3 u, Vec3 v, const Material& m,
              int tag) {
    const Vec3 p[4] = {o, o + u, o + u + v, o + v};
    std::vector<double> verts;
    for (const Vec3& q : p) verts.insert(verts.end(), {q.x, q.y, q.z});
    d.add_mesh(name, verts, {0, 1, 2, 0, 2, 3}, m, {tag, tag});
}

// A room with one tagged window in its south wall, a lamp, and an open floor outside it.
SceneDesc room() {
    SceneDesc d;
    add_quad(d, "window", {1, 0, 1}, {1.5, 0, 0}, {0, 0, 1.2}, Material::glass(1.52, 0.96), 1);
    add_quad(d, "floor", {-3, -6, 0}, {10, 0, 0}, {0, 12, 0}, Material::diffuse(Rgb(0.3)), 0);
    add_quad(d, "back", {0, 3, 0}, {4, 0, 0}, {0, 0, 2.5}, Material::diffuse(Rgb(0.6)), 0);
    // A lamp, so surface rays (emitted by the base strategies only) are checked too.
    add_quad(d, "lamp", {1.5, 1.5, 2.4}, {0.3, 0, 0}, {0, 0.3, 0}, Material::emitter(Rgb(20000)),
             0);
    return d;
}

// Synthetic Q: rays whose line passes east of the centre matter 100 times more, so the
// learned density becomes far from uniform.
double synthetic_q(const EmittedRay& ray, Vec3 centre) {
    return ray.origin.x > centre.x ? 100.0 : 1.0;
}

// Passes of 20k of the strategy's own rays, each fed back the Q that `q_of` gives it.
template <class Q>
void train(EmissionStrategy& em, int passes, Rng& rng, Q q_of) {
    for (int p = 0; p < passes; ++p) {
        for (int k = 0; k < 20000; ++k) {
            const EmittedRay ray = em.sample(rng);
            const double q = ray.flux.is_black() ? 0.0 : q_of(ray);
            const double g_over_p = ray.flux.luminance();
            em.feedback(ray, {q, q * g_over_p * g_over_p, 1});
        }
        em.end_pass();
    }
}

// Crosses the window rectangle x in [1, 2.5], z in [1, 2.2] at y = 0?
bool through_window(const EmittedRay& ray) {
    if (ray.direction.y == 0) return false;
    const double t = -ray.origin.y / ray.direction.y;
    const Vec3 p = ray.origin + ray.direction * t;
    return p.x >= 1 && p.x <= 2.5 && p.z >= 1 && p.z <= 2.2;
}

// The fraction of 100k of the strategy's own draws that `accept` accepts.
template <class Accept>
double fraction_of_draws(const EmissionStrategy& em, Rng& rng, Accept accept) {
    const int n = 100000;
    int accepted = 0;
    for (int k = 0; k < n; ++k) accepted += accept(em.sample(rng));
    return static_cast<double>(accepted) / n;
}

struct Check {
    double mean_flux = 0, error = 0;
    int bad_weight = 0, samples = 0;
};

// n rays, one sample() call each or, `batched`, batch_size() at a time as the session draws
// them.
Check sample_and_check(const EmissionStrategy& em, Rng& rng, int n, bool batched = false) {
    Check c;
    double sum = 0, sum_sq = 0;
    std::vector<EmittedRay> batch(em.batch_size());
    for (int k = 0; k < n; ++k) {
        const int slot = k % em.batch_size();
        if (batched && slot == 0) em.sample_batch(rng, batch.data(), em.batch_size());
        const EmittedRay ray = batched ? batch[slot] : em.sample(rng);
        double x = 0;
        // A rejected proposal carries no radiance; any other ray whose weight came out black
        // (a density of 0 where the ray was drawn) is a bad weight too.
        if (!ray.radiance.is_black()) {
            ++c.samples;
            const double g = ray.radiance.luminance(), m = em.density(ray);
            if (!(std::abs(ray.flux.luminance() * m - g) <= 1e-9 * g)) ++c.bad_weight;
            if (ray.source != Source::Surface && through_window(ray)) x = ray.flux.luminance();
        }
        sum += x;
        sum_sq += x * x;
    }
    c.mean_flux = sum / n;
    c.error = std::sqrt((sum_sq / n - c.mean_flux * c.mean_flux) / n);
    return c;
}

class LearnedEmission : public ::testing::Test {
  protected:
    void SetUp() override {
        desc_ = room();
        scene_ = std::make_unique<Scene>(desc_);
        sources_ = std::make_unique<LightSources>(*scene_, Sky::cie(12, 35, 190, 10000, 0),
                                                  Sun(35, 190, 60000));
    }
    // The room's marked window.
    std::shared_ptr<const Portals> tags() const { return std::make_shared<const Portals>(*scene_); }
    SceneDesc desc_;
    std::unique_ptr<Scene> scene_;
    std::unique_ptr<LightSources> sources_;
};

void expect_consistent(EmissionStrategy& em, const LightSources& sources, uint64_t seed) {
    Rng rng(seed, 1);
    const Vec3 centre = sources.scene().center();
    train(em, 6, rng, [&](const EmittedRay& ray) { return synthetic_q(ray, centre); });
    ASSERT_GT(em.state().size(), 0u);
    const Check learned = sample_and_check(em, rng, 400000);
    EXPECT_EQ(learned.bad_weight, 0) << "of " << learned.samples;
    UniformEmission uniform(sources);
    Rng rng_u(seed, 2);
    const Check base = sample_and_check(uniform, rng_u, 4000000);
    const double z = (learned.mean_flux - base.mean_flux) / std::hypot(learned.error, base.error);
    std::printf("    %s: flux through the window %.4g ± %.2g, uniform %.4g ± %.2g (z = %.2f)\n",
                em.name().c_str(), learned.mean_flux, learned.error, base.mean_flux, base.error, z);
    EXPECT_LT(std::abs(z), 4.0);
}

// uniform's batches, grouped by source: every weight exact, the flux through the window that
// single draws give, each source's share of the rays its share of the flux, and a source
// without flux never drawn.
TEST_F(LearnedEmission, UniformBatchesAreIndependentDraws) {
    const UniformEmission em(*sources_);
    ASSERT_GT(em.batch_size(), 1);
    Rng rng(13, 1), rng_single(13, 2);
    const int n = 2000000;
    const Check batched = sample_and_check(em, rng, n, true);
    const Check single = sample_and_check(em, rng_single, n);
    EXPECT_EQ(batched.bad_weight, 0);
    EXPECT_LT(std::abs(batched.mean_flux - single.mean_flux),
              4 * std::hypot(batched.error, single.error));

    std::vector<EmittedRay> batch(em.batch_size());
    int count[3] = {0, 0, 0};
    const int batches = 20000;
    for (int b = 0; b < batches; ++b) {
        em.sample_batch(rng, batch.data(), em.batch_size());
        for (const EmittedRay& ray : batch) ++count[static_cast<int>(ray.source)];
    }
    const double rays = static_cast<double>(batches) * em.batch_size();
    for (Source source : {Source::Sky, Source::Sun, Source::Surface}) {
        const double p = em.source_probability(source);
        ASSERT_GT(p, 0);
        EXPECT_LT(std::abs(count[static_cast<int>(source)] / rays - p),
                  4 * std::sqrt(p * (1 - p) / rays));
    }

    const LightSources no_sun(*scene_, Sky::cie(12, 35, 190, 10000, 0), std::nullopt),
        no_sky(*scene_, std::nullopt, Sun(35, 190, 60000));
    for (const LightSources* sources : {&no_sun, &no_sky}) {
        const UniformEmission partial(*sources);
        const Source absent = sources == &no_sun ? Source::Sun : Source::Sky;
        for (int b = 0; b < 2000; ++b) {
            partial.sample_batch(rng, batch.data(), 1 + b % em.batch_size());
            for (int k = 0; k < 1 + b % em.batch_size(); ++k) ASSERT_NE(batch[k].source, absent);
        }
    }
}

TEST_F(LearnedEmission, AdaptiveWeightsAreExact) {
    AdaptiveEmission em(*sources_, AdaptiveEmission::kDefaultDefensive);
    expect_consistent(em, *sources_, 11);
}

// Half of the defensive rays over the box of the glass (the room's window), as a session with
// aim_at_glass makes it: the weights stay exact and the flux through the window unbiased.
TEST_F(LearnedEmission, AdaptiveWeightsAreExactWithDefensiveRaysNearTheOpenings) {
    const Portals panes(*scene_, PortalSource::GlassPanes);
    ASSERT_FALSE(panes.empty());
    AdaptiveEmission em(*sources_, AdaptiveEmission::kDefaultDefensive, {}, &panes);
    expect_consistent(em, *sources_, 14);
}

TEST_F(LearnedEmission, PortalAdaptiveWeightsAreExact) {
    PortalAdaptiveEmission em(*sources_, PortalAdaptiveEmission::kDefaultDefensive, tags());
    expect_consistent(em, *sources_, 12);
}

// Taught only by `portal`'s rays (located in its leaves, each counted as the ratio of its
// densities, as a mixture's part counts them), with light only through the window, `adaptive`
// sends its own draws through the window several times as often as before it learned.
TEST_F(LearnedEmission, AdaptiveLearnsFromAnotherStrategysRays) {
    AdaptiveEmission em(*sources_, AdaptiveEmission::kDefaultDefensive);
    const PortalEmission portal(*sources_, PortalEmission::kDefaultDefensive, tags());
    Rng rng(21, 1);
    auto daylight_through_window = [](const EmittedRay& ray) {
        return ray.source != Source::Surface && through_window(ray);
    };
    const double before = fraction_of_draws(em, rng, daylight_through_window);
    for (int pass = 0; pass < 8; ++pass) {
        for (int k = 0; k < 20000; ++k) {
            EmittedRay ray = portal.sample(rng);
            if (ray.radiance.is_black() || ray.source == Source::Surface) continue;
            const AdaptiveEmission::Located here = em.locate(ray);
            ray.cell = here.leaf;
            const double q = through_window(ray) ? 100.0 : 0.0;
            em.feedback(ray, {q, 0.0, 1}, here.density / portal.density(ray));
        }
        em.end_pass();
    }
    const double after = fraction_of_draws(em, rng, daylight_through_window);
    std::printf("    adaptive's draws through the window: %.4f before, %.4f after\n", before,
                after);
    ASSERT_GT(before, 0.0);
    // Not learning leaves `before`; 8.6x measured (0.016 -> 0.137), the window being a small
    // part of the leaves it straddles after 8 refinements.
    EXPECT_GT(after, 4 * before);
}

// Light only along lines that cross no portal (onto a patch of the floor outside, not through
// the window): of the learned parts of `portal+adaptive` only `adaptive` draws such lines, so
// its records there weigh nearly 1 (the probability that it drew them; the rest is
// `portal`'s uniform share). Its draws onto the patch rose 45-52x over seeds 22-25; with the
// two parts' weights swapped, so that it learns them only from that small rest, 7.8-9.2x.
TEST_F(LearnedEmission, PortalAdaptiveLearnsLightThatCrossesNoPortal) {
    PortalAdaptiveEmission em(*sources_, PortalAdaptiveEmission::kDefaultDefensive, tags());
    auto onto_patch = [](const EmittedRay& ray) {
        if (ray.radiance.is_black() || ray.source == Source::Surface || ray.direction.z >= 0)
            return false;
        const Vec3 p = ray.origin + ray.direction * (-ray.origin.z / ray.direction.z);
        return p.x >= 5 && p.x <= 6 && p.y >= -4 && p.y <= -3;
    };
    Rng rng(22, 1);
    const double before = fraction_of_draws(em, rng, onto_patch);
    train(em, 8, rng, [&](const EmittedRay& ray) {
        return onto_patch(ray) && em.portals()->crossings(ray.origin, ray.direction) == 0 ? 100.0
                                                                                          : 0.0;
    });
    const double after = fraction_of_draws(em, rng, onto_patch);
    std::printf("    portal+adaptive's draws onto the patch: %.4f before, %.4f after\n", before,
                after);
    ASSERT_GT(before, 0.0);
    EXPECT_GT(after, 15 * before);
}

// A door frame beside the window, tagged as an opening, so its portal is the frame's hull,
// whose lines cross two of its faces; light only through the window. Crossings are listed
// by triangle, so when only a line's first crossing learned, the hull's faces that never come
// first kept their starting share of the learned draws for good: the draws through the frame
// alone fell from 0.226 to 0.133 then (0.134 at seed 27), to 0.077 now (0.075); the rest is
// the defensive shares'.
TEST_F(LearnedEmission, PortalAdaptiveLearnsEveryFaceOfAnOpeningsHull) {
    desc_ = room();
    auto frame = [&](Vec3 o, Vec3 u, Vec3 v) {
        add_quad(desc_, "frame", o, u, v, Material::diffuse(Rgb(0.5)),
                 static_cast<int>(PortalTag::Opening));
    };
    frame({3, 0, 0}, {0, 0.2, 0}, {0, 0, 2});  // jambs
    frame({4, 0, 0}, {0, 0.2, 0}, {0, 0, 2});
    frame({3, 0, 2}, {1, 0, 0}, {0, 0.2, 0});  // lintel and threshold
    frame({3, 0, 0}, {1, 0, 0}, {0, 0.2, 0});
    scene_ = std::make_unique<Scene>(desc_);
    sources_ = std::make_unique<LightSources>(*scene_, Sky::cie(12, 35, 190, 10000, 0),
                                              Sun(35, 190, 60000));
    PortalAdaptiveEmission em(*sources_, PortalAdaptiveEmission::kDefaultDefensive, tags());
    ASSERT_EQ(em.portals()->triangles().size(), 2u + 12u);
    auto through_frame_only = [&](const EmittedRay& ray) {
        return !ray.radiance.is_black() && ray.source != Source::Surface && !through_window(ray) &&
               em.portals()->crossings(ray.origin, ray.direction) > 0;
    };
    Rng rng(26, 1);
    const double before = fraction_of_draws(em, rng, through_frame_only);
    train(em, 8, rng, [&](const EmittedRay& ray) { return through_window(ray) ? 100.0 : 0.0; });
    const double after = fraction_of_draws(em, rng, through_frame_only);
    std::printf("    portal+adaptive's draws through the frame alone: %.4f before, %.4f after\n",
                before, after);
    ASSERT_GT(before, 0.0);
    EXPECT_LT(after, before / 2.5);
}

}  // namespace
}  // namespace fenestra
