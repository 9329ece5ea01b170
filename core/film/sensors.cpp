#include "film/sensors.h"

#include <stdexcept>
#include <string>

namespace fenestra {

Sensors::Sensors(std::vector<Vec3> p, std::vector<Vec3> n)
    : points(std::move(p)), normals(std::move(n)) {
    if (points.size() != normals.size())
        throw std::invalid_argument("sensors need as many normals as points (" +
                                    std::to_string(points.size()) + " points, " +
                                    std::to_string(normals.size()) + " normals)");
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!is_finite(points[i]) || !is_finite(normals[i]))
            throw std::invalid_argument("sensor " + std::to_string(i) +
                                        " has a NaN or infinite point or normal");
        double len = length(normals[i]);
        if (!(len > 1e-12))
            throw std::invalid_argument("sensor " + std::to_string(i) +
                                        " has a normal of zero length");
        normals[i] = normals[i] / len;
    }
}

}  // namespace fenestra
