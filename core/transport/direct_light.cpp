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

Rgb DirectLight::camera_sample(int x, int y, Rng& rng) const {
    const Camera& cam = *receivers_.camera;
    Vec3 d = cam.direction(x + rng.uniform(), y + rng.uniform());
    auto walk = sources_.scene().trace_through_glass(cam.position, d,
                                                     std::numeric_limits<double>::infinity());
    if (walk.hit.found) {
        const Material& m = sources_.scene().material(walk.hit.triangle);
        return m.kind == Material::Kind::Emitter ? m.luminance * walk.carried : Rgb();
    }
    double l = sources_.sky_luminance(d);
    if (sources_.sun() && sources_.sun()->contains(d)) l += sources_.sun()->luminance();
    return Rgb(walk.carried * l);
}

double DirectLight::sensor_sample(std::size_t s, Rng& rng) const {
    const Scene& scene = sources_.scene();
    const Vec3 p = receivers_.sensors.points[s], n = receivers_.sensors.normals[s];
    double e = 0;
    const Distribution1D& table = sky_tables_[sensor_table_[s]];
    if (sources_.sky() && !table.empty()) {
        const Sky& sky = *sources_.sky();
        double sum = 0;
        for (int k = 0; k < sky_samples_; ++k) {
            // Stratified through the table: each sample gets its own slice of the CDF.
            int cell = static_cast<int>(table.sample((k + rng.uniform()) / sky_samples_));
            Sky::Direction d = sky.sample_in_cell(cell, rng.uniform(), rng.uniform());
            const Vec3 v = d.v;
            double f = d.luminance * std::max(0.0, dot(v, n));
            if (f == 0) continue;
            double pdf = table.pmf(cell) / sky.cell_solid_angle(cell);
            sum += f / pdf * scene.transmittance(p, v, std::numeric_limits<double>::infinity());
        }
        e += sum / sky_samples_;
    }
    if (const auto& sun = sources_.sun(); sun) {
        double sum = 0;
        for (int k = 0; k < kSunSamples; ++k) {
            Vec3 v = sun->sample((k + rng.uniform()) / kSunSamples, rng.uniform());
            double c = dot(v, n);
            if (c > 0 && v.z > 0)
                sum += c * scene.transmittance(p, v, std::numeric_limits<double>::infinity());
        }
        e += sun->normal_illuminance() * sum / kSunSamples;
    }
    return e;
}

}  // namespace fenestra
