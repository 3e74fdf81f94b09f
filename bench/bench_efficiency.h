// Efficiency of an estimator on a stack at one direction pair, shared by the
// benchmarks that compare estimators (bench_bdpt.cpp) and microsurface models
// (bench_microsurface.cpp): counters "rel_var" (relative variance of one
// sample: mean over channels of var / mean^2), "us_per_sample" (CPU time of
// this thread per sample), "efficiency" = 1 / (rel_var x seconds per sample)
// and "mean" (the estimate, averaged over channels).
#pragma once

#include <benchmark/benchmark.h>

#include <ctime>

#include "strata/estimators.h"

namespace strata_bench {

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
    double rel = 0;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) rel += m2[c] / (n - 1) / (mean[c] * mean[c]);
    rel /= double(Spectrum::size());
    state.counters["rel_var"] = rel;
    state.counters["us_per_sample"] = 1e6 * secs / n;
    state.counters["efficiency"] = 1.0 / (rel * secs / n);
    state.counters["mean"] = mean.average();
}

}  // namespace strata_bench
