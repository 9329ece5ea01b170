#include "transport/direct_light.h"

#include <map>
#include <tuple>

namespace fenestra {
namespace {

// The sun disc is sampled this many times per sensor estimate; only a partly shadowed disc
// makes them differ.
constexpr int kSunSamples = 16;
constexpr double kReachableShare = 1e-4;

}  // namespace

DirectLight::DirectLight(const LightSources& sources, const Receivers& receivers, int sky_samples)
    : sources_(sources), receivers_(receivers), sky_samples_(sky_samples) {
    const auto& sky = sources_.sky();
    std::map<std::tuple<double, double, double>, std::size_t> by_normal;
    for (Vec3 n : receivers_.sensors.normals) {
        auto key = std::make_tuple(n.x, n.y, n.z);
        auto it = by_normal.find(key);
        if (it == by_normal.end()) {
            std::vector<double> w;
            if (sky)
                for (int c = 0; c < sky->cell_count(); ++c)
                    // The small share of plain flux keeps every lit cell reachable, so a cell
                    // whose quadrature points all miss the sensor's hemisphere loses no light.
                    w.push_back(sky->integrate_cell(c, [n](Vec3 v) {
                        return std::max(0.0, dot(v, n));
                    }) + kReachableShare * sky->cell_flux()[c]);
            it = by_normal.emplace(key, sky_tables_.size()).first;
            sky_tables_.emplace_back(w);
        }
        sensor_table_.push_back(it->second);
    }
}

void DirectLight::camera_samples(int x0, int y, int n, uint64_t seed, Rgb* radiance) const {
    const Camera& cam = *receivers_.camera;
    Vec3 dirs[Scene::kPacket];
    for (int k = 0; k < n; ++k) {
        Rng rng(seed, static_cast<uint64_t>(y) * cam.width + x0 + k);
        const double jx = rng.uniform(), jy = rng.uniform();
        dirs[k] = cam.direction(x0 + k + jx, y + jy);
    }
    Scene::ThroughGlass walks[Scene::kPacket];
    sources_.scene().trace_through_glass(cam.position, dirs, n, walks);
    for (int k = 0; k < n; ++k) {
        const Scene::ThroughGlass& walk = walks[k];
        if (walk.hit.found) {
            const Material& m = sources_.scene().material(walk.hit.triangle);
            radiance[k] = m.kind == Material::Kind::Emitter ? m.luminance * walk.carried : Rgb();
            continue;
        }
        double l = sources_.sky_luminance(dirs[k]);
        if (sources_.sun() && sources_.sun()->contains(dirs[k])) l += sources_.sun()->luminance();
        radiance[k] = Rgb(walk.carried * l);
    }
}

double DirectLight::sensor_sample(std::size_t s, Rng& rng) const {
    const Scene& scene = sources_.scene();
    const Vec3 p = receivers_.sensors.points[s], n = receivers_.sensors.normals[s];
    // Directions are drawn a packet at a time; only those that carry light are traced.
    Vec3 dirs[Scene::kPacket];
    double weights[Scene::kPacket], carried[Scene::kPacket];
    int lit = 0;
    auto weighted_sum = [&] {
        scene.transmittance_to_sky(p, dirs, lit, carried);
        double sum = 0;
        for (int j = 0; j < lit; ++j) sum += weights[j] * carried[j];
        lit = 0;
        return sum;
    };
    double e = 0;
    const Distribution1D& table = sky_tables_[sensor_table_[s]];
    if (sources_.sky() && !table.empty()) {
        const Sky& sky = *sources_.sky();
        double sum = 0;
        for (int k0 = 0; k0 < sky_samples_; k0 += Scene::kPacket) {
            for (int k = k0; k < std::min(sky_samples_, k0 + Scene::kPacket); ++k) {
                // Stratified through the table: each sample gets its own slice of the CDF.
                int cell = static_cast<int>(table.sample((k + rng.uniform()) / sky_samples_));
                Sky::Direction d = sky.sample_in_cell(cell, rng.uniform(), rng.uniform());
                double f = d.luminance * std::max(0.0, dot(d.v, n));
                if (f == 0) continue;
                dirs[lit] = d.v;
                weights[lit++] = f * sky.cell_solid_angle(cell) / table.pmf(cell);
            }
            sum += weighted_sum();
        }
        e += sum / sky_samples_;
    }
    if (const auto& sun = sources_.sun(); sun) {
        static_assert(kSunSamples <= Scene::kPacket, "the sun's samples are one packet");
        for (int k = 0; k < kSunSamples; ++k) {
            Vec3 v = sun->sample((k + rng.uniform()) / kSunSamples, rng.uniform());
            double c = dot(v, n);
            if (c > 0 && v.z > 0) {
                dirs[lit] = v;
                weights[lit++] = c;
            }
        }
        e += sun->normal_illuminance() * weighted_sum() / kSunSamples;
    }
    return e;
}

}  // namespace fenestra
