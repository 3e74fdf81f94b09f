// The renderer-shaped parts of LayeredBSDF (issue 12): lobe flags of the
// stack and of every sample, the relative index of a sampled transmission,
// the conventions for unnormalised and invalid directions, two-sided opaque
// stacks, and noexcept calls.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "crosscheck/stack_grid.h"
#include "strata/bsdf.h"
#include "strata/material_io.h"
#include "support/stats.h"

namespace strata {
namespace {

namespace grid = test::grid;

BSDFOptions quick_options() {
    BSDFOptions o;
    o.pdf.walks_per_row = 1 << 10;
    return o;
}
Stack example(const std::string& name) {
    return Stack(load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json"));
}
Stack from_json(const char* text) { return Stack(parse_material_text(text)); }

// The flags a grid class must have, from its own description (not the library's).
BSDFFlags expected_flags(const grid::StackClass& c) {
    using grid::Iface;
    const auto& f = c.interfaces;
    const std::size_t n = f.size();
    BSDFFlags e = BSDFFlags::None;
    bool reflects = false, all_delta = true;
    for (Iface i : f) {
        const bool delta = i == Iface::Smooth || i == Iface::SmoothToWater || i == Iface::Matched || i == Iface::Conductor;
        reflects = reflects || i != Iface::Matched;
        if (!delta) all_delta = false;
        if (i == Iface::Diffuse) e |= BSDFFlags::Diffuse;
        if (i == Iface::Rough || i == Iface::Glossy || i == Iface::RoughConductor || grid::multiple_scattering(i))
            e |= BSDFFlags::Glossy;
    }
    for (grid::Slab s : c.slabs)
        if (s == grid::Slab::Scattering || s == grid::Slab::Chromatic) {
            reflects = true;
            e |= BSDFFlags::Diffuse;
        }
    const bool transmits = !c.opaque_base();
    if (reflects) e |= BSDFFlags::Reflection;
    if (transmits) e |= BSDFFlags::Transmission;
    auto specular_from = [&](bool top) {
        for (std::size_t j = 0; j < n; ++j) {
            const Iface i = f[top ? j : n - 1 - j];
            if (i == Iface::Smooth || i == Iface::SmoothToWater || i == Iface::Conductor) return true;
            if (i != Iface::Matched) return false;
        }
        return false;
    };
    if (specular_from(true) || (transmits && specular_from(false)) || (transmits && all_delta)) e |= BSDFFlags::Specular;
    return e;
}

TEST(BSDFFlags, MatchTheStackOnEveryGridClass) {
    for (const grid::StackClass& c : grid::full_grid())
        EXPECT_EQ(unsigned(stack_flags(Stack(c.desc()))), unsigned(expected_flags(c))) << c.name();
}

TEST(BSDFFlags, NamedStacks) {
    // A smooth coat over a diffuse base: specular and diffuse reflection.
    EXPECT_EQ(unsigned(stack_flags(example("plastic"))),
              unsigned(BSDFFlags::Reflection | BSDFFlags::Specular | BSDFFlags::Diffuse));
    // The translucent sheet: smooth faces around a scattering slab, so
    // specular reflection and straight-through transmission, and diffuse both ways.
    EXPECT_EQ(unsigned(stack_flags(example("translucent-sheet"))),
              unsigned(BSDFFlags::Reflection | BSDFFlags::Transmission | BSDFFlags::Specular | BSDFFlags::Diffuse));
    // Round 1's sheet transmits through rough interfaces and a scattering slab: glossy, no specular.
    EXPECT_EQ(unsigned(stack_flags(Stack(load_material(std::string(STRATA_SOURCE_DIR) +
                                                       "/tests/data/materials/rough-diffusing-sheet.json")))),
              unsigned(BSDFFlags::Reflection | BSDFFlags::Transmission | BSDFFlags::Glossy | BSDFFlags::Diffuse));
    // Coated gold: a glossy coat, an absorbing slab, a rough conductor: glossy reflection only.
    EXPECT_EQ(unsigned(stack_flags(example("coated-gold"))), unsigned(BSDFFlags::Reflection | BSDFFlags::Glossy));
    // Below a semi-infinite slab nothing is met: a rough bottom adds no glossy lobe.
    EXPECT_EQ(unsigned(stack_flags(from_json(R"({"layers": [{"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.5, "thickness": "inf", "sigma_t": 1, "albedo": 0.9},
        {"type": "dielectric", "roughness": 0.3}]})"))),
              unsigned(BSDFFlags::Reflection | BSDFFlags::Specular | BSDFFlags::Diffuse));
}

// Every sample's flags are among the stack's, and on a plastic both the
// coat's specular reflection and the base's diffuse one occur.
TEST(BSDFFlags, SamplesCarryTheirLobe) {
    for (const char* name : {"plastic", "translucent-sheet", "car-paint", "coated-gold"}) {
        const LayeredBSDF bsdf(example(name), quick_options());
        Rng rng(3, 4);
        unsigned seen = 0;
        for (int i = 0; i < 20000; ++i) {
            const Vec3 wo = i % 2 && has_all(bsdf.flags(), BSDFFlags::Transmission) ? direction_from_degrees(140, 30)
                                                                                     : direction_from_degrees(40, 0);
            const auto s = bsdf.sample(wo, rng);
            if (!s) continue;
            seen |= unsigned(s->flags);
            EXPECT_TRUE(has_all(bsdf.flags(), s->flags)) << name;
            EXPECT_EQ(has_all(s->flags, BSDFFlags::Reflection), s->reflection) << name;
            EXPECT_EQ(has_all(s->flags, BSDFFlags::Specular), s->delta) << name;
            // Exactly one side and one kind.
            EXPECT_EQ(has_all(s->flags, BSDFFlags::Reflection) + has_all(s->flags, BSDFFlags::Transmission), 1);
            EXPECT_EQ(has_all(s->flags, BSDFFlags::Specular) + has_all(s->flags, BSDFFlags::Diffuse) +
                          has_all(s->flags, BSDFFlags::Glossy),
                      1);
        }
        if (std::string(name) == "plastic") EXPECT_EQ(seen, unsigned(bsdf.flags())) << "specular and diffuse samples";
    }
}

// pbrt's etap: the exterior index on wi's side over that on wo's.
TEST(BSDFSample, RelativeIndexOfATransmission) {
    const LayeredBSDF bsdf(from_json(R"({"top": {"ior": 1.0}, "bottom": {"ior": 1.33}, "layers": [
        {"type": "dielectric", "roughness": 0.3}, {"type": "medium", "ior": 1.5, "thickness": 0.5},
        {"type": "dielectric", "roughness": 0}]})"),
                           quick_options());
    Rng rng(8, 1);
    int transmitted[2] = {0, 0};
    for (int i = 0; i < 4000; ++i) {
        const bool from_top = i % 2 == 0;
        const auto s = bsdf.sample(direction_from_degrees(from_top ? 30 : 150, 0), rng);
        if (!s) continue;
        if (s->reflection) {
            EXPECT_EQ(s->eta, 1.0);
        } else {
            ++transmitted[from_top];
            EXPECT_DOUBLE_EQ(s->eta, from_top ? 1.33 : 1 / 1.33);
        }
    }
    EXPECT_GT(transmitted[0], 100);
    EXPECT_GT(transmitted[1], 100);
}

TEST(Directions, UnnormalisedAreNormalisedAndInvalidGiveNothing) {
    const LayeredBSDF bsdf(example("rough-plastic"), quick_options());
    const Vec3 wo = direction_from_degrees(40, 10), wi = direction_from_degrees(25, 200);
    Rng a(1, 1), b(1, 1);
    // Equal up to the rounding of the normalisation (1e-12 relative).
    const Spectrum fa = bsdf.eval(wi, wo, a), fb = bsdf.eval(wi * 7.5, wo * 0.3, b);
    for (std::size_t c = 0; c < fa.size(); ++c) EXPECT_NEAR(fa[c], fb[c], 1e-12 * fa[c]);
    EXPECT_NEAR(bsdf.pdf(wo, wi), bsdf.pdf(wo * 3, wi * 0.7), 1e-12 * bsdf.pdf(wo, wi));
    // Scaled by a power of two the normalised direction is bit-identical, and so
    // is the sample (its stream is seeded by those bits).
    const auto s = bsdf.sample(wo, 0.3, 0.6, 0.2), t = bsdf.sample(wo * 4, 0.3, 0.6, 0.2);
    ASSERT_TRUE(s && t);
    EXPECT_EQ(s->wi, t->wi);
    EXPECT_EQ(s->weight, t->weight);
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    for (const Vec3& bad : {Vec3(nan, 0, 1), Vec3(0, inf, 1), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, -1)}) {
        Rng r(2, 2);
        EXPECT_TRUE(bsdf.eval(wi, bad, r).is_black());
        EXPECT_FALSE(bsdf.sample(bad, r));
        EXPECT_FALSE(bsdf.sample(bad, 0.5, 0.5, 0.5));
        EXPECT_EQ(bsdf.pdf(bad, wi), 0.0);
        EXPECT_EQ(bsdf.delta_probability(bad), 0.0);
        const auto both = bsdf.eval_and_sample(wi, bad, r);
        EXPECT_TRUE(both.f.is_black());
        EXPECT_FALSE(both.sample);
        if (bad.z >= 0 || !std::isfinite(bad.x)) {  // as wi too (below an opaque stack f is 0 anyway)
            EXPECT_TRUE(bsdf.eval(bad, wo, r).is_black());
            EXPECT_EQ(bsdf.pdf(wo, bad), 0.0);
        }
    }
    // A light behind an opaque stack: f is 0, and eval_and_sample still samples, with either method.
    for (Method m : {Method::Uni, Method::Bdpt}) {
        BSDFOptions o = quick_options();
        o.method = m;
        const LayeredBSDF opaque(example("rough-plastic"), o);
        int sampled = 0;
        Rng r(4, 4);
        for (int k = 0; k < 64; ++k) {
            const auto both = opaque.eval_and_sample(direction_from_degrees(120, 0), wo, r);
            EXPECT_TRUE(both.f.is_black());
            sampled += bool(both.sample);
        }
        EXPECT_GT(sampled, 8) << method_name(m);  // ~70% of rough-plastic walks return at 40 deg (the rest are absorbed)
    }
    static_assert(noexcept(bsdf.eval(wi, wo, a)) && noexcept(bsdf.sample(wo, a)) &&
                  noexcept(bsdf.sample(wo, 0.5, 0.5, 0.5)) && noexcept(bsdf.pdf(wo, wi)) &&
                  noexcept(bsdf.eval_and_sample(wi, wo, a)) && noexcept(bsdf.delta_probability(wo)));
}

// An opaque stack marked two-sided answers from below exactly as from above,
// mirrored; a transmissive one ignores the option.
TEST(Directions, TwoSidedOpaqueStacksMirror) {
    BSDFOptions o = quick_options();
    o.two_sided = true;
    const LayeredBSDF bsdf(example("coated-gold"), o);
    const Vec3 wo = direction_from_degrees(40, 10), wi = direction_from_degrees(25, 200);
    auto below = [](Vec3 w) { return Vec3(w.x, w.y, -w.z); };
    Rng a(5, 5), b(5, 5);
    const Spectrum top = bsdf.eval(wi, wo, a);
    EXPECT_GT(top.max(), 0);
    EXPECT_EQ(top, bsdf.eval(below(wi), below(wo), b));
    EXPECT_EQ(bsdf.pdf(wo, wi), bsdf.pdf(below(wo), below(wi)));
    const auto s = bsdf.sample(wo, 0.4, 0.3, 0.7), t = bsdf.sample(below(wo), 0.4, 0.3, 0.7);
    ASSERT_TRUE(s && t);
    EXPECT_EQ(below(s->wi), t->wi);
    EXPECT_EQ(s->weight, t->weight);
    EXPECT_TRUE(t->reflection);
    // Without the option, below is nothing.
    const LayeredBSDF one_sided(example("coated-gold"), quick_options());
    Rng c(5, 5);
    EXPECT_TRUE(one_sided.eval(below(wi), below(wo), c).is_black());
    EXPECT_FALSE(one_sided.sample(below(wo), 0.4, 0.3, 0.7));
    // A sheet is seen from below as itself.
    BSDFOptions so = quick_options();
    so.two_sided = true;
    const LayeredBSDF sheet(example("translucent-sheet"), so), plain(example("translucent-sheet"), quick_options());
    Rng d(6, 6), e(6, 6);
    EXPECT_EQ(sheet.eval(below(wi), below(wo), d), plain.eval(below(wi), below(wo), e));
}

// albedo(wo), read from the pdf fit's radiance-mode walks, against the
// albedo walks (importance mode, light from wo: another estimator). In
// reflection the two are the same integral (f is symmetric); in transmission
// the radiance-mode integral of f(wi, wo) |cos wi| is the transmitted energy
// times (eta on wo's side / eta on the other)^2. Within 4 combined sigma
// (the walks' and the table's own) + 1% (the table's interpolation in
// |cos wo|).
TEST(BSDFAlbedo, AgreesWithTheAlbedoWalks) {
    const std::pair<const char*, Stack> stacks[] = {
        {"plastic", example("plastic")},
        {"translucent sheet", example("translucent-sheet")},
        {"sheet into water", from_json(R"({"top": {"ior": 1.0}, "bottom": {"ior": 1.33}, "layers": [
            {"type": "dielectric", "roughness": 0.3},
            {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 0.5, "albedo": 0.9},
            {"type": "dielectric", "roughness": 0}]})")},
    };
    test::Tolerance tol;
    tol.rel_floor = 0.01;
    for (const auto& [name, stack] : stacks) {
        const LayeredBSDF bsdf(stack, BSDFOptions{});
        for (double theta : {0.0, 30.0, 60.0, 75.0, 120.0, 165.0}) {
            if (theta > 90 && !stack.transmissive()) continue;
            const Vec3 w = direction_from_degrees(theta, 40);
            const PdfModel::Albedo a = bsdf.albedo(w);
            const AlbedoEstimate e = test::run_albedo(stack, w, 1 << 16, 21);
            const double eta_here = w.z > 0 ? stack.top_ior() : stack.bottom_ior();
            const double eta_there = w.z > 0 ? stack.bottom_ior() : stack.top_ior();
            const double k = (eta_here / eta_there) * (eta_here / eta_there);
            EXPECT_TRUE(test::agree(test::Measured(a.R, a.R_stderr), test::Measured(e.R.mean, e.R.stderr_), tol))
                << name << " R at " << theta;
            EXPECT_TRUE(test::agree(test::Measured(a.T, a.T_stderr), test::Measured(e.T.mean * k, e.T.stderr_ * k), tol))
                << name << " T at " << theta;
            if (stack.transmissive()) EXPECT_GT(a.T.max(), 0.01) << name;
        }
    }
    // Invalid directions, and below an opaque stack: nothing.
    const LayeredBSDF plastic(example("plastic"), quick_options());
    EXPECT_TRUE(plastic.albedo(Vec3(0, 0, -1)).R.is_black());
    EXPECT_TRUE(plastic.albedo(Vec3(0, 0, 0)).R.is_black());
}

// roughness() and regularized(alpha): path regularisation for renderers.
TEST(Regularization, RaisesEveryMicrofacetInterfaceToTheFloor) {
    EXPECT_EQ(min_roughness(example("plastic")), 0.0);           // a smooth coat
    EXPECT_EQ(min_roughness(example("coated-gold")), 0.05);      // coat 0.05 over a 0.15 conductor
    EXPECT_EQ(min_roughness(from_json(R"({"layers": [{"type": "diffuse"}]})")), 1.0);
    // An index-matched smooth interface does nothing and does not count.
    EXPECT_EQ(min_roughness(from_json(R"({"top": {"ior": 1.5}, "layers": [{"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.5, "thickness": 1, "sigma_t": 1, "albedo": 0.5},
        {"type": "conductor", "roughness": 0.2, "eta": 0.2, "k": 3}]})")),
              0.2);

    const LayeredBSDF plastic(example("plastic"), quick_options());
    const LayeredBSDF smooth = plastic.regularized(0.1);
    EXPECT_DOUBLE_EQ(smooth.roughness(), 0.1);
    EXPECT_FALSE(has_all(smooth.flags(), BSDFFlags::Specular));  // the coat's delta lobe is gone...
    EXPECT_TRUE(has_all(smooth.flags(), BSDFFlags::Glossy));     // ...into a glossy one
    // Off the mirror direction by 2 degrees the smooth coat adds nothing to
    // f; the regularised one adds its glossy lobe on top of the diffuse base.
    const Vec3 wo = direction_from_degrees(40, 0), wi = direction_from_degrees(42, 180);
    const Spectrum f0 = estimate_eval(plastic.stack(), wi, wo, test::fixed_run(1 << 14, 3)).mean;
    const Spectrum f1 = estimate_eval(smooth.stack(), wi, wo, test::fixed_run(1 << 14, 3)).mean;
    EXPECT_GT(f1[1], 2 * f0[1]);
    // Rougher interfaces are left alone: the description is unchanged.
    const StackDesc gold = example("coated-gold").desc();
    EXPECT_TRUE(regularized(gold, 0.05) == gold);
    EXPECT_FALSE(regularized(gold, 0.06) == gold);
    EXPECT_THROW(regularized(gold, -0.1), std::invalid_argument);
}

}  // namespace
}  // namespace strata
