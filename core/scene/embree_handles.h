#pragma once
// Owning handles for Embree objects.
#include <embree3/rtcore.h>

#include <memory>

namespace fenestra {

struct EmbreeDeviceDeleter {
    void operator()(RTCDevice d) const { rtcReleaseDevice(d); }
};
struct EmbreeSceneDeleter {
    void operator()(RTCScene s) const { rtcReleaseScene(s); }
};
using EmbreeDevice = std::unique_ptr<RTCDeviceTy, EmbreeDeviceDeleter>;
using EmbreeScene = std::unique_ptr<RTCSceneTy, EmbreeSceneDeleter>;

}  // namespace fenestra
