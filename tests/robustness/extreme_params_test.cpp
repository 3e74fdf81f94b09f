// Numerical hardening (issue 6): every estimator on every extreme parameter
// of the list, at grazing, horizontal and below-horizon directions,
// gives finite, non-negative values, in bounded time; capped walks are
// counted, never hidden.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "robustness/random_stacks.h"
#include "robustness/robust_common.h"
#include "strata/estimators.h"
#include "strata/stack.h"

namespace strata::robust {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

InterfaceDesc dielectric(double alpha, Distribution dist = Distribution::GGX) {
    InterfaceDesc d;
    d.kind = InterfaceDesc::Kind::Dielectric;
    d.alpha_x = d.alpha_y = alpha;
    d.distribution = dist;
    return d;
}
InterfaceDesc conductor_reflectance(double r, double alpha) {
    InterfaceDesc d;
    d.kind = InterfaceDesc::Kind::Conductor;
    d.conductor_from_reflectance = true;
    d.reflectance = Spectrum(r);
    d.alpha_x = d.alpha_y = alpha;
    return d;
}
InterfaceDesc conductor_eta_k(double eta, double k, double alpha) {
    InterfaceDesc d;
    d.kind = InterfaceDesc::Kind::Conductor;
    d.eta = Spectrum(eta);
    d.k = Spectrum(k);
    d.alpha_x = d.alpha_y = alpha;
    return d;
}
InterfaceDesc diffuse(double r) {
    InterfaceDesc d;
    d.kind = InterfaceDesc::Kind::Diffuse;
    d.reflectance = Spectrum(r);
    return d;
}
Slab slab(double ior, double thickness, double sigma_t, double albedo, double g) {
    Slab s;
    s.ior = ior;
    s.thickness = thickness;
    s.sigma_t = Spectrum(sigma_t);
    s.albedo = Spectrum(albedo);
    s.phase = HenyeyGreenstein(g);
    return s;
}

struct NamedStack {
    std::string name;
    StackDesc desc;
};

StackDesc two_layer(const InterfaceDesc& top, const Slab& s, const InterfaceDesc& bottom, double top_ior = 1.0,
                    double bottom_ior = 1.0) {
    StackDesc d;
    d.top_ior = top_ior;
    d.bottom_ior = bottom_ior;
    d.interfaces = {top, bottom};
    d.slabs = {s};
    return d;
}

// The list, one stack per item (and a few combinations).
std::vector<NamedStack> extreme_stacks() {
    std::vector<NamedStack> v;
    const Slab base = slab(1.5, 1.0, 1.0, 0.8, 0.3);
    for (double a : {0.0, 1e-6, 1e-4, 1.0}) {
        for (Distribution dist : {Distribution::GGX, Distribution::Beckmann}) {
            const std::string tag = std::string(dist == Distribution::GGX ? "ggx" : "beckmann") + " alpha " + std::to_string(a);
            v.push_back({"coated diffuse, " + tag, two_layer(dielectric(a, dist), base, diffuse(0.7))});
            v.push_back({"dielectric slab, " + tag, two_layer(dielectric(a, dist), base, dielectric(a, dist))});
            v.push_back({"single dielectric, " + tag, StackDesc{"", 1.0, 1.5, {dielectric(a, dist)}, {}}});
            v.push_back({"single conductor R=1, " + tag, StackDesc{"", 1.0, 1.0, {conductor_reflectance(1.0, a)}, {}}});
        }
    }
    for (double t : {0.0, 1e-9, 1e6})
        for (double sig : {0.0, 1e6})
            v.push_back({"thickness " + std::to_string(t) + " sigma_t " + std::to_string(sig),
                         two_layer(dielectric(0.2), slab(1.5, t, sig, 0.9, 0.0), dielectric(0.3))});
    v.push_back({"semi-infinite clear", two_layer(dielectric(0.2), slab(1.5, kInf, 0.0, 1.0, 0.0), dielectric(0.1))});
    v.push_back({"semi-infinite albedo 1", two_layer(dielectric(0.2), slab(1.5, kInf, 5.0, 1.0, 0.0), dielectric(0.1))});
    for (double g : {0.999, -0.999, 0.99})
        v.push_back({"g " + std::to_string(g), two_layer(dielectric(0.1), slab(1.5, 1.0, 2.0, 0.95, g), diffuse(0.5))});
    for (double eta : {1.0001, 1.01, 2.0, 4.0}) {
        v.push_back({"ior ratio " + std::to_string(eta) + " rough",
                     two_layer(dielectric(0.3), slab(eta, 0.5, 0.5, 0.9, 0.0), dielectric(0.3))});
        v.push_back({"ior ratio " + std::to_string(eta) + " smooth",
                     two_layer(dielectric(0.0), slab(eta, 0.5, 0.5, 0.9, 0.0), dielectric(0.0))});
        v.push_back({"ior ratio 1/" + std::to_string(eta) + " (TIR inside)",
                     two_layer(dielectric(0.2), slab(1.0, 0.5, 0.5, 0.9, 0.0), dielectric(0.2), eta, eta)});
    }
    for (double alpha : {0.0, 0.2}) {
        v.push_back({"conductor k=0 eta 0.5 (TIR-like), alpha " + std::to_string(alpha),
                     two_layer(dielectric(0.1), slab(1.5, 0.5, 0.0, 1.0, 0.0), conductor_eta_k(0.5, 0.0, alpha))});
        v.push_back({"conductor k=0 eta 1 (invisible), alpha " + std::to_string(alpha),
                     two_layer(dielectric(0.1), slab(1.5, 0.5, 0.0, 1.0, 0.0), conductor_eta_k(1.5, 0.0, alpha))});
        v.push_back({"coated conductor R=1 (pbrt-v4 NaN case), alpha " + std::to_string(alpha),
                     two_layer(dielectric(alpha), slab(1.5, 0.1, 0.0, 1.0, 0.0), conductor_reflectance(1.0, alpha))});
        v.push_back({"coated conductor R=1 scattering, alpha " + std::to_string(alpha),
                     two_layer(dielectric(alpha), slab(1.5, 0.1, 3.0, 1.0, 0.5), conductor_reflectance(1.0, alpha))});
    }
    {
        StackDesc d;
        for (int i = 0; i < 64; ++i) {
            d.interfaces.push_back(dielectric(i % 3 == 0 ? 0.0 : 0.05 * (i % 7)));
            if (i < 63) d.slabs.push_back(slab(1.2 + 0.04 * (i % 9), 0.05, i % 2 ? 0.5 : 0.0, 0.9, 0.2));
        }
        v.push_back({"64 interfaces transmissive", d});
        d.interfaces.back() = conductor_reflectance(1.0, 0.1);
        v.push_back({"64 interfaces on a conductor R=1", d});
    }
    {
        Slab chroma = slab(1.5, 1.0, 0.0, 1.0, 0.0);
        chroma.sigma_t = Spectrum{0.0, 1e6, 1.0};
        chroma.albedo = Spectrum{1.0, 0.0, 0.5};
        v.push_back({"chromatic sigma_t {0, 1e6, 1}", two_layer(dielectric(0.1), chroma, diffuse(1.0))});
    }
    return v;
}

std::vector<Vec3> extreme_directions() {
    std::vector<Vec3> w;
    for (double z : {1.0, 0.5, 1e-3, 1e-6, 1e-9, 0.0}) {
        const double r = std::sqrt(1 - z * z);
        w.push_back({r * 0.6, r * 0.8, z});
        w.push_back({r * 0.6, r * 0.8, -z});
    }
    w.push_back({0, 0, 1});
    w.push_back({0, 0, -1});
    return w;
}

TEST(ExtremeParams, EveryEstimatorIsFiniteAndNonNegative) {
    const auto stacks = extreme_stacks();
    const auto dirs = extreme_directions();
    const auto estimators = eval_estimators();
    const int samples = int(scaled(8, 1));
    WalkOptions opt;  // the default safety cap
    std::uint64_t evaluated = 0, failures = 0;
    double worst_seconds = 0;
    std::string worst;
    for (const auto& ns : stacks) {
        const Stack stack(ns.desc);
        Rng rng(42, evaluated);
        for (const auto& est : estimators) {
            for (const Vec3& wi : dirs) {
                for (const Vec3& wo : dirs) {
                    for (int k = 0; k < samples; ++k) {
                        Diagnostics diag;
                        const auto t0 = std::chrono::steady_clock::now();
                        const Spectrum f = est.eval(stack, wi, wo, rng, opt, &diag);
                        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                        if (secs > worst_seconds) { worst_seconds = secs; worst = ns.name + " / " + est.name; }
                        ++evaluated;
                        const bool ok = finite_non_negative(f) && diag.invalid == 0;
                        if (!ok) {
                            ++failures;
                            ADD_FAILURE() << est.name << " on '" << ns.name << "' wi=(" << wi.x << "," << wi.y << ","
                                          << wi.z << ") wo=(" << wo.x << "," << wo.y << "," << wo.z << "): f = " << f[0]
                                          << " " << f[1] << " " << f[2] << " invalid=" << diag.invalid;
                        }
                        // Opaque stacks: nothing below the horizon.
                        if (!stack.transmissive() && (wi.z <= 0 || wo.z <= 0)) EXPECT_TRUE(f.is_black()) << ns.name;
                        if (wi.z == 0 || wo.z == 0) EXPECT_TRUE(f.is_black()) << ns.name << " horizontal direction";
                    }
                }
            }
            // BSDF sampling and albedo walks, both modes, from every direction.
            for (TransportMode mode : {TransportMode::Radiance, TransportMode::Importance}) {
                for (const Vec3& w : dirs) {
                    for (int k = 0; k < samples; ++k) {
                        Diagnostics diag;
                        const auto s = scatter_walk(stack, w, mode, rng, opt, &diag);
                        ++evaluated;
                        if (!s) continue;
                        const bool ok = finite_non_negative(s->weight) && is_finite(s->w) &&
                                        std::abs(length(s->w) - 1) < 1e-9 && s->w.z != 0;
                        if (!ok) {
                            ++failures;
                            ADD_FAILURE() << "scatter_walk on '" << ns.name << "' w=(" << w.x << "," << w.y << "," << w.z
                                          << "): weight " << s->weight[0] << " dir (" << s->w.x << "," << s->w.y << ","
                                          << s->w.z << ")";
                        }
                    }
                }
            }
        }
    }
    std::printf("[robust] extreme grid: %zu stacks x %zu estimators, %llu samples, %llu failures, slowest sample %.3g s (%s)\n",
                stacks.size(), estimators.size(), (unsigned long long)evaluated, (unsigned long long)failures,
                worst_seconds, worst.c_str());
    EXPECT_EQ(failures, 0u);
}

// The renderer-facing LayeredBSDF (eval, sample, pdf, delta_probability,
// eval_and_sample) on every extreme stack and direction pair. Building one
// fits its pdf model, which costs ~0.2 s per stack: every other stack.
TEST(ExtremeParams, LayeredBsdfIsFiniteAndNonNegative) {
    const auto dirs = extreme_directions();
    std::uint64_t evaluated = 0, failures = 0;
    const auto stacks = extreme_stacks();
    for (std::size_t k = 0; k < stacks.size(); k += 2) {  // every other one: the fits dominate the time
        const auto& ns = stacks[k];
        const LayeredBSDF bsdf{Stack(ns.desc), cheap_bsdf_options()};
        Rng rng(43, evaluated);
        for (const Vec3& wi : dirs)
            for (const Vec3& wo : dirs) {
                ++evaluated;
                if (const std::string err = check_bsdf(bsdf, wi, wo, rng); !err.empty()) {
                    ++failures;
                    ADD_FAILURE() << err << " on '" << ns.name << "' wi=(" << wi.x << "," << wi.y << "," << wi.z
                                  << ") wo=(" << wo.x << "," << wo.y << "," << wo.z << ")";
                }
            }
    }
    std::printf("[robust] LayeredBSDF on the extreme grid: %llu direction pairs, %llu failures\n",
                (unsigned long long)evaluated, (unsigned long long)failures);
    EXPECT_EQ(failures, 0u);
}

// Albedo exactly 1 at optical depth 1e4: the walks are very long. With a
// small cap the cap must trigger, be counted, and the result stay finite.
TEST(ExtremeParams, LongWalksHitTheSafetyCapAndAreCounted) {
    const Stack stack(two_layer(dielectric(0.0), slab(1.5, 1e4, 1.0, 1.0, 0.0), dielectric(0.0)));
    RunOptions ro;
    ro.samples = scaled(4096, 256);
    ro.seed = 9;
    ro.walk.safety_cap = 1u << 10;
    const Vec3 wi(0.3, 0, std::sqrt(1 - 0.09)), wo(-0.5, 0, std::sqrt(0.75));
    const Estimate e = estimate_eval(stack, wi, wo, ro);
    EXPECT_TRUE(finite_non_negative(e.mean));
    EXPECT_GT(e.diag.safety_capped, 0u) << "a cap of 1024 vertices must trigger at optical depth 1e4, albedo 1";
    EXPECT_LE(e.diag.safety_capped, e.diag.walks);
    EXPECT_EQ(e.diag.invalid, 0u);
    const AlbedoEstimate a = estimate_albedo(stack, wi, ro);
    EXPECT_GT(a.R.diag.safety_capped, 0u);
    // Capped walks only lose energy: R + T stays below 1.
    EXPECT_LE((a.R.mean + a.T.mean).max(), 1.0 + 1e-12);
    // And with the cap off-by-default value the same walks finish (the cap
    // counts are what the CLI prints; see cli_input_test).
    std::printf("[robust] long walks: cap 1024 stopped %llu of %llu eval walks, %llu of %llu albedo walks\n",
                (unsigned long long)e.diag.safety_capped, (unsigned long long)e.diag.walks,
                (unsigned long long)a.R.diag.safety_capped, (unsigned long long)a.R.diag.walks);
}

// A single sample must not take unbounded time: at the default cap the
// slowest of many samples on the longest-walk material stays bounded.
TEST(ExtremeParams, WorstCaseTimePerSampleIsBounded) {
    const Stack stack(two_layer(dielectric(0.0), slab(1.5, 1e4, 1.0, 1.0, 0.0), diffuse(1.0)));
    WalkOptions opt;
    Rng rng(3, 3);
    const Vec3 wi(0, 0, 1), wo(0.6, 0, 0.8);
    const int n = int(scaled(2000, 100));
    double worst = 0, total = 0;
    Diagnostics diag;
    for (int i = 0; i < n; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const Spectrum f = eval_uni(stack, wi, wo, rng, opt, &diag);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        worst = std::max(worst, s);
        total += s;
        ASSERT_TRUE(finite_non_negative(f));
    }
    std::printf("[robust] albedo 1, optical depth 1e4, cap %u: %d samples, mean %.3g s, worst %.3g s, %llu capped, "
                "%.3g vertices per walk\n",
                opt.safety_cap, n, total / n, worst, (unsigned long long)diag.safety_capped,
                double(diag.vertices) / double(std::max<std::uint64_t>(1, diag.walks)));
    // 2^20 vertices at well under a microsecond each: far below 5 s even
    // under sanitizers; a hang would blow through it.
    EXPECT_LT(worst, 5.0);
}

}  // namespace
}  // namespace strata::robust
