// Albedo semantics from both sides: R is the fraction that returns to the
// side the light came from, T the fraction that crosses to the other side,
// whichever side that is. Checked on a lone smooth interface against the
// reference Fresnel, and on a two-slab stack lit from below against the same
// stack turned upside down and lit from above (an exact symmetry: mirroring
// z maps every interface, slab and phase function onto the flipped stack's).
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reference/microfacet_reference.h"
#include "strata/estimators.h"
#include "strata/material_io.h"
#include "support/stacks.h"
#include "support/stats.h"

using namespace strata;
using nlohmann::json;

namespace {

constexpr std::uint64_t kSamples = 1 << 17;

std::string lone_interface(double top, double bottom) {
    return json{{"top", {{"ior", top}}}, {"bottom", {{"ior", bottom}}},
                {"layers", {{{"type", "dielectric"}, {"roughness", 0}}}}}
        .dump();
}

// The same stack upside down: layers reversed, exteriors swapped.
json flipped(const json& material) {
    json out = material;
    json layers = json::array();
    for (auto it = material.at("layers").rbegin(); it != material.at("layers").rend(); ++it) layers.push_back(*it);
    out["layers"] = layers;
    out["top"] = material.value("bottom", json{{"ior", 1.0}});
    out["bottom"] = material.value("top", json{{"ior", 1.0}});
    return out;
}

}  // namespace

TEST(AlbedoSides, FlipHelperReversesLayersAndSwapsExteriors) {
    const json j = {{"top", {{"ior", 1.1}}},
                    {"layers", {{{"type", "dielectric"}, {"roughness", 0.2}}, {{"type", "medium"}, {"ior", 1.4}},
                                {{"type", "dielectric"}}}}};
    const json f = flipped(j);
    EXPECT_EQ(f["top"]["ior"], 1.0);
    EXPECT_EQ(f["bottom"]["ior"], 1.1);
    EXPECT_EQ(f["layers"][0], j["layers"][2]);
    EXPECT_EQ(f["layers"][2], j["layers"][0]);
    EXPECT_EQ(flipped(f)["layers"], j["layers"]);
}

// One smooth interface: every walk is one Fresnel coin flip (weight 1), so the
// error is known, the binomial sqrt(F (1 - F) / n), and is 0 under total
// internal reflection (R must then be exactly 1).
TEST(AlbedoSides, LoneSmoothInterfaceIsAFresnelCoinFlipFromBothSides) {
    std::uint64_t seed = 100;
    for (const auto& [top, bottom] : std::vector<std::pair<double, double>>{{1.0, 1.5}, {1.5, 1.0}}) {
        const Stack stack = test::stack_from_json(lone_interface(top, bottom));
        // From below beyond 41.8 deg (dense side 1.5) or from above beyond it: total reflection.
        for (double theta : {0.0, 30.0, 40.0, 45.0, 60.0, 85.0, 180.0, 150.0, 140.0, 135.0, 120.0, 95.0}) {
            const Vec3 wi = direction_from_degrees(theta, 15);
            const bool from_top = wi.z > 0;
            const double n1 = from_top ? top : bottom, n2 = from_top ? bottom : top;
            const double F = ref::fresnel_dielectric_exact(std::abs(wi.z), n1, n2);
            const AlbedoEstimate a = test::run_albedo(stack, wi, kSamples, ++seed);
            const std::string what = "top " + std::to_string(top) + " bottom " + std::to_string(bottom) + " theta " +
                                     std::to_string(theta) + (from_top ? " (from above)" : " (from below)");
            const Spectrum sigma(std::sqrt(F * (1 - F) / double(kSamples)));
            EXPECT_TRUE(test::agree(test::Measured(a.R.mean, sigma), Spectrum(F))) << what << ": R = F";
            EXPECT_TRUE(test::agree(test::Measured(a.T.mean, sigma), Spectrum(1 - F))) << what << ": T = 1 - F";
            // Every walk is specular: the delta parts are the whole.
            EXPECT_EQ(a.R_delta.mean, a.R.mean) << what;
            EXPECT_EQ(a.T_delta.mean, a.T.mean) << what;
        }
    }
}

// The delta parts of a smooth coat over a diffuse base: only the walks that
// reflect off the coat at once stay specular (a coin flip of probability F,
// weight 1); any that enter meet the diffuse base. A rough coat has none.
TEST(AlbedoSides, DeltaPartsOfACoatOverADiffuseBase) {
    std::uint64_t seed = 300;
    for (double roughness : {0.0, 0.3}) {
        const json material = {{"layers",
                                {{{"type", "dielectric"}, {"roughness", roughness}},
                                 {{"type", "medium"}, {"ior", 1.5}, {"thickness", 0.2}, {"sigma_t", 0.5}, {"albedo", 0.7}},
                                 {{"type", "diffuse"}, {"reflectance", 0.8}}}}};
        const Stack stack(parse_material(material));
        for (double theta : {0.0, 45.0, 80.0}) {
            const AlbedoEstimate a = test::run_albedo(stack, direction_from_degrees(theta, 0), kSamples, ++seed);
            const double F = roughness == 0 ? ref::fresnel_dielectric_exact(std::cos(theta * M_PI / 180), 1.0, 1.5) : 0;
            const Spectrum sigma(std::sqrt(F * (1 - F) / double(kSamples)));
            EXPECT_TRUE(test::agree(test::Measured(a.R_delta.mean, sigma), Spectrum(F)))
                << "roughness " << roughness << " theta " << theta << ": R_delta = F";
            EXPECT_EQ(a.T_delta.mean, Spectrum(0.0));
            EXPECT_GT(a.R.mean.min(), a.R_delta.mean.max());  // the diffuse part is there too
        }
    }
}

// Rough interfaces, a scattering slab and a chromatic absorbing one, three
// different indices and top_ior != bottom_ior: lit from below at theta, the
// stack must reflect and transmit what its flip does lit from above at 180 - theta.
TEST(AlbedoSides, FromBelowEqualsTheFlippedStackFromAbove) {
    const json material = {
        {"top", {{"ior", 1.0}}},
        {"bottom", {{"ior", 1.33}}},
        {"layers",
         {{{"type", "dielectric"}, {"roughness", 0.25}},
          {{"type", "medium"}, {"ior", 1.5}, {"thickness", 0.6}, {"sigma_t", 1.2}, {"albedo", 0.85}, {"g", 0.4}},
          {{"type", "dielectric"},
           {"roughness", {0.15, 0.35}},
           {"distribution", "beckmann"},
           {"shadowing", "separable"}},
          {{"type", "medium"}, {"ior", 1.25}, {"thickness", 0.4}, {"sigma_t", {0.3, 0.6, 1.0}}, {"albedo", 0}},
          {{"type", "dielectric"}, {"roughness", 0}}}}};
    const Stack stack(parse_material(material)), flip(parse_material(flipped(material)));
    ASSERT_TRUE(stack.transmissive());
    std::uint64_t seed = 500;
    // 100 deg: beyond the critical angle of the smooth bottom interface (1.33 -> 1.25), R = 1 exactly.
    for (double theta : {140.0, 175.0, 115.0, 100.0}) {
        const Vec3 below = direction_from_degrees(theta, 30);
        const Vec3 mirrored(below.x, below.y, -below.z);
        const AlbedoEstimate a = test::run_albedo(stack, below, kSamples, ++seed);
        const AlbedoEstimate b = test::run_albedo(flip, mirrored, kSamples, ++seed);
        EXPECT_TRUE(test::agree(a.R, b.R)) << "theta " << theta << ": R from below vs the flip's R from above";
        EXPECT_TRUE(test::agree(a.T, b.T)) << "theta " << theta << ": T from below vs the flip's T from above";
        EXPECT_EQ(a.R.diag.invalid + a.R.diag.safety_capped + b.R.diag.invalid + b.R.diag.safety_capped, 0u);
        EXPECT_GT(b.R.mean.min() + b.T.mean.min(), 0.0);  // not trivially 0 = 0
    }
}
