// Textures change the image where, and only where, the texture varies: a
// checker on the base reflectance (a = the constant material's value) leaves
// every pixel whose footprint lies on "a" squares bit-identical to the
// constant render, and brightens the pixels on "b" squares.
#include <cmath>

#include <gtest/gtest.h>

#include "render/render_common.h"
#include "strata/constants.h"
#include "support/stats.h"

namespace strata::test {
namespace {

std::string plastic(const std::string& reflectance) {
    return R"({"layers": [{"type": "dielectric", "roughness": 0.2},
        {"type": "medium", "ior": 1.5, "thickness": 0.1, "sigma_t": 0},
        {"type": "diffuse", "reflectance": )" + reflectance + "}]}";
}

// Which checker squares a pixel's footprint touches (probe camera: the film
// is the square [-1, 1]^2 and the sphere's uv follows scene.h).
int footprint(int x, int y, int n, double scale) {
    int mask = 0;
    for (int j = 0; j <= 6; ++j)
        for (int i = 0; i <= 6; ++i) {
            const double px = (x + i / 6.0) / n * 2 - 1, py = 1 - (y + j / 6.0) / n * 2;
            const double r2 = px * px + py * py;
            if (r2 >= 1) { mask |= 4; continue; }
            const Vec3 p{px, py, std::sqrt(1 - r2)};
            double u = 0.5 + std::atan2(p.x, p.z) / kTwoPi;
            const double v = std::acos(p.y) / kPi;
            const long long parity = static_cast<long long>(std::floor(u * scale)) + static_cast<long long>(std::floor(v * scale));
            mask |= (parity & 1) ? 2 : 1;
        }
    return mask;  // 1: only a, 2: only b, 4: off the sphere
}

TEST(RenderTexture, CheckerChangesExactlyTheCheckeredPixels) {
    // Scale 4: the uv centre (0.5, 0.5) falls on an "a" square, so the
    // template's MIS pdf is fitted for the constant material too.
    const MaterialTemplate tex = material_from(plastic(R"({"checker": {"a": 0.2, "b": 0.8, "scale": 4}})"));
    const MaterialTemplate flat = material_from(plastic("0.2"));
    ASSERT_TRUE(tex.textured());
    ASSERT_FALSE(flat.textured());
    const int n = 48;
    // 16 spp: a pixel whose every path leaves by the coat's own reflection
    // never sees the base, and is rightly the same in both. With one walk for
    // the light and the path (eval_and_sample), the coat's reflection (about
    // F) takes both, so at 4 spp 7 of 11 seeds left such a pixel near the rim;
    // at 16, none of 16 seeds did.
    const auto s = small_settings(preview::SceneKind::Probe, n, 16);
    const auto env = preview::Environment::studio(128);
    const auto rt = preview::render(tex, env, s), rf = preview::render(flat, env, s);
    int same = 0, a_pixels = 0, b_pixels = 0;
    Accumulator ratio;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const int m = footprint(x, y, n, 4);
            const float* pt = rt.image.at(x, y);
            const float* pf = rf.image.at(x, y);
            const bool identical = pt[0] == pf[0] && pt[1] == pf[1] && pt[2] == pf[2];
            if (m == 1) {
                ++a_pixels;
                EXPECT_TRUE(identical) << "pixel " << x << "," << y << " lies on an 'a' square";
            } else if (m == 2) {
                ++b_pixels;
                ratio.add((pt[0] + pt[1] + pt[2]) / std::max(1e-6f, pf[0] + pf[1] + pf[2]));
                same += identical;
            }
        }
    ASSERT_GT(a_pixels, 200);
    ASSERT_GT(b_pixels, 200);
    EXPECT_EQ(same, 0) << "'b' pixels must all change";
    EXPECT_GT(ratio.mean()[0], 1.5) << "reflectance 0.8 vs 0.2 must brighten the 'b' squares";
}

TEST(RenderTexture, BadTexturesNameTheKeyPath) {
    auto message = [](const std::string& refl) {
        try {
            material_from(plastic(refl));
        } catch (const MaterialError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message(R"({"checker": {"a": 0.2, "b": 1.5}})").find("layers[2].reflectance.checker.b"), std::string::npos);
    EXPECT_NE(message(R"({"texture": "no-such-file.png"})").find("layers[2].reflectance.texture"), std::string::npos);
    EXPECT_NE(message(R"({"texture": "examples/materials/tiles.png", "scale": 2})").find("layers[2].reflectance"),
              std::string::npos);  // texel values up to 2 exceed a reflectance
    EXPECT_NE(message(R"({"noise": {"a": 0.1}})").find("layers[2].reflectance.noise.b"), std::string::npos);
    // The constant-only loader refuses textures, naming the key.
    try {
        parse_material_text(plastic(R"({"checker": {"a": 0.2, "b": 0.8}})"), "m.json");
        FAIL() << "parse_material accepted a texture";
    } catch (const MaterialError& e) {
        EXPECT_NE(std::string(e.what()).find("m.json: layers[2].reflectance: is a textured parameter"), std::string::npos)
            << e.what();
    }
}

TEST(RenderTexture, ImageTextureReadsTheExamplePng) {
    const TextureImage img = read_png_texture(std::string(STRATA_SOURCE_DIR) + "/examples/materials/tiles.png", true);
    ASSERT_EQ(img.width, 64);
    ASSERT_EQ(img.height, 32);
    const Texture t = Texture::image(std::make_shared<TextureImage>(img), 1.0, 1, 1);
    // Texel (4, 4) of tile (0, 0) is terracotta (191, 90, 51) in sRGB.
    const Spectrum c = t.eval(4.5 / 64, 4.5 / 32);
    EXPECT_NEAR(c[0], std::pow((191 / 255.0 + 0.055) / 1.055, 2.4), 1e-6);
    EXPECT_NEAR(c[2], std::pow((51 / 255.0 + 0.055) / 1.055, 2.4), 1e-6);
}

}  // namespace
}  // namespace strata::test
