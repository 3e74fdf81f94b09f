// The white furnace for layered stacks whose rough interfaces scatter
// multiply on their microsurface ("microsurface": "multiple",
// docs/microsurface.md). Every stack here is non-absorbing: its rough
// dielectrics and mirror-like conductors (reflectance 1) conserve energy on
// the microsurface, its base is white (a diffuse reflectance of 1 or a
// reflectance-1 conductor) and its slabs are clear or white (albedo 1), with
// the same exterior index (air) above and below. Such a stack returns all
// the light it receives, so
//  * the white furnace, the integral of f(wi, wo) |cos wi| over every wi on
//    the sphere (R on wo's side, T on the other), is 1 for every wo, from
//    eval_uni and from eval_bdpt alike; with equal exteriors f is
//    reciprocal, so R and T are also the albedo walks' R and T from wo;
//  * each albedo walk (scatter_walk in Importance mode, what `strata albedo`
//    runs through estimate_albedo) leaves with weight exactly 1: R + T = 1
//    with no variance at all, so any lost walk fails the test.
// The same stacks with "single" return only 24-82% of the light
// (SingleScatteringLosesEnergy: the furnace sees exactly what "multiple" adds).
//
// Then LayeredBSDF on coloured, absorbing multiple-scattering materials:
// the mean weight of sample() equals the eval integral over the sphere,
// sample()'s density is pdf(), and eval_and_sample's two outputs are those of
// eval and sample. (pdf normalisation and the per-bin weighted histogram of
// the same materials are in tests/sampling/layered_sampling_test.cpp.)
//
// Tolerances: 4 combined standard errors plus a round-off floor
// (support/stats.h); fixed seeds. STRATA_TEST_SCALE scales the sample counts
// (the sanitizer stage runs at 0.05).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "robustness/robust_common.h"
#include "strata/bsdf.h"
#include "strata/constants.h"
#include "strata/estimators.h"
#include "strata/material_io.h"
#include "support/stacks.h"
#include "support/stats.h"

namespace strata::test {
namespace {

struct FurnaceCase {
    const char* name;
    const char* json;  ///< with "microsurface": "multiple" on every rough interface
    std::vector<double> thetas;  ///< incidence angles of wo, degrees (> 90: from below)
};

// gtest prints the parameter of a failing test by its name.
inline void PrintTo(const FurnaceCase& c, std::ostream* os) { *os << c.name; }

// Interfaces and slabs the cases are built from.
#define COAT(ALPHA) R"({"type": "dielectric", "roughness": )" ALPHA R"(, "microsurface": "multiple"})"
#define CLEAR R"({"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 0})"
#define WHITE_SLAB R"({"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 2, "albedo": 1, "g": 0.5})"
#define WHITE_METAL(ALPHA) \
    R"({"type": "conductor", "reflectance": 1, "roughness": )" ALPHA R"(, "microsurface": "multiple"})"

const std::vector<FurnaceCase>& furnace_cases() {
    static const std::vector<FurnaceCase> cases = {
        {"coat0p3_clear_diffuse", R"({"layers": [)" COAT("0.3") "," CLEAR R"(, {"type": "diffuse", "reflectance": 1}]})",
         {30, 70}},
        {"coat1p0_clear_diffuse", R"({"layers": [)" COAT("1.0") "," CLEAR R"(, {"type": "diffuse", "reflectance": 1}]})",
         {30, 70}},
        // Beckmann, anisotropic, over a rough mirror: every interface multiple.
        {"beckmann_aniso_coat_clear_metal0p3",
         R"({"layers": [{"type": "dielectric", "roughness": [0.5, 0.2], "distribution": "beckmann",
                         "microsurface": "multiple"},)" CLEAR "," WHITE_METAL("0.3") "]}",
         {30, 70}},
        {"coat0p3_whiteslab_metal1p0", R"({"layers": [)" COAT("0.3") "," WHITE_SLAB "," WHITE_METAL("1.0") "]}",
         {30, 70}},
        {"coat0p3_whiteslab_diffuse", R"({"layers": [)" COAT("0.3") "," WHITE_SLAB R"(, {"type": "diffuse", "reflectance": 1}]})",
         {45, 80}},
        // Transmissive, air on both sides: frosted glass (light trapped between
        // two rough faces by total internal reflection) and a white sheet.
        {"frosted_pane", R"({"layers": [)" COAT("0.3") "," CLEAR "," COAT("0.3") "]}", {30, 150}},
        {"coat0p3_whiteslab_coat1p0", R"({"layers": [)" COAT("0.3") "," WHITE_SLAB "," COAT("1.0") "]}",
         {70, 120}},
        // One interface: the rough mirror alone.
        {"metal1p0", R"({"layers": [)" WHITE_METAL("1.0") "]}", {30, 75}},
    };
    return cases;
}

std::string with_single(std::string json) {
    const std::string from = "\"multiple\"", to = "\"single\"";
    for (std::size_t p; (p = json.find(from)) != std::string::npos;) json.replace(p, from.size(), to);
    return json;
}

// The integral of f(wi, wo) |cos wi| over the hemisphere of wi on `side`
// (+1 above, -1 below), by cosine-weighted directions: pi E[f].
Measured hemisphere_integral(const Stack& stack, Method method, const Vec3& wo, double side, std::uint64_t n,
                             std::uint64_t seed) {
    return monte_carlo(n, seed, [&](Rng& rng) {
        const double r = std::sqrt(rng.next()), phi = kTwoPi * rng.next();
        const Vec3 wi(r * std::cos(phi), r * std::sin(phi), side * std::sqrt(std::max(0.0, 1 - r * r)));
        return eval_sample(method, stack, wi, wo, rng) * kPi;
    });
}
Measured sum(const Measured& a, const Measured& b) {
    return {a.mean + b.mean, sqrt(a.stderr_ * a.stderr_ + b.stderr_ * b.stderr_)};
}

// The R + T of each albedo walk: its error accounts for the R/T correlation.
Measured walk_totals(const Stack& stack, const Vec3& wi, std::uint64_t n, std::uint64_t seed) {
    return monte_carlo(n, seed, [&](Rng& rng) {
        const auto s = scatter_walk(stack, wi, TransportMode::Importance, rng);
        return s ? s->weight : Spectrum(0.0);
    });
}

// Samples per hemisphere integral: bdpt costs 2-4x uni's per sample here and
// has 0.6-0.8x its standard error. Both reach 0.4-0.9% on these stacks.
std::uint64_t scaled(std::uint64_t n) { return robust::scaled(n, 1 << 10); }
const std::uint64_t kUniSamples = scaled(1 << 15), kBdptSamples = scaled(1 << 14), kWalks = scaled(1 << 16);

class WhiteFurnace : public ::testing::TestWithParam<FurnaceCase> {};

TEST_P(WhiteFurnace, EvalIntegratesToOneWithUniAndBdpt) {
    const FurnaceCase& c = GetParam();
    const Stack stack = stack_from_json(c.json);
    ASSERT_TRUE(std::string(c.json).find("multiple") != std::string::npos);
    for (double theta : c.thetas) {
        const Vec3 wo = direction_from_degrees(theta, 20);
        const double side = wo.z > 0 ? 1.0 : -1.0;
        const AlbedoEstimate a = run_albedo(stack, wo, kWalks, 7 + std::uint64_t(theta));
        for (Method m : {Method::Uni, Method::Bdpt}) {
            const std::string where = std::string(c.name) + ", " + std::string(method_name(m)) + ", theta_o " +
                                      std::to_string(theta);
            const std::uint64_t seed = 1000 * std::uint64_t(m) + std::uint64_t(theta);
            const std::uint64_t n = m == Method::Uni ? kUniSamples : kBdptSamples;
            const Measured R = hemisphere_integral(stack, m, wo, side, n, seed);
            const Measured T = stack.transmissive() ? hemisphere_integral(stack, m, wo, -side, n, seed + 1)
                                                    : Measured(Spectrum(0.0));
            std::printf("%s: R %.5f +- %.5f  T %.5f +- %.5f  R+T %.5f (albedo walks R %.5f T %.5f)\n", where.c_str(),
                        R.mean[0], R.stderr_[0], T.mean[0], T.stderr_[0], R.mean[0] + T.mean[0], a.R.mean[0],
                        a.T.mean[0]);
            EXPECT_TRUE(agree(sum(R, T), Spectrum(1.0))) << where << ": R + T, R = " << to_string(R.mean)
                                                         << " T = " << to_string(T.mean);
            // Each side against the albedo walks (reciprocity: equal exteriors).
            EXPECT_TRUE(agree(R, a.R)) << where << ": R against the albedo walks";
            EXPECT_TRUE(agree(T, a.T)) << where << ": T against the albedo walks";
        }
        // Rough everywhere: no delta lobe, so eval's R + T is all of it.
        EXPECT_EQ(a.R_delta.mean.max() + a.T_delta.mean.max(), 0.0) << c.name;
    }
}

TEST_P(WhiteFurnace, AlbedoWalksLoseNothing) {
    const FurnaceCase& c = GetParam();
    const Stack stack = stack_from_json(c.json);
    for (double theta : c.thetas) {
        const Vec3 wi = direction_from_degrees(theta, 20);
        const Measured total = walk_totals(stack, wi, kWalks, 31 + std::uint64_t(theta));
        EXPECT_TRUE(agree(total, Spectrum(1.0))) << c.name << ", theta " << theta << ": R + T per walk";
        // And through the library's driver (strata albedo): sigma_R + sigma_T
        // bounds the error of the sum whatever the correlation.
        const AlbedoEstimate a = run_albedo(stack, wi, kWalks, 41 + std::uint64_t(theta));
        EXPECT_TRUE(agree(Measured(a.R.mean + a.T.mean, a.R.stderr_ + a.T.stderr_), Spectrum(1.0)))
            << c.name << ", theta " << theta << ": estimate_albedo R " << to_string(a.R.mean) << " T "
            << to_string(a.T.mean);
        EXPECT_EQ(a.R.diag.safety_capped + a.R.diag.invalid, 0u) << c.name;
        if (!stack.transmissive()) EXPECT_EQ(a.T.mean.max(), 0.0) << c.name;
    }
}

// The control: the same stacks with the single-scattering microsurface lose
// energy far beyond the walks' noise, so the tests above can fail.
TEST_P(WhiteFurnace, SingleScatteringLosesEnergy) {
    const FurnaceCase& c = GetParam();
    const Stack stack = stack_from_json(with_single(c.json));
    const Vec3 wi = direction_from_degrees(c.thetas.front(), 20);
    const Measured total = walk_totals(stack, wi, 1 << 14, 53);
    std::printf("%s with \"single\", theta %g: R + T = %.4f +- %.4f\n", c.name, c.thetas.front(), total.mean[0],
                total.stderr_[0]);
    EXPECT_LT(total.mean.max() + 10 * total.stderr_.max(), 1.0)
        << c.name << " with \"single\": " << to_string(total.mean) << " +- " << to_string(total.stderr_);
}

INSTANTIATE_TEST_SUITE_P(MultipleScattering, WhiteFurnace, ::testing::ValuesIn(furnace_cases()),
                         [](const ::testing::TestParamInfo<FurnaceCase>& info) { return std::string(info.param.name); });

// ------------------------------------------------------- LayeredBSDF

// Coloured and absorbing: the weights and f are not trivially 1.
const char* kCoatedPlastic = R"({"layers": [)" COAT("0.5") R"(,
    {"type": "medium", "ior": 1.5, "thickness": 0.3, "sigma_t": [0.2, 0.5, 0.9], "albedo": 0},
    {"type": "diffuse", "reflectance": [0.8, 0.6, 0.4]}]})";
const char* kCoatedCopper = R"({"layers": [)" COAT("0.3") R"(,
    {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 0},
    {"type": "conductor", "eta": [0.2, 0.92, 1.1], "k": [3.9, 2.45, 2.14], "roughness": 0.6, "microsurface": "multiple"}]})";
const char* kTintedSheet = R"({"layers": [)" COAT("0.3") R"(,
    {"type": "medium", "ior": 1.4, "thickness": 0.8, "sigma_t": [1.0, 1.5, 2.0], "albedo": [0.95, 0.8, 0.9], "g": 0.4},
    {"type": "dielectric", "roughness": [0.8, 0.4], "distribution": "beckmann", "microsurface": "multiple"}]})";

BSDFOptions quick_options() {
    BSDFOptions o;
    o.pdf.walks_per_row = 1 << 13;
    return o;
}

struct BsdfCase {
    const char* name;
    const char* json;
    std::vector<double> thetas;
};
inline void PrintTo(const BsdfCase& c, std::ostream* os) { *os << c.name; }
const std::vector<BsdfCase> kBsdfCases = {
    {"coated_plastic", kCoatedPlastic, {20, 65}},
    {"coated_copper", kCoatedCopper, {40}},
    {"tinted_sheet", kTintedSheet, {35, 130}},
};

// The mean weight of sample() (delta samples included: there are none)
// against the integral of eval(wi, wo) |cos wi| over the sphere.
class MultipleScatteringBSDF : public ::testing::TestWithParam<BsdfCase> {};

TEST_P(MultipleScatteringBSDF, SampleWeightsMeanIsTheEvalIntegral) {
    {
        const BsdfCase& c = GetParam();
        const LayeredBSDF bsdf(stack_from_json(c.json), quick_options());
        for (double theta : c.thetas) {
            const Vec3 wo = direction_from_degrees(theta, -30);
            const double side = wo.z > 0 ? 1.0 : -1.0;
            const std::uint64_t seed = 300 + std::uint64_t(theta);
            const Measured weights = monte_carlo(scaled(1 << 16), seed, [&](Rng& rng) {
                const auto s = bsdf.sample(wo, rng);
                return s ? s->weight : Spectrum(0.0);
            });
            auto integral = [&](double s, std::uint64_t sd) {
                return monte_carlo(scaled(1 << 15), sd, [&](Rng& rng) {
                    const double r = std::sqrt(rng.next()), phi = kTwoPi * rng.next();
                    const Vec3 wi(r * std::cos(phi), r * std::sin(phi), s * std::sqrt(std::max(0.0, 1 - r * r)));
                    return bsdf.eval(wi, wo, rng) * kPi;
                });
            };
            Measured f = integral(side, seed + 1);
            if (bsdf.stack().transmissive()) f = sum(f, integral(-side, seed + 2));
            EXPECT_TRUE(agree(weights, f)) << c.name << " theta_o " << theta << ": mean weight " << to_string(weights.mean)
                                           << ", eval integral " << to_string(f.mean);
            EXPECT_GT(f.mean.min(), 0.05) << c.name;
            EXPECT_LT(f.mean.max(), 0.98) << c.name;  // absorbing: not a furnace
        }
    }
}

// sample() reports the density pdf() gives its direction (MIS needs the
// two to be one function), in both transport modes and from renderer values.
TEST_P(MultipleScatteringBSDF, SamplePdfIsPdf) {
    {
        const BsdfCase& c = GetParam();
        const LayeredBSDF bsdf(stack_from_json(c.json), quick_options());
        Rng rng(61, 1);
        for (double theta : c.thetas) {
            const Vec3 wo = direction_from_degrees(theta, 10);
            int checked = 0;
            for (int i = 0; i < 2000; ++i) {
                const TransportMode mode = i % 2 ? TransportMode::Importance : TransportMode::Radiance;
                const auto s = i % 3 ? bsdf.sample(wo, rng, mode) : bsdf.sample(wo, rng.next(), rng.next(), rng.next(), mode);
                if (!s || s->delta) continue;
                ++checked;
                ASSERT_TRUE(s->weight.is_finite() && s->pdf > 0) << c.name;
                ASSERT_NEAR(s->pdf, bsdf.pdf(wo, s->wi, mode), 1e-9 * s->pdf) << c.name << " sample " << i;
            }
            EXPECT_GT(checked, 1000) << c.name;
        }
    }
}

// eval_and_sample: f is eval's estimate, and the sample's weight has the
// law of sample()'s (its R against the albedo walks, its T too).
TEST_P(MultipleScatteringBSDF, EvalAndSampleMatchesEvalAndSample) {
    {
        const BsdfCase& c = GetParam();
        const Stack stack = stack_from_json(c.json);
        const LayeredBSDF bsdf(stack, quick_options());
        const Vec3 wo = direction_from_degrees(c.thetas.front(), 0);
        // Light on wo's side, and for a sheet on the other.
        const Vec3 wl = stack.transmissive() ? direction_from_degrees(150, 40) : direction_from_degrees(25, 120);
        Accumulator f, R, T;
        Rng rng(8, 8);
        for (std::uint64_t i = 0; i < scaled(1 << 16); ++i) {
            const auto r = bsdf.eval_and_sample(wl, wo, rng);
            f.add(r.f);
            const bool refl = r.sample && r.sample->reflection;
            R.add(refl ? r.sample->weight : Spectrum(0.0));
            T.add(r.sample && !refl ? r.sample->weight : Spectrum(0.0));
        }
        EXPECT_TRUE(agree(f.measured(), run_eval(stack, wl, wo, scaled(1 << 17), 5))) << c.name;
        EXPECT_GT(f.mean().min(), 0.0) << c.name;
        // Equal exteriors: the radiance-mode weights' means are the albedo walks' R and T from wo.
        const AlbedoEstimate a = run_albedo(stack, wo, scaled(1 << 17), 6);
        EXPECT_TRUE(agree(R.measured(), a.R)) << c.name;
        EXPECT_TRUE(agree(T.measured(), a.T)) << c.name;
    }
}

INSTANTIATE_TEST_SUITE_P(MultipleScattering, MultipleScatteringBSDF, ::testing::ValuesIn(kBsdfCases),
                         [](const ::testing::TestParamInfo<BsdfCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace strata::test
