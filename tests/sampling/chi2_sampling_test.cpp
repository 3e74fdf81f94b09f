// Chi-square goodness of fit of LayeredBSDF::sample against a density known
// exactly: pdf() itself for single interfaces (where the model is exact), and
// closed forms for stacks whose sampled density is known.
#include <cmath>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "strata/bsdf.h"
#include "strata/sampling.h"
#include "support/chi2.h"
#include "support/sphere_histogram.h"
#include "support/stacks.h"

namespace strata::test {
namespace {

constexpr double kSignificance = 0.01;

// Draws `n` samples for wo and tests their histogram against `density`
// (normalised over successful, non-delta samples).
Chi2Result run_chi2(const LayeredBSDF& bsdf, const Vec3& wo, const std::function<double(const Vec3&)>& density,
                    int n = 400000, std::uint64_t seed = 7) {
    const SphereGrid grid(32, 64);
    std::vector<double> observed(std::size_t(grid.size()), 0.0);
    Rng rng(seed, 1);
    int ok = 0;
    for (int i = 0; i < n; ++i) {
        const auto s = bsdf.sample(wo, rng);
        if (!s || s->delta) continue;
        observed[std::size_t(grid.bin(s->wi))] += 1;
        ++ok;
    }
    auto expected = grid.integrate(density, 6);
    double mass = 0;
    for (double& e : expected) { mass += e; e *= ok; }
    EXPECT_NEAR(mass, 1.0, 2e-3) << "the reference density must be normalised";
    return chi2_test(observed, expected);
}

Chi2Result chi2_against_pdf(const LayeredBSDF& bsdf, const Vec3& wo) {
    return run_chi2(bsdf, wo, [&](const Vec3& wi) { return bsdf.pdf(wo, wi); });
}

TEST(Chi2Harness, IncompleteGammaMatchesKnownQuantiles) {
    // 95% quantiles of the chi-square distribution (standard tables).
    EXPECT_NEAR(chi2_survival(3.841459, 1), 0.05, 1e-6);
    EXPECT_NEAR(chi2_survival(18.307038, 10), 0.05, 1e-6);
    EXPECT_NEAR(chi2_survival(124.342113, 100), 0.05, 1e-6);
    EXPECT_NEAR(gamma_p(1, 2), 1 - std::exp(-2.0), 1e-12);  // P(1, x) = 1 - e^-x
    EXPECT_NEAR(gamma_p(3, 50) + gamma_q(3, 50), 1.0, 1e-12);
}

TEST(Chi2Harness, RejectsAWrongDensityAndPoolsSmallCells) {
    const LayeredBSDF lambert(stack_from_json(R"({"layers": [{"type": "diffuse", "reflectance": 0.5}]})"));
    const Vec3 wo = direction_from_degrees(40, 0);
    // Cosine-weighted sampling tested against a uniform hemisphere must fail.
    const auto wrong = run_chi2(lambert, wo, [](const Vec3& w) { return w.z > 0 ? (0.5 * kInvPi) : 0.0; }, 100000);
    EXPECT_LT(wrong.p_value, 1e-6) << wrong.summary();
    const auto right = run_chi2(lambert, wo, [](const Vec3& w) { return cosine_hemisphere_pdf(w.z); }, 20000);
    EXPECT_GT(right.p_value, kSignificance) << right.summary();
    EXPECT_GT(right.pooled, 0) << "the grazing cells have small expectations and must be pooled";
}

struct InterfaceCase {
    const char* name;
    const char* json;
    double theta_o;
};

class SingleInterface : public ::testing::TestWithParam<InterfaceCase> {};

TEST_P(SingleInterface, SampleMatchesPdf) {
    const auto& c = GetParam();
    const LayeredBSDF bsdf(stack_from_json(c.json));
    const auto r = chi2_against_pdf(bsdf, direction_from_degrees(c.theta_o, 30));
    EXPECT_TRUE(r.problem.empty()) << r.summary();
    EXPECT_GT(r.p_value, kSignificance) << c.name << ": " << r.summary();
}

INSTANTIATE_TEST_SUITE_P(
    Interfaces, SingleInterface,
    ::testing::Values(
        InterfaceCase{"ggx_dielectric_above", R"({"bottom": {"ior": 1.5}, "layers": [{"type": "dielectric", "roughness": 0.3}]})", 35},
        InterfaceCase{"ggx_dielectric_below", R"({"bottom": {"ior": 1.5}, "layers": [{"type": "dielectric", "roughness": 0.3}]})", 150},
        InterfaceCase{"ggx_dielectric_below_tir", R"({"bottom": {"ior": 1.5}, "layers": [{"type": "dielectric", "roughness": 0.2}]})", 115},
        InterfaceCase{"beckmann_aniso_dielectric", R"({"bottom": {"ior": 1.33}, "layers": [{"type": "dielectric", "roughness": [0.4, 0.15], "distribution": "beckmann"}]})", 60},
        InterfaceCase{"ggx_conductor", R"({"layers": [{"type": "conductor", "eta": [0.2, 0.9, 1.1], "k": [3.9, 2.4, 2.1], "roughness": 0.25}]})", 45},
        InterfaceCase{"ggx_conductor_grazing", R"({"layers": [{"type": "conductor", "eta": 1.5, "k": 3, "roughness": 0.6}]})", 80},
        InterfaceCase{"lambertian", R"({"layers": [{"type": "diffuse", "reflectance": 0.8}]})", 20}),
    [](const auto& info) { return std::string(info.param.name); });

// An index-matched clear layer over a base: the walk passes straight through,
// so the sampled density is the base's own sampling density.
TEST(KnownStacks, IndexMatchedCoatOverRoughConductorSamplesTheConductorLobe) {
    const Stack stack = stack_from_json(R"({"layers": [
        {"type": "dielectric"}, {"type": "medium", "ior": 1.0, "thickness": 0.5, "sigma_t": 0},
        {"type": "conductor", "eta": 1.2, "k": 2.5, "roughness": 0.3}]})");
    const LayeredBSDF bsdf(stack);
    const Interface& base = stack.interface(1);
    const Vec3 wo = direction_from_degrees(50, 10);
    // The conductor's sampler loses the directions it reflects below the horizon.
    const double kept = [&] {
        const SphereGrid g(64, 64);
        double m = 0;
        for (double v : g.integrate([&](const Vec3& w) { return base.pdf(wo, w); }, 6)) m += v;
        return m;
    }();
    const auto r = run_chi2(bsdf, wo, [&](const Vec3& w) { return base.pdf(wo, w) / kept; });
    EXPECT_GT(r.p_value, kSignificance) << r.summary();
}

TEST(KnownStacks, IndexMatchedClearSlabOverLambertianIsCosineDistributed) {
    const LayeredBSDF bsdf(stack_from_json(R"({"layers": [
        {"type": "dielectric"}, {"type": "medium", "ior": 1.0, "thickness": 2, "sigma_t": 0},
        {"type": "diffuse", "reflectance": 0.9}]})"));
    const auto r = run_chi2(bsdf, direction_from_degrees(70, 0), [](const Vec3& w) { return cosine_hemisphere_pdf(w.z); });
    EXPECT_GT(r.p_value, kSignificance) << r.summary();
}

}  // namespace
}  // namespace strata::test
