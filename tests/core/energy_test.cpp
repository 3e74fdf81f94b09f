// Energy: stacks of smooth dielectrics and non-absorbing media conserve
// energy exactly (R + T = 1); rough microfacet interfaces lose what their
// single-scattering model drops (so there R + T must match the integral of
// the reference BSDF for one interface, and stay <= 1 for stacks); absorbing
// stacks never give R + T > 1 beyond error.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reference/microfacet_reference.h"
#include "strata/estimators.h"
#include "strata/material_io.h"
#include "support/stats.h"

using namespace strata;
using nlohmann::json;

namespace {

// A deterministic random stack. Interface roughness is 0 unless `rough`;
// media are non-absorbing unless `absorbing`, which also allows an opaque base.
struct Chroma {
    double sigma_max = 1.5;  ///< largest grey extinction per unit thickness
    double spread = 0.3;     ///< channels differ by up to this fraction
};
json random_stack(Rng& rng, bool rough, bool absorbing, Chroma chroma = {}) {
    auto uniform = [&](double a, double b) { return a + (b - a) * rng.next(); };
    const int interfaces = 3 + int(rng.next() * 3);  // 3..5
    json layers = json::array();
    double prev_ior = uniform(1.0, 1.4);
    const double top_ior = prev_ior;
    for (int i = 0; i < interfaces; ++i) {
        json iface = {{"type", "dielectric"}, {"roughness", 0}};
        if (rough && rng.next() < 0.7) {
            iface["roughness"] = rng.next() < 0.5 ? json(uniform(0.05, 0.6)) : json::array({uniform(0.05, 0.6), uniform(0.05, 0.6)});
            iface["distribution"] = rng.next() < 0.5 ? "ggx" : "beckmann";
            iface["shadowing"] = rng.next() < 0.5 ? "height-correlated" : "separable";
        }
        const bool last = i + 1 == interfaces;
        if (last && absorbing && rng.next() < 0.6) {
            iface = rng.next() < 0.5 ? json{{"type", "diffuse"}, {"reflectance", {uniform(0, 1), uniform(0, 1), uniform(0, 1)}}}
                                     : json{{"type", "conductor"}, {"reflectance", {uniform(0, 1), uniform(0, 1), uniform(0, 1)}},
                                            {"roughness", uniform(0.0, 0.5)}};
        }
        layers.push_back(iface);
        if (last) break;
        // A quarter of the slabs repeat the index above: index-matched interfaces.
        const double ior = rng.next() < 0.25 ? prev_ior : uniform(1.0, 2.2);
        prev_ior = ior;
        json medium = {{"type", "medium"}, {"ior", ior}, {"thickness", uniform(0.05, 2.0)}, {"g", uniform(-0.8, 0.8)}};
        if (rng.next() < 0.8) {  // chromatic
            const double base = uniform(0, chroma.sigma_max);
            medium["sigma_t"] = {base * (1 + chroma.spread * uniform(-1, 1)), base * (1 + chroma.spread * uniform(-1, 1)),
                                 base * (1 + chroma.spread * uniform(-1, 1))};
        }
        medium["albedo"] = absorbing ? json{uniform(0.3, 1), uniform(0.3, 1), uniform(0.3, 1)} : json(1.0);
        layers.push_back(medium);
    }
    return {{"top", {{"ior", top_ior}}}, {"bottom", {{"ior", uniform(1.0, 1.6)}}}, {"layers", layers}};
}

// R + T per walk, so its standard error accounts for the R/T correlation.
test::Measured total_albedo(const Stack& stack, const Vec3& wi, std::uint64_t n, std::uint64_t seed) {
    return test::monte_carlo(n, seed, [&](Rng& rng) {
        const auto s = scatter_walk(stack, wi, TransportMode::Importance, rng);
        return s ? s->weight : Spectrum(0.0);
    });
}

const std::vector<double> kThetas = {0.0, 40.0, 80.0, 130.0};  // 130: from below

}  // namespace

TEST(Energy, SmoothNonAbsorbingStacksConserveEnergy) {
    Rng gen(4242);
    for (int k = 0; k < 8; ++k) {
        const json j = random_stack(gen, false, false);
        const Stack stack(parse_material(j));
        ASSERT_TRUE(stack.transmissive());
        for (double theta : kThetas) {
            const Vec3 wi = direction_from_degrees(theta, 25);
            const auto sum = total_albedo(stack, wi, 1 << 15, 77 + k);
            EXPECT_TRUE(test::agree(sum, Spectrum(1.0))) << "theta " << theta << " stack " << j.dump();
            // The library's albedo driver: R and T are correlated, so bound the
            // error of their sum by sigma_R + sigma_T (valid for any correlation).
            const AlbedoEstimate a = test::run_albedo(stack, wi, 1 << 15, 99 + k);
            const test::Measured rt(a.R.mean + a.T.mean, a.R.stderr_ + a.T.stderr_);
            EXPECT_TRUE(test::agree(rt, Spectrum(1.0))) << "estimate_albedo, theta " << theta << " stack " << j.dump();
            EXPECT_EQ(a.R.diag.safety_capped + a.R.diag.invalid, 0u);
        }
    }
}

// Strongly chromatic, optically thick, non-absorbing media: the per-segment
// spectral MIS of sample_flight (a channel drawn afresh at every flight) has
// heavy-tailed, apparently infinite-variance path weights here: the per-channel
// weight ratios multiply along long walks. Means of the slow channel drift by
// many reported sigmas (e.g. 0.70 +- 0.013 for an expected 1). The walk now
// uses path-level spectral MIS (one hero channel per walk, path pdf averaged
// over channels, walk.h SpectralPath), and this test guards it.
TEST(Energy, StronglyChromaticThickStacksConserveEnergy) {
    Rng gen(4242);
    for (int k = 0; k < 8; ++k) {
        const json j = random_stack(gen, false, false, {3.0, 1.0});
        const Stack stack(parse_material(j));
        for (double theta : kThetas) {
            const auto sum = total_albedo(stack, direction_from_degrees(theta, 25), 1 << 15, 77 + k);
            EXPECT_TRUE(test::agree(sum, Spectrum(1.0))) << "theta " << theta << " stack " << j.dump();
        }
    }
}

TEST(Energy, RoughNonAbsorbingStacksNeverExceedOne) {
    Rng gen(777);
    for (int k = 0; k < 6; ++k) {
        const json j = random_stack(gen, true, false);
        const Stack stack(parse_material(j));
        for (double theta : kThetas) {
            const auto sum = total_albedo(stack, direction_from_degrees(theta, 60), 1 << 15, 500 + k);
            EXPECT_TRUE(test::at_most(sum, Spectrum(1.0))) << "theta " << theta << " stack " << j.dump();
        }
    }
}

TEST(Energy, AbsorbingStacksNeverExceedOne) {
    Rng gen(31337);
    for (int k = 0; k < 8; ++k) {
        const json j = random_stack(gen, true, true);
        const Stack stack(parse_material(j));
        for (double theta : kThetas) {
            const auto sum = total_albedo(stack, direction_from_degrees(theta, 10), 1 << 14, 900 + k);
            EXPECT_TRUE(test::at_most(sum, Spectrum(1.0))) << "theta " << theta << " stack " << j.dump();
        }
    }
}

TEST(Energy, OneRoughInterfaceAlbedoIsTheIntegralOfItsBsdf) {
    // Reference: integral of f_ref |cos| over each hemisphere, by cosine-weighted
    // Monte Carlo of the reference BSDF (E[f * pi] per hemisphere).
    struct Case {
        ref::RoughSurface s;
        const char* distribution;
        const char* shadowing;
        double top, bottom;
    };
    const std::vector<Case> cases = {
        {{ref::Ndf::GGX, ref::Masking::HeightCorrelated, {0.3, 0.3}}, "ggx", "height-correlated", 1.0, 1.5},
        {{ref::Ndf::Beckmann, ref::Masking::Separable, {0.5, 0.2}}, "beckmann", "separable", 1.4, 1.0},
        {{ref::Ndf::GGX, ref::Masking::Separable, {0.8, 0.8}}, "ggx", "separable", 1.0, 2.0},
    };
    for (const Case& c : cases) {
        json rough = c.s.r.ax == c.s.r.ay ? json(c.s.r.ax) : json::array({c.s.r.ax, c.s.r.ay});
        const json j = {{"top", {{"ior", c.top}}},
                        {"bottom", {{"ior", c.bottom}}},
                        {"layers", {{{"type", "dielectric"}, {"roughness", rough}, {"distribution", c.distribution},
                                     {"shadowing", c.shadowing}}}}};
        const Stack stack(parse_material(j));
        for (double theta : {10.0, 60.0, 85.0, 120.0, 170.0}) {
            const Vec3 wi = direction_from_degrees(theta, 30);
            auto hemisphere = [&](double sign, std::uint64_t seed) {
                return test::monte_carlo(1 << 18, seed, [&](Rng& rng) {
                    // Cosine-weighted direction (Malley), flipped into the wanted hemisphere.
                    const double r = std::sqrt(rng.next()), phi = 2 * ref::kPi * rng.next();
                    const Vec3 wo(r * std::cos(phi), r * std::sin(phi), sign * std::sqrt(std::max(0.0, 1 - r * r)));
                    return Spectrum(ref::dielectric_bsdf(c.s, c.top, c.bottom, wi, wo) * ref::kPi);
                });
            };
            // R returns to the light's side, T crosses to the other.
            const double side = wi.z > 0 ? 1.0 : -1.0;
            const auto back = hemisphere(side, 11), through = hemisphere(-side, 12);
            const AlbedoEstimate a = test::run_albedo(stack, wi, 1 << 18, 13);
            EXPECT_TRUE(test::agree(a.R, back)) << c.distribution << " theta " << theta << " (R)";
            EXPECT_TRUE(test::agree(a.T, through)) << c.distribution << " theta " << theta << " (T)";
            EXPECT_TRUE(test::at_most(test::Measured(a.R.mean + a.T.mean, a.R.stderr_ + a.T.stderr_), Spectrum(1.0)));
        }
    }
}
