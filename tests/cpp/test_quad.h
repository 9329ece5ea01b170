#pragma once
// Test scenes built of quads.
#include <vector>

#include "scene/scene_desc.h"

namespace fenestra {

// The parallelogram o, o + u, o + u + v, o + v as a mesh of two triangles.
inline void quad(SceneDesc& d, const char* name, Vec3 o, Vec3 u, Vec3 v, const Material& m) {
    std::vector<double> verts;
    for (Vec3 p : {o, o + u, o + u + v, o + v}) verts.insert(verts.end(), {p.x, p.y, p.z});
    d.add_mesh(name, verts, {0, 1, 2, 0, 2, 3}, m, {});
}

}  // namespace fenestra
