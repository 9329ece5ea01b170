#include "transport/light_tracer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "math/frame.h"
#include "math/sampling.h"
#include "scene/glass.h"

namespace fenestra {
namespace {

// A path this long has carried nothing measurable for hundreds of bounces; it only guards
// against a scene of perfect reflectors.
constexpr int kMaxVertices = 1024;
// Russian roulette against what the ray was emitted with: a path carries on in full until its
// flux falls below this share of that, and survivors keep the share (times the weight of the
// bounce that follows, at most 2 for an aimed or guided one). Roulette with probability
// max(ρ) at every bounce made the few rays that survive a sunlit ground (ρ 0.2) carry 5 times
// its light into the windows; on the house that doubled the region's error.
constexpr double kRouletteFloor = 0.1;

Vec3 reflect(Vec3 d, Vec3 n) {
    return d - n * (2 * dot(d, n));
}

}  // namespace

LightTracer::LightTracer(const Scene& scene, const Receivers& receivers, const BounceGuide* guide,
                         const Portals* portals)
    : scene_(scene), receivers_(receivers), guide_(guide) {
    if (portals && !portals->empty()) {
        portal_bounce_.emplace(*portals);
        portals_are_panes_ = portals->source() == PortalSource::GlassPanes;
    }
    const Sensors& sensors = receivers_.sensors;
    std::map<std::tuple<double, double, double>, std::vector<std::pair<double, int>>> by_normal;
    for (std::size_t s = 0; s < sensors.size(); ++s) {
        const Vec3 n = sensors.normals[s];
        by_normal[{n.x, n.y, n.z}].emplace_back(dot(n, sensors.points[s]), static_cast<int>(s));
    }
    for (auto& [n, members] : by_normal) {
        std::sort(members.begin(), members.end());
        SensorGroup g{{std::get<0>(n), std::get<1>(n), std::get<2>(n)}, {}, {}};
        for (auto [offset, s] : members) {
            g.offsets.push_back(offset);
            g.sensors.push_back(s);
        }
        sensor_groups_.push_back(std::move(g));
    }
}

int LightTracer::connect_to_camera(Vec3 x, Vec3 side, Rgb factor, RayScratch& out) const {
    if (!receivers_.camera) return -1;
    const Camera& cam = *receivers_.camera;
    const Vec3 to_cam = cam.position - x;
    const double facing = dot(side, to_cam);  // unnormalised: no root for faces turned away
    if (facing <= 0) return -1;
    const double dist2 = dot(to_cam, to_cam), dist = std::sqrt(dist2), inv_dist = 1 / dist;
    const Vec3 d = to_cam * inv_dist;
    const Camera::Projection proj = cam.project(-d);
    if (!proj.visible) return -1;
    out.count_traced();
    const double t = scene_.transmittance(x, d, dist);
    if (t == 0) return -1;
    // Pixel value = mean radiance over the pixel's area on the image plane at unit distance.
    const double cos_x = facing * inv_dist, c = proj.cos_axis;
    out.add_pixel(proj.pixel, factor * (t * cos_x / (dist2 * cam.pixel_area() * c * c * c)));
    return proj.pixel;
}

bool LightTracer::connect_to_sensors(Vec3 x, Vec3 side, Rgb factor, RayScratch& out) const {
    const Sensors& sensors = receivers_.sensors;
    bool reached = false;
    const double y = factor.luminance();
    // The shadow rays leave x together, as packets.
    int targets[Scene::kPacket];
    Vec3 directions[Scene::kPacket];
    double distances[Scene::kPacket], dist2[Scene::kPacket], proj_x[Scene::kPacket],
        proj_s[Scene::kPacket], carried[Scene::kPacket];
    int m = 0;
    auto flush = [&] {
        scene_.transmittance(x, directions, distances, m, carried);
        for (int k = 0; k < m; ++k) {
            const double t = carried[k];
            if (!(t > 0)) continue;
            out.add_sensor(targets[k], y * t * proj_x[k] * proj_s[k] / (dist2[k] * dist2[k]));
            reached = true;
        }
        m = 0;
    };
    for (const SensorGroup& g : sensor_groups_) {
        // The prefix bound is loose by epsilon; the exact facing test below decides.
        const double limit = dot(g.normal, x) + scene_.epsilon();
        for (std::size_t k = 0; k < g.offsets.size() && g.offsets[k] < limit; ++k) {
            const int s = g.sensors[k];
            Vec3 to_s = sensors.points[s] - x;
            // Facing tests first, unnormalised: many sensors fail them.
            proj_x[m] = dot(side, to_s);
            proj_s[m] = -dot(sensors.normals[s], to_s);
            if (proj_x[m] <= 0 || proj_s[m] <= 0) continue;
            dist2[m] = dot(to_s, to_s);
            const double dist = std::sqrt(dist2[m]);
            out.count_traced();
            targets[m] = s;
            directions[m] = to_s / dist;
            distances[m] = dist;
            if (++m == Scene::kPacket) flush();
        }
    }
    flush();
    return reached;
}

void LightTracer::first_hits(const EmittedRay* rays, int n, Hit* hits) const {
    // A strategy that draws one ray at a time: no packet, and no packet's arrays to set up
    // (they were a twentieth of `adaptive`'s time).
    if (n == 1) {
        if (!rays[0].flux.is_black())
            hits[0] = scene_.intersect(rays[0].origin, rays[0].direction, 0.0,
                                       std::numeric_limits<double>::infinity());
        return;
    }
    // Rejected proposals carry nothing and are not traced: the packets hold the others.
    Vec3 origins[Scene::kPacket], directions[Scene::kPacket];
    int lanes[Scene::kPacket];
    Hit found[Scene::kPacket];
    int m = 0;
    auto flush = [&] {
        scene_.intersect(origins, directions, m, found);
        for (int k = 0; k < m; ++k) hits[lanes[k]] = found[k];
        m = 0;
    };
    for (int i = 0; i < n; ++i) {
        if (rays[i].flux.is_black()) continue;
        origins[m] = rays[i].origin;
        directions[m] = rays[i].direction;
        lanes[m++] = i;
        if (m == Scene::kPacket) flush();
    }
    flush();
}

void LightTracer::trace(const EmittedRay& ray, Rng& rng, RayScratch& out,
                        const Hit* first_hit) const {
    if (ray.flux.is_black()) return;  // a rejected proposal: counted, carries nothing
    if (ray.source == Source::Surface) {
        // Direct light of an emitting surface at the sensors; the camera sees it directly.
        // The ray's flux covers both faces, one chosen at random: this face carries twice its
        // half, so its radiance per unit flux is 1/π.
        Vec3 n = scene_.normal(ray.triangle);
        Vec3 side = dot(n, ray.direction) > 0 ? n : -n;
        connect_to_sensors(ray.origin, side, ray.flux / kPi, out);
    }
    // Daylight that has not crossed a portal yet is outside: its bounces (with panes for
    // portals, its first) aim at the portals.
    const bool outside = portal_bounce_ && ray.source != Source::Surface;
    std::vector<Path> pending;  // allocates only when a path splits
    // First come, first served: the path followed first, and its latest copies, may use it all.
    int spare = kMaxPaths - 1;
    follow(
        {ray.origin, ray.direction, ray.flux, ray.flux.max(), 0.0, 1.0, 0, -1, -1, outside, true},
        rng, out, first_hit, pending, spare);
    while (!pending.empty()) {
        const Path p = pending.back();
        pending.pop_back();
        follow(p, rng, out, nullptr, pending, spare);
    }
}

void LightTracer::follow(Path p, Rng& rng, RayScratch& out, const Hit* first_hit,
                         std::vector<Path>& pending, int& spare) const {
    out.set_copies(p.copies);
    out.resume_at(p.parent);
    for (; p.vertex < kMaxVertices; ++p.vertex) {
        const Hit hit = first_hit ? *first_hit
                                  : scene_.intersect(p.origin, p.dir, p.tnear,
                                                     std::numeric_limits<double>::infinity());
        first_hit = nullptr;
        out.count_traced();
        if (!hit.found) return;
        const Material& m = scene_.material(hit.triangle);
        if (p.outside && crosses_portal(p, hit, m)) p.outside = false;
        if (m.kind == Material::Kind::Glass) {
            // Specular: reflect or pass straight through, chosen in proportion, absorbing the rest.
            GlassResponse g = thin_glass(dot(p.dir, hit.normal), m.ior, m.transmissivity);
            double kept = g.reflectance + g.transmittance;
            if (rng.uniform() * kept < g.reflectance) p.dir = reflect(p.dir, hit.normal);
            p.flux *= kept;
            p.origin = hit.point;
            p.tnear = scene_.epsilon();
            continue;
        }
        if (!m.scatters_diffusely()) return;
        const Vec3 side = dot(p.dir, hit.normal) < 0 ? hit.normal : -hit.normal;
        const Vec3 x = hit.point + side * scene_.epsilon();
        const Rgb reflected = p.flux * m.reflectance;
        const uint32_t slot = importance_ ? importance_->slot_of(x, side) : RayScratch::kNoSlot;
        if (importance_) importance_->prefetch(slot);
        p.parent = out.begin_vertex(p.parent, slot, reflected.luminance(), p.arrived_by);
        p.arrived_by = -1;
        const int pixel = connect_to_camera(x, side, reflected / kPi, out);
        // Where the ray entered the visible scene: its first diffuse vertex, past any glass.
        if (p.first_diffuse && pixel >= 0) out.set_entry(pixel);
        p.first_diffuse = false;
        const bool reached = connect_to_sensors(x, side, reflected / kPi, out) || pixel >= 0;
        const Fate f = fate(p, reflected, slot, reached, spare + 1);
        if (rng.uniform() >= f.survive) return;
        p.flux = reflected / f.survive;
        const int copies = f.copies;
        if (copies > 1) {
            spare -= copies - 1;  // copies whose bounce fails count too: it bounds paths made
            p.flux = p.flux / copies;
            p.roulette_flux /= copies;
            p.copies *= copies;
            out.set_copies(p.copies);
            // Each copy draws its own bounce and waits to be followed from the next vertex.
            for (int k = 1; k < copies; ++k) {
                Path copy = p;
                if (!bounce(x, side, copy, rng, out)) continue;
                ++copy.vertex;
                pending.push_back(copy);
            }
        }
        if (!bounce(x, side, p, rng, out)) return;
    }
}

bool LightTracer::crosses_portal(const Path& p, const Hit& hit, const Material& m) const {
    // Meeting a pane is crossing it, reflected or not; a marked pane counts once reached.
    if (portals_are_panes_) return m.kind == Material::Kind::Glass;
    return portal_bounce_->crosses(p.origin, p.dir, hit.t + scene_.epsilon());
}

LightTracer::Fate LightTracer::fate(const Path& p, Rgb reflected, uint32_t slot, bool reached,
                                    int room) const {
    const double per_flux = importance_ ? importance_->copies_per_flux(slot) : -1.0;
    if (per_flux < 0) {
        const double survive = std::min(1.0, reflected.max() / (kRouletteFloor * p.roulette_flux));
        return {survive, split_count(reached, reflected / survive, room)};
    }
    const double q = reflected.luminance() * per_flux;
    // Survivors never carry more than the ray was emitted with (a copy, its share): a path
    // that learning wrote off (the ground outside, seen through a gap) but that finds the
    // camera lands no heavier than a ray emitted toward it. Surviving at q alone, uniform's
    // rays on the inner room read an RMS of 57 in one seed of three (2.1-2.5 in the others).
    if (q < 1) return {std::min(1.0, std::max(q, reflected.max() / p.roulette_flux)), 1};
    return {1.0, static_cast<int>(std::lround(std::min(q, static_cast<double>(room))))};
}

int LightTracer::split_count(bool reached, Rgb flux, int room) const {
    if (!reached || split_flux_ <= 0) return 1;
    const double share = flux.luminance() / split_flux_;
    return share > 1 ? std::min(room, static_cast<int>(std::ceil(share))) : 1;
}

bool LightTracer::bounce(Vec3 x, Vec3 side, Path& p, Rng& rng, RayScratch& out) const {
    if (p.outside) {
        const PortalBounce::Draw b = portal_bounce_->sample(x, side, rng);
        if (b.weight == 0) return false;  // drawn into the surface: carries nothing
        p.flux *= b.weight;
        p.dir = b.direction;
        if (portals_are_panes_) p.outside = false;
    } else if (guide_) {
        // A colour the surface does not reflect (red light on a green wall) ends here: it
        // carries nothing, and a zero flux would make the bounce's feedback infinite.
        if (!(p.flux.luminance() > 0)) return false;
        const BounceGuide::Draw g = guide_->sample(x, side, rng);
        p.arrived_by = out.add_guided_bounce(g.slot, p.flux.luminance(), g.pdf);
        const double cos_out = dot(g.direction, side);
        if (cos_out <= 0) return false;  // drawn into the surface: carries nothing
        p.flux *= cos_out / (kPi * g.pdf);
        p.dir = g.direction;
    } else {
        p.dir = Frame(side).to_world(sample_cosine_hemisphere(rng));
    }
    p.origin = x;
    p.tnear = 0;
    return true;
}

}  // namespace fenestra
