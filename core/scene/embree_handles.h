#pragma once
// Owning handles for Embree objects, and the ray record Embree takes.
#include <embree3/rtcore.h>

#include <limits>
#include <memory>

#include "math/vec3.h"

namespace fenestra {

struct EmbreeDeviceDeleter {
    void operator()(RTCDevice d) const { rtcReleaseDevice(d); }
};
struct EmbreeSceneDeleter {
    void operator()(RTCScene s) const { rtcReleaseScene(s); }
};
using EmbreeDevice = std::unique_ptr<RTCDeviceTy, EmbreeDeviceDeleter>;
using EmbreeScene = std::unique_ptr<RTCSceneTy, EmbreeSceneDeleter>;

// A ray with no hit yet; an infinite tfar stays infinite in float.
inline RTCRayHit embree_ray(Vec3 o, Vec3 d, double tnear, double tfar) {
    RTCRayHit rh{};
    rh.ray.org_x = static_cast<float>(o.x);
    rh.ray.org_y = static_cast<float>(o.y);
    rh.ray.org_z = static_cast<float>(o.z);
    rh.ray.dir_x = static_cast<float>(d.x);
    rh.ray.dir_y = static_cast<float>(d.y);
    rh.ray.dir_z = static_cast<float>(d.z);
    rh.ray.tnear = static_cast<float>(tnear);
    rh.ray.tfar = tfar == std::numeric_limits<double>::infinity()
                      ? std::numeric_limits<float>::infinity()
                      : static_cast<float>(tfar);
    rh.ray.mask = 0xFFFFFFFF;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    return rh;
}

}  // namespace fenestra
