#pragma once
// The compiled scene: triangles in an Embree BVH with per-triangle shading data.
#include <embree3/rtcore.h>

#include <memory>
#include <vector>

#include "math/box.h"
#include "scene/embree_handles.h"
#include "scene/scene_desc.h"

namespace fenestra {

struct Hit {
    bool found = false;
    double t = 0;
    uint32_t triangle = 0;
    Vec3 point, normal;  // unit geometric normal
};

// Collects the rays a trace issued, so a benchmark can replay them through raw Embree.
struct RayRecord {
    float origin[3], direction[3], tnear, tfar;
    bool occlusion;
    unsigned mask;  // Embree's: the engine's occlusion queries look past the glass
};

class Scene {
  public:
    explicit Scene(const SceneDesc& desc);
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    Hit intersect(Vec3 origin, Vec3 direction, double tnear, double tfar) const;
    // Fraction of light carried from `origin` along `direction` over `distance` (infinite for
    // the sky): 1 in the clear, the product of glass transmittances, 0 when blocked.
    double transmittance(Vec3 origin, Vec3 direction, double distance) const;
    // The first surface that is not glass, and the transmittance of the panes before it,
    // closest hit by closest hit, not logged: the reference the packets and shadow rays are
    // tested against.
    struct ThroughGlass {
        Hit hit;
        double carried = 1.0;
    };
    ThroughGlass trace_through_glass(Vec3 origin, Vec3 direction, double tfar) const;

    // Rays that leave one point (the camera, a sensor) are traced together as one Embree
    // packet of up to kPacket rays: a row's camera rays ran 2-5 times faster so than one by
    // one (docs/PERFORMANCE.md).
    static constexpr int kPacket = 16;
    // trace_through_glass with no far limit for n <= kPacket directions from `origin`.
    void trace_through_glass(Vec3 origin, const Vec3* directions, int n, ThroughGlass* walks) const;
    // transmittance(origin, directions[k], infinity) for n <= kPacket directions.
    void transmittance_to_sky(Vec3 origin, const Vec3* directions, int n, double* out) const;
    // transmittance(origin, directions[k], distances[k]) for n <= kPacket directions: a
    // vertex's shadow rays to the sensors.
    void transmittance(Vec3 origin, const Vec3* directions, const double* distances, int n,
                       double* out) const;
    // intersect(origins[k], directions[k], 0, infinity) for n <= kPacket rays: the first
    // segments of a batch of forward rays, whose origins differ (one ray alone is traced
    // alone).
    void intersect(const Vec3* origins, const Vec3* directions, int n, Hit* hits) const;

    const Material& material(uint32_t triangle) const {
        return materials_[material_ids_[triangle]];
    }
    Vec3 normal(uint32_t triangle) const { return normals_[triangle]; }
    double area(uint32_t triangle) const { return areas_[triangle]; }
    Vec3 vertex(uint32_t triangle, int k) const;
    std::size_t triangle_count() const { return normals_.size(); }
    const std::vector<uint32_t>& emitter_triangles() const { return emitters_; }
    int32_t portal_tag(uint32_t triangle) const { return portal_tags_[triangle]; }

    Vec3 lo() const { return lo_; }  // the box around every vertex
    Vec3 hi() const { return hi_; }
    Vec3 center() const { return center_; }
    double radius() const { return radius_; }
    // Offset that keeps a ray from finding the surface it leaves, for this scene's scale.
    double epsilon() const { return epsilon_; }

    // Rays are recorded into `log` (one vector per calling thread slot) while it is set.
    void set_ray_log(std::vector<std::vector<RayRecord>>* log) { ray_log_ = log; }
    RTCScene embree_scene() const { return rtc_scene_.get(); }

  private:
    // Embree geometry masks: glass is its own geometry, so a shadow ray can ask whether
    // anything opaque blocks it with one occlusion query and leave the panes to glass_scene_.
    static constexpr unsigned kOpaqueMask = 1, kGlassMask = 2, kAllMasks = 0xFFFFFFFF;
    // Logs a ray as cast, with the mask it was cast with.
    void record(Vec3 o, Vec3 d, double tnear, double tfar, bool occlusion, unsigned mask) const;
    // The scene's triangle behind Embree's (geometry, primitive) of a hit.
    uint32_t triangle_of(unsigned geometry, unsigned primitive) const {
        return geometry_triangles_[geometry][primitive];
    }
    Hit hit_at(Vec3 o, Vec3 d, float t, uint32_t triangle) const;
    // A committed Embree geometry of the listed triangles (the caller releases it).
    RTCGeometry new_geometry(const std::vector<uint32_t>& triangles, unsigned mask) const;
    // intersect() on `scene` (rtc_scene_ or glass_scene_), not logged.
    Hit closest_hit(RTCScene scene, Vec3 o, Vec3 d, double tnear, double tfar) const;
    // trace_through_glass on `scene`: on glass_scene_, the panes alone along a segment.
    ThroughGlass walk_through_glass(RTCScene scene, Vec3 o, Vec3 d, double tfar) const;
    // A shadow ray's far limit: short of the receiver by epsilon (the sky: unlimited).
    double shadow_far(double distance) const;
    // transmittance's second step, for a segment nothing opaque blocks: the panes on it.
    double through_panes(Vec3 o, Vec3 d, double tfar) const;
    // Crosses the pane `walk` has just hit; false when the hit ends the walk instead.
    bool crosses_pane(Vec3 d, ThroughGlass& walk) const;

    EmbreeDevice device_;
    EmbreeScene rtc_scene_;
    EmbreeScene glass_scene_;  // the panes alone, small: the walk of an unblocked shadow ray
    // Per geometry of rtc_scene_ (opaque, then glass), the scene's triangle of each primitive.
    // glass_scene_ holds the glass one under the same ID.
    std::vector<std::vector<uint32_t>> geometry_triangles_;
    // Around every pane, grown by epsilon: a shadow ray that misses it meets no glass, so it
    // skips the query of glass_scene_ (as most shadow rays inside a room do).
    Box glass_bounds_;

    std::vector<float> vertices_;
    std::vector<uint32_t> triangles_, material_ids_;
    std::vector<int32_t> portal_tags_;
    std::vector<Material> materials_;
    std::vector<Vec3> normals_;
    std::vector<double> areas_;
    std::vector<uint32_t> emitters_;
    Vec3 lo_, hi_, center_;
    double radius_ = 0, epsilon_ = 0;
    std::vector<std::vector<RayRecord>>* ray_log_ = nullptr;
};

}  // namespace fenestra
