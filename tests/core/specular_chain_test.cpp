// Chains of smooth dielectric interfaces over clear or absorbing slabs,
// against the exact adding-method reference (reference/specular_chain.h):
// with a Lambertian base, f from uni and bdpt; without one (every lobe a
// delta), f = 0 and the albedo walk's R and T, lit from above and from below.
// The reference is checked first against the one-interface closed form, its
// own energy balance and an independent flux iteration.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reference/diffuse_fresnel.h"
#include "reference/microfacet_reference.h"
#include "reference/specular_chain.h"
#include "strata/estimators.h"
#include "strata/material_io.h"
#include "support/stacks.h"
#include "support/stats.h"

using namespace strata;
using nlohmann::json;

namespace {

// One description gives both the material file and the reference chain.
struct Pair {
    double ti, pi, to, po;  ///< degrees
};
struct ChainCase {
    std::string name;
    ref::SmoothChain chain;
    std::string material;         ///< JSON text
    std::vector<Pair> extra = {};  ///< pairs this stack needs besides the common ones
};

ChainCase make_case(const std::string& name, const ref::SmoothChain& chain) {
    json layers = json::array();
    for (const ref::ChainSlab& s : chain.slabs) {
        layers.push_back({{"type", "dielectric"}, {"roughness", 0}});
        // albedo 0: a purely absorbing slab (nothing scatters).
        layers.push_back({{"type", "medium"}, {"ior", s.ior}, {"thickness", s.thickness},
                          {"sigma_t", {s.sigma_t[0], s.sigma_t[1], s.sigma_t[2]}}, {"albedo", 0}});
    }
    if (chain.lambertian_base)
        layers.push_back({{"type", "diffuse"}, {"reflectance", {chain.rho[0], chain.rho[1], chain.rho[2]}}});
    else
        layers.push_back({{"type", "dielectric"}, {"roughness", 0}});
    const json j = {{"top", {{"ior", chain.top_ior}}}, {"bottom", {{"ior", chain.bottom_ior}}}, {"layers", layers}};
    return {name, chain, j.dump(), {}};
}

ref::SmoothChain based(double top_ior, std::vector<ref::ChainSlab> slabs, ref::ChainSpectrum rho) {
    ref::SmoothChain c;
    c.top_ior = top_ior;
    c.slabs = std::move(slabs);
    c.lambertian_base = true;
    c.rho = rho;
    return c;
}
ref::SmoothChain transmissive(double top_ior, std::vector<ref::ChainSlab> slabs, double bottom_ior) {
    ref::SmoothChain c;
    c.top_ior = top_ior;
    c.slabs = std::move(slabs);
    c.bottom_ior = bottom_ior;
    return c;
}

// Lambertian bases under one, two and three smooth interfaces.
std::vector<ChainCase> base_cases() {
    std::vector<ChainCase> cases;
    // The user report, verbatim (uni returned 0, bdpt 0.187 at wi = 30, wo = (45, 180)).
    cases.push_back({"user report: two clear slabs 1.5 / 1.6",
                     based(1.0, {{1.5, 0.5}, {1.6, 0.5}}, {0.8, 0.8, 0.8}),
                     R"({"layers": [{"type": "dielectric", "roughness": 0},)"
                     R"( {"type": "medium", "ior": 1.5, "thickness": 0.5}, {"type": "dielectric", "roughness": 0},)"
                     R"( {"type": "medium", "ior": 1.6, "thickness": 0.5}, {"type": "diffuse", "reflectance": 0.8}]})",
                     {}});
    // One interface, chromatic absorption: the case uni already handles.
    cases.push_back(make_case("one interface, chromatic absorbing slab",
                              based(1.0, {{1.5, 0.3, {0.2, 0.8, 2.0}}}, {0.9, 0.6, 0.3})));
    // An index-matched inner interface between an absorbing and a clear slab.
    cases.push_back(make_case("two interfaces, the inner one index-matched",
                              based(1.0, {{1.4, 0.4, {0.5, 0.5, 0.5}}, {1.4, 0.6}}, {0.7, 0.7, 0.7})));
    // Dense over light: light from the base (1.7) is totally reflected at the
    // 1.3 slab beyond 49.9 deg, and at the top from inside the 2.0 slab.
    cases.push_back(make_case("three interfaces 2.0 / 1.3 chromatic / 1.7, internal TIR",
                              based(1.0, {{2.0, 0.2}, {1.3, 0.5, {0.1, 0.3, 0.6}}, {1.7, 0.3}}, {0.6, 0.6, 0.6})));
    // Under water: the 1.2 film reflects totally beyond 64.4 deg outside, so
    // f is exactly 0 there (three of the common pairs); two more pairs just inside.
    cases.push_back(make_case("top ior 1.33 over a 1.2 film and an absorbing 1.5 slab",
                              based(1.33, {{1.2, 0.5}, {1.5, 0.3, {0.4, 0.4, 0.4}}}, {0.5, 0.5, 0.5})));
    cases.back().extra = {{63, 0, 50, 200}, {45, 0, 62, 10}};
    cases.push_back(make_case("three interfaces, chromatic absorption, an index-matched one",
                              based(1.0, {{1.5, 0.2, {0.05, 0.1, 0.2}}, {1.5, 0.3}, {1.8, 0.4, {0.3, 0.3, 0.3}}},
                                    {0.8, 0.8, 0.4})));
    // A low-index base slab: from the base, everything beyond 65.4 deg is trapped (TIR at the top).
    cases.push_back(make_case("two interfaces 1.6 / 1.1, absorbing base slab",
                              based(1.0, {{1.6, 0.3}, {1.1, 0.5, {0.3, 0.2, 0.1}}}, {0.9, 0.9, 0.9})));
    return cases;
}

// All-smooth transmissive stacks (delta lobes only).
std::vector<ChainCase> transmissive_cases() {
    return {
        make_case("two interfaces, clear 1.5, bottom 1.33", transmissive(1.0, {{1.5, 0.5}}, 1.33)),
        make_case("three interfaces, chromatic absorbing 1.4 over clear 1.8, bottom 1.2",
                  transmissive(1.0, {{1.4, 0.3, {0.2, 0.5, 1.0}}, {1.8, 0.2}}, 1.2)),
        make_case("three interfaces, top 1.2, absorbing 1.6, index-matched, chromatic 1.3, bottom 1.5",
                  transmissive(1.2, {{1.6, 0.4, {0.6, 0.6, 0.6}}, {1.6, 0.2}, {1.3, 0.5, {0.1, 0.2, 0.3}}}, 1.5)),
        make_case("four interfaces, 1.3 / 2.2 / 1.3 clear, bottom 1.0",
                  transmissive(1.0, {{1.3, 0.2}, {2.2, 0.1}, {1.3, 0.3}}, 1.0)),
    };
}


// ---------------------------------------------------------------- the reference

// The adding method against an independent solution: the up and down beam
// powers on both sides of every interface, iterated to their fixed point
// (each interface splits what arrives on it, each slab attenuates).
ref::ChainAlbedo flux_iteration(const ref::SmoothChain& chain, double mu_signed, int channel) {
    const bool from_top = mu_signed > 0;
    const double s2 = ref::snell_invariant_sq(mu_signed, from_top ? chain.top_ior : chain.bottom_ior);
    const std::size_t n = chain.slabs.size();  // slabs; interfaces n + 1
    std::vector<double> iors = {chain.top_ior};
    for (const auto& s : chain.slabs) iors.push_back(s.ior);
    iors.push_back(chain.bottom_ior);
    // Per slab k: power going down at its top (after interface k), going up at its bottom.
    std::vector<double> down_top(n, 0.0), up_bottom(n, 0.0), trans(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double mu = ref::chain_cosine(s2, chain.slabs[k].ior);
        const double tau = chain.slabs[k].sigma_t[std::size_t(channel)] * chain.slabs[k].thickness;
        trans[k] = mu <= 0 ? 0.0 : std::exp(-tau / mu);
    }
    auto fresnel = [&](std::size_t i) {  // interface i between iors[i] and iors[i + 1]
        const double c = ref::chain_cosine(s2, iors[i]), d = ref::chain_cosine(s2, iors[i + 1]);
        return c <= 0 || d <= 0 ? 1.0 : ref::fresnel_dielectric_exact(c, iors[i], iors[i + 1]);
    };
    double up_out = 0, down_out = 0;
    for (int it = 0; it < 200000; ++it) {
        std::vector<double> nd(n), nu(n);
        double change = 0;
        for (std::size_t i = 0; i <= n; ++i) {
            const double F = fresnel(i);
            // Arriving at interface i from above and from below.
            const double from_above = i == 0 ? (from_top ? 1.0 : 0.0) : down_top[i - 1] * trans[i - 1];
            const double from_below = i == n ? (from_top ? 0.0 : 1.0) : up_bottom[i] * trans[i];
            const double go_down = (1 - F) * from_above + F * from_below;
            const double go_up = F * from_above + (1 - F) * from_below;
            if (i < n) { change = std::max(change, std::abs(go_down - down_top[i])); nd[i] = go_down; }
            else down_out = go_down;
            if (i > 0) { change = std::max(change, std::abs(go_up - up_bottom[i - 1])); nu[i - 1] = go_up; }
            else up_out = go_up;
        }
        down_top = nd;
        up_bottom = nu;
        if (change < 1e-15) break;
    }
    return from_top ? ref::ChainAlbedo{up_out, down_out} : ref::ChainAlbedo{down_out, up_out};
}

TEST(SpecularChainReference, AddingMethodMatchesFluxIteration) {
    for (const ChainCase& c : transmissive_cases())
        for (double mu : {1.0, 0.8, 0.4, 0.1, -1.0, -0.7, -0.3, -0.05})
            for (int ch = 0; ch < 3; ++ch) {
                const ref::ChainAlbedo a = ref::smooth_chain_albedo(c.chain, mu, ch);
                const ref::ChainAlbedo b = flux_iteration(c.chain, mu, ch);
                EXPECT_NEAR(a.R, b.R, 1e-12) << c.name << " mu " << mu;
                EXPECT_NEAR(a.T, b.T, 1e-12) << c.name << " mu " << mu;
            }
}

TEST(SpecularChainReference, ClearChainsConserveEnergyAndAreReciprocal) {
    for (const ChainCase& c : transmissive_cases())
        for (double s2 = 0; s2 < 1.0; s2 += 0.01) {
            const ref::ChainCoefficients k = ref::chain_coefficients(c.chain, s2, 0);
            EXPECT_NEAR(k.T_down, k.T_up, 1e-13) << c.name;  // reciprocity of power transmittance
            bool clear = true;
            for (const auto& s : c.chain.slabs) clear = clear && s.sigma_t[0] == 0;
            if (!clear) continue;
            EXPECT_NEAR(k.R_top + k.T_down, 1.0, 1e-13) << c.name;
            EXPECT_NEAR(k.R_bottom + k.T_up, 1.0, 1e-13) << c.name;
        }
}

TEST(SpecularChainReference, IndexMatchedSplitChangesNothing) {
    // A slab cut in two by an index-matched interface is the same slab.
    const ref::SmoothChain one = transmissive(1.1, {{1.6, 0.5, {0.4, 0.8, 1.2}}}, 1.3);
    const ref::SmoothChain two = transmissive(1.1, {{1.6, 0.2, {0.4, 0.8, 1.2}}, {1.6, 0.3, {0.4, 0.8, 1.2}}}, 1.3);
    for (double mu : {1.0, 0.5, 0.1, -0.9, -0.2})
        for (int ch = 0; ch < 3; ++ch) {
            EXPECT_NEAR(ref::smooth_chain_albedo(one, mu, ch).R, ref::smooth_chain_albedo(two, mu, ch).R, 1e-14);
            EXPECT_NEAR(ref::smooth_chain_albedo(one, mu, ch).T, ref::smooth_chain_albedo(two, mu, ch).T, 1e-14);
        }
}

TEST(SpecularChainReference, OneInterfaceReducesToTheClassicClosedForm) {
    const std::vector<std::tuple<double, double, double>> cases = {{1.0, 1.5, 0.9}, {1.2, 1.9, 0.7}, {1.5, 1.2, 0.6}};
    for (const auto& [top, slab, rho] : cases) {
        const ref::LambertianUnderSmoothChain L(based(top, {{slab, 0.3}}, {rho, rho, rho}));
        const double f_int = ref::diffuse_fresnel_reflectance(slab, top), eta = slab / top;
        EXPECT_NEAR(L.r_bar(0), f_int, 1e-12);
        for (double mi : {1.0, 0.7, 0.2})
            for (double mo : {0.95, 0.5, 0.1}) {
                const double Fi = ref::fresnel_dielectric_exact(mi, top, slab);
                const double Fo = ref::fresnel_dielectric_exact(mo, top, slab);
                const double expected = ref::smooth_coat_over_lambertian(rho, Fi, Fo, eta, f_int);
                EXPECT_NEAR(L.f(mi, mo, 0), expected, 1e-13 * expected) << top << " " << slab;
            }
    }
}

// int_0^1 g(mu_o) dmu_o over outside cosines, cut where a slab below becomes
// unreachable (eta_k < top_ior), with the same square-root substitution.
template <class G>
double outside_integral(const ref::SmoothChain& chain, G g) {
    std::vector<double> cuts = {0.0, 1.0};
    for (const auto& s : chain.slabs)
        if (s.ior < chain.top_ior) cuts.push_back(std::sqrt(1 - (s.ior / chain.top_ior) * (s.ior / chain.top_ior)));
    std::sort(cuts.begin(), cuts.end());
    static const ref::Quadrature q = ref::gauss_legendre(200, 0.0, 1.0);
    double total = 0;
    for (std::size_t p = 0; p + 1 < cuts.size(); ++p)
        for (std::size_t j = 0; j < q.x.size(); ++j) {
            const double u = q.x[j], a = cuts[p], b = cuts[p + 1];
            total += q.w[j] * g(a + (b - a) * u * u) * 2 * (b - a) * u;
        }
    return total;
}

TEST(SpecularChainReference, BaseIntegralsConvergeAndBalance) {
    for (const ChainCase& c : base_cases()) {
        const ref::LambertianUnderSmoothChain L(c.chain);
        for (int ch = 0; ch < 3; ++ch) {
            const double r = L.reflectance_from_base(ch, 96), e = L.escape_from_base(ch, 96);
            EXPECT_NEAR(L.reflectance_from_base(ch, 192), r, 1e-10) << c.name;
            EXPECT_NEAR(L.escape_from_base(ch, 192), e, 1e-10) << c.name;
            // Brute-force midpoint sum (no splitting, no substitution): its own error is ~1e-8 at the kinks.
            const double eta_b = L.base_ior();
            const int n = 200000;
            double brute = 0;
            for (int a = 0; a < n; ++a) {
                const double mu = (a + 0.5) / n;
                brute += ref::chain_coefficients(c.chain, eta_b * eta_b * (1 - mu * mu), ch).R_bottom * 2 * mu / n;
            }
            EXPECT_NEAR(brute, r, 1e-7) << c.name;
            bool clear = true;
            for (const auto& s : c.chain.slabs) clear = clear && s.sigma_t[std::size_t(ch)] == 0;
            if (clear) EXPECT_NEAR(r + e, 1.0, 1e-12) << c.name;
            else EXPECT_LT(r + e, 1.0) << c.name;
            // t_down and t_up computed separately: power reciprocity.
            for (double mu : {1.0, 0.6, 0.17}) EXPECT_NEAR(L.t_down(mu, ch), L.t_up(mu, ch), 1e-13) << c.name;
            // The (eta_top / eta_b)^2 factor: int f mu_o dw_o over the outside hemisphere,
            // by quadrature there, equals t_down rho e_bar / (1 - rho r_bar) from the base side.
            for (double mi : {0.9, 0.4}) {
                const double out =
                    outside_integral(c.chain, [&](double mo) { return L.f(mi, mo, ch) * mo * 2 * ref::kPi; });
                const double rho = c.chain.rho[std::size_t(ch)];
                const double expected = L.t_down(mi, ch) * rho * L.e_bar(ch) / (1 - rho * L.r_bar(ch));
                EXPECT_NEAR(out, expected, 1e-12) << c.name;
            }
        }
    }
}

// ---------------------------------------------------------------- estimators

// Sized so that the relative standard error is about 1% or less at every pair
// below (bdpt costs more per sample and has less variance).
const std::uint64_t kUniSamples = test::scaled(1 << 18, 1 << 12), kBdptSamples = test::scaled(1 << 15, 1 << 10);

const std::vector<Pair> kPairs = {
    {30, 0, 45, 180},  // the user report's pair
    {0, 0, 5, 90},     // near-normal
    {20, 0, 80, 180},  // grazing view
    {80, 0, 40, 30},   // grazing light
    {60, 0, 65, 120},
};

Estimate run(const Stack& stack, const Vec3& wi, const Vec3& wo, Method m, std::uint64_t seed) {
    RunOptions o = test::fixed_run(m == Method::Uni ? kUniSamples : kBdptSamples, seed);
    o.method = m;
    return estimate_eval(stack, wi, wo, o);
}

std::string where(const ChainCase& c, const Pair& p, Method m) {
    char buf[160];
    std::snprintf(buf, sizeof buf, " wi=(%g,%g) wo=(%g,%g) ", p.ti, p.pi, p.to, p.po);
    return c.name + buf + std::string(method_name(m));
}

// The material file and the reference describe the same stack.
void expect_same_stack(const Stack& stack, const ref::SmoothChain& chain, const std::string& name) {
    ASSERT_EQ(stack.num_slabs(), int(chain.slabs.size())) << name;
    EXPECT_EQ(stack.top_ior(), chain.top_ior) << name;
    EXPECT_EQ(stack.transmissive(), !chain.lambertian_base) << name;
    if (!chain.lambertian_base) EXPECT_EQ(stack.bottom_ior(), chain.bottom_ior) << name;
    for (int k = 0; k < stack.num_slabs(); ++k) {
        const ref::ChainSlab& s = chain.slabs[std::size_t(k)];
        EXPECT_EQ(stack.slab(k).ior, s.ior) << name;
        EXPECT_EQ(stack.slab(k).thickness, s.thickness) << name;
        EXPECT_EQ(stack.slab(k).sigma_t, (Spectrum{s.sigma_t[0], s.sigma_t[1], s.sigma_t[2]})) << name;
        EXPECT_TRUE(s.sigma_t == ref::ChainSpectrum{} || stack.slab(k).albedo == Spectrum(0.0)) << name;
    }
}

void check_base_stacks(Method m) {
    std::uint64_t seed = m == Method::Uni ? 1000 : 2000;
    for (const ChainCase& c : base_cases()) {
        const Stack stack = test::stack_from_json(c.material);
        expect_same_stack(stack, c.chain, c.name);
        const ref::LambertianUnderSmoothChain L(c.chain);
        std::vector<Pair> pairs = kPairs;
        pairs.insert(pairs.end(), c.extra.begin(), c.extra.end());
        for (const Pair& p : pairs) {
            const Vec3 wi = direction_from_degrees(p.ti, p.pi), wo = direction_from_degrees(p.to, p.po);
            Spectrum expected;
            for (int ch = 0; ch < 3; ++ch) expected[std::size_t(ch)] = L.f(wi.z, wo.z, ch);
            const Estimate e = run(stack, wi, wo, m, ++seed);
            EXPECT_TRUE(test::agree(e, expected)) << where(c, p, m);
            EXPECT_EQ(e.diag.invalid + e.diag.safety_capped + e.diag.depth_limited, 0u) << where(c, p, m);
            // The test keeps its power: a few-% bias must stand out.
            for (std::size_t ch = 0; ch < 3; ++ch)
                if (test::full_scale() && expected[ch] > 0 && e.mean[ch] > 0)
                    EXPECT_LT(e.stderr_[ch], 0.015 * expected[ch]) << where(c, p, m) << " channel " << ch;
        }
    }
}

}  // namespace

TEST(SpecularChain, LambertianBaseUniMatchesReference) { check_base_stacks(Method::Uni); }
TEST(SpecularChain, LambertianBaseBdptMatchesReference) { check_base_stacks(Method::Bdpt); }

TEST(SpecularChain, AllSmoothTransmissiveStacksHaveNoNonDeltaLobe) {
    // Reflection and transmission, from above and from below, the mirror pair included.
    const std::vector<Pair> pairs = {{30, 0, 45, 180}, {0, 0, 0, 0}, {30, 0, 150, 180}, {140, 0, 20, 90},
                                     {150, 0, 130, 0}};
    for (const ChainCase& c : transmissive_cases()) {
        const Stack stack = test::stack_from_json(c.material);
        expect_same_stack(stack, c.chain, c.name);
        for (const Pair& p : pairs)
            for (Method m : {Method::Uni, Method::Bdpt}) {
                const Vec3 wi = direction_from_degrees(p.ti, p.pi), wo = direction_from_degrees(p.to, p.po);
                RunOptions o = test::fixed_run(1 << 12, 31);
                o.method = m;
                const Estimate e = estimate_eval(stack, wi, wo, o);
                EXPECT_EQ(e.mean, Spectrum(0.0)) << where(c, p, m) << " " << test::to_string(e.mean);
                EXPECT_EQ(e.diag.invalid, 0u) << where(c, p, m);
            }
    }
}

// R is what returns to the side the light came from, T what crosses the stack.
TEST(SpecularChain, AllSmoothTransmissiveAlbedoMatchesReference) {
    std::uint64_t seed = 3000;
    for (const ChainCase& c : transmissive_cases()) {
        const Stack stack = test::stack_from_json(c.material);
        expect_same_stack(stack, c.chain, c.name);
        for (double theta : {0.0, 35.0, 70.0, 85.0, 180.0, 150.0, 125.0, 100.0}) {
            const Vec3 wi = direction_from_degrees(theta, 40);
            Spectrum R, T;
            for (int ch = 0; ch < 3; ++ch) {
                const ref::ChainAlbedo a = ref::smooth_chain_albedo(c.chain, wi.z, ch);
                R[std::size_t(ch)] = a.R;
                T[std::size_t(ch)] = a.T;
            }
            const AlbedoEstimate e = test::run_albedo(stack, wi, 1 << 17, ++seed);
            const std::string side = theta < 90 ? " (from above)" : " (from below)";
            EXPECT_TRUE(test::agree(e.R, R)) << c.name << " theta " << theta << side << ": R";
            EXPECT_TRUE(test::agree(e.T, T)) << c.name << " theta " << theta << side << ": T";
        }
    }
}
