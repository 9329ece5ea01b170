#pragma once
// Surface materials. Every surface is two-sided, as in Radiance and Blender.
#include <string>

#include "math/vec3.h"

namespace fenestra {

struct Material {
    enum class Kind { Diffuse, Black, Glass, Emitter };
    Kind kind = Kind::Black;
    Rgb reflectance;              // Diffuse and Emitter: Lambertian reflectance in [0, 1]
    double ior = 1.52;            // Glass
    double transmissivity = 1.0;  // Glass: internal transmissivity at normal incidence
    Rgb luminance;                // Emitter: emitted luminance, cd/m², on both sides

    static Material diffuse(Rgb reflectance);
    static Material black();
    static Material glass(double ior, double transmissivity);
    static Material emitter(Rgb luminance, Rgb reflectance = Rgb(0.0));

    bool scatters_diffusely() const { return !reflectance.is_black(); }
    std::string describe() const;
};

}  // namespace fenestra
