#pragma once
// Writing renders through OpenImageIO.
#include <string>
#include <vector>

namespace fenestra {

// A rendered frame: linear Rec.709 RGB and photometric Y, both in absolute cd/m², row 0 at
// the top.
struct FrameImage {
    int width = 0, height = 0;
    std::vector<float> rgb;        // 3 per pixel
    std::vector<float> luminance;  // Y per pixel
};

// The format follows the extension (case-insensitive):
//   .exr         32-bit float channels R, G, B, Y keeping absolute cd/m² (half would overflow
//                on the solar disc), with the attribute "fenestra:units" = "cd/m2";
//   .png / .jpg  8-bit sRGB, tone-mapped with `exposure` (scene-linear multiplier; 0 picks
//                auto_exposure's), then an extended Reinhard curve per channel (white point
//                16) instead of clipping.
// Throws std::invalid_argument when the pixel arrays do not match width x height or the
// exposure is negative or not finite, and std::runtime_error naming the file when it cannot
// be written (or the extension is unknown).
void write_image(const FrameImage& image, const std::string& path, double exposure = 0);

// The exposure that maps the log-average of Y (row-major, width x height) to middle grey
// 0.18; 1 for a black image. The log-average is over blocks of pixels, about 32 across the
// smaller side, not over pixels: early in a light-tracing render most pixels are still 0 and
// the few others carry large values, so the positive pixels alone read far too bright (daylit
// room, `uniform`: by pixels, the exposure after one pass was a twentieth of that after 64;
// by blocks, 0.86 of it). Block means are unbiased, and far less sparse.
double auto_exposure(const std::vector<float>& luminance, int width, int height);

// A false-colour PNG (or .jpg) of Y on a logarithmic scale from `min_cdm2` to `max_cdm2`
// (<= 0: from the image's 1st and 99th percentiles of positive Y), in the viridis colour map,
// with a legend bar labelled in cd/m² to the right. Small images are enlarged (nearest
// neighbour) so the legend stays legible. Same exceptions as write_image.
void write_false_colour(const FrameImage& image, const std::string& path, double min_cdm2 = 0,
                        double max_cdm2 = 0);

}  // namespace fenestra
