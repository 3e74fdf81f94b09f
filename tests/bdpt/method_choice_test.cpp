// choose_method: the default estimator is the more efficient one per stack
// (issue 3). The choice must be deterministic, must pick bdpt where uni's
// samples are heavy-tailed (chains of glossy events: the car paint example, a
// glossy base under a smooth coat) and uni where it is several times more
// efficient (rough coats, diffuse bases, thick media). The decisive cases
// below differ by 5x to 200x in efficiency, far from the threshold.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "crosscheck/stack_grid.h"
#include "strata/estimators.h"
#include "strata/material_io.h"
#include "support/stats.h"

namespace strata {
namespace {

Stack example(const std::string& name) {
    return Stack(load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name));
}
Stack from_json(const char* text) { return Stack(parse_material_text(text)); }

TEST(MethodChoice, IsDeterministic) {
    const Stack st = example("translucent-sheet.json");
    const MethodChoice a = choose_method(st), b = choose_method(st);
    EXPECT_EQ(a.method, b.method);
    EXPECT_EQ(a.bdpt_over_uni, b.bdpt_over_uni);
    EXPECT_EQ(a.pairs, 6);  // a transmissive stack gets a pair through it each way and one lit from below
}

// A glossy base under a smooth coat. The light the coat reflects back down
// meets the base again; uni samples the base from the exit's side at the
// last bounce (the bounce light), but a path of three base bounces whose
// first one lies off its narrow lobe is still only evaluated there, at an
// arrival sampled off the entrance's side. At grazing light (60 degrees) the
// coat reflects enough for those paths to matter, and bdpt, which samples
// them from the light's side, is far ahead.
const char* kGlossyBase = R"({"layers": [
    {"type": "dielectric", "roughness": 0},
    {"type": "medium", "ior": 1.5, "thickness": 1, "sigma_t": 0},
    {"type": "conductor", "eta": [0.2, 0.9, 1.1], "k": [3.9, 2.4, 2.2], "roughness": 0.02}]})";

TEST(MethodChoice, PicksBdptForChainsOfGlossyEvents) {
    const MethodChoice glossy_base = choose_method(from_json(kGlossyBase));
    EXPECT_EQ(glossy_base.method, Method::Bdpt);
    EXPECT_GT(glossy_base.bdpt_over_uni, 2.0);
}

TEST(MethodChoice, PicksUniWhereItIsClearlyMoreEfficient) {
    for (const char* name : {"semi-infinite.json", "lacquered-copper.json", "translucent-sheet.json"}) {
        const MethodChoice c = choose_method(example(name));
        EXPECT_EQ(c.method, Method::Uni) << name;
        EXPECT_LT(c.bdpt_over_uni, 0.7) << name;
    }
    const MethodChoice thick = choose_method(from_json(R"({"layers": [
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.5, "thickness": 4, "sigma_t": 1, "albedo": 0.95},
        {"type": "diffuse", "reflectance": 0.6}]})"));
    EXPECT_EQ(thick.method, Method::Uni);
}

double relative_variance(const Stack& st, Method m, std::uint64_t n, const Vec3& wi, const Vec3& wo) {
    RunOptions o = test::fixed_run(n, 77);
    o.method = m;
    const Estimate e = estimate_eval(st, wi, wo, o);
    return e.stderr_[0] * e.stderr_[0] * double(n) / (e.mean[0] * e.mean[0]);
}

// The pilot's premise, without timing: at that grazing pair uni's relative
// variance per sample is orders of magnitude above bdpt's (heavy tails), more
// than any cost ratio between them (bdpt costs 3x-17x a uni sample).
TEST(MethodChoice, GlossyBaseVarianceGapExceedsAnyCostRatio) {
    const Stack st = from_json(kGlossyBase);
    const Vec3 wi = direction_from_degrees(60, 0), wo = direction_from_degrees(20, 180);
    const double uni = relative_variance(st, Method::Uni, 1 << 18, wi, wo);
    EXPECT_GT(uni, 50.0 * relative_variance(st, Method::Bdpt, 1 << 14, wi, wo));
}

// Where the second base bounce carries the glossy paths (light at 30
// degrees), the bounce light alone brings uni to bdpt's order (relative
// variance per sample 5.4 before it, 280x bdpt's; now ~5x).
TEST(MethodChoice, GlossyBaseTwoBouncesAreNotHeavyTailedForUni) {
    const Stack st = from_json(kGlossyBase);
    const Vec3 wi = direction_from_degrees(30, 0), wo = direction_from_degrees(50, 180);
    const double uni = relative_variance(st, Method::Uni, 1 << 18, wi, wo);
    EXPECT_LT(uni, 20.0 * relative_variance(st, Method::Bdpt, 1 << 14, wi, wo));
}

// Glossy interfaces on both sides of a clear slab, lit through one and seen
// through the other: before the bounce light, uni's paths reflected inside
// evaluated the far interface's narrow lobe at the walk's arrival, and its
// short pilots came out 3.6% low, 11 sigma from bdpt's (heavy tails). uni is
// no longer heavy-tailed on this sheet, but the sheet is near-specular and
// gets bdpt by rule: the same sheet under a matched top (grid class
// matched0.3|clear|glossy0.02|absorb|glossy0.02) still has uni 5% low in
// reflection (z 6.6), and no pilot would see it (NearSpecularStacksGetBdpt).
TEST(MethodChoice, GlossySheetIsNotHeavyTailedForUni) {
    const Stack st = from_json(R"({"layers": [
        {"type": "dielectric", "roughness": 0.02},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 0.8, "albedo": 0},
        {"type": "dielectric", "roughness": 0.02}]})");
    const Vec3 wi = direction_from_degrees(60, 0), wo = direction_from_degrees(20, 180);
    EXPECT_LT(relative_variance(st, Method::Uni, 1 << 18, wi, wo),
              10.0 * relative_variance(st, Method::Bdpt, 1 << 14, wi, wo));
    const MethodChoice c = choose_method(st);
    EXPECT_EQ(c.diag.disagreements, 0u);
    EXPECT_TRUE(c.near_specular);
    EXPECT_EQ(c.method, Method::Bdpt);
}

// A glossy interlayer crossed twice around a smooth mirror: uni samples the
// exit's light through it at both crossings (the second deep light), and is
// no longer heavy-tailed there (relative variance ~6000 per sample before).
TEST(MethodChoice, GlossyInterlayerAroundAMirrorIsNotHeavyTailedForUni) {
    const Stack st = from_json(R"({"top": {"ior": 1.5}, "layers": [
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": [0.3, 0.8, 1.6], "albedo": [0.9, 0.7, 0.95],
         "g": 0.3},
        {"type": "dielectric", "roughness": 0.02},
        {"type": "medium", "ior": 1.8, "thickness": 0.5, "sigma_t": 0.8, "albedo": 0},
        {"type": "conductor", "eta": [0.2, 0.92, 1.1], "k": [3.9, 2.45, 2.14], "roughness": 0}]})");
    const Vec3 wi = direction_from_degrees(30, 0), wo = direction_from_degrees(15, 90);
    const double uni = relative_variance(st, Method::Uni, 1 << 18, wi, wo);
    EXPECT_LT(uni, 10.0 * relative_variance(st, Method::Bdpt, 1 << 14, wi, wo));
}

// The car paint (a glossy coat over a rough inner interface) once gave uni a
// relative variance of ~10^4 per sample; uni's exit light sampled through
// the inner interface (docs/unidirectional.md, "The deep light") brings it to
// bdpt's order, and uni, 6x cheaper per sample, is the choice.
TEST(MethodChoice, CarPaintIsUniSinceTheDeepLight) {
    const Stack st = example("car-paint.json");
    const Vec3 wi = direction_from_degrees(30, 0), wo = direction_from_degrees(50, 180);
    const double uni = relative_variance(st, Method::Uni, 1 << 18, wi, wo);
    const double bdpt = relative_variance(st, Method::Bdpt, 1 << 14, wi, wo);
    EXPECT_LT(uni, 10.0 * bdpt);
    EXPECT_EQ(choose_method(st).method, Method::Uni);
}

// Near-specular stacks (every vertex where light can scatter a glossy
// interface) get bdpt whatever the pilots say: there off-specular light comes
// from paths of many glossy events, any one of which may take the whole
// deviation, and uni samples only the last few from the exit's side. Its
// deficit hides in samples too rare for a pilot. Measured with 2^21-2^22
// samples per estimate (red channel, bdpt's standard error 0.02-0.2%):
//  - smooth|clear|glossy0.02|clear|mirror, 60 -> 20: uni 4.1% low, no closer
//    at 2^22 samples than at 2^20 (its standard error stays 0.6%);
//  - smooth|clear|glossy0.02|absorb|mirror, 60 -> 20: uni 1.1% low (22 sigma);
//  - glossy0.02|absorb|glossy0.02|clear|matched0.3, 140 -> 25: 4.8% low.
// The rule is structural; this checks it against the grid's own description
// of every class (tests/crosscheck/stack_grid.h), not the library's.
TEST(MethodChoice, NearSpecularStacksGetBdpt) {
    namespace grid = test::grid;
    using grid::Iface;
    using grid::Slab;
    int near = 0;
    for (const grid::StackClass& sc : grid::full_grid()) {
        bool expected = sc.interfaces.size() >= 2;
        bool glossy = false;
        for (Iface f : sc.interfaces) {
            if (f == Iface::Rough || f == Iface::RoughConductor || f == Iface::Diffuse) expected = false;
            glossy = glossy || f == Iface::Glossy;
        }
        for (Slab k : sc.slabs)
            if (k == Slab::Scattering || k == Slab::Chromatic) expected = false;
        expected = expected && glossy;
        EXPECT_EQ(near_specular(Stack(sc.desc())), expected) << sc.name();
        near += expected;
    }
    EXPECT_GT(near, 100);  // the rule is not vacuous: 2184 classes, 130 of them near-specular
    // The glossy base under a smooth coat (the pilots pick bdpt too), and a
    // glossy coat over a rough base (not near-specular: the pilots decide).
    EXPECT_TRUE(near_specular(from_json(kGlossyBase)));
    EXPECT_FALSE(near_specular(example("car-paint.json")));
    EXPECT_FALSE(near_specular(example("coated-gold.json")));
    // One glossy interface alone: nothing to chain, and both estimators are exact.
    EXPECT_FALSE(near_specular(from_json(R"({"layers": [{"type": "dielectric", "roughness": 0.02}]})")));
    for (const char* name : {"smooth|clear|glossy0.02|clear|mirror", "glossy0.02|absorb|glossy0.02|clear|matched0.3",
                             "smooth|clear|glossy0.02|absorb|mirror"}) {
        const auto all = grid::full_grid();
        const auto it = std::find_if(all.begin(), all.end(), [&](const auto& c) { return c.name() == name; });
        ASSERT_NE(it, all.end()) << name;
        const MethodChoice c = choose_method(Stack(it->desc()));
        EXPECT_TRUE(c.near_specular) << name;
        EXPECT_EQ(c.method, Method::Bdpt) << name;
    }
}

// Light from below is another estimate for uni (another exit, another X),
// so a transmissive stack gets pilots lit from below too. Through this one
// (a glossy top, a rough interface between indices 1.5 and 1.8, a dense
// exterior below) from below, uni's walk from the top must pick the rough
// interface's weak reflection (Fresnel ~0.4%) before the light trapped by
// total internal reflection under the top reaches it: relative variance per
// sample ~3600, against bdpt's ~0.6. Lit from above only, the pilots saw
// none of it and picked uni.
TEST(MethodChoice, PilotsLitFromBelowCatchUnisHeavyTails) {
    const Stack st = from_json(R"({"top": {"ior": 1.0}, "bottom": {"ior": 1.8}, "layers": [
        {"type": "dielectric", "roughness": 0.02},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 0},
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.8, "thickness": 0.5, "sigma_t": 0},
        {"type": "dielectric", "roughness": 0.3}]})");
    const Vec3 wi = direction_from_degrees(140, 200), wo = direction_from_degrees(30, 0);
    EXPECT_GT(relative_variance(st, Method::Uni, 1 << 18, wi, wo),
              100.0 * relative_variance(st, Method::Bdpt, 1 << 14, wi, wo));
    const MethodChoice c = choose_method(st);
    EXPECT_FALSE(c.near_specular);
    EXPECT_EQ(c.method, Method::Bdpt);
}

TEST(MethodChoice, ZeroValuedStacksKeepUni) {
    // One smooth dielectric: eval is zero everywhere (its lobes are deltas).
    const MethodChoice c = choose_method(from_json(R"({"bottom": {"ior": 1.5}, "layers": [{"type": "dielectric"}]})"));
    EXPECT_EQ(c.method, Method::Uni);
    EXPECT_EQ(c.pairs, 0);
}

// The decision rule on synthetic pilots: a zero mean has zero relative
// variance, and must still never win against an estimator that sees light.
Estimate pilot(double mean, double stderr_, std::uint64_t vertices, std::uint64_t connections = 0) {
    Estimate e;
    e.mean = Spectrum(mean);
    e.stderr_ = Spectrum(stderr_);
    e.samples = 1000;
    e.diag.vertices = vertices;
    e.diag.connections = connections;
    return e;
}

TEST(MethodChoice, AZeroOrShortEstimatorNeverWins) {
    // The report that started it: uni 0 +- 0, bdpt 0.187 +- 0.0004 on two smooth coats over a diffuse base.
    PilotComparison c = compare_pilots(pilot(0, 0, 5000), pilot(0.187, 0.0004, 20000, 100000));
    EXPECT_TRUE(c.disagree);
    EXPECT_GT(c.log_gain, 10.0);
    // The other way round.
    c = compare_pilots(pilot(0.187, 0.0004, 5000), pilot(0, 0, 20000, 100000));
    EXPECT_TRUE(c.disagree);
    EXPECT_LT(c.log_gain, -10.0);
    // Both see light but one comes out short beyond noise (half the paths missed).
    c = compare_pilots(pilot(0.05, 0.0001, 5000), pilot(0.10, 0.002, 20000, 100000));
    EXPECT_TRUE(c.disagree);
    EXPECT_GT(c.log_gain, 10.0);
    // A zero without enough noise to call it a disagreement still cannot win.
    c = compare_pilots(pilot(0, 0, 5000), pilot(0.001, 0.0005, 20000, 100000));
    EXPECT_FALSE(c.disagree);
    EXPECT_GT(c.log_gain, 10.0);
}

TEST(MethodChoice, AgreeingPilotsAreComparedByEfficiency) {
    // Equal means within noise: the lower relative variance x cost wins.
    PilotComparison c = compare_pilots(pilot(0.2, 0.001, 5000), pilot(0.2015, 0.004, 20000, 100000));
    EXPECT_FALSE(c.disagree);
    EXPECT_LT(c.log_gain, 0.0);  // uni: 16x less variance, cheaper
    c = compare_pilots(pilot(0.2, 0.02, 5000), pilot(0.2005, 0.0005, 20000, 100000));
    EXPECT_FALSE(c.disagree);
    EXPECT_GT(c.log_gain, 0.0);  // bdpt: 1600x less variance
}

// Stacks whose light leaves through chains of delta layers (the class uni
// once missed): the pilots must agree.
TEST(MethodChoice, NoDisagreementOnSmoothChains) {
    for (const char* json : {
             R"({"layers": [{"type": "dielectric", "roughness": 0}, {"type": "medium", "ior": 1.5, "thickness": 0.5},
                 {"type": "dielectric", "roughness": 0}, {"type": "medium", "ior": 1.6, "thickness": 0.5},
                 {"type": "diffuse", "reflectance": 0.8}]})",
             R"({"layers": [{"type": "dielectric", "roughness": 0.3},
                 {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 1, "albedo": 0},
                 {"type": "dielectric", "roughness": 0}, {"type": "medium", "ior": 1.3, "thickness": 0.5},
                 {"type": "dielectric", "roughness": 0}]})",
         }) {
        const MethodChoice c = choose_method(from_json(json));
        EXPECT_GT(c.pairs, 0) << json;
        EXPECT_EQ(c.diag.disagreements, 0u) << json;
    }
}

}  // namespace
}  // namespace strata
