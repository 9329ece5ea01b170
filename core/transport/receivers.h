#pragma once
// What light is measured by: the pinhole camera (optional) and the sensors.
#include <optional>

#include "film/camera.h"
#include "film/sensors.h"

namespace fenestra {

struct Receivers {
    std::optional<Camera> camera;
    Sensors sensors;  // points already lifted off the surface they sit on
    std::size_t pixel_count() const {
        return camera ? static_cast<std::size_t>(camera->width) * camera->height : 0;
    }
};

}  // namespace fenestra
