// Property tests over random stacks (issue 6): finite, non-negative eval on
// >= 10^5 random stacks and direction pairs; R + T <= 1; reciprocity; and
// determinism with the seed, also across thread counts.
#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "robustness/random_stacks.h"
#include "robustness/robust_common.h"
#include "strata/estimators.h"
#include "strata/stack.h"

namespace strata::robust {
namespace {

bool achromatic_media(const StackDesc& d) {
    for (const Slab& s : d.slabs)
        if (!(s.sigma_t[0] == s.sigma_t[1] && s.sigma_t[1] == s.sigma_t[2])) return false;
    return true;
}

bool bit_identical(const Spectrum& a, const Spectrum& b) { return std::memcmp(&a, &b, sizeof(Spectrum)) == 0; }

// The core property: 10^5 random stacks, one random direction pair each
// (grazing, horizontal and below-horizon directions included), one sample
// per estimator, plus one BSDF-sampling walk and one albedo walk.
TEST(Property, RandomStacksGiveFiniteNonNegativeValues) {
    const std::uint64_t n_stacks = scaled(100000, 2000);
    const auto estimators = eval_estimators();
    RngSource src(20240601);
    WalkOptions opt;
    std::uint64_t pairs = 0, samples = 0, failures = 0, bound_checked = 0, capped = 0, bsdf_checked = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::uint64_t i = 0; i < n_stacks; ++i) {
        const StackDesc desc = wild_stack(src);
        const Stack stack(desc);
        const Vec3 wi = wild_direction(src), wo = wild_direction(src);
        ++pairs;
        Rng rng(i, 11);
        auto fail = [&](const std::string& what, const Spectrum& v) {
            if (++failures <= 10)
                ADD_FAILURE() << what << " on stack #" << i << " wi=(" << wi.x << "," << wi.y << "," << wi.z << ") wo=("
                              << wo.x << "," << wo.y << "," << wo.z << "): " << v[0] << " " << v[1] << " " << v[2]
                              << "\n" << describe(desc);
        };
        Diagnostics diag;
        // The unidirectional estimators on every stack, the bidirectional ones
        // (quadratic in path length) on every 4th, to keep the test fast.
        for (std::size_t e = 0; e < estimators.size(); ++e) {
            if (e >= 2 && i % 4 != 0) continue;
            const Spectrum f = estimators[e].eval(stack, wi, wo, rng, opt, &diag);
            ++samples;
            if (!finite_non_negative(f)) fail(estimators[e].name, f);
        }
        // Importance-mode walks (light leaving wi): in achromatic media every
        // vertex's weight f |cos| / p is at most 1 (G / G1, F / F, albedo,
        // Russian roulette rescales to max 1), so each walk carries <= 1.
        for (TransportMode mode : {TransportMode::Radiance, TransportMode::Importance}) {
            const auto s = scatter_walk(stack, mode == TransportMode::Radiance ? wo : wi, mode, rng, opt, &diag);
            ++samples;
            if (!s) continue;
            if (!finite_non_negative(s->weight) || !is_finite(s->w) || s->w.z == 0) fail("scatter_walk", s->weight);
            if (mode == TransportMode::Importance && achromatic_media(desc)) {
                ++bound_checked;
                if (s->weight.max() > 1.0 + 1e-9) fail("importance walk weight > 1", s->weight);
            }
        }
        if (diag.invalid) fail("invalid samples counted", Spectrum(double(diag.invalid)));
        // The renderer-facing API. Its construction fits a pdf model, with a
        // fixed cost of some 10^4-10^5 interface samples whatever the
        // options, so every 100th stack.
        if (i % 100 == 0) {
            const LayeredBSDF bsdf(stack, cheap_bsdf_options());
            ++bsdf_checked;
            if (const std::string err = check_bsdf(bsdf, wi, wo, rng); !err.empty()) fail(err, Spectrum(0.0));
        }
        capped += diag.safety_capped;
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[robust] property: %llu random stacks, %llu direction pairs, %llu samples (%zu eval estimators, "
                "bidirectional ones on every 4th stack, + 2 walks), %llu LayeredBSDF checks, %llu energy-bound checks, %llu safety-capped, %llu failures, %.2f s\n",
                (unsigned long long)n_stacks, (unsigned long long)pairs, (unsigned long long)samples, estimators.size(),
                (unsigned long long)bsdf_checked, (unsigned long long)bound_checked, (unsigned long long)capped, (unsigned long long)failures, secs);
    EXPECT_EQ(failures, 0u);
}

// R + T <= 1 within error, per channel, on fewer stacks with more samples.
TEST(Property, ReflectedPlusTransmittedAtMostOne) {
    const std::uint64_t n_stacks = scaled(200, 20);
    RngSource src(777);
    StackLimits lim;
    lim.p_many = 0.0;
    std::uint64_t failures = 0;
    double worst_z = -1e300;
    for (std::uint64_t i = 0; i < n_stacks; ++i) {
        const StackDesc desc = wild_stack(src, lim);
        const Stack stack(desc);
        Vec3 wi = wild_direction(src);
        if (wi.z == 0) wi = {0, 0, 1};
        RunOptions ro;
        ro.samples = scaled(4000, 500);
        ro.seed = 1000 + i;
        const AlbedoEstimate a = estimate_albedo(stack, wi, ro);
        for (std::size_t c = 0; c < Spectrum::size(); ++c) {
            const double sum = a.R.mean[c] + a.T.mean[c];
            // R and T come from the same walks: the sum's error is at most the sum of errors.
            const double sigma = a.R.stderr_[c] + a.T.stderr_[c];
            if (sigma > 0) worst_z = std::max(worst_z, (sum - 1.0) / sigma);
            if (!(std::isfinite(sum) && sum <= 1.0 + 4.0 * sigma + 1e-9)) {
                if (++failures <= 5)
                    ADD_FAILURE() << "stack #" << i << " channel " << c << ": R + T = " << sum << " +- " << sigma << "\n"
                                  << describe(desc);
            }
        }
    }
    std::printf("[robust] R+T<=1: %llu stacks, largest (R+T-1)/sigma = %.2f, %llu failures\n",
                (unsigned long long)n_stacks, worst_z, (unsigned long long)failures);
    EXPECT_EQ(failures, 0u);
}

// Reciprocity: f(wi, wo) = f(wo, wi) for reflection, and for transmission
// when both exteriors have the same IOR. Tamer stacks (no extreme values,
// roughness >= 0.05) keep the variance finite enough for a 4-sigma
// comparison: a walk entering through a rough interface and leaving through
// a very narrow lobe is unbiased but heavy-tailed (fireflies), and its
// sample variance then underestimates the true error.
TEST(Property, ReciprocityWithinError) {
    const std::uint64_t n_stacks = scaled(30, 6);
    RngSource src(4242);
    StackLimits lim;
    lim.p_many = 0.0;
    lim.p_extreme = 0.0;
    lim.max_interfaces = 4;
    lim.equal_exteriors = true;
    lim.min_alpha = 0.05;
    std::uint64_t failures = 0, compared = 0;
    for (const auto& est : eval_estimators()) {
        // The importance walk mirrors eval_uni (compared in core tests); the
        // naive bdpt is bdpt's O(n^3) oracle, with the same weights.
        if (est.name == "walk-importance" || est.name == "bdpt-naive") continue;
        for (std::uint64_t i = 0; i < n_stacks; ++i) {
            const StackDesc desc = wild_stack(src, lim);
            const Stack stack(desc);
            // Moderate angles (|cos| >= 0.2): grazing values are tiny and noisy.
            auto dir = [&](int side) {
                Vec3 w = wild_direction(src, side);
                if (std::abs(w.z) < 0.2) w = normalize(Vec3(w.x, w.y, side * 0.5));
                return w;
            };
            const bool transmit = stack.transmissive() && src.next() < 0.5;
            const Vec3 wi = dir(1), wo = dir(transmit ? -1 : 1);
            const std::uint64_t n = scaled(10000, 1000);
            auto run = [&](const Vec3& a, const Vec3& b, std::uint64_t seed) {
                Accum acc;
                Rng rng(seed, 5);
                Diagnostics diag;
                for (std::uint64_t k = 0; k < n; ++k) acc.add(est.eval(stack, a, b, rng, {}, &diag));
                return acc;
            };
            const Accum fwd = run(wi, wo, 2 * i + 1), bwd = run(wo, wi, 2 * i + 2);
            ++compared;
            for (std::size_t c = 0; c < Spectrum::size(); ++c) {
                const double d = fwd.mean(c) - bwd.mean(c);
                const double sigma = std::hypot(fwd.stderr_(c), bwd.stderr_(c));
                const double tol = 4.0 * sigma + 1e-9 * std::max(fwd.mean(c), bwd.mean(c)) + 1e-12;
                if (!(std::abs(d) <= tol) && ++failures <= 5)
                    ADD_FAILURE() << est.name << " stack #" << i << (transmit ? " (T)" : " (R)") << " channel " << c
                                  << ": f(wi,wo) = " << fwd.mean(c) << " +- " << fwd.stderr_(c)
                                  << ", f(wo,wi) = " << bwd.mean(c) << " +- " << bwd.stderr_(c) << ", z = " << d / sigma
                                  << "\n" << describe(desc);
            }
        }
    }
    std::printf("[robust] reciprocity: %llu stack/pair comparisons, %llu failures\n", (unsigned long long)compared,
                (unsigned long long)failures);
    EXPECT_EQ(failures, 0u);
}

// Same seed, same bits: per sample, and for the parallel drivers across
// thread counts (1, 2 and all worker threads).
TEST(Property, DeterministicWithTheSeed) {
    RngSource src(99);
    const std::uint64_t n_stacks = scaled(500, 100);
    for (std::uint64_t i = 0; i < n_stacks; ++i) {
        const Stack stack(wild_stack(src));
        const Vec3 wi = wild_direction(src), wo = wild_direction(src);
        for (const auto& est : eval_estimators()) {
            Rng a(i, 1), b(i, 1);
            const Spectrum fa = est.eval(stack, wi, wo, a, {}, nullptr);
            const Spectrum fb = est.eval(stack, wi, wo, b, {}, nullptr);
            ASSERT_TRUE(bit_identical(fa, fb)) << est.name << " stack #" << i;
        }
    }
    RngSource src2(5);
    StackLimits lim;
    lim.p_many = 0;
    for (int i = 0; i < 6; ++i) {
        const Stack stack(wild_stack(src2, lim));
        Vec3 wi = wild_direction(src2, 1), wo = wild_direction(src2);
        RunOptions ro;
        ro.samples = 20000;  // 20 chunks: enough for the threads to interleave
        ro.seed = 31 + i;
        for (const char* name : {"uni", "bdpt"}) {
            const auto m = parse_method(name);
            if (!m) continue;
            ro.method = *m;
            Estimate ref;
            AlbedoEstimate aref;
            bool first = true;
            for (int threads : {1, 2, tbb::this_task_arena::max_concurrency()}) {
                tbb::task_arena arena(threads);
                Estimate e;
                AlbedoEstimate a;
                arena.execute([&] {
                    e = estimate_eval(stack, wi, wo, ro);
                    a = estimate_albedo(stack, wi, ro);
                });
                if (first) { ref = e; aref = a; first = false; continue; }
                EXPECT_TRUE(bit_identical(e.mean, ref.mean) && bit_identical(e.stderr_, ref.stderr_))
                    << name << " stack " << i << " with " << threads << " threads";
                EXPECT_TRUE(bit_identical(a.R.mean, aref.R.mean) && bit_identical(a.T.mean, aref.T.mean))
                    << "albedo, stack " << i << " with " << threads << " threads";
                EXPECT_EQ(e.diag.vertices, ref.diag.vertices);
            }
        }
    }
}

}  // namespace
}  // namespace strata::robust
