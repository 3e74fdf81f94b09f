// Russian roulette (walk.h): unbiased for either survivor weight, with the
// survival probability and the survivors' throughput each rule promises.
#include <cmath>
#include <initializer_list>

#include <gtest/gtest.h>

#include "strata/walk.h"

namespace strata {
namespace {

TEST(RussianRoulette, LeavesThroughputAboveTheThresholdOrEarlyAlone) {
    Rng rng(5, 1);
    for (double survivor : {kClassicSurvivor, kThresholdSurvivor}) {
        Spectrum beta({0.3, 0.1, 0.05});  // max 0.3 >= 0.25
        EXPECT_TRUE(russian_roulette(beta, 10, rng, survivor));
        EXPECT_EQ(beta, Spectrum({0.3, 0.1, 0.05}));
        Spectrum early({0.01, 0.02, 0.001});
        for (int depth = 0; depth < 4; ++depth) EXPECT_TRUE(russian_roulette(early, depth, rng, survivor));
        EXPECT_EQ(early, Spectrum({0.01, 0.02, 0.001}));
    }
}

// Below the threshold: survivors carry `survivor` in their largest channel
// (the channels keep their ratios), they survive with probability
// max / survivor, and the mean throughput over many trials is the input's.
TEST(RussianRoulette, UnbiasedWithTheSurvivalProbabilityOfEachRule) {
    constexpr int kTrials = 1 << 20;
    for (double survivor : {kClassicSurvivor, kThresholdSurvivor}) {
        for (double m : {0.2, 0.05, 0.001}) {
            const Spectrum beta({m, 0.5 * m, 0.1 * m});
            Rng rng(17, std::uint64_t(1e6 * m) + (survivor == kClassicSurvivor ? 0 : 1));
            double sum = 0, sum2 = 0;
            int survived = 0;
            for (int i = 0; i < kTrials; ++i) {
                Spectrum b = beta;
                if (!russian_roulette(b, 8, rng, survivor)) continue;
                ++survived;
                ASSERT_NEAR(b.max(), survivor, 1e-12 * survivor);
                ASSERT_NEAR(b[1] / b[0], 0.5, 1e-12);
                sum += b[0];
                sum2 += b[0] * b[0];
            }
            const double p = m / survivor;
            const double rate = double(survived) / kTrials;
            EXPECT_NEAR(rate, p, 4 * std::sqrt(p * (1 - p) / kTrials) + 1e-12) << "survivor " << survivor << " m " << m;
            const double mean = sum / kTrials, var = sum2 / kTrials - mean * mean;
            EXPECT_NEAR(mean, m, 4 * std::sqrt(var / kTrials) + 1e-15) << "survivor " << survivor << " m " << m;
        }
    }
}

}  // namespace
}  // namespace strata
