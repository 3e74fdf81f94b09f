// choose_method: the default estimator is the more efficient one per stack
// (issue 3). The choice must be deterministic, must pick bdpt where it is
// several times more efficient and uni where uni is (rough coats, diffuse
// bases, thick media, and since its light subpath the glossy stacks whose
// chains of glossy events once made its samples heavy-tailed, pinned here by
// their relative variances). The decisive cases below differ by 1.5x to 5x
// in efficiency or more, away from the threshold (1.1).
#include <cmath>

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>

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
// meets the base again, and at grazing light (60 degrees) paths of several
// base bounces carry much of f, any one of which may take the deviation from
// the specular direction. uni's light subpath samples the base from the
// exit's side at every bounce (docs/unidirectional.md, "The light subpath").
const char* kGlossyBase = R"({"layers": [
    {"type": "dielectric", "roughness": 0},
    {"type": "medium", "ior": 1.5, "thickness": 1, "sigma_t": 0},
    {"type": "conductor", "eta": [0.2, 0.9, 1.1], "k": [3.9, 2.4, 2.2], "roughness": 0.02}]})";

// bdpt wins where its relative variance times its work per sample is the
// lower one: the rule (compare_pilots) on two pilots made up to differ only
// there, then the whole choice on a stack with the threshold below its
// measured ratio.
//
// Until 2026-12-24 the smooth plastic example was pinned here (2.0x by the
// pilots). Russian roulette's survivors at the threshold in uni's estimates
// (docs/unidirectional.md, "Russian roulette") cut uni's variance 2-3x on
// such stacks and no example or tested stack is a decisive case for bdpt any
// more: the pilots give 0.08-0.55 on the examples (the plastic 0.55), 1.05
// on smooth|absorb|rough0.3|clear|smooth>1.33.
TEST(MethodChoice, PicksBdptWhereItIsClearlyMoreEfficient) {
    Estimate u, b;
    u.samples = b.samples = 4096;
    u.mean = b.mean = Spectrum(0.5);
    u.diag.vertices = b.diag.vertices = 4 * 4096;  // equal work per sample...
    u.stderr_ = Spectrum(0.5 * std::sqrt(1.0 / 4096));  // ...relative variance 1 against 0.01
    b.stderr_ = Spectrum(0.05 * std::sqrt(1.0 / 4096));
    const PilotComparison cmp = compare_pilots(u, b);
    EXPECT_FALSE(cmp.disagree);
    EXPECT_GT(cmp.log_gain, std::log(10.0));  // bdpt ahead: 100x the variance, bdpt's vertices ~3x dearer
    EXPECT_LT(compare_pilots(b, u).log_gain, -std::log(10.0));  // and the other way round
    const MethodChoice c = choose_method(example("plastic.json"), 0.3);
    EXPECT_GT(c.bdpt_over_uni, 0.3);
    EXPECT_EQ(c.method, Method::Bdpt);
    EXPECT_EQ(c.diag.disagreements, 0u);
    EXPECT_EQ(choose_method(example("plastic.json")).method, Method::Uni);  // the default threshold
}

Stack test_material(const std::string& name) {
    return Stack(load_material(std::string(STRATA_SOURCE_DIR) + "/tests/data/materials/" + name));
}

TEST(MethodChoice, PicksUniWhereItIsClearlyMoreEfficient) {
    // The diffusing sheet (g 0.6, warm albedo) is the translucent-sheet
    // example as it was before it became a frosted sheet (g 0.85, albedo
    // 0.97); on the frosted one the pilots give bdpt_over_uni 0.84, so it is
    // no decisive case for either estimator.
    //
    // The lacquered copper was pinned here too until the pilots ran by RQMC.
    // It is no decisive case: measured per pair (2^16 samples, RQMC) bdpt /
    // uni is 0.31 at 30/50, 0.97 at 10/70 and 8.7 at 60/20, where uni's
    // relative variance is 1.0-1.4 (heavy-tailed: the glossy coat over the
    // glossy metal at grazing light) against bdpt's 0.05; the pilots' ratio
    // moves between 0.55 and 0.98 with the random streams alone.
    const std::pair<const char*, Stack> stacks[] = {
        {"semi-infinite", example("semi-infinite.json")},
        {"rough diffusing sheet", test_material("rough-diffusing-sheet.json")},
    };
    for (const auto& [name, stack] : stacks) {
        const MethodChoice c = choose_method(stack);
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

// At that grazing pair uni's relative variance per sample was 8.6, 100x
// bdpt's, before the light subpath; now it is of bdpt's order (0.10 against
// 0.08), and with a cheaper sample uni is the choice.
TEST(MethodChoice, GlossyBaseIsNotHeavyTailedForUni) {
    const Stack st = from_json(kGlossyBase);
    const Vec3 wi = direction_from_degrees(60, 0), wo = direction_from_degrees(20, 180);
    const double uni = relative_variance(st, Method::Uni, 1 << 18, wi, wo);
    EXPECT_LT(uni, 4.0 * relative_variance(st, Method::Bdpt, 1 << 14, wi, wo));
    const MethodChoice c = choose_method(st);
    EXPECT_EQ(c.diag.disagreements, 0u);
    EXPECT_EQ(c.method, Method::Uni);
}

// Where the second base bounce carries the glossy paths (light at 30
// degrees), uni was already of bdpt's order (relative variance per sample
// 5.4 before the exit's light reflected off the base, 280x bdpt's).
TEST(MethodChoice, GlossyBaseTwoBouncesAreNotHeavyTailedForUni) {
    const Stack st = from_json(kGlossyBase);
    const Vec3 wi = direction_from_degrees(30, 0), wo = direction_from_degrees(50, 180);
    const double uni = relative_variance(st, Method::Uni, 1 << 18, wi, wo);
    EXPECT_LT(uni, 10.0 * relative_variance(st, Method::Bdpt, 1 << 14, wi, wo));
}

// Glossy interfaces on both sides of a clear slab, lit through one and seen
// through the other: before the exit's light reflected off the far
// interface, uni's paths reflected inside evaluated its narrow lobe at the
// walk's arrival, and its short pilots came out 3.6% low, 11 sigma from
// bdpt's (heavy tails).
TEST(MethodChoice, GlossySheetIsNotHeavyTailedForUni) {
    const Stack st = from_json(R"({"layers": [
        {"type": "dielectric", "roughness": 0.02},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 0.8, "albedo": 0},
        {"type": "dielectric", "roughness": 0.02}]})");
    const Vec3 wi = direction_from_degrees(60, 0), wo = direction_from_degrees(20, 180);
    EXPECT_LT(relative_variance(st, Method::Uni, 1 << 18, wi, wo),
              10.0 * relative_variance(st, Method::Bdpt, 1 << 14, wi, wo));
    EXPECT_EQ(choose_method(st).diag.disagreements, 0u);
}

// A glossy interlayer crossed twice around a smooth mirror: uni samples the
// exit's light through it at both crossings (its light subpath), and is no
// longer heavy-tailed there (relative variance ~6000 per sample before).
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
// the inner interface (docs/unidirectional.md, "The light subpath") brings it
// to bdpt's order, and uni, 6x cheaper per sample, is the choice.
TEST(MethodChoice, CarPaintIsUniSinceTheLightSubpath) {
    const Stack st = example("car-paint.json");
    const Vec3 wi = direction_from_degrees(30, 0), wo = direction_from_degrees(50, 180);
    const double uni = relative_variance(st, Method::Uni, 1 << 18, wi, wo);
    const double bdpt = relative_variance(st, Method::Bdpt, 1 << 14, wi, wo);
    EXPECT_LT(uni, 10.0 * bdpt);
    EXPECT_EQ(choose_method(st).method, Method::Uni);
}

// Near-specular stacks (every vertex where light can scatter is a glossy
// interface) where uni came out several percent low, far beyond its error,
// before its light subpath followed the exit's light through every interface
// event (docs/unidirectional.md, "The light subpath"): off the specular
// direction one of many glossy events takes the deviation, and uni sampled
// only the last two or three from the exit's side. At the pairs where each
// failed in the full grid, uni (2^18 samples) and bdpt (2^16) now agree to
// 4 sigma; before, uni was 4.1%, 4.8% and 5% low (40, 70 and 7 of these
// sigmas) and its pilots disagreed with bdpt's on the first.
TEST(MethodChoice, NearSpecularStacksAgree) {
    namespace grid = test::grid;
    struct Case {
        const char* name;
        Vec3 wi, wo;
    };
    const Case cases[] = {
        {"smooth|clear|glossy0.02|clear|mirror", direction_from_degrees(60, 0), direction_from_degrees(20, 180)},
        {"glossy0.02|absorb|glossy0.02|clear|matched0.3", direction_from_degrees(140, 200),
         direction_from_degrees(25, 0)},
        {"matched0.3|clear|glossy0.02|absorb|glossy0.02", direction_from_degrees(20, 0),
         direction_from_degrees(45, 160)},
        {"matched0.3|clear|glossy0.02|absorb|glossy0.02", direction_from_degrees(45, 160),
         direction_from_degrees(20, 0)},
    };
    const auto all = grid::full_grid();
    for (const Case& k : cases) {
        const auto it = std::find_if(all.begin(), all.end(), [&](const auto& c) { return c.name() == k.name; });
        ASSERT_NE(it, all.end()) << k.name;
        const Stack st(it->desc());
        RunOptions o = test::fixed_run(1 << 18, 41);
        const Estimate uni = estimate_eval(st, k.wi, k.wo, o);
        o = test::fixed_run(1 << 16, 42);
        o.method = Method::Bdpt;
        const Estimate bdpt = estimate_eval(st, k.wi, k.wo, o);
        EXPECT_TRUE(test::agree(uni, bdpt)) << k.name << " uni against bdpt, wi.z " << k.wi.z << " wo.z " << k.wo.z;
    }
    EXPECT_EQ(choose_method(Stack(std::find_if(all.begin(), all.end(), [](const auto& c) {
                                      return c.name() == "smooth|clear|glossy0.02|clear|mirror";
                                  })->desc()))
                  .diag.disagreements,
              0u);
}

// Light from below is another estimate for uni (another exit, another X),
// so a transmissive stack gets pilots lit from below too. Through this one
// (a glossy top, a rough interface between indices 1.5 and 1.8, a dense
// exterior below) from below, uni's walk from the top must pick the rough
// interface's weak reflection (Fresnel ~0.4%) before the light trapped by
// total internal reflection under the top reaches it. Its relative variance
// per sample was ~3600 against bdpt's ~0.6 (the pilots lit from below saw
// it and picked bdpt); the light subpath, which follows the trapped light
// from the exit's side through both interfaces, brings it to ~0.8.
TEST(MethodChoice, TrappedLightFromBelowIsNotHeavyTailedForUni) {
    const Stack st = from_json(R"({"top": {"ior": 1.0}, "bottom": {"ior": 1.8}, "layers": [
        {"type": "dielectric", "roughness": 0.02},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 0},
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.8, "thickness": 0.5, "sigma_t": 0},
        {"type": "dielectric", "roughness": 0.3}]})");
    const Vec3 wi = direction_from_degrees(140, 200), wo = direction_from_degrees(30, 0);
    EXPECT_LT(relative_variance(st, Method::Uni, 1 << 18, wi, wo),
              4.0 * relative_variance(st, Method::Bdpt, 1 << 14, wi, wo));
    EXPECT_EQ(choose_method(st).diag.disagreements, 0u);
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
