// Layered stacks: the sampler's weights against independent eval estimates
// (weighted histogram), pdf normalisation, MIS in a one-pixel renderer,
// delta lobes, and eval_and_sample.
#include <array>
#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "reference/diffuse_fresnel.h"
#include "reference/microfacet_reference.h"
#include "strata/bsdf.h"
#include "strata/material_io.h"
#include "strata/mis.h"
#include "strata/sampling.h"
#include "support/sphere_histogram.h"
#include "support/stacks.h"
#include "support/stats.h"

namespace strata::test {
namespace {

Stack example(const std::string& name) {
    return Stack(load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json"));
}
// The translucent sheet of round 1, whose interfaces are rough (alpha 0.2):
// the example is now a smooth-faced sheet, with delta lobes.
Stack rough_sheet() {
    return Stack(load_material(std::string(STRATA_SOURCE_DIR) + "/tests/data/materials/rough-diffusing-sheet.json"));
}

// Small fits keep the tests fast; the tests hold for any fit.
BSDFOptions quick_options() {
    BSDFOptions o;
    o.pdf.walks_per_row = 1 << 13;
    return o;
}

// Multiple-scattering microsurfaces: at the entry (from either side), inside
// and at the base; one interface alone (no inner part) too.
const std::vector<std::string>& multiple_materials() {
    static const std::vector<std::string> list = {
        R"({"name": "ms-rough-plastic", "layers": [
            {"type": "dielectric", "roughness": 0.3, "microsurface": "multiple"},
            {"type": "medium", "ior": 1.5, "thickness": 0.3, "sigma_t": 0.5, "albedo": 0.8},
            {"type": "diffuse", "reflectance": [0.8, 0.6, 0.4]}]})",
        R"({"name": "ms-coated-copper", "layers": [
            {"type": "dielectric", "roughness": 1.0, "microsurface": "multiple"},
            {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 0},
            {"type": "conductor", "eta": [0.2, 0.92, 1.1], "k": [3.9, 2.45, 2.14], "roughness": 0.5, "microsurface": "multiple"}]})",
        R"({"name": "ms-frosted-sheet", "layers": [
            {"type": "dielectric", "roughness": 0.4, "distribution": "beckmann", "microsurface": "multiple"},
            {"type": "medium", "ior": 1.4, "thickness": 0.5, "sigma_t": 1, "albedo": 0.9, "g": 0.5},
            {"type": "dielectric", "roughness": [0.5, 0.2], "microsurface": "multiple"},
            {"type": "medium", "ior": 1.6, "thickness": 0.3, "sigma_t": 0},
            {"type": "dielectric", "roughness": 0.3, "microsurface": "multiple"}]})",
        R"({"name": "ms-rough-glass", "bottom": {"ior": 1.5},
            "layers": [{"type": "dielectric", "roughness": 0.6, "microsurface": "multiple"}]})",
        R"({"name": "ms-rough-metal", "layers": [
            {"type": "conductor", "eta": [0.2, 0.92, 1.1], "k": [3.9, 2.45, 2.14], "roughness": 0.8, "microsurface": "multiple"}]})",
    };
    return list;
}
Stack multiple_material(const std::string& name) {
    for (const std::string& json : multiple_materials()) {
        Stack s = stack_from_json(json);
        if (s.name() == name) return s;
    }
    throw std::invalid_argument("no material " + name);
}

// ------------------------------------------------------ weighted histogram

// The renderer-shaped sample(wo, uc, u1, u2) driven by a stratified design:
// uc in 8 strata, (u1, u2) on a 192 x 192 grid, each jittered; sample i of
// the 8 * 192^2 = 294912.
constexpr int kLobeStrata = 8, kGrid = 192, kStratifiedCount = kLobeStrata * kGrid * kGrid;
std::optional<BSDFSample> stratified_sample(const LayeredBSDF& bsdf, const Vec3& wo, int i, Rng& jitter,
                                            TransportMode mode = TransportMode::Radiance) {
    const double uc = (i % kLobeStrata + jitter.next()) / kLobeStrata;
    const double u1 = ((i / kLobeStrata) % kGrid + jitter.next()) / kGrid;
    const double u2 = (i / (kLobeStrata * kGrid) + jitter.next()) / kGrid;
    return bsdf.sample(wo, uc, u1, u2, mode);
}

// E[weight 1{wi in B}] from sample() must equal the integral over B of
// f |cos wi| estimated by eval at uniform directions in B. With `stratified`,
// from sample(wo, uc, u1, u2) over the stratified design (the histogram's
// iid standard errors then overestimate, which keeps the test valid). In
// Importance mode the sampler is a walk in that mode from wo and eval the
// unidirectional estimate of f(wo, wi) from the other side: two estimators of
// the adjoint BSDF that share no walk.
void weighted_histogram_check(const Stack& stack, const Vec3& wo, bool stratified = false,
                              TransportMode mode = TransportMode::Radiance) {
    const LayeredBSDF bsdf(stack, quick_options());
    const SphereGrid grid(6, 8);
    WeightedHistogram h(grid);
    Rng rng(11, 2);
    for (int i = 0; i < (stratified ? kStratifiedCount : 300000); ++i) {
        h.count_sample();
        const auto s = stratified ? stratified_sample(bsdf, wo, i, rng, mode) : bsdf.sample(wo, rng, mode);
        if (s && !s->delta) h.add(s->wi, s->weight);
    }
    Rng erng(13, 4);
    for (int b = 0; b < grid.size(); ++b) {
        Accumulator acc;
        const double omega = grid.solid_angle(b);
        for (int k = 0; k < 3000; ++k) {
            const Vec3 wi = grid.uniform_in_bin(b, erng.next(), erng.next());
            acc.add(bsdf.eval(wi, wo, erng, mode) * (std::abs(wi.z) * omega));
        }
        EXPECT_TRUE(agree(Measured(h.mean(b), h.standard_error(b)), acc.measured()))
            << stack.name() << " bin " << b << " (centre z = " << grid.centre(b).z << ")";
    }
}

TEST(WeightedHistogram, RoughPlastic) { weighted_histogram_check(example("rough-plastic"), direction_from_degrees(40, 0)); }
TEST(WeightedHistogram, SmoothCoatPlastic) { weighted_histogram_check(example("plastic"), direction_from_degrees(60, 0)); }
TEST(WeightedHistogram, TranslucentSheetBothSides) {
    weighted_histogram_check(rough_sheet(), direction_from_degrees(30, 0));
    weighted_histogram_check(rough_sheet(), direction_from_degrees(135, 90));
}
TEST(WeightedHistogram, CoatedGold) { weighted_histogram_check(example("coated-gold"), direction_from_degrees(20, 0)); }
// Importance mode, where it differs from radiance: transmission between
// exteriors of different index (f and its adjoint differ by (eta_i/eta_o)^2).
TEST(WeightedHistogram, ImportanceModeSamplesTheAdjoint) {
    const Stack into_glass(parse_material_text(R"({"bottom": {"ior": 1.5}, "layers": [
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.3, "thickness": 0.5, "sigma_t": 1, "albedo": 0.9, "g": 0.3},
        {"type": "dielectric", "roughness": 0.2}]})"));
    for (const Vec3& wo : {direction_from_degrees(30, 0), direction_from_degrees(140, 90)})
        weighted_histogram_check(into_glass, wo, false, TransportMode::Importance);
    weighted_histogram_check(into_glass, direction_from_degrees(30, 0), true, TransportMode::Importance);
    weighted_histogram_check(rough_sheet(), direction_from_degrees(135, 90), false, TransportMode::Importance);
}

// The two modes are different answers there. Seen from air above glass, the
// mean transmitted weight in Importance mode is the energy that goes into
// the glass, integral of f(wo, wi) |cos wi|; in Radiance mode it is the
// integral of f(wi, wo) |cos wi|, and reciprocity in transmission,
// f(wi, wo) / eta(wo)^2 = f(wo, wi) / eta(wi)^2, makes it exactly 1 / 1.5^2
// of the other (tests/core/reciprocity_test.cpp derives the relation).
TEST(WeightedHistogram, ImportanceAndRadianceDifferByTheIndexRatioSquared) {
    const Stack into_glass(parse_material_text(R"({"bottom": {"ior": 1.5}, "layers": [
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.3, "thickness": 0.5, "sigma_t": 0},
        {"type": "dielectric", "roughness": 0.2}]})"));
    const LayeredBSDF bsdf(into_glass, quick_options());
    const Vec3 wo = direction_from_degrees(20, 0);
    Accumulator rad, imp;
    Rng rng(3, 4);
    for (int i = 0; i < 200000; ++i) {
        const auto r = bsdf.sample(wo, rng, TransportMode::Radiance);
        rad.add(r && !r->reflection ? r->weight * 2.25 : Spectrum(0.0));
        const auto m = bsdf.sample(wo, rng, TransportMode::Importance);
        imp.add(m && !m->reflection ? m->weight : Spectrum(0.0));
    }
    EXPECT_TRUE(agree(rad.measured(), imp.measured()));
    EXPECT_GT(imp.mean()[0], 0.5);  // most of the light goes in
}

// sample() of multiple-scattering materials (the walk's exact weights, reported
// with the stand-in density) against eval (stochastic interface estimates).
TEST(WeightedHistogram, MultipleScattering) {
    weighted_histogram_check(multiple_material("ms-rough-plastic"), direction_from_degrees(40, 0));
    weighted_histogram_check(multiple_material("ms-frosted-sheet"), direction_from_degrees(135, 90));
}

TEST(WeightedHistogram, StratifiedRendererSamples) {
    weighted_histogram_check(example("rough-plastic"), direction_from_degrees(40, 0), true);
    weighted_histogram_check(example("translucent-sheet"), direction_from_degrees(135, 90), true);
}

// ------------------------------------------- sample from renderer values

// sample(wo, uc, u1, u2) is a function of its arguments: the same values give
// bit-identical samples, from one BSDF or another built alike, and from
// threads running at once.
TEST(RendererSample, IsAFunctionOfItsArguments) {
    const Stack stack = example("car-paint");
    const LayeredBSDF a(stack, quick_options()), b(stack, quick_options());
    const Vec3 wo = direction_from_degrees(35, 20);
    auto same = [](const std::optional<BSDFSample>& x, const std::optional<BSDFSample>& y) {
        if (!x || !y) return !x && !y;
        return x->wi == y->wi && x->weight == y->weight && x->pdf == y->pdf && x->delta == y->delta &&
               x->reflection == y->reflection;
    };
    std::vector<std::optional<BSDFSample>> first(256);
    Rng u(5, 6);
    std::vector<std::array<double, 3>> values(first.size());
    for (auto& v : values) v = {u.next(), u.next(), u.next()};
    for (std::size_t i = 0; i < values.size(); ++i) first[i] = a.sample(wo, values[i][0], values[i][1], values[i][2]);
    std::set<double> directions;
    std::size_t returned = 0;
    for (std::size_t i = 0; i < values.size(); ++i) {
        EXPECT_TRUE(same(first[i], a.sample(wo, values[i][0], values[i][1], values[i][2]))) << i;
        EXPECT_TRUE(same(first[i], b.sample(wo, values[i][0], values[i][1], values[i][2]))) << i;
        if (first[i]) {
            ++returned;
            directions.insert(first[i]->wi.x);
        }
    }
    // And not one answer for all inputs: the walks that return (the rest are
    // absorbed by the paint) leave along distinct directions.
    EXPECT_GT(returned, 50u);
    EXPECT_EQ(directions.size(), returned);
    std::vector<std::optional<BSDFSample>> threaded(values.size());
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            for (std::size_t i = std::size_t(t); i < values.size(); i += 4)
                threaded[i] = a.sample(wo, values[i][0], values[i][1], values[i][2]);
        });
    for (auto& t : threads) t.join();
    for (std::size_t i = 0; i < values.size(); ++i) EXPECT_TRUE(same(first[i], threaded[i])) << i;
    // Out-of-range values are clamped into [0, 1), never a crash or a NaN.
    for (double x : {-1.0, 1.0, 2.0, std::nan("")}) {
        const auto s = a.sample(wo, x, x, x);
        if (s) EXPECT_TRUE(s->weight.is_finite() && std::isfinite(s->pdf));
    }
}

// The stratified design's mean weight (delta samples included) against the
// Rng-driven sampler's: the same integral of f |cos| over the sphere, from
// independent estimators. The stratified side's error comes from 8 jitter
// replicas of the whole design.
TEST(RendererSample, StratifiedMeanMatchesRandomSampling) {
    for (const char* name : {"plastic", "coated-gold", "translucent-sheet"}) {
        const LayeredBSDF bsdf(example(name), quick_options());
        const Vec3 wo = direction_from_degrees(50, 0);
        Accumulator replicas;
        for (int r = 0; r < 8; ++r) {
            Rng jitter(100 + r, 7);
            Spectrum sum(0.0);
            for (int i = 0; i < kStratifiedCount / 8; ++i)
                if (const auto s = stratified_sample(bsdf, wo, i * 8 + r % 8, jitter)) sum += s->weight;
            replicas.add(sum / double(kStratifiedCount / 8));
        }
        Accumulator random;
        Rng rng(3, 9);
        for (int i = 0; i < 200000; ++i)
            if (const auto s = bsdf.sample(wo, rng)) random.add(s->weight);
            else random.add(0.0);
        EXPECT_TRUE(agree(replicas.measured(), random.measured())) << name;
    }
}

// ---------------------------------------------------------- normalisation

// Integral of pdf over the sphere plus the delta share. The first-exit lobe
// (possibly very sharp) is integrated by sampling the entry interface; the
// rest by Gauss-Legendre quadrature, where it is a smooth tabulated density.
// A multiple-scattering entry's density is a stand-in (interfaces.h), its
// single-scattering twin's density (1 - m) p_single plus a cosine lobe of
// weight m (docs/microsurface.md): its sharp part is integrated by sampling
// the twin, and the smooth lobe stays in the quadrature.
double pdf_total(const LayeredBSDF& bsdf, const Vec3& wo) {
    const Stack& st = bsdf.stack();
    const Interface& entry = st.interface(wo.z > 0 ? 0 : st.num_interfaces() - 1);
    const Interface sharp = entry.single_scattering();  // entry itself unless it scatters multiply
    const double share = 1.0 - entry.diffuse_share();  // 1 unless it scatters multiply
    const double S = bsdf.pdf_model().success_probability(wo);
    auto exits = [&](const Vec3& w) { return st.num_interfaces() == 1 || w.z * wo.z > 0; };
    const bool exact_entry = !entry.delta();
    double first = 0;
    if (exact_entry) {
        Rng rng(5, 5);
        const int n = 1 << 20;
        int hits = 0;
        for (int i = 0; i < n; ++i) {
            const auto s = sharp.sample(wo, rng.next(), rng.next(), rng.next(), TransportMode::Radiance);
            if (s && s->pdf > 0 && exits(s->wi)) ++hits;
        }
        first = share * double(hits) / n / S;
    }
    const SphereGrid grid(120, 240);  // fine enough for the table's edges: 90 x 180 is off by up to 1%
    double rest = 0;
    for (double v : grid.integrate(
             [&](const Vec3& w) {
                 const double p = bsdf.pdf(wo, w);
                 return exact_entry && exits(w) ? p - share * sharp.pdf(wo, w) / S : p;
             },
             4))
        rest += v;
    return first + rest + bsdf.delta_probability(wo);
}

TEST(PdfNormalisation, EveryExampleWithinOnePercent) {
    for (const char* name : {"plastic", "rough-plastic", "coated-gold", "lacquered-copper", "car-paint",
                             "translucent-sheet", "semi-infinite", "frosted-glass", "pastel-satin"}) {
        const LayeredBSDF bsdf(example(name), quick_options());
        for (double theta : {0.0, 45.0, 80.0, 140.0}) {
            if (theta > 90 && !bsdf.stack().transmissive()) continue;
            const double total = pdf_total(bsdf, direction_from_degrees(theta, 25));
            EXPECT_NEAR(total, 1.0, 0.01) << name << " theta_o = " << theta;
        }
    }
}

std::string random_stack_json(Rng& rng) {
    auto u = [&](double a, double b) { return a + (b - a) * rng.next(); };
    const char* dist = rng.next() < 0.5 ? "ggx" : "beckmann";
    std::string base;
    const double pick = rng.next();
    if (pick < 0.33) base = R"({"type": "diffuse", "reflectance": )" + std::to_string(u(0.2, 0.9)) + "}";
    else if (pick < 0.66) base = R"({"type": "conductor", "eta": 0.5, "k": 3, "roughness": )" + std::to_string(u(0.05, 0.5)) + "}";
    else base = R"({"type": "dielectric", "roughness": )" + std::to_string(u(0.05, 0.5)) + "}";
    return std::string(R"({"layers": [{"type": "dielectric", "distribution": ")") + dist + R"(", "roughness": )" +
           std::to_string(u(0.0, 0.5)) + R"(}, {"type": "medium", "ior": )" + std::to_string(u(1.2, 1.8)) +
           R"(, "thickness": )" + std::to_string(u(0.05, 1.0)) + R"(, "sigma_t": )" + std::to_string(u(0.0, 3.0)) +
           R"(, "albedo": )" + std::to_string(u(0.0, 1.0)) + R"(, "g": )" + std::to_string(u(-0.5, 0.8)) + "}, " + base + "]}";
}

TEST(PdfNormalisation, RandomStacksWithinOnePercent) {
    Rng rng(2024, 9);
    for (int k = 0; k < 5; ++k) {
        const std::string json = random_stack_json(rng);
        const LayeredBSDF bsdf(stack_from_json(json), quick_options());
        for (double theta : {10.0, 60.0, 120.0}) {
            if (theta > 90 && !bsdf.stack().transmissive()) continue;
            EXPECT_NEAR(pdf_total(bsdf, direction_from_degrees(theta, -40)), 1.0, 0.01) << json << " theta " << theta;
        }
    }
}

TEST(PdfNormalisation, MultipleScatteringWithinOnePercent) {
    for (const std::string& json : multiple_materials()) {
        const LayeredBSDF bsdf(stack_from_json(json), quick_options());
        for (double theta : {30.0, 85.0, 140.0}) {
            if (theta > 90 && !bsdf.stack().transmissive()) continue;
            EXPECT_NEAR(pdf_total(bsdf, direction_from_degrees(theta, 25)), 1.0, 0.01)
                << bsdf.stack().name() << " theta_o = " << theta;
        }
    }
}

// An anisotropic entry leaves at once with a probability that depends on the
// azimuth of wo as well as on |cos wo|: at grazing incidence across the
// smooth axis a coat of roughness (0.4, 0.1) integrated to 1.34 when the
// model tabulated that probability in the xz-plane only.
TEST(PdfNormalisation, AnisotropicEntriesAtEveryAzimuth) {
    const std::vector<std::string> materials = {
        R"({"name": "aniso-coat", "layers": [{"type": "dielectric", "roughness": [0.4, 0.1]},
            {"type": "medium", "ior": 1.5, "thickness": 0.3, "sigma_t": 0}, {"type": "diffuse", "reflectance": 0.8}]})",
        R"({"name": "ms-aniso-sheet", "layers": [
            {"type": "dielectric", "roughness": [0.4, 0.2], "distribution": "beckmann", "microsurface": "multiple"},
            {"type": "medium", "ior": 1.4, "thickness": 0.5, "sigma_t": 1, "albedo": 0.9, "g": 0.5},
            {"type": "dielectric", "roughness": [0.1, 0.3]}]})",
        R"({"name": "aniso-metal", "layers": [{"type": "conductor", "reflectance": 0.9, "roughness": [0.1, 0.4]}]})",
    };
    for (const std::string& json : materials) {
        const LayeredBSDF bsdf(stack_from_json(json), quick_options());
        for (const auto& [theta, phi] : std::vector<std::pair<double, double>>{{85, 30}, {85, 90}, {60, 90}, {140, 90}}) {
            if (theta > 90 && !bsdf.stack().transmissive()) continue;
            EXPECT_NEAR(pdf_total(bsdf, direction_from_degrees(theta, phi)), 1.0, 0.01)
                << bsdf.stack().name() << " theta_o = " << theta << " phi_o = " << phi;
        }
    }
}

TEST(PdfNormalisation, PositiveWhereverTheBsdfIs) {
    const LayeredBSDF bsdf(example("car-paint"), quick_options());
    Rng rng(3, 3);
    for (int i = 0; i < 2000; ++i) {
        const Vec3 wo = sample_uniform_sphere(rng.next(), rng.next() * 0.5 + 0.0);
        const Vec3 wi = sample_uniform_sphere(rng.next(), rng.next());
        if (wo.z <= 0 || wi.z <= 0) continue;
        EXPECT_GT(bsdf.pdf(wo, wi), 0.0);
    }
}

// ------------------------------------------------------------------- MIS

// One pixel under a white environment: BSDF sampling plus uniform light
// sampling, power heuristic with the deterministic pdf. The answer is the
// directional albedo, estimated independently by estimate_albedo (the
// examples have equal exteriors, so f is reciprocal).
void mis_check(const Stack& stack, const Vec3& wo) {
    const LayeredBSDF bsdf(stack, quick_options());
    Accumulator pixel;
    Rng rng(17, 8);
    for (int i = 0; i < 200000; ++i) {
        Spectrum L(0.0);
        if (const auto s = bsdf.sample(wo, rng)) {
            const double w = s->delta ? 1.0 : power_heuristic(s->pdf, uniform_sphere_pdf());
            L += s->weight * w;
        }
        const Vec3 wl = sample_uniform_sphere(rng.next(), rng.next());
        const double w = power_heuristic(uniform_sphere_pdf(), bsdf.pdf(wo, wl));
        L += bsdf.eval(wl, wo, rng) * (std::abs(wl.z) * w / uniform_sphere_pdf());
        pixel.add(L);
    }
    const auto a = estimate_albedo(stack, wo, fixed_run(1 << 19, 99));
    EXPECT_TRUE(agree(pixel.measured(), Measured(a.R.mean + a.T.mean, sqrt(a.R.stderr_ * a.R.stderr_ + a.T.stderr_ * a.T.stderr_))))
        << stack.name();
}

TEST(MisRenderer, MatchesAlbedo) {
    mis_check(example("rough-plastic"), direction_from_degrees(35, 0));
    mis_check(example("plastic"), direction_from_degrees(70, 0));
    mis_check(example("translucent-sheet"), direction_from_degrees(50, 0));
}

TEST(MisRenderer, MultipleScatteringMatchesAlbedo) {
    mis_check(multiple_material("ms-coated-copper"), direction_from_degrees(35, 0));
}

TEST(MisRenderer, LambertianClosedForm) {
    const Stack stack = stack_from_json(R"({"layers": [{"type": "diffuse", "reflectance": [0.3, 0.6, 0.9]}]})");
    const LayeredBSDF bsdf(stack);
    Accumulator pixel;
    Rng rng(1, 1);
    const Vec3 wo = direction_from_degrees(30, 0);
    for (int i = 0; i < 100000; ++i) {
        Spectrum L(0.0);
        if (const auto s = bsdf.sample(wo, rng)) L += s->weight * power_heuristic(s->pdf, uniform_sphere_pdf());
        const Vec3 wl = sample_uniform_sphere(rng.next(), rng.next());
        L += bsdf.eval(wl, wo, rng) * (std::abs(wl.z) * power_heuristic(uniform_sphere_pdf(), bsdf.pdf(wo, wl)) /
                                       uniform_sphere_pdf());
        pixel.add(L);
    }
    EXPECT_TRUE(agree(pixel.measured(), Measured(Spectrum{0.3, 0.6, 0.9})));
}

// ----------------------------------------------------------------- delta

TEST(Delta, SmoothCoatPutsTheFresnelFractionIntoTheDeltaLobe) {
    const LayeredBSDF bsdf(example("plastic"), quick_options());
    for (double theta : {0.0, 45.0, 75.0, 88.0}) {
        const Vec3 wo = direction_from_degrees(theta, 0);
        const double F = ref::fresnel_dielectric_exact(wo.z, 1.0, 1.5);  // the reference, not the library's
        Rng rng(21, std::uint64_t(theta));
        const int n = 200000;
        int delta = 0;
        for (int i = 0; i < n; ++i) {
            const auto s = bsdf.sample(wo, rng);
            if (s && s->delta) {
                ++delta;
                ASSERT_NEAR(s->wi.z, wo.z, 1e-12);
                ASSERT_TRUE(close_relative(s->weight, Spectrum(1.0), 1e-12));  // F |cos| / (F |cos|)
                ASSERT_EQ(s->pdf, 0.0);
                ASSERT_TRUE(s->reflection);
            }
        }
        const double sigma = std::sqrt(F * (1 - F) / n);
        EXPECT_NEAR(double(delta) / n, F, 4 * sigma + 1e-12) << "theta " << theta;
    }
}

TEST(Delta, NoDeltaSamplesWithoutADeltaLobe) {
    for (const char* name : {"rough-plastic", "semi-infinite", "rough-diffusing-sheet"}) {
        const LayeredBSDF bsdf(std::string(name) == "rough-diffusing-sheet" ? rough_sheet() : example(name), quick_options());
        Rng rng(4, 4);
        for (int i = 0; i < 20000; ++i) {
            const auto s = bsdf.sample(direction_from_degrees(30, 0), rng);
            ASSERT_FALSE(s && s->delta) << name;
        }
        EXPECT_EQ(bsdf.delta_probability(direction_from_degrees(30, 0)), 0.0) << name;
    }
}

// -------------------------------------------------------- eval_and_sample

TEST(EvalAndSample, BothOutputsUnbiased) {
    const Stack stack = example("rough-plastic");
    const LayeredBSDF bsdf(stack, quick_options());
    const Vec3 wo = direction_from_degrees(40, 0), wl = direction_from_degrees(25, 120);
    Accumulator f, albedo;
    Rng rng(8, 8);
    for (int i = 0; i < 200000; ++i) {
        const auto r = bsdf.eval_and_sample(wl, wo, rng);
        f.add(r.f);
        albedo.add(r.sample ? r.sample->weight : Spectrum(0.0));
    }
    EXPECT_TRUE(agree(f.measured(), run_eval(stack, wl, wo, 1 << 19, 5)));
    const auto a = estimate_albedo(stack, wo, fixed_run(1 << 19, 6));
    EXPECT_TRUE(agree(albedo.measured(), a.R));
}

// The preview renderer's call on a smooth coat, where the shared walk takes
// the coat's delta reflection by a coin flip and leaves: f must stay unbiased
// (the transmitted walks carry 1 / (1 - F)). Against independent arbiters:
// the closed form of a smooth coat over a Lambertian base for f, and the
// coat's Fresnel reflectance for the share of delta samples and their weight.
TEST(EvalAndSample, SmoothCoatAgainstTheClosedForm) {
    const Stack stack = example("plastic");  // smooth coat (1.5), clear slab, Lambertian [0.7, 0.2, 0.1]
    const LayeredBSDF bsdf(stack, quick_options());
    const double theta_o = 40, theta_l = 25, deg = kPi / 180;
    const Vec3 wo = direction_from_degrees(theta_o, 0), wl = direction_from_degrees(theta_l, 120);
    const double Fo = ref::fresnel_dielectric_exact(std::cos(theta_o * deg), 1.0, 1.5);
    const double Fi = ref::fresnel_dielectric_exact(std::cos(theta_l * deg), 1.0, 1.5);
    Accumulator f, delta_weight;
    int deltas = 0;
    const int n = 200000;
    Rng rng(9, 9);
    for (int i = 0; i < n; ++i) {
        const auto r = bsdf.eval_and_sample(wl, wo, rng);
        f.add(r.f);
        const bool delta = r.sample && r.sample->delta;
        deltas += delta;
        delta_weight.add(delta ? r.sample->weight : Spectrum(0.0));
    }
    const double f_int = ref::diffuse_fresnel_reflectance(1.5, 1.0);
    const Spectrum rho({0.7, 0.2, 0.1});
    Spectrum expected(0.0);
    for (std::size_t c = 0; c < Spectrum::size(); ++c)
        expected[c] = ref::smooth_coat_over_lambertian(rho[c], Fi, Fo, 1.5, f_int);
    EXPECT_TRUE(agree(f.measured(), Measured(expected)));
    // Delta samples are the coat's mirror reflection alone (the base is
    // Lambertian): their expected weight is F in every channel.
    EXPECT_TRUE(agree(delta_weight.measured(), Measured(Spectrum(Fo))));
    EXPECT_NEAR(double(deltas) / n, Fo, 4 * std::sqrt(Fo * (1 - Fo) / n));
}

}  // namespace
}  // namespace strata::test
