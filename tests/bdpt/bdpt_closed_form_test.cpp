// The core issue's closed-form and energy checks, run with the bidirectional
// estimator: a smooth coat over a Lambertian base, Chandrasekhar's
// semi-infinite half-space, energy conservation (where the lost part is a
// delta lobe with a closed form), and energy against the albedo walk on
// random rough stacks. References come from tests/reference, not the library.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "random_stacks.h"
#include "reference/chandrasekhar_h.h"
#include "reference/diffuse_fresnel.h"
#include "reference/microfacet_reference.h"
#include "strata/material_io.h"
#include "strata/constants.h"
#include "strata/sampling.h"
#include "support/stats.h"

namespace strata {
namespace {

using nlohmann::json;

Estimate run_bdpt(const Stack& st, const Vec3& wi, const Vec3& wo, std::uint64_t n, std::uint64_t seed) {
    RunOptions o = test::fixed_run(n, seed);
    o.method = Method::Bdpt;
    return estimate_eval(st, wi, wo, o);
}

std::string where(double ti, double to) { return "theta_i=" + std::to_string(ti) + " theta_o=" + std::to_string(to); }

// The non-delta albedo, integral of f(wi, wo) |cos wo| over wo, with bdpt
// values at cosine-distributed wo (both hemispheres, one at random, when the
// stack transmits): each sample is pi f (2 pi f with the hemisphere choice).
test::Measured bdpt_albedo(const Stack& st, const Vec3& wi, std::uint64_t n, std::uint64_t seed) {
    return test::monte_carlo(n, seed, [&](Rng& rng) {
        Vec3 wo = sample_cosine_hemisphere(rng.next(), rng.next());
        double scale = kPi;
        if (st.transmissive()) {
            scale *= 2;
            if (rng.next() < 0.5) wo = -wo;
        }
        return eval_bdpt(st, wi, wo, rng) * scale;
    });
}

TEST(BdptClosedForm, SmoothCoatOverLambertian) {
    struct Case {
        double top_ior, slab_ior;
        Spectrum rho;
    };
    for (const Case& c : {Case{1.0, 1.5, {0.9, 0.5, 0.1}}, Case{1.2, 1.9, {1.0, 0.7, 0.3}}}) {
        const json j = {{"top", {{"ior", c.top_ior}}},
                        {"layers",
                         {{{"type", "dielectric"}, {"roughness", 0}},
                          {{"type", "medium"}, {"ior", c.slab_ior}, {"thickness", 0.3}, {"sigma_t", 0}},
                          {{"type", "diffuse"}, {"reflectance", {c.rho[0], c.rho[1], c.rho[2]}}}}}};
        const Stack st(parse_material(j));
        const double eta = c.slab_ior / c.top_ior;
        const double f_int = ref::diffuse_fresnel_reflectance(c.slab_ior, c.top_ior);
        for (const auto& [ti, to] : std::vector<std::pair<double, double>>{{0, 0}, {30, 60}, {75, 20}}) {
            const Vec3 wi = direction_from_degrees(ti, 0), wo = direction_from_degrees(to, 140);
            const double Fi = ref::fresnel_dielectric_exact(wi.z, c.top_ior, c.slab_ior);
            const double Fo = ref::fresnel_dielectric_exact(wo.z, c.top_ior, c.slab_ior);
            Spectrum expected;
            for (std::size_t k = 0; k < 3; ++k)
                expected[k] = c.rho[k] * (1 - Fi) * (1 - Fo) / (ref::kPi * eta * eta * (1 - c.rho[k] * f_int));
            const Estimate e = run_bdpt(st, wi, wo, 1 << 14, 101);
            EXPECT_TRUE(test::agree(e, expected)) << where(ti, to) << " slab ior " << c.slab_ior;
            EXPECT_EQ(e.diag.invalid, 0u);
        }
    }
}

TEST(BdptClosedForm, SemiInfiniteIsotropicHalfSpaceMatchesChandrasekhar) {
    for (double omega : {0.5, 0.95}) {
        const json j = {{"layers",
                         {{{"type", "dielectric"}, {"roughness", 0}},
                          {{"type", "medium"}, {"ior", 1.0}, {"thickness", "inf"}, {"sigma_t", 1.0}, {"albedo", omega},
                           {"g", 0}},
                          {{"type", "dielectric"}}}}};
        const Stack st(parse_material(j));
        const ref::HFunction H(omega);
        for (const auto& [ti, to] : std::vector<std::pair<double, double>>{{0, 0}, {30, 60}, {75, 20}, {60, 85}}) {
            const Vec3 wi = direction_from_degrees(ti, 0), wo = direction_from_degrees(to, 110);
            const Estimate e = run_bdpt(st, wi, wo, 1 << 14, 202);
            EXPECT_TRUE(test::agree(e, Spectrum(H.brdf(wi.z, wo.z)))) << where(ti, to) << " omega " << omega;
            EXPECT_EQ(e.diag.invalid + e.diag.safety_capped + e.diag.depth_limited, 0u);
        }
    }
}

// Smooth coat, non-absorbing scattering slab, white Lambertian base: nothing
// is absorbed or transmitted, and the only delta lobe is the coat's own
// reflection, so the non-delta albedo is exactly 1 - F(theta_i).
TEST(BdptEnergy, WhiteBaseUnderSmoothCoatLosesOnlyTheSpecularReflection) {
    const json j = {{"layers",
                     {{{"type", "dielectric"}, {"roughness", 0}},
                      {{"type", "medium"}, {"ior", 1.5}, {"thickness", 0.5}, {"sigma_t", 1.0}, {"albedo", 1.0}, {"g", 0.3}},
                      {{"type", "diffuse"}, {"reflectance", 1.0}}}}};
    const Stack st(parse_material(j));
    for (double ti : {0.0, 45.0, 80.0}) {
        const Vec3 wi = direction_from_degrees(ti, 30);
        const double expected = 1.0 - ref::fresnel_dielectric_exact(wi.z, 1.0, 1.5);
        EXPECT_TRUE(test::agree(bdpt_albedo(st, wi, 1 << 17, 31), Spectrum(expected))) << "theta_i " << ti;
    }
}

// A non-absorbing scattering sheet between two smooth walls (air on both
// sides): R + T = 1, and the delta part is the unscattered light bouncing
// between the walls, R_d = F + (1-F)^2 F tau^2 / (1 - F^2 tau^2) and
// T_d = (1-F)^2 tau / (1 - F^2 tau^2) with tau the slab's transmittance along
// the refracted direction. The non-delta albedo is 1 - R_d - T_d.
TEST(BdptEnergy, SmoothWalledSheetConservesEnergy) {
    const double ior = 1.5, thick = 0.4, sigma = 1.5;
    const json j = {{"layers",
                     {{{"type", "dielectric"}, {"roughness", 0}},
                      {{"type", "medium"}, {"ior", ior}, {"thickness", thick}, {"sigma_t", sigma}, {"albedo", 1.0}, {"g", -0.2}},
                      {{"type", "dielectric"}, {"roughness", 0}}}}};
    const Stack st(parse_material(j));
    for (double ti : {0.0, 50.0, 130.0}) {
        const Vec3 wi = direction_from_degrees(ti, 10);
        const double cos_i = std::abs(wi.z);
        const double F = ref::fresnel_dielectric_exact(cos_i, 1.0, ior);
        const double cos_t = std::sqrt(1.0 - (1.0 - cos_i * cos_i) / (ior * ior));
        const double tau = std::exp(-sigma * thick / cos_t);
        const double denom = 1.0 - F * F * tau * tau;
        const double Rd = F + (1 - F) * (1 - F) * F * tau * tau / denom;
        const double Td = (1 - F) * (1 - F) * tau / denom;
        EXPECT_TRUE(test::agree(bdpt_albedo(st, wi, 1 << 17, 41), Spectrum(1.0 - Rd - Td))) << "theta_i " << ti;
    }
}

// Random rough stacks (no delta lobes): the integral of the bdpt values is
// the albedo walk's R + T, an independent estimator, and never exceeds 1.
TEST(BdptEnergy, RoughStacksMatchTheAlbedoWalk) {
    Rng gen(5150);
    for (int k = 0; k < 6; ++k) {
        const Stack st(test::random_stack_desc(gen, false));
        for (double ti : {20.0, 70.0}) {
            const Vec3 wi = direction_from_degrees(ti, 50);
            const test::Measured b = bdpt_albedo(st, wi, 1 << 13, 60 + std::uint64_t(k));
            const AlbedoEstimate a = test::run_albedo(st, wi, 1 << 15, 70 + std::uint64_t(k));
            // R and T are correlated: sigma_R + sigma_T bounds the error of their sum.
            const test::Measured rt(a.R.mean + a.T.mean, a.R.stderr_ + a.T.stderr_);
            EXPECT_TRUE(test::agree(b, rt)) << "stack " << k << " theta_i " << ti;
            EXPECT_TRUE(test::at_most(b, Spectrum(1.0))) << "stack " << k << " theta_i " << ti;
        }
    }
}

}  // namespace
}  // namespace strata
