// Layered stacks with exact solutions, against the unidirectional and the
// bidirectional estimator:
// a smooth coat over a Lambertian base (the classic closed form with the
// internal diffuse Fresnel reflectance) and Chandrasekhar's semi-infinite
// isotropic half-space (H-function BRDF).
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reference/chandrasekhar_h.h"
#include "reference/diffuse_fresnel.h"
#include "reference/microfacet_reference.h"
#include "strata/material_io.h"
#include "support/stats.h"

using namespace strata;
using nlohmann::json;

namespace {
std::string where(double ti, double to) { return "theta_i=" + std::to_string(ti) + " theta_o=" + std::to_string(to); }

// Every closed form is checked with both estimators (issue 3: the core's
// closed-form tests also pass with --method bdpt); bdpt has lower variance
// per sample and costs more, so it gets fewer samples.
const Method kMethods[] = {Method::Uni, Method::Bdpt};
Estimate run(const Stack& stack, const Vec3& wi, const Vec3& wo, Method m, std::uint64_t seed) {
    RunOptions o = test::fixed_run(m == Method::Uni ? 1 << 17 : 1 << 14, seed);
    o.method = m;
    return estimate_eval(stack, wi, wo, o);
}
}  // namespace

TEST(ClosedFormLayered, ReferenceDiffuseFresnelSatisfiesTheInversionIdentity) {
    // Internal and external hemispherical reflectances obey 1 - F_int = (1 - F_ext) / n^2.
    for (double n : {1.2, 1.5, 2.0}) {
        const double f_int = ref::diffuse_fresnel_reflectance(n, 1.0);
        const double f_ext = ref::diffuse_fresnel_reflectance(1.0, n);
        EXPECT_NEAR(1.0 - f_int, (1.0 - f_ext) / (n * n), 1e-10) << "n = " << n;
        EXPECT_GT(f_int, 1.0 - 1.0 / (n * n));  // at least the total-internal-reflection part
    }
}

TEST(ClosedFormLayered, SmoothCoatOverLambertianMatchesClosedForm) {
    struct Case {
        double top_ior, slab_ior;
        Spectrum rho;
    };
    const std::vector<Case> cases = {{1.0, 1.5, {0.9, 0.5, 0.1}}, {1.2, 1.9, {1.0, 0.7, 0.3}}};
    const std::vector<std::pair<double, double>> angles = {{0, 0}, {30, 60}, {75, 20}};
    for (const Case& c : cases) {
        const json j = {{"top", {{"ior", c.top_ior}}},
                        {"layers",
                         {{{"type", "dielectric"}, {"roughness", 0}},
                          {{"type", "medium"}, {"ior", c.slab_ior}, {"thickness", 0.3}, {"sigma_t", 0}},
                          {{"type", "diffuse"}, {"reflectance", {c.rho[0], c.rho[1], c.rho[2]}}}}}};
        const Stack stack(parse_material(j));
        const double eta = c.slab_ior / c.top_ior;
        const double f_int = ref::diffuse_fresnel_reflectance(c.slab_ior, c.top_ior);
        for (const auto& [ti, to] : angles) {
            const Vec3 wi = direction_from_degrees(ti, 0), wo = direction_from_degrees(to, 140);
            const double Fi = ref::fresnel_dielectric_exact(wi.z, c.top_ior, c.slab_ior);
            const double Fo = ref::fresnel_dielectric_exact(wo.z, c.top_ior, c.slab_ior);
            Spectrum expected;
            for (std::size_t k = 0; k < 3; ++k)
                expected[k] = ref::smooth_coat_over_lambertian(c.rho[k], Fi, Fo, eta, f_int);
            for (Method m : kMethods) {
                const Estimate e = run(stack, wi, wo, m, 101);
                EXPECT_TRUE(test::agree(e, expected)) << where(ti, to) << " slab ior " << c.slab_ior << " " << method_name(m);
                EXPECT_EQ(e.diag.invalid, 0u);
            }
        }
    }
}

TEST(ClosedFormLayered, ReferenceHFunctionSatisfiesKnownIdentities) {
    const ref::Quadrature q = ref::gauss_legendre(400, 0.0, 1.0);
    for (double omega : {0.5, 0.95, 0.999}) {
        const ref::HFunction H(omega);
        // Exact zeroth moment: (omega/2) int H = 1 - sqrt(1 - omega).
        EXPECT_NEAR(H.moment0(), 2.0 / omega * (1.0 - std::sqrt(1.0 - omega)), 1e-9) << omega;
        EXPECT_NEAR(H(0.0), 1.0, 1e-12);
        // The other classical form, H = 1 + (omega/2) mu H(mu) int H(mu') / (mu + mu') dmu',
        // on a finer independent grid and off the solver's nodes.
        for (double mu : {0.05, 0.3, 0.77, 1.0}) {
            double s = 0;
            for (std::size_t a = 0; a < q.x.size(); ++a) s += q.w[a] * H(q.x[a]) / (mu + q.x[a]);
            EXPECT_NEAR(H(mu), 1.0 + 0.5 * omega * mu * H(mu) * s, 1e-6 * H(mu)) << omega << " " << mu;
        }
    }
    // Weak scattering: H = 1 + (omega/2) mu ln(1 + 1/mu) + O(omega^2).
    const ref::HFunction Hs(1e-4);
    for (double mu : {0.1, 0.5, 1.0}) EXPECT_NEAR(Hs(mu), 1.0 + 0.5e-4 * mu * std::log(1 + 1 / mu), 1e-8);
}

TEST(ClosedFormLayered, SemiInfiniteIsotropicHalfSpaceMatchesChandrasekhar) {
    const std::vector<std::pair<double, double>> angles = {{0, 0}, {30, 60}, {75, 20}, {60, 85}};
    for (double omega : {0.5, 0.95}) {
        const json j = {{"layers",
                         {{{"type", "dielectric"}, {"roughness", 0}},
                          {{"type", "medium"}, {"ior", 1.0}, {"thickness", "inf"}, {"sigma_t", 1.0}, {"albedo", omega},
                           {"g", 0}},
                          {{"type", "dielectric"}}}}};
        const Stack stack(parse_material(j));
        const ref::HFunction H(omega);
        for (const auto& [ti, to] : angles) {
            const Vec3 wi = direction_from_degrees(ti, 0), wo = direction_from_degrees(to, 110);
            const Spectrum expected(H.brdf(wi.z, wo.z));
            for (Method m : kMethods) {
                const Estimate e = run(stack, wi, wo, m, 202);
                EXPECT_TRUE(test::agree(e, expected)) << where(ti, to) << " omega " << omega << " " << method_name(m);
                EXPECT_EQ(e.diag.invalid + e.diag.safety_capped + e.diag.depth_limited, 0u);
            }
        }
    }
}
