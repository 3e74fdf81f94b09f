// A renderer's use (issue 6): many threads calling eval / sample / pdf on
// one shared Stack and LayeredBSDF, each with its own Rng. Results must be
// bit-identical to a single-threaded run with the same per-thread seeds.
// Plain std::threads, so that ThreadSanitizer (scripts/ci-sanitizers) sees
// every synchronisation: TBB's own is in an uninstrumented library.
#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <cstring>
#include <thread>
#include <vector>

#include "robustness/random_stacks.h"
#include "robustness/robust_common.h"
#include "strata/bsdf.h"

namespace strata::robust {
namespace {

// Everything one thread computes, folded into a checksum of raw bits.
std::vector<double> work(const Stack& stack, const LayeredBSDF& bsdf, std::uint64_t seed, int n) {
    std::vector<double> out;
    Rng rng(seed, 77);
    RngSource dirs(seed);
    const auto estimators = eval_estimators();
    for (int i = 0; i < n; ++i) {
        const Vec3 wi = wild_direction(dirs), wo = wild_direction(dirs);
        for (const auto& est : estimators) {
            const Spectrum f = est.eval(stack, wi, wo, rng, {}, nullptr);
            out.insert(out.end(), f.begin(), f.end());
        }
        const Spectrum fb = bsdf.eval(wi, wo, rng);
        out.insert(out.end(), fb.begin(), fb.end());
        out.push_back(bsdf.pdf(wo, wi));
        if (const auto s = bsdf.sample(wo, rng)) {
            out.push_back(s->wi.z);
            out.push_back(s->weight[0]);
            out.push_back(s->pdf);
        }
        // The renderer-shaped calls (issue 12): sample values given, albedo, eval_and_sample.
        const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
        if (const auto s = bsdf.sample(wo, uc, u1, u2)) {
            out.push_back(s->wi.x);
            out.push_back(s->weight[1]);
            out.push_back(double(unsigned(s->flags)));
            out.push_back(s->eta);
        }
        const PdfModel::Albedo a = bsdf.albedo(wo);
        out.push_back(a.R[0]);
        out.push_back(a.T[2]);
        const auto both = bsdf.eval_and_sample(wi, wo, rng);
        out.push_back(both.f[0]);
        if (both.sample) out.push_back(both.sample->wi.y);
        // Importance mode (light tracing).
        out.push_back(bsdf.eval(wi, wo, rng, TransportMode::Importance)[1]);
        if (const auto s = bsdf.sample(wo, rng, TransportMode::Importance)) out.push_back(s->weight[2]);
        if (const auto s = bsdf.sample(wo, uc, u1, u2, TransportMode::Importance)) out.push_back(s->weight[0]);
    }
    return out;
}

TEST(Concurrency, SharedBsdfAcrossThreadsIsDeterministic) {
    RngSource src(2718);
    StackLimits lim;
    lim.p_many = 0;
    const int n = int(scaled(400, 40));
    for (int k = 0; k < 3; ++k) {
        const Stack stack(wild_stack(src, lim));
        std::optional<LayeredBSDF> bsdf;
        tbb::task_arena one(1);  // the pdf fit's parallel_for on one thread: TBB stays out of TSan's view
        // The same for albedo()'s table, built on its first call (std::call_once:
        // the threads below read it through call_once's synchronisation).
        one.execute([&] {
            bsdf.emplace(stack, cheap_bsdf_options());
            (void)bsdf->albedo(Vec3(0, 0, 1));
        });
        constexpr int kThreads = 4;
        std::vector<std::vector<double>> serial(kThreads), parallel(kThreads);
        for (int t = 0; t < kThreads; ++t) serial[t] = work(stack, *bsdf, 100 + t, n);
        std::vector<std::thread> threads;
        for (int t = 0; t < kThreads; ++t)
            threads.emplace_back([&, t] { parallel[t] = work(stack, *bsdf, 100 + t, n); });
        for (auto& th : threads) th.join();
        for (int t = 0; t < kThreads; ++t) {
            ASSERT_EQ(serial[t].size(), parallel[t].size()) << "stack " << k << " thread " << t;
            EXPECT_EQ(std::memcmp(serial[t].data(), parallel[t].data(), serial[t].size() * sizeof(double)), 0)
                << "stack " << k << " thread " << t << ": results depend on other threads";
        }
    }
}

}  // namespace
}  // namespace strata::robust
