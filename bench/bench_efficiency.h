// Efficiency of an estimator on a stack at one direction pair, shared by the
// benchmarks that compare estimators (bench_bdpt.cpp) and microsurface models
// (bench_microsurface.cpp): counters "rel_var" (relative variance of one
// sample: mean over channels of var / mean^2), "us_per_sample" (CPU time of
// this thread per sample), "efficiency" = 1 / (rel_var x seconds per sample)
// and "mean" (the estimate, averaged over channels). efficiency_rqmc: the
// same counters for estimate_eval with RQMC (docs/rqmc.md), from the
// replicates' standard error.
#pragma once

#include <benchmark/benchmark.h>

#include <ctime>

#include <tbb/task_arena.h>

#include "strata/estimators.h"

namespace strata_bench {

/// The counters from a mean, a per-sample variance and CPU seconds per sample.
inline void report(benchmark::State& state, const strata::Spectrum& mean, const strata::Spectrum& var,
                   double seconds_per_sample) {
    double rel = 0;
    for (std::size_t c = 0; c < strata::Spectrum::size(); ++c) rel += var[c] / (mean[c] * mean[c]);
    rel /= double(strata::Spectrum::size());
    state.counters["rel_var"] = rel;
    state.counters["us_per_sample"] = 1e6 * seconds_per_sample;
    state.counters["efficiency"] = 1.0 / (rel * seconds_per_sample);
    state.counters["mean"] = mean.average();
}

inline void efficiency(benchmark::State& state, const strata::StackDesc& desc, strata::Method m,
                       const strata::Vec3& wi, const strata::Vec3& wo) {
    using strata::Spectrum;
    const strata::Stack stack(desc);
    strata::Rng rng(11);
    double n = 0;
    Spectrum mean(0.0), m2(0.0);
    // CPU time of this thread: the shared VM's other load does not count.
    const std::clock_t t0 = std::clock();
    for (auto _ : state) {
        const Spectrum x = strata::eval_sample(m, stack, wi, wo, rng);
        n += 1;
        const Spectrum delta = x - mean;
        mean += delta / n;
        m2 += delta * (x - mean);
    }
    const double secs = double(std::clock() - t0) / CLOCKS_PER_SEC;
    report(state, mean, m2 / (n - 1), secs / n);
}

/// The counters of efficiency() for estimate_eval's randomised QMC: each
/// iteration is one estimate of `samples` samples (replicates of 1024
/// points) on one thread, from a fresh seed; rel_var is the effective
/// per-sample relative variance, samples x stderr^2 / mean^2, pooled over
/// the iterations.
inline void efficiency_rqmc(benchmark::State& state, const strata::StackDesc& desc, strata::Method m,
                            const strata::Vec3& wi, const strata::Vec3& wo, std::uint64_t samples) {
    using strata::Spectrum;
    const strata::Stack stack(desc);
    strata::RunOptions opt;
    opt.samples = samples;
    opt.method = m;
    tbb::task_arena one_thread(1);
    double n = 0;
    Spectrum mean(0.0), var(0.0);
    const std::clock_t t0 = std::clock();
    for (auto _ : state) {
        opt.seed = 101 + std::uint64_t(n);
        strata::Estimate e;
        one_thread.execute([&] { e = strata::estimate_eval(stack, wi, wo, opt); });
        n += 1;
        mean += e.mean;
        var += e.stderr_ * e.stderr_ * double(e.samples);
    }
    const double secs = double(std::clock() - t0) / CLOCKS_PER_SEC;
    report(state, mean / n, var / n, secs / (n * double(samples)));
}

/// What a benchmark measures: an estimator per sample (i.i.d., eval_sample),
/// or by estimate_eval's RQMC, or `auto` (choose_method's pick for the
/// stack, made before the timed loop; the counter "auto_bdpt" says which).
/// AutoRqmc is what `strata eval` runs by default.
enum class Pick { Uni, Bdpt, Auto, UniRqmc, BdptRqmc, AutoRqmc };

inline void measure(benchmark::State& state, const strata::StackDesc& desc, Pick pick, const strata::Vec3& wi,
                    const strata::Vec3& wo) {
    using strata::Method;
    const bool rqmc = pick == Pick::UniRqmc || pick == Pick::BdptRqmc || pick == Pick::AutoRqmc;
    Method m = pick == Pick::Uni || pick == Pick::UniRqmc ? Method::Uni : Method::Bdpt;
    if (pick == Pick::Auto || pick == Pick::AutoRqmc) {
        m = strata::choose_method(strata::Stack(desc)).method;
        state.counters["auto_bdpt"] = m == Method::Bdpt ? 1 : 0;
    }
    if (rqmc) efficiency_rqmc(state, desc, m, wi, wo, 1 << 16);
    else efficiency(state, desc, m, wi, wo);
}

}  // namespace strata_bench
