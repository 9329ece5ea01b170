#include "scene/material.h"

#include <sstream>
#include <stdexcept>

namespace fenestra {
namespace {

void check_unit_rgb(Rgb c, const char* what) {
    for (double v : {c.r, c.g, c.b})
        if (!std::isfinite(v) || v < 0 || v > 1)
            throw std::invalid_argument(std::string(what) + " must be in [0, 1], got " +
                                        std::to_string(v));
}

}  // namespace

Material Material::diffuse(Rgb reflectance) {
    check_unit_rgb(reflectance, "diffuse reflectance");
    Material m;
    m.kind = Kind::Diffuse;
    m.reflectance = reflectance;
    return m;
}

Material Material::black() {
    return Material{};
}

Material Material::glass(double ior, double transmissivity) {
    if (!std::isfinite(ior) || ior < 1.0)
        throw std::invalid_argument("glass ior must be at least 1, got " + std::to_string(ior));
    if (!std::isfinite(transmissivity) || transmissivity <= 0 || transmissivity > 1)
        throw std::invalid_argument("glass transmissivity must be in (0, 1], got " +
                                    std::to_string(transmissivity));
    Material m;
    m.kind = Kind::Glass;
    m.ior = ior;
    m.transmissivity = transmissivity;
    return m;
}

Material Material::emitter(Rgb luminance, Rgb reflectance) {
    for (double v : {luminance.r, luminance.g, luminance.b})
        if (!std::isfinite(v) || v < 0)
            throw std::invalid_argument("emitter luminance must be finite and >= 0, got " +
                                        std::to_string(v));
    check_unit_rgb(reflectance, "emitter reflectance");
    Material m;
    m.kind = Kind::Emitter;
    m.luminance = luminance;
    m.reflectance = reflectance;
    return m;
}

std::string Material::describe() const {
    std::ostringstream s;
    switch (kind) {
        case Kind::Diffuse:
            s << "Diffuse(" << reflectance.r << ", " << reflectance.g << ", " << reflectance.b
              << ")";
            break;
        case Kind::Black:
            s << "Black()";
            break;
        case Kind::Glass:
            s << "Glass(ior=" << ior << ", transmissivity=" << transmissivity << ")";
            break;
        case Kind::Emitter:
            s << "Emitter(" << luminance.r << ", " << luminance.g << ", " << luminance.b << ")";
            break;
    }
    return s.str();
}

}  // namespace fenestra
