#include "scene/scene.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "scene/glass.h"

namespace fenestra {
namespace {

// Glass panes a shadow ray may cross before it is treated as blocked.
constexpr int kMaxGlassCrossings = 32;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// For packets of rays that leave one point.
RTCIntersectContext coherent_context() {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    return ctx;
}

// Lane k of a packet: a ray from o along d with no far limit.
void set_lane(RTCRay16& ray, int k, Vec3 o, Vec3 d, float tnear) {
    ray.org_x[k] = static_cast<float>(o.x);
    ray.org_y[k] = static_cast<float>(o.y);
    ray.org_z[k] = static_cast<float>(o.z);
    ray.dir_x[k] = static_cast<float>(d.x);
    ray.dir_y[k] = static_cast<float>(d.y);
    ray.dir_z[k] = static_cast<float>(d.z);
    ray.tnear[k] = tnear;
    ray.tfar[k] = std::numeric_limits<float>::infinity();
    ray.time[k] = 0.0f;
    ray.mask[k] = 0xFFFFFFFF;
    ray.flags[k] = 0;
}

}  // namespace

Scene::Scene(const SceneDesc& desc)
    : vertices_(desc.vertices),
      triangles_(desc.triangles),
      material_ids_(desc.material_ids),
      portal_tags_(desc.portal_tags),
      materials_(desc.materials) {
    if (desc.triangle_count() == 0)
        throw std::invalid_argument("scene is empty: add at least one mesh with triangles");
    device_.reset(rtcNewDevice(nullptr));
    if (!device_) throw std::runtime_error("Embree device could not be created");
    rtc_scene_.reset(rtcNewScene(device_.get()));
    rtcSetSceneBuildQuality(rtc_scene_.get(), RTC_BUILD_QUALITY_HIGH);
    // Watertight edges: a closed room must not leak light along a triangle's diagonal.
    rtcSetSceneFlags(rtc_scene_.get(), RTC_SCENE_FLAG_ROBUST);

    std::vector<uint32_t> opaque, glass;
    for (uint32_t t = 0; t < desc.triangle_count(); ++t)
        (material(t).kind == Material::Kind::Glass ? glass : opaque).push_back(t);
    for (auto [triangles, mask] : {std::pair{&opaque, kOpaqueMask}, {&glass, kGlassMask}}) {
        if (triangles->empty()) continue;
        RTCGeometry geom = new_geometry(*triangles, mask);
        const unsigned id = rtcAttachGeometry(rtc_scene_.get(), geom);
        if (mask == kGlassMask) {
            glass_scene_.reset(rtcNewScene(device_.get()));
            rtcSetSceneFlags(glass_scene_.get(), RTC_SCENE_FLAG_ROBUST);
            // Shared with rtc_scene_, under the same ID, so a hit names its triangle alike.
            rtcAttachGeometryByID(glass_scene_.get(), geom, id);
            rtcCommitScene(glass_scene_.get());
        }
        rtcReleaseGeometry(geom);
        geometry_triangles_.resize(id + 1);
        geometry_triangles_[id] = std::move(*triangles);
    }
    rtcCommitScene(rtc_scene_.get());

    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (std::size_t i = 0; i < desc.vertex_count(); ++i) {
        Vec3 p{vertices_[3 * i], vertices_[3 * i + 1], vertices_[3 * i + 2]};
        lo = min(lo, p);
        hi = max(hi, p);
    }
    lo_ = lo;
    hi_ = hi;
    center_ = (lo + hi) * 0.5;
    radius_ = std::max(1e-3, 0.5 * length(hi - lo));
    // About 30 float ulps at the scene's largest coordinate.
    epsilon_ = 2e-6 * std::max(1.0, length(center_) + radius_);
    if (glass_scene_) {
        RTCBounds b;
        rtcGetSceneBounds(glass_scene_.get(), &b);
        const Vec3 grow{epsilon_, epsilon_, epsilon_};
        glass_bounds_ = {Vec3{b.lower_x, b.lower_y, b.lower_z} - grow,
                         Vec3{b.upper_x, b.upper_y, b.upper_z} + grow};
    }

    const std::size_t nt = desc.triangle_count();
    normals_.resize(nt);
    areas_.resize(nt);
    for (uint32_t t = 0; t < nt; ++t) {
        Vec3 c = cross(vertex(t, 1) - vertex(t, 0), vertex(t, 2) - vertex(t, 0));
        areas_[t] = 0.5 * length(c);
        normals_[t] = normalize(c);
        const Material& m = material(t);
        if (m.kind == Material::Kind::Emitter && !m.luminance.is_black()) emitters_.push_back(t);
    }
}

RTCGeometry Scene::new_geometry(const std::vector<uint32_t>& triangles, unsigned mask) const {
    RTCGeometry geom = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                           RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                           vertices_.size() / 3));
    std::copy(vertices_.begin(), vertices_.end(), vb);
    auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), triangles.size()));
    for (std::size_t i = 0; i < triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) ib[3 * i + k] = triangles_[3 * triangles[i] + k];
    rtcSetGeometryMask(geom, mask);
    rtcCommitGeometry(geom);
    return geom;
}

Vec3 Scene::vertex(uint32_t triangle, int k) const {
    const float* v = &vertices_[3 * triangles_[3 * triangle + k]];
    return {v[0], v[1], v[2]};
}

void Scene::record(Vec3 o, Vec3 d, double tnear, double tfar, bool occlusion, unsigned mask) const {
    RayRecord r{{float(o.x), float(o.y), float(o.z)},
                {float(d.x), float(d.y), float(d.z)},
                float(tnear),
                float(tfar),
                occlusion,
                mask};
    int slot = tbb::this_task_arena::current_thread_index();
    (*ray_log_)[slot].push_back(r);
}

Hit Scene::hit_at(Vec3 o, Vec3 d, float t, uint32_t triangle) const {
    Hit h;
    h.found = true;
    h.t = t;
    h.triangle = triangle;
    h.point = o + d * h.t;
    h.normal = normals_[triangle];
    return h;
}

Hit Scene::intersect(Vec3 o, Vec3 d, double tnear, double tfar) const {
    if (ray_log_) record(o, d, tnear, tfar, false, kAllMasks);
    return closest_hit(rtc_scene_.get(), o, d, tnear, tfar);
}

Hit Scene::closest_hit(RTCScene scene, Vec3 o, Vec3 d, double tnear, double tfar) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = embree_ray(o, d, tnear, tfar);
    rtcIntersect1(scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return Hit{};
    return hit_at(o, d, rh.ray.tfar, triangle_of(rh.hit.geomID, rh.hit.primID));
}

double Scene::shadow_far(double distance) const {
    return distance == kInfinity ? distance : distance - epsilon_;
}

double Scene::transmittance(Vec3 o, Vec3 d, double distance) const {
    const double tfar = shadow_far(distance);
    // One occlusion query that looks past the glass, then, for a segment nothing opaque
    // blocks, the panes alone on the small glass_scene_. (The panes first was slower: on
    // `house` most sensor rays are blocked.) The glass walk's rays are not logged: the
    // benchmark replays the occlusion ray, and the engine pays for the walk.
    if (ray_log_) record(o, d, 0.0, tfar, true, kOpaqueMask);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray = embree_ray(o, d, 0.0, tfar).ray;
    ray.mask = kOpaqueMask;
    rtcOccluded1(rtc_scene_.get(), &ctx, &ray);
    if (ray.tfar < 0) return 0.0;
    return through_panes(o, d, tfar);
}

double Scene::through_panes(Vec3 o, Vec3 d, double tfar) const {
    if (!glass_scene_ || !glass_bounds_.meets(o, d, 0.0, tfar)) return 1.0;
    const ThroughGlass panes = walk_through_glass(glass_scene_.get(), o, d, tfar);
    return panes.hit.found ? 0.0 : panes.carried;
}

void Scene::transmittance(Vec3 o, const Vec3* dirs, const double* distances, int n,
                          double* out) const {
    if (n == 0) return;
    if (n == 1) {  // no packet to gain from
        out[0] = transmittance(o, dirs[0], distances[0]);
        return;
    }
    // As for one ray: the occlusion queries past the glass together, then the panes lane by lane.
    RTCIntersectContext ctx = coherent_context();
    alignas(64) int valid[kPacket];
    alignas(64) RTCRay16 ray;
    double tfar[kPacket];
    for (int k = 0; k < kPacket; ++k) {
        valid[k] = k < n ? -1 : 0;
        if (k >= n) continue;
        tfar[k] = shadow_far(distances[k]);
        if (ray_log_) record(o, dirs[k], 0.0, tfar[k], true, kOpaqueMask);
        set_lane(ray, k, o, dirs[k], 0.0f);
        ray.tfar[k] = static_cast<float>(tfar[k]);
        ray.mask[k] = kOpaqueMask;
    }
    rtcOccluded16(valid, rtc_scene_.get(), &ctx, &ray);
    for (int k = 0; k < n; ++k) out[k] = ray.tfar[k] < 0 ? 0.0 : through_panes(o, dirs[k], tfar[k]);
}

bool Scene::crosses_pane(Vec3 d, ThroughGlass& walk) const {
    if (!walk.hit.found) return false;
    const Material& m = material(walk.hit.triangle);
    if (m.kind != Material::Kind::Glass) return false;
    walk.carried *= thin_glass(dot(d, walk.hit.normal), m.ior, m.transmissivity).transmittance;
    return true;
}

Scene::ThroughGlass Scene::trace_through_glass(Vec3 o, Vec3 d, double tfar) const {
    return walk_through_glass(rtc_scene_.get(), o, d, tfar);
}

Scene::ThroughGlass Scene::walk_through_glass(RTCScene scene, Vec3 o, Vec3 d, double tfar) const {
    ThroughGlass walk;
    double travelled = 0.0;
    for (int crossing = 0; crossing <= kMaxGlassCrossings; ++crossing) {
        walk.hit =
            closest_hit(scene, o + d * travelled, d, crossing ? epsilon_ : 0.0, tfar - travelled);
        if (!crosses_pane(d, walk)) return walk;
        travelled += walk.hit.t;
    }
    walk.carried = 0.0;  // a stack of panes this deep lets nothing through
    return walk;
}

void Scene::trace_through_glass(Vec3 o, const Vec3* dirs, int n, ThroughGlass* walks) const {
    if (n == 0) return;
    RTCIntersectContext ctx = coherent_context();
    alignas(64) int valid[kPacket];
    alignas(64) RTCRayHit16 rh;
    Vec3 origins[kPacket];
    for (int k = 0; k < kPacket; ++k) {
        valid[k] = k < n ? -1 : 0;
        if (k < n) {
            walks[k] = ThroughGlass{};
            origins[k] = o;
        }
    }
    for (int crossing = 0; crossing <= kMaxGlassCrossings; ++crossing) {
        const float tnear = crossing ? static_cast<float>(epsilon_) : 0.0f;
        for (int k = 0; k < n; ++k) {
            if (!valid[k]) continue;
            if (ray_log_) record(origins[k], dirs[k], tnear, kInfinity, false, kAllMasks);
            set_lane(rh.ray, k, origins[k], dirs[k], tnear);
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, rtc_scene_.get(), &ctx, &rh);
        bool any = false;
        for (int k = 0; k < n; ++k) {
            if (!valid[k]) continue;
            walks[k].hit = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID
                               ? Hit{}
                               : hit_at(origins[k], dirs[k], rh.ray.tfar[k],
                                        triangle_of(rh.hit.geomID[k], rh.hit.primID[k]));
            if (crosses_pane(dirs[k], walks[k])) {
                origins[k] = walks[k].hit.point;
                any = true;
            } else {
                valid[k] = 0;
            }
        }
        if (!any) return;
    }
    for (int k = 0; k < n; ++k)
        if (valid[k]) walks[k].carried = 0.0;  // as for one ray: too deep a stack of panes
}

void Scene::transmittance_to_sky(Vec3 o, const Vec3* dirs, int n, double* out) const {
    if (n == 0) return;
    if (glass_scene_) {
        ThroughGlass walks[kPacket];
        trace_through_glass(o, dirs, n, walks);
        for (int k = 0; k < n; ++k) out[k] = walks[k].hit.found ? 0.0 : walks[k].carried;
        return;
    }
    double unlimited[kPacket];
    std::fill(unlimited, unlimited + n, kInfinity);
    transmittance(o, dirs, unlimited, n, out);
}

void Scene::intersect(const Vec3* origins, const Vec3* dirs, int n, Hit* hits) const {
    if (n == 0) return;
    if (n == 1) {  // a strategy that draws one ray at a time: no packet to gain from
        hits[0] = intersect(origins[0], dirs[0], 0.0, kInfinity);
        return;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    alignas(64) int valid[kPacket];
    alignas(64) RTCRayHit16 rh;
    for (int k = 0; k < kPacket; ++k) {
        valid[k] = k < n ? -1 : 0;
        if (k >= n) continue;
        if (ray_log_) record(origins[k], dirs[k], 0.0, kInfinity, false, kAllMasks);
        set_lane(rh.ray, k, origins[k], dirs[k], 0.0f);
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, rtc_scene_.get(), &ctx, &rh);
    for (int k = 0; k < n; ++k)
        hits[k] = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID
                      ? Hit{}
                      : hit_at(origins[k], dirs[k], rh.ray.tfar[k],
                               triangle_of(rh.hit.geomID[k], rh.hit.primID[k]));
}

}  // namespace fenestra
