#pragma once
// Light that reaches a receiver with no diffuse bounce, gathered from the receiving side:
// the sky, sun and emitters the camera sees (through glass), and the direct sky and sun at
// each sensor. Forward rays carry everything else.
#include <vector>

#include "emission/light_sources.h"
#include "math/rng.h"
#include "transport/receivers.h"

namespace fenestra {

class DirectLight {
  public:
    // sky_samples: sky directions per sensor per call to sensor_sample.
    DirectLight(const LightSources& sources, const Receivers& receivers, int sky_samples);

    // Radiance along jittered camera rays through pixels (x0 + k, y), k < n <= Scene::kPacket,
    // traced as one packet. Pixel p's jitter is stream p of `seed`: the same whatever the
    // scheduling.
    void camera_samples(int x0, int y, int n, uint64_t seed, Rgb* radiance) const;
    // One estimate of the direct daylight illuminance (lux) at sensor s.
    double sensor_sample(std::size_t s, Rng& rng) const;

  private:
    const LightSources& sources_;
    const Receivers& receivers_;
    int sky_samples_;
    // Sky cells weighted by ∫ L max(0, n·v) dω, one table per distinct sensor normal.
    std::vector<Distribution1D> sky_tables_;
    std::vector<std::size_t> sensor_table_;
};

}  // namespace fenestra
