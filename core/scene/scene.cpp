#include "scene/scene.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>

#include <limits>
#include <stdexcept>

#include "scene/glass.h"

namespace fenestra {
namespace {

// Glass panes a shadow ray may cross before it is treated as blocked.
constexpr int kMaxGlassCrossings = 32;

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

    RTCGeometry geom = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                           RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                           desc.vertex_count()));
    std::copy(vertices_.begin(), vertices_.end(), vb);
    auto* ib = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(uint32_t), desc.triangle_count()));
    std::copy(triangles_.begin(), triangles_.end(), ib);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(rtc_scene_.get(), geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(rtc_scene_.get());

    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (std::size_t i = 0; i < desc.vertex_count(); ++i) {
        Vec3 p{vertices_[3 * i], vertices_[3 * i + 1], vertices_[3 * i + 2]};
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    lo_ = lo;
    hi_ = hi;
    center_ = (lo + hi) * 0.5;
    radius_ = std::max(1e-3, 0.5 * length(hi - lo));
    // About 30 float ulps at the scene's largest coordinate.
    epsilon_ = 2e-6 * std::max(1.0, length(center_) + radius_);

    const std::size_t nt = desc.triangle_count();
    normals_.resize(nt);
    areas_.resize(nt);
    for (uint32_t t = 0; t < nt; ++t) {
        Vec3 c = cross(vertex(t, 1) - vertex(t, 0), vertex(t, 2) - vertex(t, 0));
        areas_[t] = 0.5 * length(c);
        normals_[t] = normalize(c);
        const Material& m = material(t);
        if (m.kind == Material::Kind::Glass) has_glass_ = true;
        if (m.kind == Material::Kind::Emitter && !m.luminance.is_black()) emitters_.push_back(t);
    }
}

Vec3 Scene::vertex(uint32_t triangle, int k) const {
    const float* v = &vertices_[3 * triangles_[3 * triangle + k]];
    return {v[0], v[1], v[2]};
}

void Scene::record(Vec3 o, Vec3 d, double tnear, double tfar, bool occlusion) const {
    RayRecord r{{float(o.x), float(o.y), float(o.z)},
                {float(d.x), float(d.y), float(d.z)},
                float(tnear),
                float(tfar),
                occlusion};
    int slot = tbb::this_task_arena::current_thread_index();
    (*ray_log_)[slot].push_back(r);
}

Hit Scene::intersect(Vec3 o, Vec3 d, double tnear, double tfar) const {
    if (ray_log_) record(o, d, tnear, tfar, false);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = embree_ray(o, d, tnear, tfar);
    rtcIntersect1(rtc_scene_.get(), &ctx, &rh);
    Hit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.found = true;
    h.t = rh.ray.tfar;
    h.triangle = rh.hit.primID;
    h.point = o + d * h.t;
    h.normal = normals_[h.triangle];
    return h;
}

double Scene::transmittance(Vec3 o, Vec3 d, double distance) const {
    const double tfar =
        distance == std::numeric_limits<double>::infinity() ? distance : distance - epsilon_;
    if (!has_glass_) {
        if (ray_log_) record(o, d, 0.0, tfar, true);
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRay ray = embree_ray(o, d, 0.0, tfar).ray;
        rtcOccluded1(rtc_scene_.get(), &ctx, &ray);
        return ray.tfar < 0 ? 0.0 : 1.0;
    }
    ThroughGlass walk = trace_through_glass(o, d, tfar);
    return walk.hit.found ? 0.0 : walk.carried;
}

Scene::ThroughGlass Scene::trace_through_glass(Vec3 o, Vec3 d, double tfar) const {
    ThroughGlass walk;
    double travelled = 0.0;
    for (int crossing = 0; crossing <= kMaxGlassCrossings; ++crossing) {
        walk.hit = intersect(o + d * travelled, d, crossing ? epsilon_ : 0.0, tfar - travelled);
        if (!walk.hit.found) return walk;
        const Material& m = material(walk.hit.triangle);
        if (m.kind != Material::Kind::Glass) return walk;
        walk.carried *= thin_glass(dot(d, walk.hit.normal), m.ior, m.transmissivity).transmittance;
        travelled += walk.hit.t;
    }
    walk.carried = 0.0;  // a stack of panes this deep lets nothing through
    return walk;
}

}  // namespace fenestra
