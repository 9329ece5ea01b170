#pragma once
// Thin clear glass: two parallel Fresnel surfaces with absorption between them.

namespace fenestra {

struct GlassResponse {
    double reflectance = 0, transmittance = 0;
};

// cos_incidence in (0, 1]. Fresnel for s and p separately, each with the multiple reflections
// inside the pane, then averaged: averaging the single-surface reflectance first is off by
// 1.5% at 60 degrees. Internal transmissivity is for normal incidence and is raised to the
// refracted path length.
GlassResponse thin_glass(double cos_incidence, double ior, double transmissivity);

}  // namespace fenestra
