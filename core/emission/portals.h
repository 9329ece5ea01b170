#pragma once
// The openings light is sent through (Algorithm 1 of METHOD.md): window and door faces as they
// are, and each connected group of opening faces replaced by the triangles of its convex hull.
// Or, with no marking at all, the scene's glass panes as windows (PortalSource::GlassPanes):
// what the portal strategies emit through, and outdoor bounces aim at, when nothing is marked.
#include <embree3/rtcore.h>

#include <memory>
#include <string>
#include <vector>

#include "math/rng.h"
#include "scene/embree_handles.h"
#include "scene/scene.h"

namespace fenestra {

struct PortalTriangle {
    Vec3 a, b, c, normal;  // unit normal
    double area = 0;
    int plane = 0;  // index into Portals::planes()
    // The side daylight comes from: +1 the normal's, -1 the other, 0 either (marked portals,
    // and panes whose two sides see as much sky).
    int outdoor_side = 0;
};

// Portal triangles grouped by orientation: sums over |v·n| run over planes, not triangles.
struct PortalPlane {
    Vec3 normal;  // n and -n are one plane for |v·n|: the one with n.z >= 0
    double area = 0;
};

// Where a line crosses a portal triangle: which one, and the (u1, u2) in [0,1]² that
// sample_point maps there.
struct PortalCrossing {
    uint32_t triangle;
    double u1, u2;
};

enum class PortalSource { FaceTags, GlassPanes };

// Glass of more triangles than this is not taken for windows (curved glazing, a vase): an
// aimed bounce weighs every pane, which would cost more than the aiming saves.
inline constexpr std::size_t kMaxGlassPanes = 256;

// Whether any face is tagged window, door or opening.
bool has_portal_faces(const Scene& scene);
// Whether the scene's glass is few enough triangles (kMaxGlassPanes) to stand in for portals.
bool glass_can_be_portals(const Scene& scene);

class Portals {
  public:
    explicit Portals(const Scene& scene, PortalSource source = PortalSource::FaceTags);
    Portals(const Portals&) = delete;
    Portals& operator=(const Portals&) = delete;

    bool empty() const { return triangles_.empty(); }
    PortalSource source() const { return source_; }
    const std::vector<PortalTriangle>& triangles() const { return triangles_; }
    const std::vector<std::string>& warnings() const { return warnings_; }
    double total_area() const { return total_area_; }
    const std::vector<PortalPlane>& planes() const { return planes_; }

    // A(v) = Σ_t S_t |v·n_t|: the portals' projected area seen from direction v.
    double projected_area(Vec3 v) const;
    // A triangle with probability S_t |v·n_t| / A(v) (equation 1), from one uniform number;
    // `a_of_v` is projected_area(v).
    std::size_t choose_triangle(Vec3 v, double a_of_v, double u) const;
    // A point uniform on triangle t.
    Vec3 sample_point(std::size_t t, double u1, double u2) const;
    // N(x, v): how many portal triangles the line through `origin` along `direction` crosses;
    // all of them, lowest triangle first, go to `where` when given.
    int crossings(Vec3 origin, Vec3 direction, std::vector<PortalCrossing>* where = nullptr) const;
    // Whether the segment from `origin` along unit `direction` up to `distance` crosses one.
    bool crosses(Vec3 origin, Vec3 direction, double distance) const;

  private:
    void add_opening_hulls(const Scene& scene, const std::vector<uint32_t>& opening_triangles);
    // Each pane's outdoor side: the one from which more of a fixed set of cosine-distributed
    // rays reach the sky.
    void find_outdoor_sides(const Scene& scene);

    void group_planes();

    PortalSource source_;
    std::vector<PortalTriangle> triangles_;
    std::vector<PortalPlane> planes_;
    std::vector<std::string> warnings_;
    double total_area_ = 0;
    EmbreeDevice device_;
    EmbreeScene rtc_scene_;  // the portal triangles alone, for counting crossings
    Vec3 origin_;            // the Embree copy is stored relative to this, for float precision
};

}  // namespace fenestra
