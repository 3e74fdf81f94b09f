// White furnace: a non-absorbing material under a uniform white environment,
// with nothing else in the scene, must render to exactly 1 (within noise) at
// every point of the object: near the centre, near the rim, on every side.
#include <cmath>

#include <gtest/gtest.h>

#include "render/render_common.h"
#include "support/stats.h"

namespace strata::test {
namespace {

using preview::Environment;
using preview::SceneKind;

void expect_furnace(const std::string& json, int spp, Method method = Method::Uni) {
    const MaterialTemplate m = material_from(json);
    auto s = small_settings(SceneKind::Probe, 32, spp);
    s.method = method;
    const auto r = preview::render(m, Environment::uniform(Spectrum(1.0)), s);
    // Regions: 3 rings by radius x 4 quadrants, over fully covered pixels.
    Accumulator region[12], all;
    const int n = r.image.width;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const std::size_t i = std::size_t(y) * n + std::size_t(x);
            const double px = (x + 0.5) / n * 2 - 1, py = (y + 0.5) / n * 2 - 1;
            const double rad = std::hypot(px, py);
            if (r.coverage[i] < 1) {
                if (r.coverage[i] == 0) EXPECT_EQ(r.image.at(x, y)[0], 1.0f) << "background must be the environment";
                continue;
            }
            const Spectrum v{r.image.at(x, y)[0], r.image.at(x, y)[1], r.image.at(x, y)[2]};
            const int ring = rad < 0.5 ? 0 : rad < 0.8 ? 1 : 2;
            const int quad = (px > 0) + 2 * (py > 0);
            region[ring * 4 + quad].add(v);
            all.add(v);
        }
    ASSERT_GT(all.count(), 500u);
    EXPECT_TRUE(agree(all.measured(), Measured(Spectrum(1.0)))) << "whole object";
    for (int k = 0; k < 12; ++k) {
        ASSERT_GT(region[k].count(), 10u);
        EXPECT_TRUE(agree(region[k].measured(), Measured(Spectrum(1.0)))) << "ring " << k / 4 << " quadrant " << k % 4;
    }
}

TEST(RenderFurnace, SmoothCoatOverWhiteLambertian) {
    expect_furnace(R"({"layers": [
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.5, "thickness": 0.1, "sigma_t": 0},
        {"type": "diffuse", "reflectance": 1}]})", 16);
}

TEST(RenderFurnace, NonAbsorbingTranslucentShell) {
    // Transmits into the sphere: the paths bounce inside the shell many times.
    expect_furnace(R"({"layers": [
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.3, "thickness": 0.3, "sigma_t": 3, "albedo": 1, "g": 0.3},
        {"type": "dielectric", "roughness": 0}]})", 8);
}

// Two and three smooth coats over a white base: light leaves through a chain
// of delta interfaces, which the estimators must connect through (a uni that
// could not rendered the two-coat stack to 0.83).
TEST(RenderFurnace, TwoSmoothCoatsOverWhiteLambertianWithEveryMethod) {
    const char* json = R"({"layers": [
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.5, "thickness": 0.5},
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.6, "thickness": 0.5},
        {"type": "diffuse", "reflectance": 1}]})";
    for (Method m : {Method::Uni, Method::Bdpt}) {
        SCOPED_TRACE(std::string(method_name(m)));
        expect_furnace(json, 16, m);
    }
}

TEST(RenderFurnace, ThreeSmoothCoatsWithAScatteringSlabWithEveryMethod) {
    const char* json = R"({"layers": [
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.4, "thickness": 0.3},
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.8, "thickness": 0.4, "sigma_t": 1, "albedo": 1, "g": 0.5},
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.3, "thickness": 0.2},
        {"type": "diffuse", "reflectance": 1}]})";
    for (Method m : {Method::Uni, Method::Bdpt}) {
        SCOPED_TRACE(std::string(method_name(m)));
        expect_furnace(json, 16, m);
    }
}

}  // namespace
}  // namespace strata::test
