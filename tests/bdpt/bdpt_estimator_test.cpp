// The bidirectional estimator against the unidirectional one (an independent
// estimator) on many stacks, and against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "random_stacks.h"
#include "reference/diffuse_fresnel.h"
#include "reference/microfacet_reference.h"
#include "strata/constants.h"
#include "strata/material_io.h"
#include "support/stats.h"

namespace strata {
namespace {

InterfaceDesc dielectric(double ax, double ay = -1, Distribution d = Distribution::GGX) {
    InterfaceDesc i;
    i.distribution = d;
    i.alpha_x = ax;
    i.alpha_y = ay < 0 ? ax : ay;
    return i;
}
InterfaceDesc diffuse(double r) {
    InterfaceDesc i;
    i.kind = InterfaceDesc::Kind::Diffuse;
    i.reflectance = Spectrum(r);
    return i;
}
InterfaceDesc conductor(double alpha) {
    InterfaceDesc i;
    i.kind = InterfaceDesc::Kind::Conductor;
    i.alpha_x = i.alpha_y = alpha;
    i.eta = Spectrum({0.2, 0.9, 1.1});
    i.k = Spectrum({3.9, 2.4, 2.2});
    return i;
}
Slab slab(double ior, double thick, Spectrum sigma = Spectrum(0.0), double albedo = 0.9, double g = 0.0) {
    Slab s;
    s.ior = ior;
    s.thickness = thick;
    s.sigma_t = sigma;
    s.albedo = Spectrum(albedo);
    s.phase = HenyeyGreenstein(g);
    return s;
}

struct Case {
    const char* name;
    StackDesc desc;
    Vec3 wi, wo;
};

std::vector<Case> cases() {
    std::vector<Case> c;
    auto D = [](std::vector<InterfaceDesc> i, std::vector<Slab> s, double bottom = 1.0) {
        StackDesc d;
        d.interfaces = std::move(i);
        d.slabs = std::move(s);
        d.bottom_ior = bottom;
        return d;
    };
    const Vec3 wi30 = direction_from_degrees(30, 0), wo45 = direction_from_degrees(45, 160);
    c.push_back({"rough coat, scattering slab, diffuse base",
                 D({dielectric(0.3), diffuse(0.6)}, {slab(1.5, 0.5, Spectrum(1.0), 0.8, 0.3)}), wi30, wo45});
    c.push_back({"smooth coat, scattering slab, diffuse base",
                 D({dielectric(0), diffuse(0.7)}, {slab(1.5, 0.7, Spectrum(1.5), 0.9, -0.3)}), wi30, wo45});
    c.push_back({"rough coat, clear slab, rough conductor",
                 D({dielectric(0.2), conductor(0.3)}, {slab(1.5, 1.0)}), direction_from_degrees(20, 0),
                 direction_from_degrees(35, 190)});
    c.push_back({"anisotropic coat over scattering over conductor",
                 D({dielectric(0.08, 0.5), conductor(0.2)}, {slab(1.4, 0.6, Spectrum(0.8), 0.95, 0.6)}), wi30, wo45});
    c.push_back({"thin rough sheet, transmission",
                 D({dielectric(0.25), dielectric(0.35)}, {slab(1.5, 0.3, Spectrum(1.0), 0.9, 0.5)}), wi30,
                 direction_from_degrees(150, 40)});
    c.push_back({"chromatic extinction sheet, transmission",
                 D({dielectric(0.3, -1, Distribution::Beckmann), dielectric(0.2)},
                   {slab(1.3, 0.8, Spectrum({0.3, 1.0, 2.5}), 0.85, 0.2)}),
                 direction_from_degrees(40, 0), direction_from_degrees(125, 200)});
    c.push_back({"smooth sheet with scattering, transmission",
                 D({dielectric(0), dielectric(0)}, {slab(1.5, 0.5, Spectrum(1.2), 0.9, 0.3)}), wi30,
                 direction_from_degrees(140, 100)});
    c.push_back({"four interfaces, smooth middle, diffuse base",
                 D({dielectric(0.2), dielectric(0), dielectric(0.4), diffuse(0.5)},
                   {slab(1.4, 0.4, Spectrum(0.7), 0.9, 0.0), slab(1.7, 0.3), slab(1.3, 0.5, Spectrum({1.0, 0.5, 0.2}), 0.8, 0.4)}),
                 wi30, wo45});
    c.push_back({"three interfaces, index-matched join, transmission",
                 D({dielectric(0.3), dielectric(0.5), dielectric(0.15)},
                   {slab(1.5, 0.4, Spectrum(1.0), 0.9, 0.2), slab(1.5, 0.4, Spectrum(0.5), 0.7, -0.2)}, 1.2),
                 direction_from_degrees(25, 0), direction_from_degrees(160, 30)});
    c.push_back({"grazing angles on a coated diffuse",
                 D({dielectric(0.3), diffuse(0.6)}, {slab(1.5, 0.5, Spectrum(1.0), 0.8, 0.3)}),
                 direction_from_degrees(85, 0), direction_from_degrees(80, 170)});
    c.push_back({"grazing transmission through a rough sheet",
                 D({dielectric(0.4), dielectric(0.4)}, {slab(1.5, 0.4, Spectrum(1.0), 0.9, 0.0)}),
                 direction_from_degrees(82, 0), direction_from_degrees(170, 60)});
    c.push_back({"smooth coat over rough conductor, clear",
                 D({dielectric(0), conductor(0.25)}, {slab(1.5, 0.5)}), wi30, wo45});
    c.push_back({"rough coat over semi-infinite scattering",
                 D({dielectric(0.3), dielectric(0.3)},
                   {slab(1.4, std::numeric_limits<double>::infinity(), Spectrum(1.0), 0.9, 0.4)}),
                 wi30, wo45});
    c.push_back({"transmission from below", D({dielectric(0.3), dielectric(0)}, {slab(1.5, 0.6, Spectrum(1.0), 0.9, 0.0)}),
                 direction_from_degrees(150, 0), direction_from_degrees(30, 120)});
    return c;
}

Estimate run(const Stack& st, const Case& c, Method m, std::uint64_t n, std::uint64_t seed) {
    RunOptions o = test::fixed_run(n, seed);
    o.method = m;
    return estimate_eval(st, c.wi, c.wo, o);
}

TEST(BdptEstimator, AgreesWithUniAndNaive) {
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.name);
        const Stack st(c.desc);
        const Estimate b = run(st, c, Method::Bdpt, test::scaled(1 << 15, 1 << 10), 1);
        const Estimate nv = run(st, c, Method::BdptNaive, test::scaled(1 << 13, 1 << 9), 2);
        const Estimate u = run(st, c, Method::Uni, test::scaled(1 << 17, 1 << 12), 3);
        EXPECT_EQ(b.diag.invalid, 0u);
        EXPECT_GT(u.mean.max(), 0.0);
        EXPECT_TRUE(test::agree(b, u));
        EXPECT_TRUE(test::agree(nv, u));
    }
}

// The same seed gives the same walks, so bdpt and bdpt-naive must agree to
// round-off sample by sample: only the weight arithmetic differs.
TEST(BdptEstimator, NaiveIsTheSameEstimatorToRoundOff) {
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.name);
        const Stack st(c.desc);
        const Estimate b = run(st, c, Method::Bdpt, 1 << 11, 5);
        const Estimate nv = run(st, c, Method::BdptNaive, 1 << 11, 5);
        EXPECT_TRUE(test::close_relative(b.mean, nv.mean, 1e-9, 1e-15));
    }
}

// Light trapped by total internal reflection, where uni walks from the more
// grazing of wi and wo (docs/unidirectional.md, "Which end the walk starts
// from"): at (theta_a, theta_b) and the other way round, uni against bdpt,
// with the power pinned: uni's relative variance per sample stays below
// `max_rel_var`, which the walk from the near-normal end exceeds many times.
void expect_uni_from_the_grazing_end(const char* material, double theta_a, double theta_b, double max_rel_var,
                                     std::uint64_t seed) {
    const Stack st(parse_material_text(material));
    for (const auto& [ti, to] : {std::pair{theta_a, theta_b}, std::pair{theta_b, theta_a}}) {
        SCOPED_TRACE(testing::Message() << "theta_i " << ti << " theta_o " << to);
        const Vec3 wi = direction_from_degrees(ti, 0), wo = direction_from_degrees(to, 180);
        RunOptions o = test::fixed_run(1 << 16, seed);
        const Estimate u = estimate_eval(st, wi, wo, o);
        o.method = Method::Bdpt;
        o.samples = 1 << 15;
        o.seed = seed + 1;
        const Estimate b = estimate_eval(st, wi, wo, o);
        EXPECT_TRUE(test::agree(u, b));
        ASSERT_GT(u.mean[0], 0.0);
        const double rel_var = u.stderr_[0] * u.stderr_[0] * double(u.samples) / (u.mean[0] * u.mean[0]);
        EXPECT_LT(rel_var, max_rel_var);
    }
}

// A rough coat over a clear slab over a smooth bottom to air. Walking from a
// near-normal viewer, uni is trapped about once in 10^4 walks and its
// connections toward the grazing light are heavy-tailed (relative variance
// per sample ~23-31 at (73, 11) deg, estimates from different seeds many of
// their standard errors apart); from the grazing end ~0.1.
TEST(BdptEstimator, TrappedLightUnderARoughExitAgreesWithUniFromEitherEnd) {
    expect_uni_from_the_grazing_end(R"({"layers": [
        {"type": "dielectric", "roughness": 0.217},
        {"type": "medium", "ior": 1.5, "thickness": 1.0, "sigma_t": 0},
        {"type": "dielectric", "roughness": 0, "ior": 1.0}]})", 73, 11, 1.0, 77);
}

// The same through a sheet with two rough faces, into a denser medium below
// (so the transmission carries the eta^2 of reciprocity when uni walks from
// the light): uni's relative variance per sample at (73, 169) deg is ~170-200
// from the near-normal end (light trapped between the faces), ~13 from the
// grazing end (~8 with RQMC). Both directions of crossing.
TEST(BdptEstimator, TrappedLightInARoughSheetAgreesWithUniFromEitherEnd) {
    expect_uni_from_the_grazing_end(R"({"layers": [
        {"type": "dielectric", "roughness": 0.217},
        {"type": "medium", "ior": 1.5, "thickness": 1.0, "sigma_t": 0},
        {"type": "dielectric", "roughness": 0.217, "ior": 1.33}]})", 73, 169, 40.0, 79);
}

TEST(BdptEstimator, RandomStacksAgreeWithUni) {
    Rng gen(31337);
    for (int k = 0; k < 6; ++k) {
        const StackDesc d = test::random_stack_desc(gen);
        const Stack st(d);
        const Vec3 wi = direction_from_degrees(10 + 70 * gen.next(), 0);
        Vec3 wo = direction_from_degrees(10 + 70 * gen.next(), 360 * gen.next());
        if (st.transmissive() && k % 2) wo = -wo;
        const Case c{"random", d, wi, wo};
        SCOPED_TRACE(k);
        const Estimate b = run(st, c, Method::Bdpt, 1 << 14, 7);
        const Estimate u = run(st, c, Method::Uni, 1 << 16, 8);
        EXPECT_TRUE(test::agree(b, u));
    }
}

// Smooth coat over a Lambertian base, clear slab (the plastic closed form):
// f = rho (1-F(ti)) (1-F(to)) / (pi eta^2 (1 - rho F_int)).
TEST(BdptEstimator, PlasticClosedForm) {
    const double eta = 1.5, rho = 0.6;
    StackDesc d;
    d.interfaces = {dielectric(0), diffuse(rho)};
    d.slabs = {slab(eta, 1.0)};
    const Stack st(d);
    for (double ti : {0.0, 40.0, 75.0}) {
        const Vec3 wi = direction_from_degrees(ti, 0), wo = direction_from_degrees(55, 200);
        // Reference Fresnel terms, not the library's own.
        const double Fi = ref::fresnel_dielectric_exact(wi.z, 1.0, eta);
        const double Fo = ref::fresnel_dielectric_exact(wo.z, 1.0, eta);
        const double Fint = ref::diffuse_fresnel_reflectance(eta, 1.0);
        const double expected = ref::smooth_coat_over_lambertian(rho, Fi, Fo, eta, Fint);
        RunOptions o = test::fixed_run(1 << 15, 17);
        o.method = Method::Bdpt;
        EXPECT_TRUE(test::agree(estimate_eval(st, wi, wo, o), Spectrum(expected)));
    }
}

TEST(BdptEstimator, SingleInterfacesAreTheirOwnBsdf) {
    StackDesc lam;
    lam.interfaces = {diffuse(0.4)};
    const Stack L(lam);
    RunOptions o = test::fixed_run(1 << 10, 3);
    o.method = Method::Bdpt;
    const Vec3 wi = direction_from_degrees(30, 0), wo = direction_from_degrees(60, 100);
    EXPECT_TRUE(test::close_relative(estimate_eval(L, wi, wo, o).mean, Spectrum(0.4 / kPi), 1e-12));

    StackDesc rd;
    rd.interfaces = {dielectric(0.3)};
    rd.bottom_ior = 1.5;
    const Stack R(rd);
    // The independent Walter et al. reference, not the library's own f (the
    // two differ by round-off only, hence 1e-9 as in the interface closed forms).
    const ref::RoughSurface surface{ref::Ndf::GGX, ref::Masking::HeightCorrelated, {0.3, 0.3}};
    for (const Vec3& w : {wo, direction_from_degrees(160, 190)}) {
        const Spectrum expected(ref::dielectric_bsdf(surface, 1.0, 1.5, wi, w));
        EXPECT_GT(expected.max(), 0.0);
        EXPECT_TRUE(test::close_relative(estimate_eval(R, wi, w, o).mean, expected, 1e-9));
    }
}

// Radiance is reciprocal up to the refraction factor; for reflection,
// f(wi, wo) = f(wo, wi): two different pairs of subpaths must agree.
TEST(BdptEstimator, ReflectionIsReciprocal) {
    const auto all = cases();
    const Case& c = all[0];
    const Stack st(c.desc);
    RunOptions o = test::fixed_run(1 << 15, 21);
    o.method = Method::Bdpt;
    const Estimate a = estimate_eval(st, c.wi, c.wo, o);
    o.seed = 22;
    const Estimate b = estimate_eval(st, c.wo, c.wi, o);
    EXPECT_TRUE(test::agree(a, b));
}

}  // namespace
}  // namespace strata
