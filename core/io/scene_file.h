#pragma once
// The scene file: a versioned JSON document plus one binary sidecar holding the arrays, laid
// out so numpy can read each one directly (np.fromfile with dtype, count and offset).
#include <string>

#include "scene/scene_desc.h"

namespace fenestra {

constexpr int kSceneFileVersion = 1;

// Writes the sidecar, then `path` (conventionally X.fenestra.json). The sidecar is `path` with
// its ".json" replaced by ".bin" (X.fenestra.bin), or `path` + ".bin" when it does not end in
// ".json"; the JSON names it by basename and it is looked up next to the JSON on load.
// JSON: {"format": "fenestra-scene", "version": 1, "buffer", "arrays", "materials", "meshes",
// "sky", "sun", "camera", "sensors", "region"}; "arrays" maps a name to {"dtype", "shape",
// "offset" (bytes, a multiple of 8), "count" (elements)}: vertices (N,3) <f4, triangles (M,3)
// <u4, material_ids (M,) <u4, portal_tags (M,) <i4, and sky_theta_deg, sky_phi_deg,
// sky_luminance (T,P), sensor_points, sensor_normals (K,3) as <f8, which the sky and sensors
// sections refer to by name. Absent sections are null. Warnings are not saved. Throws
// std::runtime_error naming the path when a file cannot be written.
void save_scene(const SceneDesc& scene, const std::string& path);
// Throws std::runtime_error naming the file and the problem: unreadable, not JSON, wrong
// version, missing or inconsistent buffers, indices out of range. Values go through the same
// constructors as building the scene by hand; their std::invalid_argument is rethrown as
// std::runtime_error "scene file 'PATH': SECTION: <the same message>", so a bad file is always
// one exception type. A sky loads as a table: its description() is "table".
SceneDesc load_scene(const std::string& path);

}  // namespace fenestra
