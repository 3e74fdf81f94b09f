// The core issue's energy checks, run with the bidirectional estimator, whose
// eval has no albedo walk of its own: the integral of f |cos| over wo, where
// the energy a delta lobe takes has a closed form, and against the albedo walk
// on random rough stacks. (The layered closed forms run with both estimators
// in tests/core/closed_form_layered_test.cpp.) References: tests/reference.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "random_stacks.h"
#include "reference/microfacet_reference.h"
#include "strata/material_io.h"
#include "strata/constants.h"
#include "strata/sampling.h"
#include "support/stats.h"

namespace strata {
namespace {

using nlohmann::json;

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
        EXPECT_TRUE(test::agree(bdpt_albedo(st, wi, test::scaled(1 << 17, 1 << 12), 31), Spectrum(expected))) << "theta_i " << ti;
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
        EXPECT_TRUE(test::agree(bdpt_albedo(st, wi, test::scaled(1 << 17, 1 << 12), 41), Spectrum(1.0 - Rd - Td))) << "theta_i " << ti;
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
