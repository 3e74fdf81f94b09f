// Lobe pictures (strata/preview/lobe.h): the delta lobes' energy they print
// is the reference Fresnel reflectance of a smooth coat, an opaque stack
// gets no transmission disk, and true colour keeps each pixel's hue.
#include <cmath>

#include <gtest/gtest.h>

#include "reference/microfacet_reference.h"
#include "strata/material_io.h"
#include "strata/preview/lobe.h"

namespace strata::preview {
namespace {

Stack example(const char* name) {
    return Stack(load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json"));
}

LobeData small_lobe(const Stack& stack, const Vec3& wi) {
    LobeSettings s;
    s.wi = wi;
    s.resolution = 16;
    s.spp = 4;
    return compute_lobe(stack, s);
}

TEST(LobePicture, DeltaEnergyIsTheCoatsFresnelReflectance) {
    // The plastic's smooth coat (air to 1.5) over a diffuse base: the only
    // specular paths reflect off the coat at once, a coin flip of weight 1.
    const Vec3 wi = direction_from_degrees(30, 0);
    const LobeData d = small_lobe(example("plastic"), wi);
    const double F = ref::fresnel_dielectric_exact(wi.z, 1.0, 1.5);
    const double sigma = std::sqrt(F * (1 - F) / 65536.0);
    for (std::size_t c = 0; c < kChannels; ++c) EXPECT_NEAR(d.delta_reflection[c], F, 4 * sigma + 1e-12);
    EXPECT_EQ(d.delta_transmission, Spectrum(0.0));
    EXPECT_FALSE(d.transmissive);
    // A rough coat has no delta lobe at all.
    const LobeData rough = small_lobe(example("rough-plastic"), wi);
    EXPECT_EQ(rough.delta_reflection, Spectrum(0.0));
}

TEST(LobePicture, OpaqueStacksGetOneDiskAndTheSameTextSize) {
    const Vec3 wi = direction_from_degrees(30, 0);
    const LobeData opaque = small_lobe(example("plastic"), wi);
    const LobeData sheet = small_lobe(example("translucent-sheet"), wi);
    ASSERT_TRUE(sheet.transmissive);
    const Image a = lobe_picture(opaque, wi, LobeStyle{}, "A");
    const Image b = lobe_picture(sheet, wi, LobeStyle{}, "A");
    EXPECT_EQ(a.height, b.height);  // same text size and layout height
    EXPECT_LT(a.width, b.width);    // one disk fewer
    // The largest channel is at least the channel mean; for a grey material they
    // are equal up to rounding (max_value sums per-sample channel means, rgb sums
    // the channels), so allow for rounding: 1e-14 relative, far below any real gap.
    EXPECT_GE(sheet.max_channel, sheet.max_value * (1 - 1e-14));
}

TEST(LobePicture, TrueColourKeepsThePixelsHue) {
    // The plastic's base is red-dominant (0.7, 0.2, 0.1): the disk's centre
    // pixel must be too, where false colour maps the mean to the colour map.
    const Vec3 wi = direction_from_degrees(30, 0);
    const LobeData d = small_lobe(example("plastic"), wi);
    const Image img = lobe_picture(d, wi, LobeStyle{true, 4, false}, "");
    // Find the brightest-red pixel inside the picture: the disk.
    double best = 0;
    const float* px = nullptr;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            if (img.at(x, y)[0] - img.at(x, y)[2] > best) best = img.at(x, y)[0] - img.at(x, y)[2], px = img.at(x, y);
    ASSERT_NE(px, nullptr);
    EXPECT_GT(px[0], px[1]);
    EXPECT_GT(px[1], px[2]);
}

}  // namespace
}  // namespace strata::preview
