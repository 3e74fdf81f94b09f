// The same f(wi, wo) estimated two ways: a Radiance walk from wo (what eval
// uses) and an Importance walk from wi (the adjoint BSDFs: refraction's eta^2
// factor moves). Independent estimators of one quantity must agree within
// their combined standard error, in reflection and transmission, with
// different indices above and below.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "strata/estimators.h"
#include "support/stacks.h"
#include "support/stats.h"

using namespace strata;

namespace {

struct StackCase {
    const char* name;
    const char* json;
};

const std::vector<StackCase> kStacks = {
    {"rough coat over scattering tint over diffuse", R"({"layers": [
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": [0.5, 1.0, 2.0], "albedo": [0.9, 0.7, 0.95], "g": 0.3},
        {"type": "diffuse", "reflectance": [0.6, 0.5, 0.4]}]})"},
    {"rough coat over rough conductor", R"({"layers": [
        {"type": "dielectric", "roughness": 0.2, "distribution": "beckmann"},
        {"type": "medium", "ior": 1.4, "thickness": 1.0, "sigma_t": 0.3, "albedo": 0.8, "g": -0.2},
        {"type": "conductor", "eta": [0.2, 0.92, 1.1], "k": [3.9, 2.45, 2.14], "roughness": [0.3, 0.15]}]})"},
    {"transmissive slab, air above, water below", R"({"top": {"ior": 1.0}, "bottom": {"ior": 1.33}, "layers": [
        {"type": "dielectric", "roughness": 0.25},
        {"type": "medium", "ior": 1.6, "thickness": 0.8, "sigma_t": [0.4, 0.8, 1.6], "albedo": 0.9, "g": 0.5},
        {"type": "dielectric", "roughness": [0.35, 0.15], "distribution": "beckmann", "shadowing": "separable"}]})"},
    {"three interfaces, smooth outer, rough inner", R"({"top": {"ior": 1.1}, "bottom": {"ior": 1.0}, "layers": [
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.5, "thickness": 0.3, "sigma_t": 0.7, "albedo": 0.95, "g": 0.0},
        {"type": "dielectric", "roughness": 0.4},
        {"type": "medium", "ior": 1.25, "thickness": 0.6, "sigma_t": [1.0, 0.5, 0.2], "albedo": [0.99, 0.9, 0.8], "g": 0.6},
        {"type": "dielectric", "roughness": 0}]})"},
};

struct Dirs {
    double ti, pi, to, po;
};

}  // namespace

TEST(Adjoint, RadianceWalkFromWoEqualsImportanceWalkFromWi) {
    const std::vector<Dirs> reflection = {{20, 0, 50, 140}, {60, 30, 35, 250}, {75, 0, 70, 180}};
    const std::vector<Dirs> transmission = {{30, 0, 160, 180}, {150, 40, 45, 200}, {10, 0, 120, 90}};
    const std::vector<Dirs> below = {{130, 0, 150, 170}};
    std::uint64_t seed = 1000;
    int compared = 0;
    for (const StackCase& sc : kStacks) {
        const Stack stack = test::stack_from_json(sc.json);
        std::vector<Dirs> dirs = reflection;
        if (stack.transmissive()) {
            dirs.insert(dirs.end(), transmission.begin(), transmission.end());
            dirs.insert(dirs.end(), below.begin(), below.end());
        }
        for (const Dirs& d : dirs) {
            const Vec3 wi = direction_from_degrees(d.ti, d.pi), wo = direction_from_degrees(d.to, d.po);
            const std::uint64_t n = test::scaled(1 << 16, 1 << 12);
            const auto radiance = test::monte_carlo(n, ++seed, [&](Rng& rng) {
                return eval_walk(stack, wo, wi, TransportMode::Radiance, rng);
            });
            const auto importance = test::monte_carlo(n, ++seed, [&](Rng& rng) {
                return eval_walk(stack, wi, wo, TransportMode::Importance, rng);
            });
            EXPECT_GT(radiance.mean.max(), 0) << sc.name;
            EXPECT_TRUE(test::agree(radiance, importance))
                << sc.name << ": wi=(" << d.ti << "," << d.pi << ") wo=(" << d.to << "," << d.po << ")";
            ++compared;
        }
    }
    EXPECT_EQ(compared, 3 + 3 + 7 + 7);
}
