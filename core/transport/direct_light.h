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

    // Radiance along a jittered camera ray through pixel (x, y).
    Rgb camera_sample(int x, int y, Rng& rng) const;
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
