// Consistency of eval with the albedo walk: for light arriving along wi, the
// fraction of energy leaving into a cone C of directions is
//     int_C f(wi, wo) |cos theta_o| dwo,
// which this test estimates by its own Monte Carlo over the cone (uniform
// directions, one eval sample each), and which the Importance scatter walk
// estimates by the weighted fraction of its exits landing in C. Delta
// (all-specular) exits are not part of eval and are left out of the count.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "strata/constants.h"
#include "strata/estimators.h"
#include "strata/frame.h"
#include "support/cone.h"
#include "support/stacks.h"
#include "support/stats.h"

using namespace strata;

namespace {

using test::Cone;
using test::cone_deg;

void check_cone(const Stack& stack, const Vec3& wi, const Cone& cone, std::uint64_t seed, const char* what) {
    const auto by_eval = test::monte_carlo(1 << 17, seed, [&](Rng& rng) {
        const Vec3 wo = cone.sample(rng.next(), rng.next());
        return eval_uni(stack, wi, wo, rng) * (std::abs(wo.z) * cone.solid_angle());
    });
    const auto by_walk = test::monte_carlo(1 << 18, seed + 1, [&](Rng& rng) {
        const auto s = scatter_walk(stack, wi, TransportMode::Importance, rng);
        return s && !s->delta && cone.contains(s->w) ? s->weight : Spectrum(0.0);
    });
    EXPECT_GT(by_walk.mean.max(), 1e-3) << what << ": the cone must receive light for the test to mean anything";
    EXPECT_TRUE(test::agree(by_eval, by_walk)) << what;
}

}  // namespace

TEST(Consistency, ConeIntegralOfEvalMatchesAlbedoWalkExitsInReflection) {
    const Stack stack = test::stack_from_json(R"({"layers": [
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": [0.5, 1.0, 2.0], "albedo": [0.9, 0.7, 0.95], "g": 0.3},
        {"type": "diffuse", "reflectance": [0.6, 0.5, 0.4]}]})");
    const Vec3 wi = direction_from_degrees(40, 0);
    check_cone(stack, wi, cone_deg(40, 180, 20), 10, "rough coat, around the highlight");
    check_cone(stack, wi, cone_deg(10, 90, 25), 20, "rough coat, off-specular");
}

TEST(Consistency, SmoothCoatExcludesOnlyTheDeltaLobe) {
    const Stack stack = test::stack_from_json(R"({"layers": [
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.5, "thickness": 1.0, "sigma_t": 0.5, "albedo": 0.9, "g": 0.5},
        {"type": "conductor", "eta": [0.2, 0.92, 1.1], "k": [3.9, 2.45, 2.14], "roughness": 0.2}]})");
    const Vec3 wi = direction_from_degrees(35, 0);
    check_cone(stack, wi, cone_deg(35, 180, 20), 30, "smooth coat, cone around the mirror direction");
}

TEST(Consistency, ConeIntegralOfEvalMatchesAlbedoWalkExitsInTransmission) {
    const Stack stack = test::stack_from_json(R"({"top": {"ior": 1.0}, "bottom": {"ior": 1.33}, "layers": [
        {"type": "dielectric", "roughness": 0.25},
        {"type": "medium", "ior": 1.6, "thickness": 0.8, "sigma_t": [0.4, 0.8, 1.6], "albedo": 0.9, "g": 0.5},
        {"type": "dielectric", "roughness": [0.35, 0.15], "distribution": "beckmann"}]})");
    check_cone(stack, direction_from_degrees(30, 0), cone_deg(160, 180, 25), 40, "light above, cone below");
    check_cone(stack, direction_from_degrees(150, 0), cone_deg(25, 180, 25), 50, "light below, cone above");
    check_cone(stack, direction_from_degrees(150, 0), cone_deg(145, 180, 20), 60, "light below, reflection cone");
}
