// Reciprocity of the layered BSDF, from independent estimates of both
// argument orders (different seeds).
//
// Transmission: the radiance BSDF is not symmetric across different
// exterior indices. The invariant is the "basic" throughput of a path, which
// is symmetric: for one interface Walter's BTDF is
//     f(i -> o) = eta_o^2 * S(i, o),  S symmetric in (i, eta_i) <-> (o, eta_o),
// where i points to the light (index eta_i on its side) and o to the viewer.
// A layered path is a product of such factors; the inner eta^2 factors
// telescope (each interior eta_k^2 enters once as eta_o and once cancels as
// eta_i), leaving f(wi -> wo) = eta(wo)^2 S_stack(wi, wo). Hence
//     f(wi, wo) / eta(wo)^2 = f(wo, wi) / eta(wi)^2,
// with eta(w) the exterior index on w's side (top if w.z > 0, else bottom).
// (Check: light from air into glass, radiance grows by n^2 into the glass,
// so f(air -> glass) is the larger one, by exactly n_glass^2 / n_air^2.)
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "strata/estimators.h"
#include "support/stacks.h"
#include "support/stats.h"

using namespace strata;

namespace {

const std::vector<const char*> kStacks = {
    R"({"layers": [
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": [0.5, 1.0, 2.0], "albedo": [0.9, 0.7, 0.95], "g": 0.3},
        {"type": "diffuse", "reflectance": [0.6, 0.5, 0.4]}]})",
    R"({"top": {"ior": 1.2}, "layers": [
        {"type": "dielectric", "roughness": [0.2, 0.4], "distribution": "beckmann", "shadowing": "separable"},
        {"type": "medium", "ior": 1.4, "thickness": 1.0, "sigma_t": 0.3, "albedo": 0.8, "g": -0.2},
        {"type": "conductor", "eta": [0.2, 0.92, 1.1], "k": [3.9, 2.45, 2.14], "roughness": [0.3, 0.15]}]})",
    R"({"top": {"ior": 1.0}, "bottom": {"ior": 1.33}, "layers": [
        {"type": "dielectric", "roughness": 0.25},
        {"type": "medium", "ior": 1.6, "thickness": 0.8, "sigma_t": [0.4, 0.8, 1.6], "albedo": 0.9, "g": 0.5},
        {"type": "dielectric", "roughness": [0.35, 0.15], "distribution": "beckmann"}]})",
    R"({"top": {"ior": 1.2}, "bottom": {"ior": 1.0}, "layers": [
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.3, "thickness": 0.3, "sigma_t": 0.7, "albedo": 0.95, "g": 0.0},
        {"type": "dielectric", "roughness": 0.4},
        {"type": "medium", "ior": 1.8, "thickness": 0.6, "sigma_t": [1.0, 0.5, 0.2], "albedo": [0.99, 0.9, 0.8], "g": 0.6},
        {"type": "dielectric", "roughness": 0.2}]})",
};

double exterior_ior(const Stack& s, const Vec3& w) { return w.z > 0 ? s.top_ior() : s.bottom_ior(); }

}  // namespace

TEST(Reciprocity, ReflectionIsSymmetric) {
    const std::vector<std::pair<Vec3, Vec3>> pairs = {
        {direction_from_degrees(20, 0), direction_from_degrees(55, 140)},
        {direction_from_degrees(70, 30), direction_from_degrees(35, 250)},
        {direction_from_degrees(80, 0), direction_from_degrees(78, 180)},
        {direction_from_degrees(140, 0), direction_from_degrees(110, 200)},  // below (transmissive stacks only)
    };
    std::uint64_t seed = 1;
    int compared = 0;
    for (const char* text : kStacks) {
        const Stack stack = test::stack_from_json(text);
        for (const auto& [a, b] : pairs) {
            if (a.z < 0 && !stack.transmissive()) continue;
            const Estimate ab = test::run_eval(stack, a, b, test::scaled(1 << 16, 1 << 12), ++seed);
            const Estimate ba = test::run_eval(stack, b, a, test::scaled(1 << 16, 1 << 12), ++seed);
            EXPECT_GT(ab.mean.max(), 0);
            EXPECT_TRUE(test::agree(ab, ba)) << text << "\n wi.z=" << a.z << " wo.z=" << b.z;
            ++compared;
        }
    }
    EXPECT_EQ(compared, 4 + 4 + 3 + 3);
}

// The test above compares estimates of f(a, b) and f(b, a), but uni walks
// from the more grazing end of a pair in both (eval_uni), so where the shared
// interface is rough it compares two walks from the same end. Here the walks
// are chosen explicitly: the walk entering along wo, and the one entering
// along wi, whose value is f(wo, wi) by the physics of reflection alone.
TEST(Reciprocity, ReflectionIsSymmetricBetweenTheWalksFromEitherEnd) {
    const std::vector<std::pair<Vec3, Vec3>> pairs = {
        {direction_from_degrees(20, 0), direction_from_degrees(55, 140)},
        {direction_from_degrees(80, 0), direction_from_degrees(35, 180)},
        {direction_from_degrees(140, 0), direction_from_degrees(110, 200)},  // below (transmissive stacks only)
    };
    const std::uint64_t n = test::scaled(1 << 16, 1 << 12);
    std::uint64_t seed = 50;
    int compared = 0;
    for (const char* text : kStacks) {
        const Stack stack = test::stack_from_json(text);
        for (const auto& [wi, wo] : pairs) {
            if (wi.z < 0 && !stack.transmissive()) continue;
            auto walk_from = [&](const Vec3& start, const Vec3& target) {
                return test::monte_carlo(n, ++seed, [&](Rng& rng) {
                    return eval_walk(stack, start, target, TransportMode::Radiance, rng, WalkOptions{});
                });
            };
            const test::Measured from_wo = walk_from(wo, wi), from_wi = walk_from(wi, wo);
            EXPECT_GT(from_wo.mean.max(), 0);
            EXPECT_TRUE(test::agree(from_wo, from_wi)) << text << "\n wi.z=" << wi.z << " wo.z=" << wo.z;
            ++compared;
        }
    }
    EXPECT_EQ(compared, 3 + 3 + 2 + 2);
}

TEST(Reciprocity, TransmissionFollowsTheEtaSquaredRelation) {
    const std::vector<std::pair<Vec3, Vec3>> pairs = {
        {direction_from_degrees(30, 0), direction_from_degrees(160, 180)},
        {direction_from_degrees(60, 40), direction_from_degrees(130, 250)},
        {direction_from_degrees(5, 0), direction_from_degrees(100, 90)},
    };
    std::uint64_t seed = 100;
    int compared = 0;
    for (const char* text : kStacks) {
        const Stack stack = test::stack_from_json(text);
        if (!stack.transmissive()) continue;
        for (const auto& [a, b] : pairs) {
            const Estimate ab = test::run_eval(stack, a, b, test::scaled(1 << 16, 1 << 12), ++seed);
            const Estimate ba = test::run_eval(stack, b, a, test::scaled(1 << 16, 1 << 12), ++seed);
            EXPECT_GT(ab.mean.max(), 0);
            const double sa = 1.0 / (exterior_ior(stack, b) * exterior_ior(stack, b));
            const double sb = 1.0 / (exterior_ior(stack, a) * exterior_ior(stack, a));
            const test::Measured lhs(ab.mean * sa, ab.stderr_ * sa), rhs(ba.mean * sb, ba.stderr_ * sb);
            EXPECT_TRUE(test::agree(lhs, rhs)) << text << "\n wi.z=" << a.z << " wo.z=" << b.z;
            // The relation is not vacuous here: the two raw values differ.
            EXPECT_NE(stack.top_ior(), stack.bottom_ior());
            ++compared;
        }
    }
    EXPECT_EQ(compared, 6);
}

// A glossy top over an absorbing slab, a smooth interface, a clear slab and an
// index-matched bottom (the grid class glossy0.02|absorb|smooth|clear|matched0.3),
// seen through the bottom. The walk started at the top transmits on the top's
// narrow lobe, and the smooth interface reflects it back; paths whose first
// top event lies off that lobe and whose reflection at the top lies on its
// own were practically never sampled before uni's light reflected off the top (the walk from
// the top came out 0.42% low here, 34 standard errors, against the walk from the
// bottom and bdpt).
TEST(Reciprocity, GlossyTopOverASmoothInterfaceFromBothSides) {
    const Stack stack = test::stack_from_json(R"({"bottom": {"ior": 1.8}, "layers": [
        {"type": "dielectric", "roughness": 0.02},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 0.8, "albedo": 0},
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.8, "thickness": 0.5, "sigma_t": 0},
        {"type": "dielectric", "roughness": 0.3}]})");
    const Vec3 top = direction_from_degrees(25, 0), bottom = direction_from_degrees(140, 200);
    const Estimate down = test::run_eval(stack, top, bottom, 1 << 18, 7);  // walks from the bottom
    const Estimate up = test::run_eval(stack, bottom, top, 1 << 18, 8);    // walks from the top
    const double s_down = 1.0 / (1.8 * 1.8), s_up = 1.0;
    const test::Measured lhs(down.mean * s_down, down.stderr_ * s_down), rhs(up.mean * s_up, up.stderr_ * s_up);
    EXPECT_GT(lhs.mean.max(), 0);
    EXPECT_TRUE(test::agree(lhs, rhs));
}
