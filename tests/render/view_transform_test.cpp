// The colour pipeline of the PNGs (strata/preview/view.h, docs/render.md):
// the view transform is monotonic, +1 stop doubles the linear input, the
// neutral transform leaves mid-range colours alone up to its published toe
// offset, and `strata render` writes an EXR that is the PNG's linear input.
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "strata/preview/image.h"
#include "strata/preview/view.h"
#include "strata/texture.h"
#include "support/cli_capture.h"

namespace strata::preview {
namespace {

std::array<double, 3> view(const View& v, double r, double g, double b) {
    const double in[3] = {r, g, b};
    std::array<double, 3> out{};
    apply_view(v, in, out.data());
    return out;
}

TEST(ViewTransform, MonotonicInEveryChannelAlongRaysOfEveryHue) {
    // Scaling a colour up never darkens any channel of the display value:
    // grey and 64 hues over 12 decades of intensity.
    for (ViewTransform t : {ViewTransform::Neutral, ViewTransform::Clamp}) {
        for (int h = 0; h <= 64; ++h) {
            const double a = 2 * 3.141592653589793 * h / 64;
            const double base[3] = {h == 0 ? 1 : 0.55 + 0.45 * std::cos(a), h == 0 ? 1 : 0.55 + 0.45 * std::cos(a - 2.1),
                                    h == 0 ? 1 : 0.55 + 0.45 * std::cos(a + 2.1)};
            std::array<double, 3> prev{0, 0, 0};
            for (int i = 0; i <= 1200; ++i) {
                const double k = std::pow(10.0, -6 + i * 0.01);
                const auto out = view({t, 0}, k * base[0], k * base[1], k * base[2]);
                for (int c = 0; c < 3; ++c) {
                    ASSERT_GE(out[c], prev[c] - 1e-15) << "hue " << h << " scale " << k << " channel " << c;
                    ASSERT_GE(out[c], 0.0);
                    ASSERT_LE(out[c], 1.0);
                }
                prev = out;
            }
        }
    }
}

TEST(ViewTransform, OneStopDoublesTheLinearInput) {
    for (ViewTransform t : {ViewTransform::Neutral, ViewTransform::Clamp})
        for (double x : {0.001, 0.05, 0.3, 0.7, 1.4, 9.0})
            for (double e : {-2.0, 0.0, 3.0}) {
                EXPECT_EQ(view({t, e + 1}, x, 0.5 * x, 0.1 * x), view({t, e}, 2 * x, x, 0.2 * x)) << x << " " << e;
            }
}

TEST(ViewTransform, NeutralIsTheIdentityLessItsToeOffsetInMidRange) {
    // The published curve: with every channel >= 0.08 the offset is 0.04,
    // and below a peak of 0.76 (after the offset) nothing else changes.
    for (double r : {0.1, 0.3, 0.5, 0.79})
        for (double g : {0.08, 0.2, 0.6}) {
            const auto out = view({}, r, g, 0.15);
            EXPECT_NEAR(out[0], r - 0.04, 1e-15);
            EXPECT_NEAR(out[1], g - 0.04, 1e-15);
            EXPECT_NEAR(out[2], 0.15 - 0.04, 1e-15);
        }
    // Highlights roll off toward white, never clip to a flat colour.
    const auto bright = view({}, 4.0, 2.0, 1.0), brighter = view({}, 8.0, 4.0, 2.0);
    EXPECT_LT(bright[0], 1.0);
    EXPECT_GT(brighter[2] - brighter[0], bright[2] - bright[0]);  // desaturates as it brightens
    const auto white = view({}, 1e30, 1e30, 1e30);
    EXPECT_NEAR(white[0], 1.0, 1e-12);
    // Nothing non-finite comes out.
    for (double bad : {std::nan(""), -1.0, double(INFINITY)}) {
        const auto out = view({}, bad, 0.5, 0.5);
        for (double c : out) EXPECT_TRUE(std::isfinite(c) && c >= 0 && c <= 1) << bad;
    }
}

TEST(ViewTransform, ClampIsRoundOnesEncoding) {
    // The clamp view through the pixel encoder: the sRGB curve of min(x, 1).
    for (double x : {0.0, 0.002, 0.01, 0.2, 0.5, 0.99, 1.0, 3.0}) {
        const float in[3] = {float(x), float(x), float(x)};
        unsigned char out[3];
        encode_pixel({ViewTransform::Clamp, 0}, in, out);
        const double v = std::min(double(float(x)), 1.0);
        const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
        EXPECT_EQ(int(out[0]), int(std::lround(s * 255))) << x;
    }
}

TEST(ViewTransform, RenderWritesTheLinearExrAndThePngThroughTheView) {
    const std::string dir = ::testing::TempDir();
    const std::string png = dir + "/view.png", exr = dir + "/view.exr";
    const auto r = test::run_cli("render '" STRATA_SOURCE_DIR "/examples/materials/coated-gold.json' -o '" + png +
                                 "' --exr '" + exr + "' --size 24x16 --spp 2 --exposure 1.5 --view neutral --json");
    ASSERT_EQ(r.exit_code(), 0) << r.out;
    const Image linear = read_exr(exr);
    const TextureImage coded = read_png_texture(png, false);  // raw codes / 255
    ASSERT_EQ(linear.width, 24);
    ASSERT_EQ(coded.width, 24);
    int lit = 0;
    for (std::size_t i = 0; i < linear.rgb.size(); i += 3) {
        unsigned char expect[3];
        encode_pixel({ViewTransform::Neutral, 1.5}, &linear.rgb[i], expect);
        for (int c = 0; c < 3; ++c) ASSERT_EQ(int(std::lround(coded.rgb[i + c] * 255)), int(expect[c])) << i;
        lit += linear.rgb[i] > 0;
    }
    EXPECT_GT(lit, 0);
    // Exposure and view are usage errors when malformed.
    EXPECT_EQ(test::run_cli("render '" STRATA_SOURCE_DIR "/examples/materials/plastic.json' -o '" + png +
                            "' --size 8x8 --spp 1 --view filmic 2>/dev/null")
                  .exit_code(),
              2);
}

TEST(ViewTransform, ExrKeepsEveryBitOfAFloatImage) {
    // The linear file is the renderer's own values: read back bit for bit,
    // beyond half's range and precision too.
    Image img(3, 2);
    const float values[] = {0.1234567f, 1e5f, 3e-8f, 65504.5f, 1.0f, 0.0f};
    for (std::size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = values[i % 6] * float(1 + i);
    const std::string path = ::testing::TempDir() + "/bits.exr";
    write_exr(path, img);
    const Image back = read_exr(path);
    ASSERT_EQ(back.width, 3);
    ASSERT_EQ(back.height, 2);
    for (std::size_t i = 0; i < img.rgb.size(); ++i) EXPECT_EQ(back.rgb[i], img.rgb[i]) << i;
}

}  // namespace
}  // namespace strata::preview
