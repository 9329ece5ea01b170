#pragma once
// A scene as plain data: what the user built, what a scene file stores, what gets compiled
// for tracing.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "film/camera.h"
#include "film/sensors.h"
#include "scene/material.h"
#include "sky/sky.h"
#include "sky/sun.h"

namespace fenestra {

// Face tags: which triangles are portals, and of which kind.
enum class PortalTag : int32_t { None = 0, Window = 1, Door = 2, Opening = 3 };

struct MeshRange {
    std::string name;
    uint32_t first_triangle = 0, triangle_count = 0;
};

struct Region {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixel rectangle [x0,x1) x [y0,y1)
};

struct SceneDesc {
    std::vector<float> vertices;         // 3 per vertex
    std::vector<uint32_t> triangles;     // 3 per triangle, global vertex indices
    std::vector<uint32_t> material_ids;  // per triangle, into materials
    std::vector<int32_t> portal_tags;    // per triangle, PortalTag values
    std::vector<Material> materials;
    std::vector<MeshRange> meshes;
    std::optional<Sky> sky;
    std::optional<Sun> sun;
    std::optional<Camera> camera;
    std::optional<Sensors> sensors;
    std::optional<Region> region;
    std::vector<std::string> warnings;  // e.g. degenerate triangles dropped

    // Validates and appends a mesh. vertices: 3 per vertex; triangles: 3 per triangle,
    // indices into this mesh's vertices; portal_tags: empty or one per triangle.
    void add_mesh(const std::string& name, const std::vector<double>& vertices,
                  const std::vector<int64_t>& triangles, const Material& material,
                  const std::vector<int64_t>& portal_tags);

    std::size_t vertex_count() const { return vertices.size() / 3; }
    std::size_t triangle_count() const { return triangles.size() / 3; }
    void check_region() const;
};

}  // namespace fenestra
