// Interface-level tests of the multiple-scattering microsurface (Heitz,
// Hanika, d'Eon and Dachsbacher 2016; docs/microsurface.md): energy
// conservation two ways, the walk's first order against closed forms, the
// low-roughness limit, reciprocity of the stochastic f, eval against the
// sampled histogram, and the walk's building blocks (visible normals from any
// direction, heights) against their closed forms. Every Monte Carlo
// comparison is within 4 standard errors plus a round-off floor (a
// Bonferroni threshold where many bins are tested at once), with fixed seeds.
//
// Conventions used throughout (interfaces.h): f(wo, wi, Importance) is the
// walk's f, light arriving along -wo and leaving along wi, and
// f(wo, wi, Importance) = f(wi, wo, Radiance). In the independent reference
// (tests/reference/microfacet_reference.h, Walter's notation, i toward the
// light) that is ref::dielectric_bsdf(i = wo, o = wi).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include "reference/gauss_legendre.h"
#include "reference/microfacet_reference.h"
#include "strata/constants.h"
#include "strata/frame.h"
#include "strata/interfaces.h"
#include "strata/microsurface.h"
#include "strata/sampling.h"
#include "support/chi2.h"
#include "support/sphere_histogram.h"
#include "support/stacks.h"
#include "support/stats.h"

namespace strata::test {
namespace {

constexpr double kEtaAbove = 1.0, kEtaBelow = 1.5;
constexpr TransportMode kImp = TransportMode::Importance;
constexpr TransportMode kRad = TransportMode::Radiance;
// 4 sigma plus a round-off floor: never a hand-picked percentage.
const Tolerance kTol{4.0, 1e-12, 1e-12};

MicrofacetDistribution distribution(Distribution type, double ax, double ay) {
    return {type, ax, ay, Shadowing::HeightCorrelated};
}
ref::RoughSurface ref_surface(Distribution type, double ax, double ay, ref::Masking masking) {
    return {type == Distribution::GGX ? ref::Ndf::GGX : ref::Ndf::Beckmann, masking, {ax, ay}};
}
DielectricInterface glass(const MicrofacetDistribution& d, Microsurface m = Microsurface::Multiple) {
    return {kEtaAbove, kEtaBelow, d, m};
}
microsurface::Facets glass_facets() { return {true, kEtaAbove, kEtaBelow, Spectrum(1.0), Spectrum(0.0)}; }
// A lone layer built the way users build it (material JSON through Stack).
Interface lone_layer(const std::string& layer) {
    return stack_from_json(R"({"layers": [)" + layer + "]}").interface(0);
}
std::string conductor_json(const std::string& what, double alpha) {
    return R"({"type": "conductor", )" + what + R"(, "roughness": )" + std::to_string(alpha) +
           R"(, "microsurface": "multiple"})";
}
const char* name_of(Distribution t) { return t == Distribution::GGX ? "ggx" : "beckmann"; }
// theta in degrees from +z (above 90: below the interface), phi in degrees.
Vec3 dir(double theta, double phi = 0) { return direction_from_degrees(theta, phi); }
std::string str(const Vec3& w) {
    char b[96];
    std::snprintf(b, sizeof b, "(%.4f, %.4f, %.4f)", w.x, w.y, w.z);
    return b;
}

// Two-sided normal quantile for a tail probability p (bisection on erfc):
// the z threshold of a Bonferroni correction over many bins.
double z_for_two_sided(double p) {
    double lo = 0, hi = 40;
    for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (std::erfc(mid / std::sqrt(2.0)) > p ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

// Sample weight f |cos wi| / pdf of one sample() call (0 when it fails).
template <class Iface>
Spectrum sample_weight(const Iface& ifc, const Vec3& wo, TransportMode mode, Rng& rng, Vec3* wi = nullptr) {
    const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
    const auto s = ifc.sample(wo, uc, u1, u2, mode, Lobes::All, &rng);
    if (!s || !(s->pdf > 0)) return Spectrum(0.0);
    if (wi) *wi = s->wi;
    return s->f * (std::abs(s->wi.z) / s->pdf);
}

// Directions for the integral of eval over the sphere: a defensive mixture
// of the uniform sphere and a lobe sampler written here from the reference
// formulas (Walter et al. 2007: normals drawn from D(m) m.z, then a mirror
// reflection or a refraction of wo). Its density is known exactly, so the
// estimate is unbiased for any f, and the uniform share keeps it positive
// everywhere; the uniform sphere alone needs hundreds of times the samples
// at alpha 0.1. A draw may come back empty (a facet facing away, total internal
// reflection): that is a zero sample, not a redraw, so no density changes.
struct LobeMixture {
    ref::RoughSurface surface;
    double eta_wo = 1, eta_other = 0;  // eta_other 0: a conductor (reflection only)
    double p_uniform = 0.5;
    double p_reflect() const { return eta_other > 0 ? 0.5 : 1.0; }

    // A normal with density D(m) m.z: the unit-roughness slope distribution,
    // stretched by the roughness.
    Vec3 sample_normal(double u1, double u2) const {
        const double r2 = surface.type == ref::Ndf::GGX ? u1 / (1 - u1) : -std::log(1 - u1);
        const double r = std::sqrt(r2), phi = kTwoPi * u2;
        return normalize(Vec3(-surface.r.ax * r * std::cos(phi), -surface.r.ay * r * std::sin(phi), 1.0));
    }
    std::optional<Vec3> sample(const Vec3& wo, Rng& rng) const {
        const double u = rng.next(), u1 = rng.next(), u2 = rng.next();
        if (u < p_uniform) return sample_uniform_sphere(u1, u2);
        const Vec3 m = sample_normal(u1, u2) * (wo.z > 0 ? 1.0 : -1.0);  // facing wo's side
        const double c = dot(wo, m);
        if (!(c > 0)) return std::nullopt;
        if ((u - p_uniform) / (1 - p_uniform) < p_reflect()) return 2 * c * m - wo;
        const double eta = eta_other / eta_wo, sin2 = (1 - c * c) / (eta * eta);
        if (sin2 >= 1) return std::nullopt;
        return -wo / eta + (c / eta - std::sqrt(1 - sin2)) * m;
    }
    double pdf(const Vec3& wo, const Vec3& w) const {
        double p = p_uniform * kInv4Pi;
        const double lobes = 1 - p_uniform;
        // Reflection: m = normalize(wo + w), dm/dw = 1 / (4 |w.m|), if that
        // facet lies on wo's side (the sampler draws no other).
        const Vec3 h = normalize(wo + w);
        if (h.z * wo.z > 0) {
            const Vec3 mr = h.z > 0 ? h : -h;
            p += lobes * p_reflect() * ref::ndf(surface.type, surface.r, mr) * mr.z / (4 * std::abs(dot(w, mr)));
        }
        if (eta_other > 0) {
            // Refraction: m along eta_wo wo + eta_other w, Walter's Jacobian;
            // only if the sampler's facet (facing wo) refracts wo into w.
            Vec3 mt = normalize(wo * eta_wo + w * eta_other);
            if (mt.z < 0) mt = -mt;
            const Vec3 ms = mt * (wo.z > 0 ? 1.0 : -1.0);
            const double co = dot(wo, mt), ci = dot(w, mt);
            if (dot(wo, ms) > 0 && dot(w, ms) < 0) {
                const double d = eta_wo * co + eta_other * ci;
                p += lobes * (1 - p_reflect()) * ref::ndf(surface.type, surface.r, mt) * mt.z * eta_other * eta_other *
                     std::abs(ci) / (d * d);
            }
        }
        return p;
    }
};
LobeMixture dielectric_mixture(const ref::RoughSurface& s, const Vec3& wo) {
    return {s, wo.z > 0 ? kEtaAbove : kEtaBelow, wo.z > 0 ? kEtaBelow : kEtaAbove};
}
LobeMixture conductor_mixture(const ref::RoughSurface& s) { return {s, 1.0, 0.0}; }

// ∫ f(wo, wi, Importance) |cos wi| dwi by Monte Carlo over the mixture.
template <class Iface>
Measured eval_integral(const Iface& ifc, const Vec3& wo, const LobeMixture& mix, std::uint64_t n, std::uint64_t seed) {
    return monte_carlo(n, seed, [&](Rng& rng) {
        const auto wi = mix.sample(wo, rng);
        if (!wi || wi->z == 0) return Spectrum(0.0);
        return ifc.f(wo, *wi, kImp, rng) * (std::abs(wi->z) / mix.pdf(wo, *wi));
    });
}
template <class Iface>
Measured mean_sample_weight(const Iface& ifc, const Vec3& wo, std::uint64_t n, std::uint64_t seed) {
    return monte_carlo(n, seed, [&](Rng& rng) { return sample_weight(ifc, wo, kImp, rng); });
}
template <class Iface>
Measured mean_f(const Iface& ifc, const Vec3& wo, const Vec3& wi, TransportMode mode, std::uint64_t n,
                std::uint64_t seed) {
    return monte_carlo(n, seed, [&](Rng& rng) { return ifc.f(wo, wi, mode, rng); });
}
Measured scaled(const Measured& m, double s) { return {m.mean * s, m.stderr_ * std::abs(s)}; }

// ------------------------------------------------------------------ energy

struct EnergyCase {
    Distribution type;
    double alpha;
    bool aniso;  // roughness [alpha, alpha / 2]
};
// Readable (and deterministic) in ctest's test names, instead of the bytes.
void PrintTo(const EnergyCase& c, std::ostream* os) {
    *os << name_of(c.type) << " alpha " << c.alpha << (c.aniso ? " x alpha/2" : " isotropic");
}
std::string energy_case_name(const ::testing::TestParamInfo<EnergyCase>& info) {
    const EnergyCase& c = info.param;
    return std::string(name_of(c.type)) + "_alpha" + std::to_string(int(std::lround(c.alpha * 100))) +
           (c.aniso ? "_aniso" : "_iso");
}

class MicrosurfaceEnergy : public ::testing::TestWithParam<EnergyCase> {};

// A non-absorbing rough dielectric with every order of bounces conserves
// energy exactly, from either side: (a) the walk's sample weights, which are
// exactly 1 unless a walk is lost, and (b) the integral of the stochastic
// eval, the strong test (it checks eval's closed-form first order and its
// next-event estimate of the higher orders against the walk).
TEST_P(MicrosurfaceEnergy, LoneDielectricConservesEnergyBothWays) {
    const EnergyCase& c = GetParam();
    const double ay = c.aniso ? c.alpha / 2 : c.alpha;
    const DielectricInterface ifc = glass(distribution(c.type, c.alpha, ay));
    const ref::RoughSurface surface = ref_surface(c.type, c.alpha, ay, ref::Masking::HeightCorrelated);
    ASSERT_TRUE(ifc.multiple_scattering());
    std::uint64_t seed = 1000;
    for (const double theta : {0.0, 45.0, 75.0}) {
        for (const bool below : {false, true}) {
            const Vec3 wo = dir(below ? 180 - theta : theta, 30);
            const std::string what = std::string(below ? "from below" : "from above") + " at " +
                                     std::to_string(int(theta)) + " deg, wo " + str(wo);
            const Measured weight = mean_sample_weight(ifc, wo, 4000, ++seed);
            EXPECT_TRUE(agree(weight, Spectrum(1.0), kTol)) << "mean sample weight " << what;
            const Measured integral = eval_integral(ifc, wo, dielectric_mixture(surface, wo), 60000, ++seed);
            EXPECT_TRUE(agree(integral, Spectrum(1.0), kTol)) << "eval integral " << what;
            // The check must be sharp enough to mean something (4 sigma < 8%;
            // typically 3%: eval's next-event estimate is heavy-tailed).
            EXPECT_LT(integral.stderr_[0], 0.02) << what;
        }
    }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MicrosurfaceEnergy,
    ::testing::Values(EnergyCase{Distribution::GGX, 0.1, false}, EnergyCase{Distribution::GGX, 0.3, false},
                      EnergyCase{Distribution::GGX, 0.6, false}, EnergyCase{Distribution::GGX, 1.0, false},
                      EnergyCase{Distribution::GGX, 0.1, true}, EnergyCase{Distribution::GGX, 0.3, true},
                      EnergyCase{Distribution::GGX, 0.6, true}, EnergyCase{Distribution::GGX, 1.0, true},
                      EnergyCase{Distribution::Beckmann, 0.1, false}, EnergyCase{Distribution::Beckmann, 0.3, false},
                      EnergyCase{Distribution::Beckmann, 0.6, false}, EnergyCase{Distribution::Beckmann, 1.0, false},
                      EnergyCase{Distribution::Beckmann, 0.1, true}, EnergyCase{Distribution::Beckmann, 0.3, true},
                      EnergyCase{Distribution::Beckmann, 0.6, true}, EnergyCase{Distribution::Beckmann, 1.0, true}),
    energy_case_name);

TEST(MicrosurfaceConductor, PerfectMirrorReflectsEverythingBothWays) {
    // reflectance 1 is the index eta = +inf, k = 0 (conductor_ior_from_artist):
    // every facet reflects all, so only a lost walk could lose energy.
    std::uint64_t seed = 2000;
    for (const double alpha : {0.3, 0.6, 1.0}) {
        const Interface ifc = lone_layer(conductor_json(R"("reflectance": 1)", alpha));
        const auto surface = ref_surface(Distribution::GGX, alpha, alpha, ref::Masking::HeightCorrelated);
        ASSERT_TRUE(ifc.multiple_scattering());
        for (const double theta : {0.0, 45.0, 75.0}) {
            const Vec3 wo = dir(theta, 30);
            const std::string what = "alpha " + std::to_string(alpha) + " at " + std::to_string(int(theta)) + " deg";
            EXPECT_TRUE(agree(mean_sample_weight(ifc, wo, 4000, ++seed), Spectrum(1.0), kTol))
                << "sample weight " << what;
            const Measured integral = eval_integral(ifc, wo, conductor_mixture(surface), 60000, ++seed);
            EXPECT_TRUE(agree(integral, Spectrum(1.0), kTol)) << "eval integral " << what;
            EXPECT_LT(integral.stderr_[0], 0.02) << what;
        }
    }
}

TEST(MicrosurfaceConductor, GoldSampleWeightsMatchTheEvalIntegral) {
    // A coloured conductor: the walk's energy (a product of Fresnel factors)
    // and eval's estimate must give the same albedo in every channel.
    std::uint64_t seed = 3000;
    for (const double alpha : {0.3, 1.0}) {
        const Interface ifc = lone_layer(conductor_json(R"("metal": "gold")", alpha));
        const auto surface = ref_surface(Distribution::GGX, alpha, alpha, ref::Masking::HeightCorrelated);
        const Interface single = ifc.single_scattering();
        for (const double theta : {0.0, 60.0}) {
            const Vec3 wo = dir(theta, 30);
            const Measured weight = mean_sample_weight(ifc, wo, 40000, ++seed);
            const Measured integral = eval_integral(ifc, wo, conductor_mixture(surface), 60000, ++seed);
            EXPECT_TRUE(agree(weight, integral, kTol)) << "gold, alpha " << alpha << " at " << theta << " deg";
            const Measured lost = mean_sample_weight(single, wo, 40000, ++seed);
            std::printf("  gold alpha %.1f at %2.0f deg: albedo multiple %s +- %s, eval %s +- %s, single %s\n", alpha,
                        theta, to_string(weight.mean).c_str(), to_string(weight.stderr_).c_str(),
                        to_string(integral.mean).c_str(), to_string(integral.stderr_).c_str(),
                        to_string(lost.mean).c_str());
            // Multiple scattering only adds light.
            EXPECT_TRUE(at_most(lost, weight, kTol));
        }
    }
}

// ------------------------------------------------------------- first order

struct Pair {
    Vec3 wo, wi;
    const char* kind;
};
bool transmission(const Pair& p) { return p.wo.z * p.wi.z < 0; }
// Reflection above and below (below: inside the denser medium, total
// internal reflection included), transmission both ways, grazing ones
// where the masking terms are large.
const std::vector<Pair> kPairs = {
    {dir(30, 0), dir(50, 160), "R above"},
    {dir(70, 10), dir(65, 200), "R above"},
    {dir(80, 45), dir(75, 230), "R above, grazing"},
    {dir(150, 30), dir(140, 200), "R below"},
    {dir(120, 0), dir(125, 170), "R below, TIR"},
    {dir(30, 0), dir(160, 180), "T down"},
    {dir(60, 90), dir(150, 300), "T down"},
    {dir(75, 0), dir(130, 180), "T down, grazing"},
    {dir(85, 0), dir(110, 180), "T down, grazing"},
    {dir(170, 60), dir(20, 250), "T up"},
    {dir(140, 0), dir(35, 160), "T up"},
    {dir(130, 0), dir(75, 180), "T up, grazing"},
};
struct Rough {
    Distribution type;
    double ax, ay;
};
const std::vector<Rough> kOrder1Roughness = {{Distribution::GGX, 0.3, 0.3},      {Distribution::GGX, 1.0, 1.0},
                                             {Distribution::GGX, 0.6, 0.3},      {Distribution::Beckmann, 0.3, 0.3},
                                             {Distribution::Beckmann, 1.0, 1.0}, {Distribution::Beckmann, 0.6, 0.3}};

// The walk's first bounce alone (estimate with only = 1) against the
// closed forms, written independently in the reference: for a reflection
// the height-correlated Smith model, which is the single model; for a
// refraction Heitz 2014's height-correlated B(1 + Lambda_o, 1 + Lambda_i),
// which is not: the single model (Walter et al., pbrt-v4) uses
// 1 / (1 + Lambda_o + Lambda_i) there, and this test measures the gap.
TEST(MicrosurfaceOrder1, FirstBounceMatchesTheHeightCorrelatedClosedForms) {
    std::uint64_t seed = 4000;
    int reflections = 0, refractions = 0, distinguished = 0;
    std::printf("  order-1 transmission, walk / single model (f |cos wi|):\n");
    for (const Rough& r : kOrder1Roughness) {
        const MicrofacetDistribution D = distribution(r.type, r.ax, r.ay);
        const auto beta = ref_surface(r.type, r.ax, r.ay, ref::Masking::HeightCorrelatedBeta);
        const auto single = ref_surface(r.type, r.ax, r.ay, ref::Masking::HeightCorrelated);
        const DielectricInterface single_ifc = glass(D, Microsurface::Single);
        for (const Pair& p : kPairs) {
            const std::string what = std::string(name_of(r.type)) + " alpha (" + std::to_string(r.ax) + ", " +
                                     std::to_string(r.ay) + ") " + p.kind + " wo " + str(p.wo) + " wi " + str(p.wi);
            const Measured walk = monte_carlo(10000, ++seed, [&](Rng& rng) {
                return microsurface::estimate(D, glass_facets(), p.wo, p.wi, rng, 1, 1);
            });
            const double cos_wi = std::abs(p.wi.z);
            const double expected = ref::dielectric_bsdf(beta, kEtaAbove, kEtaBelow, p.wo, p.wi) * cos_wi;
            const double single_value = ref::dielectric_bsdf(single, kEtaAbove, kEtaBelow, p.wo, p.wi) * cos_wi;
            ASSERT_GT(expected, 0) << what << ": a pair that carries no light tests nothing";
            EXPECT_TRUE(agree(walk, Spectrum(expected), kTol)) << what;
            // The library's single model is the reference's (to round-off):
            // what "the old model" below means.
            Rng unused(1);
            EXPECT_TRUE(close_relative(single_ifc.f(p.wo, p.wi, kImp, unused) * cos_wi, Spectrum(single_value), 1e-9))
                << what;
            if (!transmission(p)) {
                ++reflections;
                continue;
            }
            ++refractions;
            const double ratio = walk.mean[0] / single_value, z = (single_value - walk.mean[0]) / walk.stderr_[0];
            std::printf("    %-8s alpha (%.1f, %.1f) %-16s %.4f +- %.4f (reference B form %.4f)\n", name_of(r.type),
                        r.ax, r.ay, p.kind, ratio, walk.stderr_[0] / single_value, expected / single_value);
            // B(1 + a, 1 + b) <= 1 / (1 + a + b): the walk never exceeds the single model...
            EXPECT_TRUE(at_most(walk, Spectrum(single_value), kTol)) << what;
            // ...and where the closed forms differ clearly, neither does the walk's estimate.
            if (single_value - expected > 8 * walk.stderr_[0]) {
                ++distinguished;
                EXPECT_GT(z, 4.0) << what << ": the first order is the single model's, not the walk's";
            }
        }
    }
    EXPECT_EQ(reflections, 30);
    EXPECT_EQ(refractions, 42);
    EXPECT_GT(distinguished, 15);  // the B form is visible at these roughnesses
}

// A conductor's first bounce is the single (Cook-Torrance) model, per
// channel, with the reference's complex-amplitude Fresnel.
TEST(MicrosurfaceOrder1, ConductorFirstBounceIsTheSingleModel) {
    const Spectrum eta{0.2, 0.92, 1.1}, k{3.9, 2.45, 2.14};
    const microsurface::Facets facets{false, 1.0, 1.0, eta, k};
    std::uint64_t seed = 4500;
    for (const Rough& r : kOrder1Roughness) {
        const MicrofacetDistribution D = distribution(r.type, r.ax, r.ay);
        const auto surface = ref_surface(r.type, r.ax, r.ay, ref::Masking::HeightCorrelated);
        for (const Pair& p : {Pair{dir(30, 0), dir(50, 160), "R"}, Pair{dir(80, 45), dir(75, 230), "R grazing"},
                              Pair{dir(0, 0), dir(70, 20), "R normal to grazing"}}) {
            const Measured walk = monte_carlo(10000, ++seed, [&](Rng& rng) {
                return microsurface::estimate(D, facets, p.wo, p.wi, rng, 1, 1);
            });
            Spectrum expected;
            for (std::size_t c = 0; c < kChannels; ++c)
                expected[c] = ref::conductor_brdf(surface, eta[c], k[c], p.wi, p.wo) * p.wi.z;
            EXPECT_TRUE(agree(walk, expected, kTol)) << name_of(r.type) << " " << r.ax << " " << r.ay << " " << p.kind;
        }
    }
}

// What the B form does to the order-1 transmittance (deterministic, by
// quadrature of the reference over the hemisphere the light enters).
TEST(MicrosurfaceOrder1, IntegratedFirstOrderTransmittance) {
    const auto q_cos = ref::gauss_legendre(96, 0.0, 1.0);
    const auto q_phi = ref::gauss_legendre(96, 0.0, kTwoPi);
    std::printf("  order-1 T, ggx: single model / B form\n");
    for (const double alpha : {0.3, 0.6, 1.0}) {
        const auto beta = ref_surface(Distribution::GGX, alpha, alpha, ref::Masking::HeightCorrelatedBeta);
        const auto single = ref_surface(Distribution::GGX, alpha, alpha, ref::Masking::HeightCorrelated);
        for (const bool below : {false, true}) {
            for (const double theta : {0.0, 45.0, 75.0}) {
                const Vec3 wo = dir(below ? 180 - theta : theta);
                double t_single = 0, t_beta = 0;
                for (std::size_t a = 0; a < q_cos.x.size(); ++a)
                    for (std::size_t b = 0; b < q_phi.x.size(); ++b) {
                        const double c = q_cos.x[a], sn = std::sqrt(1 - c * c), ph = q_phi.x[b];
                        const Vec3 wi(sn * std::cos(ph), sn * std::sin(ph), below ? c : -c);
                        const double w = q_cos.w[a] * q_phi.w[b] * c;
                        t_single += w * ref::dielectric_bsdf(single, kEtaAbove, kEtaBelow, wo, wi);
                        t_beta += w * ref::dielectric_bsdf(beta, kEtaAbove, kEtaBelow, wo, wi);
                    }
                std::printf("    alpha %.1f %s %2.0f deg: %.4f / %.4f (%.1f%% less)\n", alpha,
                            below ? "from below" : "from above", theta, t_single, t_beta,
                            100 * (1 - t_beta / t_single));
                EXPECT_LE(t_beta, t_single * (1 + 1e-12));
                if (theta == 0) {  // Lambda_o = 0: B(1, 1 + b) = 1 / (1 + b)
                    EXPECT_NEAR(t_beta, t_single, 1e-9 * t_single);
                }
            }
        }
    }
}

TEST(MicrosurfaceShadowing, LogGammaMatchesTheStandardLibrary) {
    // Our thread-safe log-gamma (std::lgamma races on signgam) against
    // std::lgamma, called here from one thread, and exact factorials.
    for (double x = 0.05; x < 400; x *= 1.07)
        EXPECT_NEAR(microsurface::log_gamma(x), std::lgamma(x), 2e-14 * std::max(1.0, std::abs(std::lgamma(x)))) << x;
    double log_factorial = 0;
    for (int n = 1; n <= 30; ++n) {
        EXPECT_NEAR(microsurface::log_gamma(n), log_factorial, 1e-14 * std::max(1.0, log_factorial)) << n;
        log_factorial += std::log(double(n));
    }
}

TEST(MicrosurfaceShadowing, TransmissionShadowingIsTheBetaFunction) {
    // B(1 + a, 1 + b): closed forms at integers and std::beta elsewhere.
    EXPECT_NEAR(microsurface::transmission_shadowing(0, 0), 1.0, 1e-14);
    EXPECT_NEAR(microsurface::transmission_shadowing(1, 1), 1.0 / 6, 1e-14);
    EXPECT_NEAR(microsurface::transmission_shadowing(2, 1), 1.0 / 12, 1e-14);
    for (const double a : {0.0, 0.01, 0.3, 1.7, 12.0, 250.0, 1e4})
        for (const double b : {0.0, 0.2, 3.0, 40.0}) {
            const double expect = std::beta(1 + a, 1 + b);
            // Both sides difference log-gammas: round-off grows with their size.
            const double logs = std::lgamma(1 + a) + std::lgamma(1 + b) + std::lgamma(2 + a + b);
            EXPECT_NEAR(microsurface::transmission_shadowing(a, b), expect, (1e-14 + 1e-15 * logs) * expect)
                << a << " " << b;
            EXPECT_EQ(microsurface::transmission_shadowing(a, b), microsurface::transmission_shadowing(b, a));
        }
    EXPECT_NEAR(microsurface::transmission_shadowing(1e6, 0), 1.0 / (1 + 1e6), 1e-8 / (1 + 1e6));
    EXPECT_EQ(microsurface::transmission_shadowing(std::numeric_limits<double>::infinity(), 0.5), 0.0);
}

TEST(MicrosurfaceReference, BetaFunctionMatchesItsIntegral) {
    // The reference's std::beta against the integral that defines it,
    // B(1 + a, 1 + b) = integral of t^a (1 - t)^b over [0, 1], by
    // Gauss-Legendre after t = sin^2 u (which tames the endpoint powers).
    const auto q = ref::gauss_legendre(200, 0.0, kPi / 2);
    for (const double a : {0.0, 0.05, 0.7, 1.43, 4.0})
        for (const double b : {0.0, 0.3, 2.5}) {
            double s = 0;
            for (std::size_t k = 0; k < q.x.size(); ++k) {
                const double sn = std::sin(q.x[k]), cs = std::cos(q.x[k]);
                s += q.w[k] * 2 * std::pow(sn, 2 * a + 1) * std::pow(cs, 2 * b + 1);
            }
            EXPECT_NEAR(std::beta(1 + a, 1 + b), s, 1e-7 * s) << a << " " << b;
        }
}

// ------------------------------------------------------- the smooth limit

// R and T of the two models from sample weights, and their differences,
// with common random numbers: both samplers get the same Latin-hypercube
// (uc, u1, u2) for the first bounce (the Fresnel choice stratified), so the
// differences are measured to a small fraction of 0.5% in a few thousand
// walks; K independent replicates give the standard errors.
struct AlbedoGap {
    Measured R, T, dR, dT;  // the single model's R and T; multiple minus single
};
AlbedoGap albedo_gap(const DielectricInterface& multiple, const DielectricInterface& single, const Vec3& wo,
                     std::uint64_t seed) {
    constexpr int kReplicates = 16, kN = 2048;
    std::vector<Spectrum> out(4 * kReplicates);
    tbb::parallel_for(0, kReplicates, [&](int k) {
        Rng rng(seed, std::uint64_t(k) + 1), walk(seed, std::uint64_t(k) + 1000);
        std::vector<int> perm[3];
        for (auto& p : perm) {
            p.resize(kN);
            for (int i = 0; i < kN; ++i) p[std::size_t(i)] = i;
            for (int i = kN - 1; i > 0; --i)
                std::swap(p[std::size_t(i)], p[std::size_t(rng.next_u32() % unsigned(i + 1))]);
        }
        Spectrum rs(0.0), ts(0.0), rm(0.0), tm(0.0);
        for (int i = 0; i < kN; ++i) {
            const double uc = (perm[0][std::size_t(i)] + rng.next()) / kN,
                         u1 = (perm[1][std::size_t(i)] + rng.next()) / kN,
                         u2 = (perm[2][std::size_t(i)] + rng.next()) / kN;
            for (const bool is_multiple : {false, true}) {
                const auto s = (is_multiple ? multiple : single).sample(wo, uc, u1, u2, kImp, Lobes::All, &walk);
                if (!s) continue;
                const Spectrum w = s->f * (std::abs(s->wi.z) / s->pdf) / double(kN);
                const bool r = s->wi.z * wo.z > 0;
                (is_multiple ? (r ? rm : tm) : (r ? rs : ts)) += w;
            }
        }
        out[std::size_t(4 * k)] = rs;
        out[std::size_t(4 * k + 1)] = ts;
        out[std::size_t(4 * k + 2)] = rm - rs;
        out[std::size_t(4 * k + 3)] = tm - ts;
    });
    Accumulator a[4];
    for (int k = 0; k < kReplicates; ++k)
        for (int j = 0; j < 4; ++j) a[j].add(out[std::size_t(4 * k + j)]);
    return {a[0].measured(), a[1].measured(), a[2].measured(), a[3].measured()};
}
Vec3 rotate_theta(const Vec3& w, double degrees) {
    const double theta = std::acos(std::clamp(w.z, -1.0, 1.0)) + degrees * kPi / 180;
    return spherical_direction(theta, std::atan2(w.y, w.x));
}
// The macro-surface's refraction of wo (none beyond the critical angle).
std::optional<Vec3> refracted(const Vec3& wo) {
    const double eta = wo.z > 0 ? kEtaBelow / kEtaAbove : kEtaAbove / kEtaBelow;
    const double s2 = (1 - wo.z * wo.z) / (eta * eta);
    if (s2 >= 1) return std::nullopt;
    return Vec3(-wo.x / eta, -wo.y / eta, -std::copysign(std::sqrt(1 - s2), wo.z));
}

// At alpha 0.02 light hardly ever meets the microsurface twice and the
// masking terms are ~0: the two models must agree within 0.5%, with a
// standard error small enough (0.1%) that the check means something.
// Albedo gaps are measured against the albedo R + T (the incident energy),
// not against R alone: from inside the glass the single model loses ~0.04%
// of the light to masking, which the walk sends back into the glass, so
// that R (~0.04) gains ~1% of itself (printed below) while the energy
// budget moves by 0.04%.
TEST(MicrosurfaceLowRoughness, AgreesWithTheSingleModelWithinHalfAPercent) {
    constexpr double kAgree = 0.005, kPrecision = 0.001;
    std::uint64_t seed = 5000;
    for (const Distribution type : {Distribution::GGX, Distribution::Beckmann}) {
        const MicrofacetDistribution D = distribution(type, 0.02, 0.02);
        const DielectricInterface multiple = glass(D), single = glass(D, Microsurface::Single);
        // Albedos from sample weights, both sides (below: within the
        // critical angle, 41.8 deg, away from its steep Fresnel).
        for (const double theta : {0.0, 30.0, 60.0, 180.0, 160.0, 150.0}) {
            const Vec3 wo = dir(theta, 30);
            const AlbedoGap g = albedo_gap(multiple, single, wo, ++seed);
            std::printf(
                "  %s alpha 0.02 at %3.0f deg: R %.5f %+.5f%% (+- %.5f%%), T %.5f %+.5f%% (+- %.5f%%) (single, "
                "multiple - single)\n",
                name_of(type), theta, g.R.mean[0], 100 * g.dR.mean[0] / g.R.mean[0],
                100 * g.dR.stderr_[0] / g.R.mean[0], g.T.mean[0], 100 * g.dT.mean[0] / g.T.mean[0],
                100 * g.dT.stderr_[0] / g.T.mean[0]);
            const double albedo = g.R.mean[0] + g.T.mean[0];
            for (const auto& [gap, lobe] : {std::pair{g.dR, "R"}, std::pair{g.dT, "T"}}) {
                EXPECT_LE(std::abs(gap.mean[0]), kAgree * albedo) << name_of(type) << " " << lobe << " at " << theta;
                EXPECT_LE(gap.stderr_[0], kPrecision * albedo) << name_of(type) << " " << lobe << " at " << theta;
            }
        }
        // f at near-specular, non-grazing pairs: averaged eval estimates
        // against the single model's closed form.
        std::vector<Pair> pairs;
        for (const double theta : {30.0, 160.0}) {
            const Vec3 wo = dir(theta, 30);
            for (const double offset : {0.4, 1.2}) {
                pairs.push_back({wo, rotate_theta(Vec3(-wo.x, -wo.y, wo.z), offset), "R"});
                if (const auto t = refracted(wo)) pairs.push_back({wo, rotate_theta(*t, offset), "T"});
            }
        }
        for (const Pair& p : pairs) {
            Rng unused(1);
            const double expected = single.f(p.wo, p.wi, kImp, unused)[0];
            const Measured got = mean_f(multiple, p.wo, p.wi, kImp, 4000, ++seed);
            std::printf("  %s alpha 0.02 f %s wo %s wi %s: %.6g +- %.3g vs single %.6g (%+.3f%%)\n", name_of(type),
                        p.kind, str(p.wo).c_str(), str(p.wi).c_str(), got.mean[0], got.stderr_[0], expected,
                        100 * (got.mean[0] / expected - 1));
            ASSERT_GT(expected, 1.0) << "a pair in the lobe";
            EXPECT_LE(std::abs(got.mean[0] - expected), kAgree * expected) << p.kind << " wo " << str(p.wo);
            EXPECT_LE(got.stderr_[0], kPrecision * expected) << p.kind << " wo " << str(p.wo);
        }
    }
}

// ------------------------------------------------------------ reciprocity

// In Radiance mode f(wo, wi) / eta_wo^2 = f(wi, wo) / eta_wi^2 (the
// generalised reciprocity of a refraction: the single model's transmission
// carries 1 / eta^2, eta = eta_wi / eta_wo, interfaces.cpp), which for a
// reflection is plain symmetry. The multiple-scattering microsurface is
// reciprocal in the same sense (Heitz et al. 2016): the two stochastic
// estimates, each the mean of many eval calls, must satisfy it.
double eta_of(const Vec3& w) { return w.z > 0 ? kEtaAbove : kEtaBelow; }
const std::vector<Pair> kReciprocityPairs = {
    {dir(40, 0), dir(150, 170), "T"},
    {dir(70, 30), dir(125, 200), "T"},
    {dir(85, 0), dir(100, 180), "T grazing"},
    {dir(30, 0), dir(60, 150), "R above"},
    {dir(75, 10), dir(70, 200), "R above"},
    {dir(150, 0), dir(130, 170), "R below"},
    {dir(110, 20), dir(115, 190), "R below, TIR"},
};

TEST(MicrosurfaceReciprocity, SingleModelSatisfiesTheEtaSquaredRelationToRoundOff) {
    // The relation on the closed-form model first, to round-off, and that it
    // is not plain symmetry (so the stochastic test below can fail).
    Rng unused(1);
    const DielectricInterface single = glass(distribution(Distribution::GGX, 0.6, 0.6), Microsurface::Single);
    for (const Pair& p : kReciprocityPairs) {
        const Spectrum a = single.f(p.wo, p.wi, kRad, unused), b = single.f(p.wi, p.wo, kRad, unused);
        ASSERT_GT(a[0], 0) << p.kind;
        const double ea = eta_of(p.wo), eb = eta_of(p.wi);
        EXPECT_TRUE(close_relative(a / (ea * ea), b / (eb * eb), 1e-12)) << p.kind << " wo " << str(p.wo);
        if (transmission(p)) {
            EXPECT_GT(std::abs(a[0] - b[0]), 0.5 * a[0]) << "plain symmetry would pass here";
        }
        // Importance mode is the adjoint: f*(wo, wi) = f(wi, wo).
        EXPECT_TRUE(close_relative(single.f(p.wo, p.wi, kImp, unused), b, 1e-12)) << p.kind;
    }
}

TEST(MicrosurfaceReciprocity, MultipleScatteringIsReciprocal) {
    std::uint64_t seed = 6000;
    for (const Rough& r : {Rough{Distribution::GGX, 0.6, 0.6}, Rough{Distribution::Beckmann, 1.0, 0.5}}) {
        const DielectricInterface ifc = glass(distribution(r.type, r.ax, r.ay));
        for (const Pair& p : kReciprocityPairs) {
            const std::string what =
                std::string(name_of(r.type)) + " " + p.kind + " wo " + str(p.wo) + " wi " + str(p.wi);
            const Measured a = mean_f(ifc, p.wo, p.wi, kRad, 20000, ++seed);
            const Measured b = mean_f(ifc, p.wi, p.wo, kRad, 20000, ++seed);
            const double ea = eta_of(p.wo), eb = eta_of(p.wi);
            EXPECT_TRUE(agree(scaled(a, 1 / (ea * ea)), scaled(b, 1 / (eb * eb)), kTol)) << what;
            // And the adjoint: Importance-mode f(wo, wi) is Radiance-mode f(wi, wo).
            EXPECT_TRUE(agree(mean_f(ifc, p.wo, p.wi, kImp, 20000, ++seed), b, kTol)) << what << " (adjoint)";
            // Sharp enough to catch a missing eta^2 (a factor 2.25).
            EXPECT_LT(a.stderr_[0], 0.05 * a.mean[0]) << what;
        }
    }
    const std::vector<Pair> conductor_pairs = {{dir(30, 0), dir(60, 150), "R"},
                                               {dir(75, 10), dir(70, 200), "R grazing"},
                                               {dir(0, 0), dir(80, 45), "R normal to grazing"}};
    for (const std::string& what : {std::string(R"("metal": "gold")"), std::string(R"("reflectance": 1)")}) {
        const Interface ifc = lone_layer(conductor_json(what, 0.6));
        for (const Pair& p : conductor_pairs) {
            const Measured a = mean_f(ifc, p.wo, p.wi, kRad, 20000, ++seed);
            const Measured b = mean_f(ifc, p.wi, p.wo, kRad, 20000, ++seed);
            EXPECT_TRUE(agree(a, b, kTol)) << what << " " << p.kind;
            EXPECT_LT(a.stderr_[0], 0.05 * a.mean[0]) << what << " " << p.kind;
        }
    }
}

// ---------------------------------------------- eval against the sampler

// The sampled directions of sample() (Importance mode, weights included)
// binned on the sphere, against the integral of the eval estimate over each
// bin (uniform directions in the bin, its own standard error): a z-test per
// bin and channel with a Bonferroni threshold (0.1% for the whole grid).
void expect_histogram_matches_eval(const Interface& ifc, const Vec3& wo, const std::string& what, std::uint64_t seed) {
    const SphereGrid grid(8, 16);
    constexpr std::uint64_t kWalks = 150000, kChunk = 8192;
    constexpr int kPerBin = 2000;
    // Walks in parallel chunks, one histogram each, merged in order.
    const std::uint64_t chunks = (kWalks + kChunk - 1) / kChunk;
    std::vector<std::vector<Spectrum>> sums(chunks), sums2(chunks);
    tbb::parallel_for(std::uint64_t(0), chunks, [&](std::uint64_t c) {
        Rng rng(seed, c + 1);
        sums[c].assign(std::size_t(grid.size()), Spectrum(0.0));
        sums2[c].assign(std::size_t(grid.size()), Spectrum(0.0));
        for (std::uint64_t i = c * kChunk; i < std::min(kWalks, (c + 1) * kChunk); ++i) {
            Vec3 wi;
            const Spectrum w = sample_weight(ifc, wo, kImp, rng, &wi);
            if (w.is_black()) continue;
            const auto b = std::size_t(grid.bin(wi));
            sums[c][b] += w;
            sums2[c][b] += w * w;
        }
    });
    std::vector<Measured> sampled(std::size_t(grid.size())), evaluated(std::size_t(grid.size()));
    for (int b = 0; b < grid.size(); ++b) {
        Spectrum s(0.0), s2(0.0);
        for (std::uint64_t c = 0; c < chunks; ++c) {
            s += sums[c][std::size_t(b)];
            s2 += sums2[c][std::size_t(b)];
        }
        const double n = double(kWalks);
        const Spectrum mean = s / n;
        sampled[std::size_t(b)] = {
            mean, sqrt(map(s2 / n - mean * mean, [n](double v) { return std::max(0.0, v) / (n - 1); }))};
    }
    tbb::parallel_for(0, grid.size(), [&](int b) {
        Rng rng(seed + 1, std::uint64_t(b) + 1);
        Accumulator acc;
        const double omega = grid.solid_angle(b);
        for (int k = 0; k < kPerBin; ++k) {
            const double u1 = rng.next(), u2 = rng.next();
            const Vec3 w = grid.uniform_in_bin(b, u1, u2);
            acc.add(ifc.f(wo, w, kImp, rng) * (std::abs(w.z) * omega));
        }
        evaluated[std::size_t(b)] = acc.measured();
    });
    // A z-test is only as good as its standard errors. Where light arrives
    // only after several bounces (near the horizon inside the glass), eval's
    // next-event estimate is a rare, large contribution, so a bin's mean of
    // a few thousand calls is skewed and its standard error unreliable: bins
    // whose eval estimate is not resolved (relative standard error above
    // 0.25) are tested together, as one region, and must hold little mass.
    struct Comparison {
        std::string where;
        double a, sa, e, se;
    };
    std::vector<Comparison> tests;
    double resolved_mass = 0, total_mass = 0;
    // A dielectric's values are grey: one channel says it all (and keeps
    // the Bonferroni count honest).
    bool grey = true;
    for (int b = 0; b < grid.size(); ++b)
        grey = grey && sampled[std::size_t(b)].mean.is_grey() && evaluated[std::size_t(b)].mean.is_grey();
    for (std::size_t c = 0; c < (grey ? 1 : kChannels); ++c) {
        Comparison pool{"the unresolved bins, channel " + std::to_string(c), 0, 0, 0, 0};
        for (int b = 0; b < grid.size(); ++b) {
            const Measured &a = sampled[std::size_t(b)], &e = evaluated[std::size_t(b)];
            if (a.mean[c] == 0 && e.mean[c] == 0) continue;
            const Comparison t{
                "bin " + std::to_string(b) + " centre " + str(grid.centre(b)) + " channel " + std::to_string(c),
                a.mean[c], a.stderr_[c], e.mean[c], e.stderr_[c]};
            if (c == 0) total_mass += std::max(0.0, e.mean[c]);
            if (e.mean[c] > 0 && e.stderr_[c] <= 0.25 * e.mean[c]) {
                tests.push_back(t);
                if (c == 0) resolved_mass += e.mean[c];
            } else {
                pool.a += t.a;
                pool.sa = std::hypot(pool.sa, t.sa);
                pool.e += t.e;
                pool.se = std::hypot(pool.se, t.se);
            }
        }
        if (pool.a > 0 || pool.e > 0) tests.push_back(pool);
    }
    const double threshold = z_for_two_sided(1e-3 / double(std::max<std::size_t>(1, tests.size())));
    std::vector<std::pair<double, std::string>> failures;
    double worst = 0;
    std::string worst_where = "-";
    for (const Comparison& t : tests) {
        // The walk's weights are energies in [0, 1], so E[w^2 1_bin] <=
        // E[w 1_bin]: a bin's variance is at most its mass / N. With the
        // eval's mass in that bound, a bin the walk rarely reaches is not
        // taken as exact because no walk landed in it (Pearson's chi-square
        // takes the expected count for the same reason).
        const double var_a = std::max(t.sa * t.sa, std::max(0.0, t.e) / double(kWalks));
        const double z = std::abs(t.a - t.e) / std::sqrt(var_a + t.se * t.se);
        if (!(z < threshold)) {
            std::ostringstream os;
            os << t.where << ": sampled " << t.a << " +- " << t.sa << ", eval " << t.e << " +- " << t.se << ", z " << z;
            failures.emplace_back(z, os.str());
        }
        if (z > worst) {
            worst = z;
            worst_where = t.where;
        }
    }
    std::sort(failures.begin(), failures.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    std::string listing;
    for (std::size_t k = 0; k < std::min<std::size_t>(5, failures.size()); ++k) listing += "\n  " + failures[k].second;
    EXPECT_TRUE(failures.empty()) << what << ": " << failures.size() << " of " << tests.size()
                                  << " bins beyond z = " << threshold << ", the worst:" << listing;
    ASSERT_GT(tests.size(), 40u) << what;
    EXPECT_GT(resolved_mass, 0.9 * total_mass) << what << ": too little of the mass is tested bin by bin";
    std::printf("  %s: %zu tests, %.1f%% of the mass in resolved bins, worst z %.2f (threshold %.2f) in %s\n",
                what.c_str(), tests.size(), 100 * resolved_mass / total_mass, worst, threshold, worst_where.c_str());
}

TEST(MicrosurfaceHistogram, EvalMatchesTheSampledDensity) {
    std::uint64_t seed = 7000;
    for (const char* distrib : {"ggx", "beckmann"}) {
        const std::string rough =
            std::string(R"("roughness": 0.6, "distribution": ")") + distrib + R"(", "microsurface": "multiple")";
        const Interface glass_layer =
            stack_from_json(R"({"top": {"ior": 1.0}, "bottom": {"ior": 1.5}, "layers": [{"type": "dielectric", )" +
                            rough + "}]}")
                .interface(0);
        ASSERT_TRUE(glass_layer.multiple_scattering());
        expect_histogram_matches_eval(glass_layer, dir(50, 20), std::string(distrib) + " dielectric from above",
                                      ++seed);
        expect_histogram_matches_eval(glass_layer, dir(145, 20), std::string(distrib) + " dielectric from below",
                                      ++seed);
        const Interface gold = lone_layer(R"({"type": "conductor", "metal": "gold", )" + rough + "}");
        expect_histogram_matches_eval(gold, dir(50, 20), std::string(distrib) + " gold", ++seed);
    }
}

// ---------------------------------------------- the walk's building blocks

// A grid for the normals visible from w, with its pole where the visibility
// boundary (w.m = 0) meets the horizon (m.z = 0): both are great circles
// through the pole, so both are lines of constant azimuth and fall on bin
// edges. Inside a bin the density is smooth (GGX's D jumps at the horizon,
// and the density has a kink at w.m = 0), so Gauss-Legendre gets the
// expected counts right; the azimuths crowd toward the visibility boundary,
// where the density piles up for w far below the horizon.
class LuneGrid {
public:
    explicit LuneGrid(const Vec3& w) {
        const double horizontal = std::hypot(w.x, w.y);
        const Vec3 p = horizontal > 1e-9 ? normalize(cross(Vec3(0, 0, 1), w)) : Vec3(0, 1, 0);
        // Frame: n = p, t = +z, s = z x p; then m.z = sin(theta) sin(phi) and
        // the normals visible from w have phi in (theta_w, pi).
        frame_ = {cross(Vec3(0, 0, 1), p), Vec3(0, 0, 1), p};
        const double theta_w = std::acos(std::clamp(w.z, -1.0, 1.0));
        for (int k = 0; k <= kPhi; ++k) phi_.push_back(theta_w + (kPi - theta_w) * double(k * k) / double(kPhi * kPhi));
    }
    static constexpr int kTheta = 24, kPhi = 24;
    int size() const { return kTheta * (kPhi + 1); }  // + one bin per theta row outside the lune
    int bin(const Vec3& m) const {
        const Vec3 l = frame_.to_local(m);
        const double theta = std::acos(std::clamp(l.z, -1.0, 1.0));
        double phi = std::atan2(l.y, l.x);
        if (phi < 0) phi += kTwoPi;
        const int i = std::min(int(theta / kPi * kTheta), kTheta - 1);
        const auto it = std::upper_bound(phi_.begin(), phi_.end(), phi);
        const int j = (it == phi_.begin() || it == phi_.end()) ? kPhi : int(it - phi_.begin()) - 1;
        return i * (kPhi + 1) + j;
    }
    // Integral of f over every bin (n x n Gauss-Legendre in cos theta and phi).
    template <class F>
    std::vector<double> integrate(F&& f, int n) const {
        std::vector<double> out(std::size_t(size()), 0.0);
        for (int i = 0; i < kTheta; ++i)
            for (int j = 0; j < kPhi; ++j) {
                const auto qc = ref::gauss_legendre(n, std::cos(kPi * (i + 1) / kTheta), std::cos(kPi * i / kTheta));
                const auto qp = ref::gauss_legendre(n, phi_[std::size_t(j)], phi_[std::size_t(j) + 1]);
                double s = 0;
                for (int a = 0; a < n; ++a)
                    for (int b = 0; b < n; ++b) {
                        const double c = qc.x[std::size_t(a)], sn = std::sqrt(std::max(0.0, 1 - c * c));
                        const double ph = qp.x[std::size_t(b)];
                        s += qc.w[std::size_t(a)] * qp.w[std::size_t(b)] *
                             f(frame_.to_world(Vec3(sn * std::cos(ph), sn * std::sin(ph), c)));
                    }
                out[std::size_t(i * (kPhi + 1) + j)] = s;
            }
        return out;
    }

private:
    Frame frame_;
    std::vector<double> phi_;
};

// sample_visible_from(w) against the reference density of the normals
// visible from w, for w above, at and below the horizon (what the walk
// needs: a ray inside the height field heading up meets facets seen from
// below). Chi-square, p > 1e-4 per case (20 cases).
TEST(MicrosurfaceVisibleNormals, SampleVisibleFromMatchesItsDensityForAnyDirection) {
    std::uint64_t seed = 8000;
    double min_p = 1;
    for (const Distribution type : {Distribution::GGX, Distribution::Beckmann})
        for (const bool aniso : {false, true}) {
            const double ax = 0.7, ay = aniso ? 0.35 : 0.7;
            const MicrofacetDistribution D = distribution(type, ax, ay);
            const ref::Ndf ndf = type == Distribution::GGX ? ref::Ndf::GGX : ref::Ndf::Beckmann;
            for (const double theta : {0.0, 45.0, 89.0, 120.0, 160.0}) {
                const Vec3 w = dir(theta, 30);
                const std::string what =
                    std::string(name_of(type)) + (aniso ? " aniso" : " iso") + " theta " + std::to_string(int(theta));
                auto density = [&](const Vec3& m) { return ref::visible_normal_density(ndf, {ax, ay}, w, m); };
                // The library's density is the reference's.
                Rng check(seed);
                for (int k = 0; k < 200; ++k) {
                    const Vec3 m = sample_uniform_sphere(check.next(), check.next());
                    EXPECT_NEAR(D.D_visible_from(w, m), density(m), 1e-10 * std::max(1.0, density(m))) << what;
                }
                const LuneGrid grid(w);
                std::vector<double> expected = grid.integrate(density, 8);
                double mass = 0;
                for (double e : expected) mass += e;
                // The normalisation (1 + Lambda_signed(w)) w.z is the projected area.
                EXPECT_NEAR(mass, 1.0, 1e-4) << what;
                constexpr int kSamples = 100000, kChunks = 16;
                std::vector<std::vector<double>> counts(kChunks, std::vector<double>(expected.size(), 0.0));
                ++seed;
                tbb::parallel_for(0, kChunks, [&](int c) {
                    Rng rng(seed, std::uint64_t(c) + 1);
                    for (int k = 0; k < kSamples / kChunks; ++k) {
                        const double u1 = rng.next(), u2 = rng.next();
                        counts[std::size_t(c)][std::size_t(grid.bin(D.sample_visible_from(w, u1, u2)))] += 1;
                    }
                });
                std::vector<double> observed(expected.size(), 0.0);
                for (const auto& c : counts)
                    for (std::size_t b = 0; b < c.size(); ++b) observed[b] += c[b];
                for (double& e : expected) e *= kSamples;
                const Chi2Result r = chi2_test(observed, expected);
                EXPECT_GT(r.p_value, 1e-4) << what << ": " << r.summary();
                min_p = std::min(min_p, r.p_value);
            }
        }
    std::printf("  visible normals: smallest chi-square p-value of the 20 cases %.3g\n", min_p);
}

// Kolmogorov-Smirnov: the largest gap between the empirical CDF of the
// values and the closed-form CDF, and its asymptotic p-value.
template <class Cdf>
double ks_p_value(std::vector<double> x, Cdf&& cdf) {
    std::sort(x.begin(), x.end());
    const double n = double(x.size());
    double d = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double f = cdf(x[i]);
        d = std::max({d, double(i + 1) / n - f, f - double(i) / n});
    }
    const double lambda = (std::sqrt(n) + 0.12 + 0.11 / std::sqrt(n)) * d;  // Stephens' small-sample correction
    double p = 0;
    for (int k = 1; k < 100; ++k) p += 2 * ((k % 2) ? 1 : -1) * std::exp(-2.0 * k * k * lambda * lambda);
    return std::clamp(p, 0.0, 1.0);
}

TEST(MicrosurfaceHeights, EscapeAndIntersectionHeightsFollowTheSmithLaws) {
    using microsurface::height_cdf;
    std::uint64_t seed = 9000;
    int upward_ks = 0;
    for (const Distribution type : {Distribution::GGX, Distribution::Beckmann}) {
        const double ax = 0.5, ay = 0.8;
        const MicrofacetDistribution D = distribution(type, ax, ay);
        const ref::Ndf ndf = type == Distribution::GGX ? ref::Ndf::GGX : ref::Ndf::Beckmann;
        for (const double theta : {30.0, 70.0, 85.0}) {
            const Vec3 up = dir(theta, 40);
            const double lambda = ref::smith_lambda(ndf, {ax, ay}, up);
            for (const double h : {-0.6, 0.2, 0.9}) {
                const double c = (h + 1) / 2;  // C1 of heights uniform on [-1, 1]
                const std::string what =
                    std::string(name_of(type)) + " theta " + std::to_string(int(theta)) + " h " + std::to_string(h);
                // Escaping upward from h: C1(h)^Lambda(w), in closed form and in frequency.
                EXPECT_NEAR(microsurface::escape_probability(D, up, h), std::pow(c, lambda), 1e-12) << what;
                constexpr int kN = 40000;
                Rng rng(++seed);
                int escaped = 0;
                std::vector<double> hits;
                for (int k = 0; k < kN; ++k) {
                    const double h2 = microsurface::sample_height(D, up, h, rng.next());
                    if (std::isinf(h2)) {
                        ++escaped;
                        continue;
                    }
                    ASSERT_GE(h2, h) << what << ": a ray heading up meets the surface above where it is";
                    hits.push_back(height_cdf(h2));
                }
                const double p = std::pow(c, lambda);
                EXPECT_NEAR(double(escaped) / kN, p, 4 * std::sqrt(p * (1 - p) / kN) + 1e-12) << what;
                // Where it meets it: unobstructed up to C1 = x with (c / x)^Lambda
                // (Beckmann at 30 deg has Lambda ~ 1e-5: next to no hits to test).
                if (hits.size() >= 200) {
                    ++upward_ks;
                    EXPECT_GT(ks_p_value(hits, [&](double x) { return (1 - std::pow(c / x, lambda)) / (1 - p); }), 1e-4)
                        << what << " (upward hits)";
                }
                // Heading down from h: it always meets the surface, below h,
                // unobstructed down to C1 = x with (x / c)^(1 + Lambda(-w)).
                const Vec3 down = -up;
                std::vector<double> down_hits;
                for (int k = 0; k < kN; ++k) {
                    const double h2 = microsurface::sample_height(D, down, h, rng.next());
                    ASSERT_TRUE(std::isfinite(h2) && h2 <= h) << what;
                    down_hits.push_back(height_cdf(h2));
                }
                EXPECT_GT(ks_p_value(down_hits, [&](double x) { return std::pow(x / c, 1 + lambda); }), 1e-4)
                    << what << " (downward hits)";
            }
            // From above the surface (where every walk starts): C1(h1) is
            // distributed as v^(1 / (1 + Lambda)) for uniform v.
            std::vector<double> first;
            Rng rng(++seed);
            for (int k = 0; k < 40000; ++k)
                first.push_back(height_cdf(microsurface::sample_height(D, -up, microsurface::kAbove, rng.next())));
            EXPECT_GT(ks_p_value(first, [&](double x) { return std::pow(x, 1 + lambda); }), 1e-4)
                << name_of(type) << " theta " << theta << " (first hit)";
        }
    }
    EXPECT_GE(upward_ks, 12);
}

}  // namespace
}  // namespace strata::test
