#pragma once
// Illuminance sensors: points with a normal, reading lux on that plane.
#include <vector>

#include "math/vec3.h"

namespace fenestra {

struct Sensors {
    std::vector<Vec3> points, normals;  // normals are unit after construction

    Sensors() = default;
    Sensors(std::vector<Vec3> points, std::vector<Vec3> normals);
    std::size_t size() const { return points.size(); }
};

}  // namespace fenestra
