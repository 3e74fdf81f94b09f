// StackDesc equality and hashing (issue 12): a renderer keys its cache of
// built stacks and BSDFs by the description, so equal descriptions must
// compare and hash equal, and a change to any one parameter must make them
// unequal.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <functional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "strata/material_io.h"
#include "strata/stack.h"

namespace strata {
namespace {

StackDesc car_paint() { return load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/car-paint.json"); }

TEST(StackDesc, EqualDescriptionsCompareAndHashEqual) {
    const StackDesc a = car_paint(), b = car_paint();
    EXPECT_TRUE(a == b);
    EXPECT_FALSE(a != b);
    EXPECT_EQ(hash_value(a), hash_value(b));
    EXPECT_EQ(std::hash<StackDesc>{}(a), hash_value(a));
    // Through the material file's JSON and back.
    const StackDesc c = parse_material(material_to_json(a));
    EXPECT_TRUE(a == c);
    EXPECT_EQ(hash_value(a), hash_value(c));
}

TEST(StackDesc, NegativeZeroEqualsZero) {
    StackDesc a = car_paint(), b = a;
    a.interfaces[2].alpha_x = 0.0;
    b.interfaces[2].alpha_x = -0.0;
    EXPECT_TRUE(a == b);
    EXPECT_EQ(hash_value(a), hash_value(b));
}

// Every parameter, changed alone, makes the description different, and all
// these variants (with the original) hash to distinct values.
TEST(StackDesc, EveryParameterCounts) {
    const StackDesc base = car_paint();
    ASSERT_EQ(base.interfaces.size(), 3u);
    std::vector<std::pair<std::string, StackDesc>> variants;
    auto vary = [&](const std::string& what, auto change) {
        StackDesc d = base;
        change(d);
        variants.emplace_back(what, d);
    };
    vary("name", [](StackDesc& d) { d.name += "'"; });
    vary("top_ior", [](StackDesc& d) { d.top_ior = 1.01; });
    vary("bottom_ior", [](StackDesc& d) { d.bottom_ior = 1.2; });
    vary("kind", [](StackDesc& d) { d.interfaces[2].kind = InterfaceDesc::Kind::Diffuse; });
    vary("distribution", [](StackDesc& d) {
        d.interfaces[0].distribution =
            d.interfaces[0].distribution == Distribution::GGX ? Distribution::Beckmann : Distribution::GGX;
    });
    vary("shadowing", [](StackDesc& d) {
        d.interfaces[0].shadowing = d.interfaces[0].shadowing == Shadowing::HeightCorrelated
                                        ? Shadowing::Separable
                                        : Shadowing::HeightCorrelated;
    });
    vary("alpha_x", [](StackDesc& d) { d.interfaces[1].alpha_x += 0.01; });
    vary("alpha_y", [](StackDesc& d) { d.interfaces[1].alpha_y += 0.01; });
    vary("eta", [](StackDesc& d) { d.interfaces[2].eta[1] += 0.01; });
    vary("k", [](StackDesc& d) { d.interfaces[2].k[2] += 0.01; });
    vary("from reflectance", [](StackDesc& d) {
        d.interfaces[2].conductor_from_reflectance = !d.interfaces[2].conductor_from_reflectance;
    });
    vary("reflectance", [](StackDesc& d) { d.interfaces[2].reflectance[0] *= 0.5; });
    vary("slab ior", [](StackDesc& d) { d.slabs[1].ior += 0.01; });
    vary("thickness", [](StackDesc& d) { d.slabs[0].thickness *= 2; });
    vary("sigma_t", [](StackDesc& d) { d.slabs[1].sigma_t[2] += 0.1; });
    vary("albedo", [](StackDesc& d) { d.slabs[1].albedo[0] *= 0.9; });
    vary("g", [](StackDesc& d) { d.slabs[1].phase = HenyeyGreenstein(0.42); });
    vary("fewer layers", [](StackDesc& d) {
        d.interfaces.pop_back();
        d.slabs.pop_back();
    });
    std::set<std::size_t> hashes = {hash_value(base)};
    for (const auto& [what, d] : variants) {
        EXPECT_FALSE(d == base) << what;
        EXPECT_TRUE(d != base) << what;
        hashes.insert(hash_value(d));
    }
    EXPECT_EQ(hashes.size(), variants.size() + 1);
}

TEST(StackDesc, KeysAnUnorderedMap) {
    std::unordered_map<StackDesc, int> cache;
    cache[car_paint()] = 1;
    StackDesc other = car_paint();
    other.slabs[0].thickness = 3;
    cache[other] = 2;
    EXPECT_EQ(cache.size(), 2u);
    EXPECT_EQ(cache.at(car_paint()), 1);
}

// mirror_symmetric decides whether the pdf model may serve light from below
// with its tables from above: every asymmetry must say no.
TEST(MirrorSymmetric, SymmetricSheetsOnlyAndEveryAsymmetryCounts) {
    auto example = [](const char* name) {
        return load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json");
    };
    const StackDesc sheet = example("frosted-glass");
    EXPECT_TRUE(mirror_symmetric(Stack(sheet)));
    EXPECT_TRUE(mirror_symmetric(Stack(example("translucent-sheet"))));
    // Opaque bases are lit from above only.
    for (const char* name : {"plastic", "car-paint", "coated-gold", "semi-infinite"})
        EXPECT_FALSE(mirror_symmetric(Stack(example(name)))) << name;
    std::vector<std::pair<const char*, StackDesc>> variants;
    auto vary = [&](const char* what, auto change) {
        StackDesc d = sheet;
        change(d);
        variants.emplace_back(what, d);
    };
    vary("bottom roughness", [](StackDesc& d) { d.interfaces.back().alpha_x = 0.3; });
    vary("bottom microsurface", [](StackDesc& d) { d.interfaces.back().microsurface = Microsurface::Single; });
    vary("bottom distribution", [](StackDesc& d) { d.interfaces.back().distribution = Distribution::Beckmann; });
    vary("exterior below", [](StackDesc& d) { d.bottom_ior = 1.33; });
    vary("two slabs of different media", [](StackDesc& d) {
        Slab s = d.slabs[0];
        s.sigma_t = Spectrum(2.0);
        s.albedo = Spectrum(0.5);
        d.slabs.push_back(s);
        InterfaceDesc matched;  // index-matched between the two
        matched.alpha_x = matched.alpha_y = 0;
        d.interfaces.insert(d.interfaces.begin() + 1, matched);
    });
    for (const auto& [what, d] : variants) EXPECT_FALSE(mirror_symmetric(Stack(d))) << what;
    // A | B | A between equal rough interfaces is symmetric; A | B | B is not.
    StackDesc aba = sheet;
    Slab b = aba.slabs[0];
    b.ior = 1.3;
    b.sigma_t = Spectrum(1.0);
    InterfaceDesc inner;
    inner.alpha_x = inner.alpha_y = 0.2;
    aba.slabs = {aba.slabs[0], b, aba.slabs[0]};
    aba.interfaces = {sheet.interfaces[0], inner, inner, sheet.interfaces[1]};
    EXPECT_TRUE(mirror_symmetric(Stack(aba)));
    aba.slabs[2] = b;
    EXPECT_FALSE(mirror_symmetric(Stack(aba)));
}

}  // namespace
}  // namespace strata
