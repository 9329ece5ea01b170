#pragma once
#include <array>
#include <cstdint>

#include "math/vec3.h"

namespace fenestra {

enum class Source : uint8_t { Sky, Sun, Surface };

// A cell index that names no cell: feedback to it is dropped.
inline constexpr uint32_t kNoCell = 0xFFFFFFFF;

// One forward ray as an emission strategy draws it.
// Built field by field in order by UniformEmission::sample_daylight: keep it in step when the
// fields change.
struct EmittedRay {
    Vec3 origin, direction;
    // g/p: the source's radiance over the density the ray was drawn with (in projected area
    // times solid angle). What one ray carries before dividing by the number of rays.
    Rgb flux;
    Rgb radiance;  // g: the source's own radiance along the ray
    Source source = Source::Sky;
    uint32_t triangle = 0;    // Surface: the emitting triangle
    uint32_t emitter = 0;     // Surface: its index among the scene's emitting triangles
    uint32_t cell = kNoCell;  // strategy-specific index for feedback
    // A two-part mixture a p_1 + (1 - a) p_2: a p_1 / m, the probability that part 1 drew a ray
    // on this line, for choosing a from the feedback (MixtureShare).
    float first_part_probability = 0;
    // A two-part mixture's cells for its second part: up to two, since a line through an
    // opening's hull crosses two of its faces and each face's cells learn from it. All cells
    // name none until a strategy sets them, so a path that forgets to cannot teach a real one.
    std::array<uint32_t, 2> second_cells{kNoCell, kNoCell};
    double flux_luminance() const { return flux.luminance(); }
};

}  // namespace fenestra
