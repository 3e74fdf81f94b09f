// One-interface stacks against the independent microfacet reference: the
// estimator's value of a lone interface is its BSDF (no walk, no noise), so
// the comparison is to round-off.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reference/microfacet_reference.h"
#include "strata/estimators.h"
#include "strata/fresnel.h"
#include "strata/material_io.h"
#include "support/stats.h"

using namespace strata;
using nlohmann::json;

namespace {

constexpr double kRel = 1e-9;

struct Pair {
    Vec3 wi, wo;
};
Pair pair_deg(double ti, double pi, double to, double po) {
    return {direction_from_degrees(ti, pi), direction_from_degrees(to, po)};
}

struct Rough {
    const char* distribution;
    const char* shadowing;
    double ax, ay;
};
const std::vector<Rough> kRoughness = {
    {"ggx", "height-correlated", 0.3, 0.3},     {"ggx", "separable", 0.3, 0.3},
    {"ggx", "height-correlated", 0.15, 0.5},    {"ggx", "separable", 0.6, 0.2},
    {"beckmann", "height-correlated", 0.3, 0.3}, {"beckmann", "separable", 0.3, 0.3},
    {"beckmann", "height-correlated", 0.15, 0.5}, {"beckmann", "separable", 0.6, 0.2},
};

json roughness_json(const Rough& r) {
    if (r.ax == r.ay) return r.ax;
    return json::array({r.ax, r.ay});
}
ref::RoughSurface surface_of(const Rough& r) {
    return {std::string(r.distribution) == "ggx" ? ref::Ndf::GGX : ref::Ndf::Beckmann,
            std::string(r.shadowing) == "separable" ? ref::Masking::Separable : ref::Masking::HeightCorrelated,
            {r.ax, r.ay}};
}

Stack one_interface(const json& layer, double top, double bottom) {
    const json j = {{"top", {{"ior", top}}}, {"bottom", {{"ior", bottom}}}, {"layers", json::array({layer})}};
    return Stack(parse_material(j));
}

std::string describe(const Rough& r, const Pair& p) {
    return std::string(r.distribution) + "/" + r.shadowing + " alpha=(" + std::to_string(r.ax) + "," +
           std::to_string(r.ay) + ") wi=(" + std::to_string(p.wi.x) + "," + std::to_string(p.wi.y) + "," +
           std::to_string(p.wi.z) + ") wo=(" + std::to_string(p.wo.x) + "," + std::to_string(p.wo.y) + "," +
           std::to_string(p.wo.z) + ")";
}

// Checks eval through the public driver (Radiance walk from wo) and the
// Importance walk from wi against the reference value.
void expect_eval(const Stack& stack, const Pair& p, const Spectrum& expected, const std::string& what) {
    const Estimate e = test::run_eval(stack, p.wi, p.wo, 8);
    EXPECT_TRUE(test::close_relative(e.mean, expected, kRel, 1e-300)) << what;
    EXPECT_EQ(e.stderr_, Spectrum(0.0)) << what << ": a one-interface eval must be deterministic";
    Rng rng(7);
    const Spectrum adj = eval_walk(stack, p.wi, p.wo, TransportMode::Importance, rng);
    EXPECT_TRUE(test::close_relative(adj, expected, kRel, 1e-300)) << what << " (importance walk from wi)";
}

const std::vector<Pair> kDielectricPairs = {
    // reflection above
    pair_deg(30, 0, 50, 120), pair_deg(70, 10, 65, 200), pair_deg(10, 0, 15, 180), pair_deg(80, 45, 75, 230),
    // reflection below (total internal reflection when the lower side is denser... or not)
    pair_deg(150, 30, 140, 200), pair_deg(120, 0, 125, 170),
    // transmission: light above, viewer below and the reverse
    pair_deg(30, 0, 160, 180), pair_deg(45, 0, 155, 170), pair_deg(60, 90, 150, 300),
    pair_deg(170, 60, 20, 250), pair_deg(140, 0, 35, 160),
};

}  // namespace

TEST(ClosedFormInterface, RoughDielectricMatchesWalterBsdf) {
    const std::vector<std::pair<double, double>> iors = {{1.0, 1.5}, {1.33, 1.0}, {1.2, 2.0}};
    int nonzero = 0, transmission_nonzero = 0;
    for (const Rough& r : kRoughness) {
        for (const auto& [top, bottom] : iors) {
            const json layer = {{"type", "dielectric"}, {"roughness", roughness_json(r)},
                                {"distribution", r.distribution}, {"shadowing", r.shadowing}};
            const Stack stack = one_interface(layer, top, bottom);
            for (const Pair& p : kDielectricPairs) {
                const double f = ref::dielectric_bsdf(surface_of(r), top, bottom, p.wi, p.wo);
                nonzero += f > 0;
                transmission_nonzero += f > 0 && p.wi.z * p.wo.z < 0;
                expect_eval(stack, p, Spectrum(f),
                            describe(r, p) + " iors " + std::to_string(top) + "/" + std::to_string(bottom));
            }
        }
    }
    // The comparison is only meaningful if most configurations carry energy.
    EXPECT_GT(nonzero, 200);
    EXPECT_GT(transmission_nonzero, 100);
}

// sample() reports the probability of the lobe it chose by uc: the Fresnel
// reflectance at the sampled microfacet (smooth: at the normal) for a
// reflection, one minus it for a refraction (the pdf model's first-exit
// quadrature integrates it). The microfacet is recovered from the pair and
// the reflectance taken from the reference's amplitudes.
TEST(ClosedFormInterface, DielectricSamplesReportTheFresnelLobeChoice) {
    Rng rng(41, 3);
    int reflections = 0, refractions = 0;
    for (const auto& [top, bottom] : std::vector<std::pair<double, double>>{{1.0, 1.5}, {1.33, 1.0}}) {
        for (double alpha : {0.0, 0.3}) {
            const Stack stack = one_interface({{"type", "dielectric"}, {"roughness", alpha}}, top, bottom);
            const Interface& I = stack.interface(0);
            for (int k = 0; k < 400; ++k) {
                const Vec3 wo = direction_from_degrees(k % 2 ? 40.0 + 0.1 * k : 180.0 - 0.2 * k, 17.0 * k);
                const auto s = I.sample(wo, rng.next(), rng.next(), rng.next(), TransportMode::Radiance);
                if (!s) continue;
                const bool reflect = s->wi.z * wo.z > 0;
                const double n_o = wo.z > 0 ? top : bottom, n_i = s->wi.z > 0 ? top : bottom;
                // The generalised half vector n_o wo + n_i wi (reflection: wo + wi).
                Vec3 h = reflect ? wo + s->wi : wo * n_o + s->wi * n_i;
                if (alpha == 0) h = Vec3(0, 0, 1);
                h = h / std::sqrt(dot(h, h));
                const double F = ref::fresnel_dielectric_exact(dot(wo, h), n_o, wo.z > 0 ? bottom : top);
                EXPECT_NEAR(s->lobe_probability, reflect ? F : 1.0 - F, 1e-9) << "alpha " << alpha << " k " << k;
                (reflect ? reflections : refractions) += 1;
            }
        }
    }
    EXPECT_GT(reflections, 100);
    EXPECT_GT(refractions, 100);
}

TEST(ClosedFormInterface, SmoothDielectricHasNoNonDeltaValue) {
    const Stack stack = one_interface({{"type", "dielectric"}, {"roughness", 0}}, 1.0, 1.5);
    for (const Pair& p : kDielectricPairs) expect_eval(stack, p, Spectrum(0.0), "smooth dielectric");
}

TEST(ClosedFormInterface, RoughConductorMatchesCookTorrance) {
    const Spectrum eta{0.2, 0.92, 1.1}, k{3.9, 2.45, 2.14};
    const std::vector<Pair> pairs = {pair_deg(30, 0, 50, 120), pair_deg(70, 10, 65, 200), pair_deg(10, 0, 15, 180),
                                     pair_deg(80, 45, 75, 230), pair_deg(40, 90, 40, 270), pair_deg(0, 0, 60, 33)};
    int nonzero = 0;
    for (const Rough& r : kRoughness) {
        for (double top : {1.0, 1.5}) {
            const json layer = {{"type", "conductor"},
                                {"eta", {eta[0], eta[1], eta[2]}},
                                {"k", {k[0], k[1], k[2]}},
                                {"roughness", roughness_json(r)},
                                {"distribution", r.distribution},
                                {"shadowing", r.shadowing}};
            const Stack stack = one_interface(layer, top, 1.0);
            for (const Pair& p : pairs) {
                Spectrum f;
                // eta and k are absolute: relative to the medium above they are divided by its index.
                for (std::size_t c = 0; c < 3; ++c)
                    f[c] = ref::conductor_brdf(surface_of(r), eta[c] / top, k[c] / top, p.wi, p.wo);
                nonzero += f[0] > 0;
                expect_eval(stack, p, f, describe(r, p) + " top ior " + std::to_string(top));
            }
            // Light or viewer below an opaque conductor: nothing.
            expect_eval(stack, pair_deg(120, 0, 30, 0), Spectrum(0.0), "conductor lit from below");
        }
    }
    EXPECT_GT(nonzero, 80);
}

// Gulbrandsen 2014 ("Artist Friendly Metallic Fresnel", JCGT 3(4), eqs. for
// n(r, g) and k(r, n)), written here independently of src/fresnel.cpp.
std::pair<double, double> gulbrandsen_nk(double r, double g) {
    const double n_min = (1 - r) / (1 + r);
    const double n_max = (1 + std::sqrt(r)) / (1 - std::sqrt(r));
    const double n = g * n_min + (1 - g) * n_max;
    const double k2 = (r * (n + 1) * (n + 1) - (n - 1) * (n - 1)) / (1 - r);
    return {n, std::sqrt(std::max(0.0, k2))};
}

TEST(ClosedFormInterface, ConductorFromReflectanceUsesGulbrandsensIndex) {
    // A reflectance conductor maps (r, edge tint g) through Gulbrandsen's
    // formulas; the default edge tint is 1. (Before edge tints it was the
    // k = 0 index (1 + sqrt r) / (1 - sqrt r), which edge_tint 0 still gives.)
    const Spectrum r0{0.9, 0.5, 0.04};
    const Rough r{"ggx", "height-correlated", 0.25, 0.25};
    for (const double g : {-1.0, 1.0, 0.0, 0.6}) {  // -1: the key left out
        json layer = {{"type", "conductor"}, {"reflectance", {r0[0], r0[1], r0[2]}}, {"roughness", 0.25}};
        if (g >= 0) layer["edge_tint"] = g;
        const Stack stack = one_interface(layer, 1.0, 1.0);
        for (const Pair& p : {pair_deg(30, 0, 50, 120), pair_deg(70, 10, 65, 200), pair_deg(5, 0, 5, 180)}) {
            Spectrum f;
            for (std::size_t c = 0; c < 3; ++c) {
                const auto [n, k] = gulbrandsen_nk(r0[c], g < 0 ? 1.0 : g);
                if (g == 0) {
                    ASSERT_NEAR(n, (1 + std::sqrt(r0[c])) / (1 - std::sqrt(r0[c])), 1e-12);
                    ASSERT_NEAR(k, 0.0, 1e-5);  // the difference form's round-off (sqrt of ~1e-12)
                }
                // Sanity of the reference itself: normal-incidence reflectance of that index is r0.
                ASSERT_NEAR(ref::fresnel_conductor_exact(1.0, n, k), r0[c], 1e-12);
                f[c] = ref::conductor_brdf(surface_of(r), n, k, p.wi, p.wo);
            }
            expect_eval(stack, p, f, "conductor from reflectance, edge tint " + std::to_string(g));
        }
    }
}

TEST(ClosedFormInterface, ReferenceFresnelFormsAgree) {
    // The two independent Fresnel forms must coincide for k = 0 (a test of
    // the reference, which everything above leans on).
    for (double c = 0.05; c <= 1.0; c += 0.05)
        for (double n : {1.2, 1.5, 2.4})
            EXPECT_NEAR(ref::fresnel_conductor_exact(c, n, 0.0), ref::fresnel_dielectric_exact(c, 1.0, n), 1e-12);
}

TEST(ClosedFormInterface, ConductorFresnelMatchesTheComplexAmplitudes) {
    // The library's real-arithmetic conductor Fresnel against the reference's
    // complex amplitude coefficients: metals, a dielectric-like index, grazing
    // and normal incidence.
    for (const auto& [eta, k] : std::vector<std::pair<double, double>>{
             {0.2, 3.9}, {0.92, 2.45}, {1.1, 2.14}, {0.05, 0.2}, {1.5, 0.0}, {2.4, 0.3}, {3.0, 6.0}})
        for (double c : {1.0, 0.9, 0.5, 0.2, 0.05, 1e-3, 0.0})
            EXPECT_NEAR(fresnel_conductor(c, eta, k), ref::fresnel_conductor_exact(c, eta, k), 1e-12)
                << "eta " << eta << " k " << k << " cos " << c;
}

TEST(ClosedFormInterface, LambertianIsReflectanceOverPi) {
    const Spectrum rho{0.8, 0.45, 0.1};
    const Stack stack = one_interface({{"type", "diffuse"}, {"reflectance", {rho[0], rho[1], rho[2]}}}, 1.0, 1.0);
    for (const Pair& p : {pair_deg(0, 0, 0, 0), pair_deg(30, 0, 50, 120), pair_deg(89, 10, 5, 200)})
        expect_eval(stack, p, rho / ref::kPi, "lambertian");
    expect_eval(stack, pair_deg(120, 0, 30, 0), Spectrum(0.0), "lambertian lit from below");
    expect_eval(stack, pair_deg(30, 0, 120, 0), Spectrum(0.0), "lambertian seen from below");
}
