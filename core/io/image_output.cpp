#include "io/image_output.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace fenestra {
namespace {

// ---------------------------------------------------------------------------------------------
// Shared helpers

void validate(const FrameImage& image) {
    if (image.width <= 0 || image.height <= 0) {
        throw std::invalid_argument("FrameImage: width and height must be positive, got " +
                                    std::to_string(image.width) + "x" +
                                    std::to_string(image.height));
    }
    const size_t n = size_t(image.width) * size_t(image.height);
    if (image.rgb.size() != 3 * n) {
        throw std::invalid_argument("FrameImage: rgb has " + std::to_string(image.rgb.size()) +
                                    " values, expected 3*width*height = " + std::to_string(3 * n));
    }
    if (image.luminance.size() != n) {
        throw std::invalid_argument("FrameImage: luminance has " +
                                    std::to_string(image.luminance.size()) +
                                    " values, expected width*height = " + std::to_string(n));
    }
}

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

bool is_ldr_extension(const std::string& ext) {
    return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

[[noreturn]] void fail(const std::string& path, const std::string& what,
                       const std::string& detail) {
    std::string msg = "cannot write image '" + path + "': " + what;
    if (!detail.empty()) msg += ": " + detail;
    throw std::runtime_error(msg);
}

// Writes a scanline image through ImageOutput so that every failure (no writer for the
// extension, unwritable directory, disk full) is reported with the path and OIIO's reason.
void write_pixels(const std::string& path, const OIIO::ImageSpec& spec, const float* pixels) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) fail(path, "no OpenImageIO writer for this file type", OIIO::geterror());
    if (!out->open(path, spec)) fail(path, "open failed", out->geterror());
    if (!out->write_image(OIIO::TypeDesc::FLOAT, pixels)) {
        const std::string err = out->geterror();
        out->close();
        fail(path, "writing pixels failed", err);
    }
    if (!out->close()) fail(path, "close failed", out->geterror());
}

// IEC 61966-2-1 sRGB encoding of a display-linear value in [0, 1].
float srgb_encode(float c) {
    if (!(c > 0.0f)) return 0.0f;  // also maps NaN to black
    if (c >= 1.0f) return 1.0f;
    return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

// ---------------------------------------------------------------------------------------------
// HDR output

void write_exr(const FrameImage& image, const std::string& path) {
    const int w = image.width, h = image.height;
    // 32-bit float rather than half: a camera that sees the solar disc records ~1e9 cd/m²,
    // far beyond half's 65504, and absolute values are the point of this file.
    OIIO::ImageSpec spec(w, h, 4, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "Y"};
    spec.alpha_channel = -1;
    spec.attribute("oiio:ColorSpace", "Linear");
    spec.attribute("compression", "zip");
    spec.attribute("fenestra:units", "cd/m2");
    spec.attribute("fenestra:colour", "linear Rec.709 RGB; Y = 0.2126 R + 0.7152 G + 0.0722 B");

    std::vector<float> pixels(size_t(w) * size_t(h) * 4);
    for (size_t i = 0, n = size_t(w) * size_t(h); i < n; ++i) {
        pixels[4 * i + 0] = image.rgb[3 * i + 0];
        pixels[4 * i + 1] = image.rgb[3 * i + 1];
        pixels[4 * i + 2] = image.rgb[3 * i + 2];
        pixels[4 * i + 3] = image.luminance[i];
    }
    write_pixels(path, spec, pixels.data());
}

// ---------------------------------------------------------------------------------------------
// Tone-mapped output

// Extended Reinhard curve per channel, c (1 + c / W²) / (1 + c), with white point W = 16
// (about 6.5 stops above middle grey). It is linear near black, compresses highlights
// smoothly instead of clipping them, and reaches exactly 1 at W. Per-channel application
// desaturates very bright colours towards white, as film does.
float tone_curve(float c) {
    constexpr float kWhite = 16.0f;
    if (!(c > 0.0f)) return 0.0f;  // negatives and NaN
    if (c >= kWhite) return 1.0f;  // also +inf
    return c * (1.0f + c / (kWhite * kWhite)) / (1.0f + c);
}

void write_tone_mapped(const FrameImage& image, const std::string& path, double exposure) {
    const int w = image.width, h = image.height;
    if (exposure == 0) exposure = auto_exposure(image.luminance, w, h);
    const float k = float(exposure);

    const size_t n = size_t(w) * size_t(h);
    std::vector<float> pixels(3 * n);
    for (size_t i = 0; i < 3 * n; ++i) pixels[i] = srgb_encode(tone_curve(image.rgb[i] * k));

    OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    spec.attribute("fenestra:exposure", k);
    write_pixels(path, spec, pixels.data());
}

// ---------------------------------------------------------------------------------------------
// False colour

// Viridis (van der Walt & Smith, matplotlib) sampled at 9 evenly spaced points, in sRGB.
// It is perceptually uniform and readable with colour-vision deficiencies, so equal steps of
// log luminance look like equal steps of colour.
constexpr std::array<std::array<unsigned char, 3>, 9> kViridis = {{{0x44, 0x01, 0x54},
                                                                   {0x47, 0x2d, 0x7b},
                                                                   {0x3b, 0x52, 0x8b},
                                                                   {0x2c, 0x72, 0x8e},
                                                                   {0x21, 0x91, 0x8c},
                                                                   {0x28, 0xae, 0x80},
                                                                   {0x5e, 0xc9, 0x62},
                                                                   {0xad, 0xdc, 0x30},
                                                                   {0xfd, 0xe7, 0x25}}};

// sRGB-encoded colour for t in [0, 1], linearly interpolated between the table entries.
std::array<float, 3> colour_map(float t) {
    if (!(t > 0.0f)) t = 0.0f;
    if (t > 1.0f) t = 1.0f;
    const float x = t * float(kViridis.size() - 1);
    const size_t i = std::min(size_t(x), kViridis.size() - 2);
    const float f = x - float(i);
    std::array<float, 3> c{};
    for (int ch = 0; ch < 3; ++ch) {
        c[ch] = ((1.0f - f) * kViridis[i][ch] + f * kViridis[i + 1][ch]) / 255.0f;
    }
    return c;
}

// The scale's end points: the caller's where positive, else the 1st / 99th percentile of the
// positive luminances. Always returns 0 < lo < hi, even for an all-zero image.
void scale_range(const FrameImage& image, double min_cdm2, double max_cdm2, double& lo,
                 double& hi) {
    lo = min_cdm2;
    hi = max_cdm2;
    if (!(lo > 0) || !(hi > 0) || !std::isfinite(lo) || !std::isfinite(hi)) {
        std::vector<float> positive;
        positive.reserve(image.luminance.size());
        for (float y : image.luminance) {
            if (y > 0.0f && std::isfinite(y)) positive.push_back(y);
        }
        double p1 = 1.0, p99 = 100.0;  // arbitrary decade pair for an image with no light
        if (!positive.empty()) {
            const size_t last = positive.size() - 1;
            const size_t i1 = size_t(std::floor(0.01 * double(last)));
            const size_t i99 = size_t(std::ceil(0.99 * double(last)));
            std::nth_element(positive.begin(), positive.begin() + i1, positive.end());
            p1 = positive[i1];
            std::nth_element(positive.begin(), positive.begin() + i99, positive.end());
            p99 = positive[i99];
        }
        if (!(lo > 0) || !std::isfinite(lo)) lo = p1;
        if (!(hi > 0) || !std::isfinite(hi)) hi = p99;
    }
    if (lo > hi) std::swap(lo, hi);
    if (!(hi > lo * 1.0001)) {
        // A (nearly) constant image: centre one decade on it so it shows as the middle colour.
        const double centre = std::sqrt(lo * hi);
        lo = centre / std::sqrt(10.0);
        hi = centre * std::sqrt(10.0);
    }
}

// A compact label: up to three significant digits in fixed notation for everyday
// luminances, scientific notation outside 0.01 .. 99999. ASCII "m2" because OIIO 2.4's
// render_text draws U+00B2 as a full-size 2 anyway.
std::string format_cdm2(double v) {
    char buf[64];
    if (v >= 0.01 && v < 99999.5) {
        const int decimals = std::max(0, 2 - int(std::floor(std::log10(v))));
        std::snprintf(buf, sizeof buf, "%.*f cd/m2", decimals, v);
    } else {
        std::snprintf(buf, sizeof buf, "%.2e cd/m2", v);
    }
    return buf;
}

std::string legend_font() {
    const char* dejavu = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
    std::error_code ec;
    if (std::filesystem::exists(dejavu, ec)) return dejavu;
    return "DejaVuSans";  // let OIIO search its font path
}

void fill_rect(std::vector<float>& px, int stride_w, int x0, int y0, int x1, int y1,
               const std::array<float, 3>& c) {
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
            float* p = &px[(size_t(y) * size_t(stride_w) + size_t(x)) * 3];
            p[0] = c[0];
            p[1] = c[1];
            p[2] = c[2];
        }
    }
}

void write_false_colour_impl(const FrameImage& image, const std::string& path, double min_cdm2,
                             double max_cdm2) {
    const int w = image.width, h = image.height;
    double lo, hi;
    scale_range(image, min_cdm2, max_cdm2, lo, hi);
    const double log_lo = std::log10(lo), log_span = std::log10(hi) - log_lo;
    auto to_t = [&](double y) { return y > 0 ? float((std::log10(y) - log_lo) / log_span) : 0.0f; };

    // Small renders are enlarged (nearest neighbour, integer factor) so the picture is at
    // least ~400 px tall and the fixed-size legend text stays legible next to it; the width
    // cap keeps a very thin strip from becoming enormous.
    constexpr int kMinPictureHeight = 400, kMaxPictureWidth = 4096;
    const int scale =
        std::max(1, std::min((kMinPictureHeight + h - 1) / h, std::max(1, kMaxPictureWidth / w)));
    const int pic_w = w * scale, pic_h = h * scale;

    // Legend layout, in pixels.
    constexpr int kFontSize = 14, kGap = 16, kBarWidth = 24, kTickLength = 6, kTextGap = 4;
    constexpr int kTicks = 5, kMinLegendHeight = 240;
    const std::string font = legend_font();
    std::vector<double> tick_values(kTicks);
    std::vector<std::string> labels(kTicks);
    int label_width = 0;
    for (int i = 0; i < kTicks; ++i) {
        tick_values[i] = std::pow(10.0, log_lo + log_span * double(i) / double(kTicks - 1));
        labels[i] = format_cdm2(tick_values[i]);
        const OIIO::ROI size = OIIO::ImageBufAlgo::text_size(labels[i], kFontSize, font);
        // 8 px per character when the font cannot be measured (the text will be missing then
        // anyway, but the layout stays the same).
        label_width =
            std::max(label_width, size.defined() ? size.width() : int(labels[i].size()) * 8);
    }
    (void)OIIO::geterror();  // drop any font error left by text_size; the layout copes

    const int bar_x0 = pic_w + kGap, bar_x1 = bar_x0 + kBarWidth;
    const int label_x = bar_x1 + kTickLength + kTextGap;
    const int out_w = label_x + label_width + kGap;
    const int out_h = std::max(pic_h, kMinLegendHeight);
    const int bar_y0 = kGap, bar_y1 = out_h - kGap;  // margins leave room for end labels

    const std::array<float, 3> background = {0.12f, 0.12f, 0.12f};
    const std::array<float, 3> white = {1.0f, 1.0f, 1.0f};
    std::vector<float> px(size_t(out_w) * size_t(out_h) * 3);
    fill_rect(px, out_w, 0, 0, out_w, out_h, background);

    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const auto c = colour_map(to_t(image.luminance[size_t(y) * size_t(w) + size_t(x)]));
            fill_rect(px, out_w, x * scale, y * scale, (x + 1) * scale, (y + 1) * scale, c);
        }
    }

    // Colour bar, high values at the top, then tick marks at the label positions.
    const int bar_rows = bar_y1 - bar_y0;
    for (int y = bar_y0; y < bar_y1; ++y) {
        const float t = 1.0f - float(y - bar_y0) / float(std::max(1, bar_rows - 1));
        fill_rect(px, out_w, bar_x0, y, bar_x1, y + 1, colour_map(t));
    }
    std::vector<int> tick_y(kTicks);
    for (int i = 0; i < kTicks; ++i) {
        tick_y[i] =
            bar_y1 - 1 - int(std::lround(double(bar_rows - 1) * double(i) / double(kTicks - 1)));
        fill_rect(px, out_w, bar_x1, tick_y[i], bar_x1 + kTickLength, tick_y[i] + 1, white);
    }

    // Labels last, drawn straight into `px`. A missing font loses the text, never the file.
    OIIO::ImageSpec buf_spec(out_w, out_h, 3, OIIO::TypeDesc::FLOAT);
    OIIO::ImageBuf buf(buf_spec, px.data());
    for (int i = 0; i < kTicks; ++i) {
        if (!OIIO::ImageBufAlgo::render_text(buf, label_x, tick_y[i], labels[i], kFontSize, font,
                                             white, OIIO::ImageBufAlgo::TextAlignX::Left,
                                             OIIO::ImageBufAlgo::TextAlignY::Center)) {
            (void)buf.geterror();  // retrieve it so OIIO does not report it at destruction
            break;
        }
    }
    (void)OIIO::geterror();

    OIIO::ImageSpec spec(out_w, out_h, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    spec.attribute("fenestra:false_colour_min_cdm2", float(lo));
    spec.attribute("fenestra:false_colour_max_cdm2", float(hi));
    write_pixels(path, spec, px.data());
}

}  // namespace

double auto_exposure(const std::vector<float>& luminance, int width, int height) {
    if (width < 0 || height < 0 || luminance.size() != std::size_t(width) * std::size_t(height))
        throw std::invalid_argument("auto_exposure: " + std::to_string(luminance.size()) +
                                    " values for a " + std::to_string(width) + " x " +
                                    std::to_string(height) + " image");
    constexpr int kBlocksAcross = 32;
    const int side = std::min(width, height), b = side >= kBlocksAcross ? side / kBlocksAcross : 1;
    double log_sum = 0;
    std::size_t count = 0;
    // Whole blocks only: the last rows and columns may be left out.
    for (int by = 0; by + b <= height; by += b) {
        for (int bx = 0; bx + b <= width; bx += b) {
            double sum = 0;
            for (int y = by; y < by + b; ++y)
                for (int x = bx; x < bx + b; ++x) sum += luminance[std::size_t(y) * width + x];
            const double mean = sum / (double(b) * b);
            if (mean > 0 && std::isfinite(mean)) {
                log_sum += std::log(mean);
                ++count;
            }
        }
    }
    return count == 0 ? 1.0 : 0.18 / std::exp(log_sum / double(count));
}

void write_image(const FrameImage& image, const std::string& path, double exposure) {
    validate(image);
    if (!std::isfinite(exposure) || exposure < 0)
        throw std::invalid_argument("exposure must be a finite number >= 0 (0: automatic), got " +
                                    std::to_string(exposure));
    const std::string ext = lower_extension(path);
    if (ext == ".exr") {
        write_exr(image, path);
    } else if (is_ldr_extension(ext)) {
        write_tone_mapped(image, path, exposure);
    } else {
        fail(path, "unsupported extension '" + ext + "' (use .exr, .png or .jpg)", "");
    }
}

void write_false_colour(const FrameImage& image, const std::string& path, double min_cdm2,
                        double max_cdm2) {
    validate(image);
    const std::string ext = lower_extension(path);
    if (!is_ldr_extension(ext)) {
        fail(path, "unsupported extension '" + ext + "' for false colour (use .png or .jpg)", "");
    }
    write_false_colour_impl(image, path, min_cdm2, max_cdm2);
}

}  // namespace fenestra
