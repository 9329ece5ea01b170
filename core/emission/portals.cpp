#include "emission/portals.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <numeric>
#include <stdexcept>
#include <type_traits>

#include "math/frame.h"
#include "math/sampling.h"

namespace fenestra {
namespace {

// Union-find over triangles that share a (welded) vertex: the connected groups of openings.
class Groups {
  public:
    explicit Groups(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
    std::size_t find(std::size_t i) {
        while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
        return i;
    }
    void join(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

  private:
    std::vector<std::size_t> parent_;
};

PortalTriangle make_triangle(Vec3 a, Vec3 b, Vec3 c) {
    Vec3 n = cross(b - a, c - a);
    double len = length(n);
    return {a, b, c, len > 0 ? n / len : Vec3{0, 0, 1}, 0.5 * len};
}

// Runs qhull ("Qt": triangulated output) on points of dimension `dim`; returns, per facet, the
// indices of its vertices, or an empty list when qhull refuses (flat or degenerate input).
std::vector<std::vector<int>> qhull_facets(const std::vector<double>& coords, int dim) {
    std::vector<std::vector<int>> facets;
    std::FILE* errors = std::fopen("/dev/null", "w");
    qhT qh_storage;
    qhT* qh = &qh_storage;
    QHULL_LIB_CHECK
    qh_zero(qh, errors);
    std::vector<double> points(coords);
    char options[] = "qhull Qt";
    int exit_code = qh_new_qhull(qh, dim, static_cast<int>(points.size() / dim), points.data(),
                                 False, options, nullptr, errors);
    if (exit_code == 0) {
        facetT* facet;
        FORALLfacets {
            std::vector<int> ids;
            vertexT *vertex, **vertexp;
            FOREACHvertex_(facet->vertices) ids.push_back(qh_pointid(qh, vertex->point));
            facets.push_back(ids);
        }
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong, totlong;
    qh_memfreeshort(qh, &curlong, &totlong);
    if (errors) std::fclose(errors);
    return facets;
}

// Collects the distinct portal triangles along a ray (Embree may report one twice); hits are
// rejected so traversal visits all. Every one is kept: a learned density through the portals
// sums a term per crossed triangle, so a line through more than the few that fit in place
// must still list them all.
struct CrossingsContext {
    RTCIntersectContext context;         // first, so Embree's pointer is also ours
    static constexpr int kInPlace = 16;  // most lines cross far fewer: no allocation for them
    std::array<PortalCrossing, kInPlace> first;
    std::vector<PortalCrossing> more;
    int count = 0;

    bool has(unsigned triangle) const {
        auto same = [triangle](const PortalCrossing& c) { return c.triangle == triangle; };
        return std::any_of(first.begin(), first.begin() + std::min(count, kInPlace), same) ||
               std::any_of(more.begin(), more.end(), same);
    }
    void add(const PortalCrossing& c) {
        if (count < kInPlace)
            first[count] = c;
        else
            more.push_back(c);
        ++count;
    }
};
// Embree hands the filter its own context's address: ours must start with it.
static_assert(std::is_standard_layout_v<CrossingsContext>);

void collect_hit(const RTCFilterFunctionNArguments* args) {
    auto* ctx = reinterpret_cast<CrossingsContext*>(args->context);
    const unsigned prim = RTCHitN_primID(args->hit, args->N, 0);
    if (!ctx->has(prim)) {
        // Embree's (u, v) weigh corners b and c; sample_point's (u1, u2) invert that map.
        const double u = RTCHitN_u(args->hit, args->N, 0), v = RTCHitN_v(args->hit, args->N, 0);
        const double s = std::clamp(u + v, 0.0, 1.0);
        ctx->add({prim, s * s, s > 0 ? std::clamp(u / s, 0.0, 1.0) : 0.0});
    }
    args->valid[0] = 0;
}

}  // namespace

bool has_portal_faces(const Scene& scene) {
    for (uint32_t t = 0; t < scene.triangle_count(); ++t)
        if (scene.portal_tag(t) != static_cast<int32_t>(PortalTag::None)) return true;
    return false;
}

bool glass_can_be_portals(const Scene& scene) {
    std::size_t glass = 0;
    for (uint32_t t = 0; t < scene.triangle_count(); ++t)
        glass += scene.material(t).kind == Material::Kind::Glass;
    return glass <= kMaxGlassPanes;
}

Portals::Portals(const Scene& scene, PortalSource source) : source_(source) {
    std::vector<uint32_t> openings;
    for (uint32_t t = 0; t < scene.triangle_count(); ++t) {
        const int32_t tag = scene.portal_tag(t);
        const bool as_is = source == PortalSource::GlassPanes
                               ? scene.material(t).kind == Material::Kind::Glass
                               : tag == static_cast<int32_t>(PortalTag::Window) ||
                                     tag == static_cast<int32_t>(PortalTag::Door);
        if (as_is)
            triangles_.push_back(
                make_triangle(scene.vertex(t, 0), scene.vertex(t, 1), scene.vertex(t, 2)));
        else if (source == PortalSource::FaceTags &&
                 tag == static_cast<int32_t>(PortalTag::Opening))
            openings.push_back(t);
    }
    if (!openings.empty()) add_opening_hulls(scene, openings);
    if (source == PortalSource::GlassPanes) find_outdoor_sides(scene);
    for (const auto& p : triangles_) total_area_ += p.area;
    if (triangles_.empty()) return;
    group_planes();

    origin_ = scene.center();
    device_.reset(rtcNewDevice(nullptr));
    rtc_scene_.reset(rtcNewScene(device_.get()));
    RTCGeometry geom = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                           RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                           3 * triangles_.size()));
    auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), triangles_.size()));
    for (std::size_t t = 0; t < triangles_.size(); ++t) {
        const PortalTriangle& p = triangles_[t];
        const Vec3 corners[3] = {p.a - origin_, p.b - origin_, p.c - origin_};
        for (int k = 0; k < 3; ++k) {
            vb[9 * t + 3 * k] = static_cast<float>(corners[k].x);
            vb[9 * t + 3 * k + 1] = static_cast<float>(corners[k].y);
            vb[9 * t + 3 * k + 2] = static_cast<float>(corners[k].z);
            ib[3 * t + k] = static_cast<uint32_t>(3 * t + k);
        }
    }
    rtcSetGeometryIntersectFilterFunction(geom, collect_hit);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(rtc_scene_.get(), geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(rtc_scene_.get());
}

void Portals::find_outdoor_sides(const Scene& scene) {
    constexpr int kRaysPerSide = 2 * Scene::kPacket;
    for (std::size_t t = 0; t < triangles_.size(); ++t) {
        PortalTriangle& p = triangles_[t];
        const Vec3 centre = (p.a + p.b + p.c) / 3.0;
        Rng rng(0x51DE, t);  // the same rays every time: the sides do not change between runs
        int sky[2] = {0, 0};
        for (int side = 0; side < 2; ++side) {
            const Frame frame(side == 0 ? p.normal : -p.normal);
            const Vec3 origin = centre + frame.n * scene.epsilon();
            for (int k = 0; k < kRaysPerSide; k += Scene::kPacket) {
                Vec3 directions[Scene::kPacket];
                double carried[Scene::kPacket];
                for (Vec3& d : directions) d = frame.to_world(sample_cosine_hemisphere(rng));
                scene.transmittance_to_sky(origin, directions, Scene::kPacket, carried);
                for (double c : carried) sky[side] += c > 0;
            }
        }
        p.outdoor_side = sky[0] > sky[1] ? 1 : sky[0] < sky[1] ? -1 : 0;
    }
}

void Portals::add_opening_hulls(const Scene& scene, const std::vector<uint32_t>& openings) {
    // Weld corners by position: separate meshes of one frame still form one group.
    std::map<std::array<double, 3>, std::size_t> welded;
    std::vector<std::array<std::size_t, 3>> corners(openings.size());
    std::vector<Vec3> positions;
    for (std::size_t i = 0; i < openings.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            Vec3 p = scene.vertex(openings[i], k);
            auto [it, inserted] = welded.try_emplace({p.x, p.y, p.z}, positions.size());
            if (inserted) positions.push_back(p);
            corners[i][k] = it->second;
        }
    Groups vertex_groups(positions.size());
    for (const auto& c : corners) {
        vertex_groups.join(c[0], c[1]);
        vertex_groups.join(c[1], c[2]);
    }
    std::map<std::size_t, std::vector<std::size_t>> group_vertices;
    for (std::size_t v = 0; v < positions.size(); ++v)
        group_vertices[vertex_groups.find(v)].push_back(v);
    std::map<std::size_t, Vec3> group_normal;  // of any one face, for a flat group's plane
    std::map<std::size_t, double> group_area;  // of its own faces
    std::map<std::size_t, int> group_faces;
    for (std::size_t i = 0; i < openings.size(); ++i) {
        const std::size_t root = vertex_groups.find(corners[i][0]);
        group_normal.try_emplace(root, scene.normal(openings[i]));
        group_area[root] += scene.area(openings[i]);
        ++group_faces[root];
    }

    for (const auto& [root, members] : group_vertices) {
        std::vector<Vec3> pts;
        std::vector<double> coords;
        for (std::size_t v : members) {
            pts.push_back(positions[v]);
            coords.insert(coords.end(), {positions[v].x, positions[v].y, positions[v].z});
        }
        const std::size_t before = triangles_.size();
        for (const auto& f : qhull_facets(coords, 3))
            if (f.size() == 3) triangles_.push_back(make_triangle(pts[f[0]], pts[f[1]], pts[f[2]]));
        if (triangles_.size() == before) {
            // qhull refuses a flat frame: the aperture is then the convex polygon the frame
            // spans in its own plane, fanned into triangles.
            const Frame plane(group_normal.at(root));
            std::vector<double> flat;
            for (Vec3 p : pts)
                flat.insert(flat.end(), {dot(p - pts[0], plane.s), dot(p - pts[0], plane.t)});
            std::vector<int> hull;
            for (const auto& edge : qhull_facets(flat, 2))
                hull.insert(hull.end(), edge.begin(), edge.end());
            std::sort(hull.begin(), hull.end());
            hull.erase(std::unique(hull.begin(), hull.end()), hull.end());
            double cx = 0, cy = 0;
            for (int h : hull) {
                cx += flat[2 * h] / hull.size();
                cy += flat[2 * h + 1] / hull.size();
            }
            std::sort(hull.begin(), hull.end(), [&](int a, int b) {
                return std::atan2(flat[2 * a + 1] - cy, flat[2 * a] - cx) <
                       std::atan2(flat[2 * b + 1] - cy, flat[2 * b] - cx);
            });
            for (std::size_t k = 1; k + 1 < hull.size(); ++k)
                triangles_.push_back(make_triangle(pts[hull[0]], pts[hull[k]], pts[hull[k + 1]]));
        }
        if (triangles_.size() == before) {
            warnings_.push_back(
                "an opening group of " + std::to_string(pts.size()) +
                " vertices has no convex hull (degenerate); it is not used as a portal");
            continue;
        }
        double hull_area = 0;
        for (std::size_t t = before; t < triangles_.size(); ++t) hull_area += triangles_[t].area;
        // A frame's hull adds the aperture it surrounds; one that adds nothing is a piece of a
        // frame that shares no corner with the rest, or a face that fills its own aperture.
        if (hull_area <= group_area.at(root) * (1 + 1e-9))
            warnings_.push_back(
                "an opening group of " + std::to_string(group_faces.at(root)) +
                " faces spans no aperture (its convex hull is no larger than its faces): the "
                "faces of one frame must share their corner vertices, and a face that fills an "
                "aperture is tagged window or door");
    }
}

void Portals::group_planes() {
    std::map<std::array<double, 3>, int> index;
    for (PortalTriangle& t : triangles_) {
        Vec3 n = t.normal;
        if (n.z < 0 || (n.z == 0 && (n.y < 0 || (n.y == 0 && n.x < 0)))) n = -n;
        auto [it, inserted] = index.try_emplace({n.x, n.y, n.z}, static_cast<int>(planes_.size()));
        if (inserted) planes_.push_back({n, 0.0});
        t.plane = it->second;
        planes_[t.plane].area += t.area;
    }
}

double Portals::projected_area(Vec3 v) const {
    double a = 0;
    for (const auto& p : planes_) a += p.area * std::abs(dot(v, p.normal));
    return a;
}

std::size_t Portals::choose_triangle(Vec3 v, double a_of_v, double u) const {
    double target = u * a_of_v, sum = 0;
    std::size_t last = 0;
    for (std::size_t t = 0; t < triangles_.size(); ++t) {
        double w = triangles_[t].area * std::abs(dot(v, triangles_[t].normal));
        if (w <= 0) continue;
        last = t;
        sum += w;
        if (target < sum) return t;
    }
    return last;
}

Vec3 Portals::sample_point(std::size_t t, double u1, double u2) const {
    const PortalTriangle& p = triangles_[t];
    Vec3 b = sample_triangle(u1, u2);
    return p.a * b.x + p.b * b.y + p.c * b.z;
}

int Portals::crossings(Vec3 ray_origin, Vec3 direction, std::vector<PortalCrossing>* where) const {
    const Vec3 origin = ray_origin - origin_;
    CrossingsContext ctx;
    rtcInitIntersectContext(&ctx.context);
    RTCRayHit rh = embree_ray(origin, direction, 0.0, std::numeric_limits<double>::infinity());
    rtcIntersect1(rtc_scene_.get(), &ctx.context, &rh);
    if (where) {
        where->assign(ctx.first.begin(),
                      ctx.first.begin() + std::min(ctx.count, CrossingsContext::kInPlace));
        where->insert(where->end(), ctx.more.begin(), ctx.more.end());
        // Traversal order is Embree's; sorting makes "the first crossing" a fixed choice.
        std::sort(where->begin(), where->end(),
                  [](const PortalCrossing& a, const PortalCrossing& b) {
                      return a.triangle < b.triangle;
                  });
    }
    return ctx.count;
}

bool Portals::crosses(Vec3 origin, Vec3 direction, double distance) const {
    if (triangles_.empty()) return false;
    RTCIntersectContext ctx;  // the counting filter is for intersections, not occlusion
    rtcInitIntersectContext(&ctx);
    RTCRay ray = embree_ray(origin - origin_, direction, 0.0, distance).ray;
    rtcOccluded1(rtc_scene_.get(), &ctx, &ray);
    return ray.tfar < 0;
}

}  // namespace fenestra
