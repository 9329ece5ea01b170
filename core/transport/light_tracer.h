#pragma once
// Forward (light) tracing: follows one emitted ray through the scene with random scattering,
// Russian roulette and splitting, and connects every diffuse vertex to the camera and to every
// sensor.
#include <optional>
#include <vector>

#include "emission/emitted_ray.h"
#include "film/tally.h"
#include "math/rng.h"
#include "scene/scene.h"
#include "transport/bounce_guide.h"
#include "transport/path_importance.h"
#include "transport/portal_bounce.h"
#include "transport/receivers.h"

namespace fenestra {

class LightTracer {
  public:
    // Given portals, the bounces of daylight that has not yet crossed one are aimed at them in
    // part (PortalBounce). Portals that are the scene's glass panes (PortalSource::GlassPanes,
    // an unmarked scene) are crossed where a path meets glass, with no query of their own, and
    // only a path's first diffuse bounce aims at them: the panes need not be all the openings,
    // and daylight that came in by an unglazed door has met none, so aiming its every bounce
    // sent it back out. The other bounces draw their directions from the guide when there is
    // one, else cosine-weighted.
    LightTracer(const Scene& scene, const Receivers& receivers, const BounceGuide* guide = nullptr,
                const Portals* portals = nullptr);
    // The first hits of n emitted rays, traced as Embree packets (a batch's rays share a
    // source, so a sun batch is parallel): what trace() takes as `first_hit`.
    void first_hits(const EmittedRay* rays, int n, Hit* hits) const;
    // `first_hit`, when given, is where the ray's first segment ends (first_hits).
    void trace(const EmittedRay& ray, Rng& rng, RayScratch& out,
               const Hit* first_hit = nullptr) const;
    // Splitting: a path that reaches a receiver carrying more than this flux luminance goes on
    // as independent copies (up to kMaxPaths in all), each with its share (0: never). Rays whose
    // weight the emission density left large (defensive rays on paths it neglects) then spread
    // their later bounces over the camera's view instead of landing as a few heavy samples.
    void set_split_flux(double flux_luminance) { split_flux_ = flux_luminance; }
    // With a learned path importance, a vertex whose slot has learned plays roulette or splits
    // as it says (PathImportance) instead of against the emitted flux and the split flux.
    void set_importance(const PathImportance* importance) { importance_ = importance; }
    // At most this many paths per emitted ray, counting every copy split off on the way: a
    // bound on its work. Bounding only the copies waiting at a time let copies split again
    // without end (docs/PERFORMANCE.md, session 21).
    static constexpr int kMaxPaths = 64;

  private:
    // A path's state where it leaves a vertex (or the source).
    struct Path {
        Vec3 origin, dir;
        Rgb flux;
        double roulette_flux;  // roulette measures against this: the emitted max, or a copy's share
        double tnear;
        double copies;  // how many copies of the emitted ray this path is one of
        int vertex;
        int parent;      // the last diffuse vertex's number in the ray's scratch, -1 at the source
        int arrived_by;  // the guided bounce it left by, in the ray's scratch; -1: none
        bool outside, first_diffuse;
    };
    // Follows p until it ends; copies split off are appended to `pending` and taken from
    // `spare`, how many more paths the ray may make.
    void follow(Path p, Rng& rng, RayScratch& out, const Hit* first_hit, std::vector<Path>& pending,
                int& spare) const;
    // How many copies a path leaving a vertex goes on as, with room for `room` (at least 1).
    int split_count(bool reached, Rgb flux, int room) const;
    // Roulette and splitting at a vertex whose light leaves with flux `reflected`: the path's
    // survival probability, and how many copies a survivor goes on as.
    struct Fate {
        double survive;
        int copies;
    };
    Fate fate(const Path& p, Rgb reflected, uint32_t slot, bool reached, int room) const;
    // Whether p's segment to `hit` (on material m) crosses a portal.
    bool crosses_portal(const Path& p, const Hit& hit, const Material& m) const;
    // Draws p's direction out of x (portals, guide or cosine) and weighs its flux; false when
    // the path ends there.
    bool bounce(Vec3 x, Vec3 side, Path& p, Rng& rng, RayScratch& out) const;
    // Light leaving point x (on the side of unit normal `side`) toward each receiver, with
    // `radiance_factor` the outgoing radiance per unit flux (the BRDF ρ/π, or 1/π for the face an
    // emitting surface emitted from) times the flux. connect_to_camera returns the pixel it
    // added to, or -1 when the camera does not see x.
    int connect_to_camera(Vec3 x, Vec3 side, Rgb radiance_factor, RayScratch& out) const;
    // True when some sensor got light.
    bool connect_to_sensors(Vec3 x, Vec3 side, Rgb radiance_factor, RayScratch& out) const;

    const Scene& scene_;
    const Receivers& receivers_;
    const BounceGuide* guide_;
    std::optional<PortalBounce> portal_bounce_;
    bool portals_are_panes_ = false;  // PortalSource::GlassPanes
    double split_flux_ = 0;
    const PathImportance* importance_ = nullptr;
    // Sensors that share a normal n, by increasing n·p. A point x is in front of those with
    // n·p < n·x only, a prefix of the list: most vertices (the floor, the ground outside)
    // face no sensor and skip the loop.
    struct SensorGroup {
        Vec3 normal;
        std::vector<double> offsets;  // n·p, ascending
        std::vector<int> sensors;
    };
    std::vector<SensorGroup> sensor_groups_;
};

}  // namespace fenestra
