// Same seed, any thread count: bit-identical images (per-pixel RNG streams).
#include <cstring>

#include <gtest/gtest.h>

#include "render/render_common.h"

namespace strata::test {
namespace {

preview::RenderResult run(const MaterialTemplate& m, int threads, std::uint64_t seed) {
    auto s = small_settings(preview::SceneKind::Sphere, 40, 4, seed);
    s.threads = threads;
    return preview::render(m, preview::Environment::studio(128), s);
}

bool identical(const preview::Image& a, const preview::Image& b) {
    return a.rgb.size() == b.rgb.size() && std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)) == 0;
}

TEST(RenderDeterminism, ThreadCountDoesNotChangeTheImage) {
    for (const char* file : {"rough-plastic.json", "translucent-sheet.json", "textured-tiles.json"}) {
        const MaterialTemplate m = load_material_template(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + file);
        const auto one = run(m, 1, 3), two = run(m, 2, 3), four = run(m, 4, 3);
        EXPECT_TRUE(identical(one.image, two.image)) << file;
        EXPECT_TRUE(identical(one.image, four.image)) << file;
        EXPECT_EQ(one.stats.object_mean, two.stats.object_mean) << file;
        // And the seed matters (so the comparison above can fail).
        EXPECT_FALSE(identical(one.image, run(m, 2, 4).image)) << file;
    }
}

}  // namespace
}  // namespace strata::test
