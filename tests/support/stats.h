// Statistical assertions for Monte Carlo tests: every comparison is
// |a - b| <= z * sqrt(sigma_a^2 + sigma_b^2) + floor, per channel, where the
// floor is tiny (round-off), never a hand-picked percentage.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

#include <vector>

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include "strata/estimators.h"
#include "strata/qmc.h"
#include "strata/spectrum.h"
#include "support/scale.h"

namespace strata::test {

struct Tolerance {
    double z = 4.0;          ///< allowed number of combined standard errors
    double abs_floor = 1e-12;  ///< absolute round-off floor
    double rel_floor = 1e-6;   ///< round-off floor relative to max(|a|, |b|)
};

/// A value with a per-channel standard error (0 for an exact value).
struct Measured {
    Spectrum mean{0.0}, stderr_{0.0};
    Measured() = default;
    Measured(const Spectrum& m, const Spectrum& s = Spectrum(0.0)) : mean(m), stderr_(s) {}  // NOLINT
    Measured(const Estimate& e) : mean(e.mean), stderr_(e.stderr_) {}                        // NOLINT
};

/// gtest predicate: a and b agree in every channel within the tolerance.
/// The failure message names the channel, both values, sigma and the z-score.
::testing::AssertionResult agree(const Measured& a, const Measured& b, const Tolerance& tol = {});
/// gtest predicate: a <= b within the tolerance (one-sided), per channel.
::testing::AssertionResult at_most(const Measured& a, const Measured& b, const Tolerance& tol = {});
/// Deterministic comparison: |a - b| <= rel * max(|a|, |b|) + abs, per channel.
::testing::AssertionResult close_relative(const Spectrum& a, const Spectrum& b, double rel, double abs = 0);

/// Running mean and standard error per channel (Welford), for tests that
/// drive their own Monte Carlo loops.
class Accumulator {
public:
    void add(const Spectrum& x);
    void add(double x) { add(Spectrum(x)); }
    std::uint64_t count() const { return n_; }
    Spectrum mean() const { return mean_; }
    Spectrum standard_error() const;
    Measured measured() const { return {mean(), standard_error()}; }
    /// Combine with another accumulator (Chan et al.'s pairwise update).
    void merge(const Accumulator& o);

private:
    std::uint64_t n_ = 0;
    Spectrum mean_{0.0}, m2_{0.0};
};

/// Fixed-seed run options (uni method, no depth cap, no progress).
RunOptions fixed_run(std::uint64_t samples, std::uint64_t seed = 12345);
Estimate run_eval(const Stack& stack, const Vec3& wi, const Vec3& wo, std::uint64_t samples,
                  std::uint64_t seed = 12345);
AlbedoEstimate run_albedo(const Stack& stack, const Vec3& wi, std::uint64_t samples, std::uint64_t seed = 12345);

/// Mean and standard error of `samples` draws of sample(rng) -> Spectrum, in
/// parallel chunks with one PCG stream each, merged in chunk order: the
/// result depends on the seed only. For tests that need their own estimator.
template <class SampleFn>
Measured monte_carlo(std::uint64_t samples, std::uint64_t seed, SampleFn sample) {
    constexpr std::uint64_t kChunk = 4096;
    const std::uint64_t chunks = (samples + kChunk - 1) / kChunk;
    std::vector<Accumulator> acc(chunks);
    tbb::parallel_for(std::uint64_t(0), chunks, [&](std::uint64_t c) {
        Rng rng(seed, 0x9e3779b97f4a7c15ULL + c);
        const std::uint64_t n = std::min(kChunk, samples - c * kChunk);
        for (std::uint64_t i = 0; i < n; ++i) acc[c].add(sample(rng));
    });
    Accumulator all;
    for (const Accumulator& a : acc) all.merge(a);
    return all.measured();
}

/// monte_carlo by randomised quasi-Monte Carlo: the first `dims` values each
/// sample draws come from a qmc::ScrambledSequence, a fresh randomisation
/// per replicate of up to 1024 points (at least 64 replicates when there
/// are 128 samples or more; a remainder short of a whole replicate is not
/// drawn), and the standard error is the replicates' means' (docs/rqmc.md).
/// Written apart from estimate_eval's driver, which tests compare with it.
template <class SampleFn>
Measured rqmc_monte_carlo(std::uint64_t samples, std::uint64_t seed, std::uint32_t dims, SampleFn sample) {
    std::uint64_t size = 1;
    while (size < 1024 && size * 128 <= samples) size *= 2;
    const std::uint64_t replicates = std::max<std::uint64_t>(1, samples / size);
    std::vector<Spectrum> means(replicates);
    tbb::parallel_for(std::uint64_t(0), replicates, [&](std::uint64_t r) {
        Rng rng(seed, 0x7e57c0deULL + r);
        const qmc::ScrambledSequence sequence(mix64(seed + 0x9e3779b97f4a7c15ULL * (r + 1)), dims);
        double u[qmc::kMaxDims];
        Spectrum sum(0.0);
        for (std::uint64_t i = 0; i < size; ++i) {
            sequence.fill(std::uint32_t(i), u, rng);
            rng.set_prefix(u, sequence.dims());
            sum += sample(rng);
            rng.set_prefix(nullptr, 0);
        }
        means[r] = sum / double(size);
    });
    Accumulator all;
    for (const Spectrum& m : means) all.add(m);
    return all.measured();
}

/// Readable rendering of a spectrum for messages.
std::string to_string(const Spectrum& s);

}  // namespace strata::test
