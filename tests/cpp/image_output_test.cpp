#include "io/image_output.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using fenestra::FrameImage;

namespace {

// A horizontal gradient over four decades with a little vertical variation, so every pixel
// has a distinct value and brighter columns are to the right.
FrameImage gradient(int w, int h) {
    FrameImage img;
    img.width = w;
    img.height = h;
    img.rgb.resize(size_t(3) * w * h);
    img.luminance.resize(size_t(w) * h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            const float base = 0.5f * std::pow(10.0f, 4.0f * float(x) / float(w - 1));
            const float r = base * (1.0f + 0.01f * y), g = base * 0.9f, b = base * 0.7f;
            img.rgb[3 * i + 0] = r;
            img.rgb[3 * i + 1] = g;
            img.rgb[3 * i + 2] = b;
            img.luminance[i] = 0.2126f * r + 0.7152f * g + 0.0722f * b;
        }
    }
    return img;
}

FrameImage constant(int w, int h, float value) {
    FrameImage img;
    img.width = w;
    img.height = h;
    img.rgb.assign(size_t(3) * w * h, value);
    img.luminance.assign(size_t(w) * h, value);
    return img;
}

struct ReadBack {
    OIIO::ImageSpec spec;
    std::vector<float> pixels;  // as float, OIIO's normalisation for integer formats
    float at(int x, int y, int c) const {
        return pixels[(size_t(y) * spec.width + x) * spec.nchannels + c];
    }
};

ReadBack read_back(const fs::path& path) {
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) throw std::runtime_error("cannot open " + path.string() + ": " + OIIO::geterror());
    ReadBack r;
    r.spec = in->spec();
    r.pixels.resize(size_t(r.spec.width) * r.spec.height * r.spec.nchannels);
    if (!in->read_image(0, 0, 0, r.spec.nchannels, OIIO::TypeDesc::FLOAT, r.pixels.data())) {
        throw std::runtime_error("cannot read " + path.string() + ": " + in->geterror());
    }
    in->close();
    return r;
}

class ImageOutputTest : public ::testing::Test {
  protected:
    void SetUp() override {
        // Unique per test and per run so parallel ctest jobs never share files.
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
        dir_ = fs::temp_directory_path() /
               ("fenestra_image_output_" + std::string(info->name()) + "_" + std::to_string(stamp));
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    fs::path dir_;
};

TEST_F(ImageOutputTest, ExrKeepsNamedChannelsAndAbsoluteValues) {
    const FrameImage img = gradient(16, 8);
    const fs::path path = dir_ / "frame.exr";
    fenestra::write_image(img, path.string());

    const ReadBack r = read_back(path);
    ASSERT_EQ(r.spec.width, 16);
    ASSERT_EQ(r.spec.height, 8);
    ASSERT_EQ(r.spec.nchannels, 4);
    int ch[4] = {-1, -1, -1, -1};
    const char* names[4] = {"R", "G", "B", "Y"};
    for (int c = 0; c < 4; ++c) {
        ch[c] = r.spec.channelindex(names[c]);
        ASSERT_GE(ch[c], 0) << "missing channel " << names[c];
    }
    EXPECT_EQ(r.spec.get_string_attribute("fenestra:units"), "cd/m2");

    for (int y = 0; y < img.height; ++y) {
        for (int x = 0; x < img.width; ++x) {
            const size_t i = size_t(y) * img.width + x;
            const float expected[4] = {img.rgb[3 * i], img.rgb[3 * i + 1], img.rgb[3 * i + 2],
                                       img.luminance[i]};
            for (int c = 0; c < 4; ++c) {
                EXPECT_NEAR(r.at(x, y, ch[c]), expected[c], 1e-3 * std::abs(expected[c]))
                    << names[c] << " at " << x << "," << y;
            }
        }
    }
}

TEST_F(ImageOutputTest, PngIsEightBitAndMonotonic) {
    const FrameImage img = gradient(32, 4);
    const fs::path path = dir_ / "frame.png";
    fenestra::write_image(img, path.string());
    ASSERT_TRUE(fs::exists(path));

    const ReadBack r = read_back(path);
    EXPECT_EQ(r.spec.format, OIIO::TypeDesc::UINT8);
    EXPECT_TRUE(r.spec.nchannels == 3 || r.spec.nchannels == 4) << r.spec.nchannels;
    ASSERT_EQ(r.spec.width, 32);
    ASSERT_EQ(r.spec.height, 4);
    for (int x = 1; x < r.spec.width; ++x) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_GE(r.at(x, 1, c), r.at(x - 1, 1, c)) << "channel " << c << " at x=" << x;
        }
    }
    // The gradient spans four decades, so it must not collapse to one grey.
    EXPECT_GT(r.at(31, 1, 1), r.at(0, 1, 1) + 0.5f);
    EXPECT_LT(r.at(31, 1, 1), 1.0f + 1e-6f);
}

TEST_F(ImageOutputTest, PngExplicitExposureScalesBrightness) {
    const FrameImage img = constant(4, 4, 100.0f);
    const fs::path dark = dir_ / "dark.png", bright = dir_ / "bright.png";
    fenestra::write_image(img, dark.string(), 0.0005);
    fenestra::write_image(img, bright.string(), 0.005);
    EXPECT_LT(read_back(dark).at(1, 1, 0), read_back(bright).at(1, 1, 0));
}

TEST_F(ImageOutputTest, NegativeOrNonFiniteExposureThrowsNamingIt) {
    const FrameImage img = constant(4, 4, 100.0f);
    for (const double exposure : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
        const fs::path path = dir_ / "bad.png";
        try {
            fenestra::write_image(img, path.string(), exposure);
            ADD_FAILURE() << "no error for exposure " << exposure;
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("exposure"), std::string::npos) << e.what();
        }
        EXPECT_FALSE(fs::exists(path));
    }
}

// Early in a light-tracing render a few pixels carry all the light: the same mean luminance
// gets about the same exposure as the converged image, not the positive pixels' own.
TEST(AutoExposure, SparseImageGetsTheConvergedImagesExposure) {
    const int w = 320, h = 240;
    std::vector<float> converged(w * h, 100.0f), sparse(w * h, 0.0f);
    for (int i = 0; i < w * h; i += 97) sparse[i] = 9700.0f;  // one pixel in 97, same mean
    EXPECT_NEAR(fenestra::auto_exposure(converged, w, h), 0.0018, 1e-12);
    const double ratio =
        fenestra::auto_exposure(sparse, w, h) / fenestra::auto_exposure(converged, w, h);
    EXPECT_GT(ratio, 0.5);
    EXPECT_LT(ratio, 2.0);
    EXPECT_EQ(fenestra::auto_exposure(std::vector<float>(12, 0.0f), 4, 3), 1.0);
    // Smaller than the blocks: pixel by pixel.
    EXPECT_NEAR(fenestra::auto_exposure({1.0f, 100.0f}, 2, 1), 0.018, 1e-12);
    EXPECT_THROW(fenestra::auto_exposure({1.0f}, 2, 1), std::invalid_argument);
}

TEST_F(ImageOutputTest, BlackPngIsBlackNotNan) {
    const fs::path path = dir_ / "black.png";
    fenestra::write_image(constant(8, 6, 0.0f), path.string());
    const ReadBack r = read_back(path);
    for (float v : r.pixels) EXPECT_EQ(v, 0.0f);
}

TEST_F(ImageOutputTest, FalseColourIsWiderAndEnlargedForSmallRenders) {
    const FrameImage img = gradient(64, 48);
    const fs::path path = dir_ / "false.png";
    fenestra::write_false_colour(img, path.string());
    ASSERT_TRUE(fs::exists(path));

    const ReadBack r = read_back(path);
    EXPECT_GT(r.spec.width, img.width);
    EXPECT_GE(r.spec.height, 400);
    EXPECT_EQ(r.spec.format, OIIO::TypeDesc::UINT8);
    // The picture is enlarged by an integer factor; everything right of it is the legend.
    const int scale = r.spec.height / img.height;
    ASSERT_GE(scale, 1);
    EXPECT_GT(r.spec.width, img.width * scale);
}

TEST_F(ImageOutputTest, FalseColourHandlesAllZeroAndExplicitRange) {
    const fs::path zero = dir_ / "zero.png", ranged = dir_ / "ranged.png";
    EXPECT_NO_THROW(fenestra::write_false_colour(constant(8, 8, 0.0f), zero.string()));
    EXPECT_TRUE(fs::exists(zero));
    EXPECT_NO_THROW(fenestra::write_false_colour(gradient(8, 8), ranged.string(), 10, 1000));
    EXPECT_TRUE(fs::exists(ranged));
}

TEST_F(ImageOutputTest, UnwritablePathThrowsNamingIt) {
    const FrameImage img = gradient(4, 4);
    for (const std::string path :
         {"/nonexistent_dir/x.exr", "/nonexistent_dir/x.png", "/nonexistent_dir/fc.png"}) {
        try {
            if (path.find("fc") != std::string::npos) {
                fenestra::write_false_colour(img, path);
            } else {
                fenestra::write_image(img, path);
            }
            ADD_FAILURE() << "no exception for " << path;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
    }
}

TEST_F(ImageOutputTest, UnknownExtensionThrowsRuntimeError) {
    EXPECT_THROW(fenestra::write_image(gradient(4, 4), (dir_ / "x.unknownext").string()),
                 std::runtime_error);
}

TEST_F(ImageOutputTest, MismatchedSizesThrowInvalidArgument) {
    FrameImage img = gradient(4, 4);
    img.rgb.pop_back();
    EXPECT_THROW(fenestra::write_image(img, (dir_ / "a.exr").string()), std::invalid_argument);
    EXPECT_THROW(fenestra::write_false_colour(img, (dir_ / "a.png").string()),
                 std::invalid_argument);

    img = gradient(4, 4);
    img.luminance.push_back(1.0f);
    EXPECT_THROW(fenestra::write_image(img, (dir_ / "b.png").string()), std::invalid_argument);
    EXPECT_FALSE(fs::exists(dir_ / "b.png"));
}

}  // namespace
