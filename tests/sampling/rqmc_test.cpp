// Randomised quasi-Monte Carlo (strata/qmc.h, docs/rqmc.md): the sequence
// against Sobol's published first points, the net property its scrambles
// must keep, the uniformity that makes an average of its points unbiased,
// the Rng prefix that feeds it to the walk, and estimate_eval's RQMC
// estimates against a closed form and against an independent replicate
// driver, with a standard error that is honest (z-scores over many seeds).
#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reference/diffuse_fresnel.h"
#include "reference/microfacet_reference.h"
#include "strata/material_io.h"
#include "strata/qmc.h"
#include "support/stats.h"

using namespace strata;

namespace {
double fraction(std::uint32_t bits) { return double(bits) / 4294967296.0; }

// Whether points (x, y), 2^m of them, form a (0,m,2)-net: every elementary
// box 2^-a x 2^-(m-a) holds exactly one point.
::testing::AssertionResult is_net(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& p, int m) {
    for (int a = 0; a <= m; ++a) {
        std::set<std::uint64_t> boxes;
        for (const auto& [x, y] : p) {
            const std::uint64_t bx = a == 0 ? 0 : x >> (32 - a), by = a == m ? 0 : y >> (32 - (m - a));
            if (!boxes.insert((bx << 32) | by).second)
                return ::testing::AssertionFailure() << "two points in one box of shape 2^-" << a << " x 2^-" << m - a;
        }
    }
    return ::testing::AssertionSuccess();
}

// The smooth coat over a Lambertian base and its closed form (as in
// closed_form_layered_test.cpp), a stack where eval has variance.
struct ClosedFormCase {
    Stack stack;
    Vec3 wi, wo;
    Spectrum expected;
};
ClosedFormCase smooth_coat_over_lambertian() {
    const double ior = 1.5;
    const Spectrum rho{0.9, 0.5, 0.1};
    const nlohmann::json j = {{"layers",
                               {{{"type", "dielectric"}, {"roughness", 0}},
                                {{"type", "medium"}, {"ior", ior}, {"thickness", 0.3}, {"sigma_t", 0}},
                                {{"type", "diffuse"}, {"reflectance", {rho[0], rho[1], rho[2]}}}}}};
    ClosedFormCase c{Stack(parse_material(j)), direction_from_degrees(30, 0), direction_from_degrees(60, 140), {}};
    const double f_int = ref::diffuse_fresnel_reflectance(ior, 1.0);
    const double Fi = ref::fresnel_dielectric_exact(c.wi.z, 1.0, ior), Fo = ref::fresnel_dielectric_exact(c.wo.z, 1.0, ior);
    for (std::size_t k = 0; k < 3; ++k)
        c.expected[k] = ref::smooth_coat_over_lambertian(rho[k], Fi, Fo, ior, f_int);
    return c;
}

// A coated conductor (the README's M3): RQMC's largest measured gain.
Stack coated_conductor() {
    const nlohmann::json j = {{"layers",
                               {{{"type", "dielectric"}, {"roughness", 0.2}},
                                {{"type", "medium"}, {"ior", 1.5}, {"thickness", 0.1}, {"sigma_t", 1}, {"albedo", 0}},
                                {{"type", "conductor"}, {"roughness", 0.2}, {"eta", {0.2, 0.92, 1.1}},
                                 {"k", {3.9, 2.45, 2.14}}}}}};
    return Stack(parse_material(j));
}
}  // namespace

TEST(Sobol, FirstPointsAreSobolsPublishedOnes) {
    // Sobol's first two dimensions, points 0..7, as Joe and Kuo's generator
    // prints them: it enumerates in Gray-code order, so point i there is
    // point i ^ (i >> 1) here.
    const double dim0[] = {0, 0.5, 0.75, 0.25, 0.375, 0.875, 0.625, 0.125};
    const double dim1[] = {0, 0.5, 0.25, 0.75, 0.375, 0.875, 0.125, 0.625};
    for (std::uint32_t i = 0; i < 8; ++i) {
        EXPECT_EQ(fraction(qmc::sobol_dim0(i ^ (i >> 1))), dim0[i]) << i;
        EXPECT_EQ(fraction(qmc::sobol_dim1(i ^ (i >> 1))), dim1[i]) << i;
    }
    // The whole 32-bit matrix, high index bits included: column j (the point
    // of index 2^j) is row j of Pascal's triangle mod 2, bit k set when
    // C(j, k) is odd, which by Lucas's theorem is when k & j == k; and the
    // points of other indices are XOR sums of the columns (a digital sequence).
    for (std::uint32_t j = 0; j < 32; ++j) {
        std::uint32_t column = 0;
        for (std::uint32_t k = 0; k <= j; ++k)
            if ((k & j) == k) column |= 1u << (31 - k);
        EXPECT_EQ(qmc::sobol_dim1(1u << j), column) << "column " << j;
    }
    Rng rng(17);
    for (int n = 0; n < 1000; ++n) {
        const std::uint32_t a = rng.next_u32(), b = rng.next_u32();
        ASSERT_EQ(qmc::sobol_dim1(a ^ b), qmc::sobol_dim1(a) ^ qmc::sobol_dim1(b)) << a << " " << b;
    }
    // And the van der Corput sequence in natural order: the bits mirrored.
    EXPECT_EQ(fraction(qmc::sobol_dim0(6)), 0.375);
    EXPECT_EQ(fraction(qmc::sobol_dim0(0x80000000u)), std::ldexp(1.0, -32));
}

TEST(Sobol, OwenScrambleIsAPermutationThatKeepsTheLeadingDigits) {
    // A nested scramble permutes each aligned block of 2^k fractions into an
    // aligned block of the same size: checked on all 2^16 16-bit prefixes.
    for (std::uint32_t seed : {0u, 1u, 0xdeadbeefu}) {
        std::vector<bool> seen(1 << 16);
        for (std::uint32_t x = 0; x < (1u << 16); ++x) {
            const std::uint32_t y = qmc::owen_scramble(x << 16, seed) >> 16;
            ASSERT_FALSE(seen[y]) << "not a permutation";
            seen[y] = true;
        }
        // Fractions sharing their top 8 bits still share them after scrambling.
        for (std::uint32_t x = 0; x < 256; ++x)
            EXPECT_EQ(qmc::owen_scramble(x << 24, seed) >> 24, qmc::owen_scramble((x << 24) | 0xabcdefu, seed) >> 24);
    }
}

TEST(Sobol, EveryPairOfEveryRandomisationIsANet) {
    for (std::uint64_t seed : {1ull, 2ull, 0x1234567ull}) {
        const qmc::ScrambledSequence s(seed, qmc::kMaxDims);
        for (std::uint32_t first : {0u, 256u, 1024u}) {  // aligned blocks of 256 points
            std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> pairs(qmc::kMaxDims / 2);
            for (std::uint32_t i = first; i < first + 256; ++i) {
                std::uint32_t bits[qmc::kMaxDims];
                s.point_bits(i, bits);
                for (std::uint32_t k = 0; k < qmc::kMaxDims / 2; ++k) pairs[k].push_back({bits[2 * k], bits[2 * k + 1]});
            }
            for (std::uint32_t k = 0; k < qmc::kMaxDims / 2; ++k)
                EXPECT_TRUE(is_net(pairs[k], 8)) << "seed " << seed << ", pair " << k << ", points from " << first;
        }
    }
}

TEST(Sobol, APointIsUniformAndItsPairsIndependentOverRandomisations) {
    // What unbiasedness needs: one point, over random seeds, is uniform on
    // the cube. Chi-square of 16 cells per dimension and of 4 x 4 cells for
    // dimensions of different pairs (0 and 2, 1 and 31), 4096 seeds each.
    constexpr int kSeeds = 4096;
    for (std::uint32_t index : {0u, 5u, 700u}) {
        std::vector<std::vector<int>> cells(qmc::kMaxDims, std::vector<int>(16)), joint(2, std::vector<int>(16));
        Rng rng(index);
        for (int r = 0; r < kSeeds; ++r) {
            const qmc::ScrambledSequence s(mix64(std::uint64_t(r) + 77), qmc::kMaxDims);
            double u[qmc::kMaxDims];
            s.fill(index, u, rng);
            for (std::uint32_t d = 0; d < qmc::kMaxDims; ++d) {
                ASSERT_GE(u[d], 0.0);
                ASSERT_LT(u[d], 1.0);
                ++cells[d][std::size_t(u[d] * 16)];
            }
            ++joint[0][std::size_t(int(u[0] * 4) * 4 + int(u[2] * 4))];
            ++joint[1][std::size_t(int(u[1] * 4) * 4 + int(u[31] * 4))];
        }
        // 15 degrees of freedom: P(chi2 > 45) ~ 7e-5 (no correction for the 34 tests needed at that level).
        auto chi2 = [&](const std::vector<int>& c) {
            double x = 0;
            for (int n : c) x += (n - kSeeds / 16.0) * (n - kSeeds / 16.0) / (kSeeds / 16.0);
            return x;
        };
        for (std::uint32_t d = 0; d < qmc::kMaxDims; ++d) EXPECT_LT(chi2(cells[d]), 45.0) << "index " << index << " dim " << d;
        for (const auto& c : joint) EXPECT_LT(chi2(c), 45.0) << "index " << index << ": pairs not independent";
    }
}

TEST(RngPrefix, DrawsThePrefixThenResumesTheStream) {
    Rng plain(9, 4), fed(9, 4);
    const double u[3] = {0.25, 0.5, 0.75};
    fed.set_prefix(u, 3);
    EXPECT_EQ(fed.next(), 0.25);
    EXPECT_EQ(fed.next(), 0.5);
    EXPECT_EQ(fed.next(), 0.75);
    for (int i = 0; i < 100; ++i) EXPECT_EQ(fed.next(), plain.next());  // the stream did not move meanwhile
    fed.set_prefix(u, 3);
    fed.seed_stream(1, 2);  // reseeding drops a prefix
    Rng fresh(1, 2);
    EXPECT_EQ(fed.next(), fresh.next());
}

TEST(RqmcEval, MatchesTheClosedFormWithAnHonestStandardError) {
    // 200 seeds of 4096 samples (64 replicates of 64): each estimate's
    // z-score against the closed form. Unbiased means mean z near 0; an
    // honest standard error, mean z^2 near 1 (63/61 for Student's t with 63
    // degrees of freedom). Bounds: 4 of their own standard errors.
    const ClosedFormCase c = smooth_coat_over_lambertian();
    constexpr int kSeeds = 200;
    for (Method m : {Method::Uni, Method::Bdpt}) {
        double sum_z = 0, sum_z2 = 0;
        int n = 0;
        for (int s = 0; s < kSeeds; ++s) {
            RunOptions o = test::fixed_run(4096, 1000 + std::uint64_t(s));
            o.method = m;
            ASSERT_EQ(o.qmc_dims, kDefaultQmcDims);
            const Estimate e = estimate_eval(c.stack, c.wi, c.wo, o);
            for (std::size_t k = 0; k < 3; ++k) {
                const double z = (e.mean[k] - c.expected[k]) / e.stderr_[k];
                sum_z += z;
                sum_z2 += z * z;
                ++n;
            }
        }
        // The three channels of one estimate share their walks: 200 independent
        // values, not 600, enter the bounds.
        const double mean_z = sum_z / n, mean_z2 = sum_z2 / n;
        EXPECT_LT(std::abs(mean_z), 4.0 / std::sqrt(double(kSeeds))) << method_name(m);
        EXPECT_NEAR(mean_z2, 63.0 / 61.0, 4.0 * std::sqrt(2.0 / kSeeds) * 1.2) << method_name(m);
    }
}

TEST(RqmcEval, AgreesWithAnIndependentReplicateDriverAndBeatsIidSampling) {
    // estimate_eval's RQMC against the test harness's own replicate driver
    // (support/stats.h) and against plain Monte Carlo, on the coated
    // conductor, where the measured variance reduction is ~5x (docs/rqmc.md).
    const Stack stack = coated_conductor();
    const Vec3 wi = direction_from_degrees(30, 0), wo = direction_from_degrees(45, 180);
    RunOptions o = test::fixed_run(1 << 16, 31);
    const Estimate rqmc = estimate_eval(stack, wi, wo, o);
    o.qmc_dims = 0;
    const Estimate iid = estimate_eval(stack, wi, wo, o);
    const test::Measured harness = test::rqmc_monte_carlo(1 << 16, 32, kDefaultQmcDims, [&](Rng& rng) {
        return eval_uni(stack, wi, wo, rng);
    });
    EXPECT_TRUE(test::agree(rqmc, iid));
    EXPECT_TRUE(test::agree(rqmc, harness));
    for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_LT(rqmc.stderr_[k], 0.7 * iid.stderr_[k]) << "channel " << k;  // a 2x variance reduction at least
        EXPECT_LT(harness.stderr_[k], 0.7 * iid.stderr_[k]) << "channel " << k;
    }
}

TEST(RqmcEval, FewSamplesAreIidReplicatesAndNoDimsIsPlainMonteCarlo) {
    const ClosedFormCase c = smooth_coat_over_lambertian();
    RunOptions o = test::fixed_run(100, 5);  // under 128 samples: replicates of one point
    const Estimate few = estimate_eval(c.stack, c.wi, c.wo, o);
    EXPECT_EQ(few.samples, 100u);
    EXPECT_TRUE(test::agree(few, c.expected));
    o.samples = 1 << 16;
    o.qmc_dims = 0;
    EXPECT_TRUE(test::agree(estimate_eval(c.stack, c.wi, c.wo, o), c.expected));
    o.qmc_dims = 1000;  // more than kMaxDims: capped, not an overrun
    EXPECT_TRUE(test::agree(estimate_eval(c.stack, c.wi, c.wo, o), c.expected));
}
