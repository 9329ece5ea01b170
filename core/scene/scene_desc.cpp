#include "scene/scene_desc.h"

#include <stdexcept>

namespace fenestra {
namespace {

constexpr double kMaxCoordinate = 1e7;  // metres

}  // namespace

void SceneDesc::add_mesh(const std::string& name, const std::vector<double>& verts,
                         const std::vector<int64_t>& tris, const Material& material,
                         const std::vector<int64_t>& tags) {
    const std::string where = "mesh '" + name + "': ";
    if (verts.size() % 3 || tris.size() % 3)
        throw std::invalid_argument(where + "vertices and triangles need 3 values per row");
    const std::size_t nv = verts.size() / 3, nt = tris.size() / 3;
    for (double v : verts) {
        if (!std::isfinite(v))
            throw std::invalid_argument(where + "vertices contain NaN or infinite values");
        // Stored and traced as float; Embree asserts on coordinates near float's range.
        if (std::abs(v) > kMaxCoordinate)
            throw std::invalid_argument(where + "vertices out of range: coordinate " +
                                        std::to_string(v) + " is beyond +-1e7 m");
    }
    for (int64_t i : tris)
        if (i < 0 || static_cast<std::size_t>(i) >= nv)
            throw std::invalid_argument(where + "triangle index " + std::to_string(i) +
                                        " out of range [0, " + std::to_string(nv) + ")");
    if (!tags.empty() && tags.size() != nt)
        throw std::invalid_argument(where + "portal needs one tag per triangle (" +
                                    std::to_string(tags.size()) + " tags, " + std::to_string(nt) +
                                    " triangles)");
    for (int64_t t : tags)
        if (t < 0 || t > 3)
            throw std::invalid_argument(where +
                                        "portal tags must be 0 none, 1 window, 2 door or "
                                        "3 opening, got " +
                                        std::to_string(t));

    uint32_t material_id = static_cast<uint32_t>(materials.size());
    materials.push_back(material);
    const uint32_t base = static_cast<uint32_t>(vertex_count());
    for (double v : verts) vertices.push_back(static_cast<float>(v));
    MeshRange range{name, static_cast<uint32_t>(triangle_count()), 0};
    std::size_t dropped = 0;
    for (std::size_t t = 0; t < nt; ++t) {
        // Zero area as traced, in float: a triangle can collapse only after rounding.
        auto p = [&](int k) {
            const float* v = &vertices[3 * (base + tris[3 * t + k])];
            return Vec3{v[0], v[1], v[2]};
        };
        if (length(cross(p(1) - p(0), p(2) - p(0))) == 0) {
            ++dropped;
            continue;
        }
        for (int k = 0; k < 3; ++k)
            triangles.push_back(base + static_cast<uint32_t>(tris[3 * t + k]));
        material_ids.push_back(material_id);
        portal_tags.push_back(tags.empty() ? 0 : static_cast<int32_t>(tags[t]));
        ++range.triangle_count;
    }
    if (dropped)
        warnings.push_back(where + std::to_string(dropped) +
                           " degenerate (zero-area) triangles dropped");
    meshes.push_back(range);
}

void SceneDesc::check_region() const {
    if (!region) return;
    const Region& r = *region;
    if (r.x0 < 0 || r.y0 < 0 || r.x1 <= r.x0 || r.y1 <= r.y0)
        throw std::invalid_argument(
            "region must be (x0, y0, x1, y1) with 0 <= x0 < x1, 0 <= y0 < y1");
    if (camera && (r.x1 > camera->width || r.y1 > camera->height))
        throw std::invalid_argument("region extends beyond the camera film");
}

}  // namespace fenestra
