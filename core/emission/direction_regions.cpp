#include "emission/direction_regions.h"

#include <algorithm>

#include "math/sampling.h"

namespace fenestra {

DirectionRegions::DirectionRegions(const LightSources& sources, int nt, int np)
    : sources_(sources) {
    if (const auto& sky = sources_.sky()) {
        regions_.resize(nt * np);
        region_of_sky_cell_.resize(sky->cell_count());
        cell_max_luminance_.resize(sky->cell_count());
        for (int c = 0; c < sky->cell_count(); ++c) {
            const Sky::CellShape shape = sky->cell_shape(c);
            cell_max_luminance_[c] = shape.max_luminance;
            const Vec3 v = shape.centre;
            const double theta = std::acos(std::clamp(v.z, -1.0, 1.0));
            double phi = std::atan2(v.x, v.y);
            if (phi < 0) phi += 2 * kPi;
            const int i = std::min(nt - 1, static_cast<int>(theta / (kPi / 2) * nt));
            const int j = std::min(np - 1, static_cast<int>(phi / (2 * kPi) * np));
            region_of_sky_cell_[c] = i * np + j;
            regions_[i * np + j].sky_cells.push_back(c);
        }
        for (Region& r : regions_) {
            std::vector<double> w;
            for (int c : r.sky_cells) w.push_back(sky->cell_flux()[c]);
            r.cell_choice = Distribution1D(w);
            r.radiance_integral = r.cell_choice.total();
        }
    }
    if (const auto& sun = sources_.sun()) {
        sun_region_ = count();
        regions_.push_back({});
        regions_.back().radiance_integral = sun->normal_illuminance();
    }
}

int DirectionRegions::region_of(Source source, Vec3 v) const {
    if (source == Source::Sun) return sun_region_;
    if (source != Source::Sky) return -1;
    const int c = sources_.sky()->cell_of(v);
    return c < 0 ? -1 : region_of_sky_cell_[c];
}

DirectionRegions::Draw DirectionRegions::sample(int r, Rng& rng) const {
    if (r == sun_region_) {
        const Sun& sun = *sources_.sun();
        return {sun.sample(sample_disk(rng)), sun.luminance(), -1};
    }
    const Region& region = regions_[r];
    const int c = region.sky_cells[region.cell_choice.sample(rng.uniform())];
    Sky::Direction d;
    do {
        d = sources_.sky()->sample_in_cell(c, rng.uniform(), rng.uniform());
    } while (rng.uniform() * cell_max_luminance_[c] >= d.luminance);
    return {d.v, d.luminance, c};
}

double DirectionRegions::density(int r, Vec3 v) const {
    if (r == sun_region_) return sources_.sun()->contains(v) ? density_in(r, 0.0) : 0.0;
    const Sky& sky = *sources_.sky();
    const int c = sky.cell_of(v);
    if (c < 0 || region_of_sky_cell_[c] != r) return 0.0;
    return density_in(r, sky.luminance(v));
}

double DirectionRegions::density_in(int r, double luminance) const {
    if (r == sun_region_) return 1.0 / sources_.sun()->solid_angle();
    return luminance / regions_[r].radiance_integral;
}

}  // namespace fenestra
