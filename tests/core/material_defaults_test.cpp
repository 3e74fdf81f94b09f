// Documented defaults of the material file, per channel. Regression: a
// brace-initialised `Spectrum albedo{1.0}` used to mean [1, 0, 0], so a
// medium without an "albedo" key absorbed everything in green and blue.
#include <gtest/gtest.h>

#include "strata/estimators.h"
#include "support/stacks.h"
#include "support/stats.h"

using namespace strata;

TEST(MaterialDefaults, SingleValueBraceInitIsGrey) {
    constexpr Spectrum s{0.25};
    EXPECT_EQ(s, Spectrum(0.25));
}

TEST(MaterialDefaults, MediumWithoutAlbedoDoesNotAbsorb) {
    const Stack stack = test::stack_from_json(R"({"layers": [
        {"type": "dielectric"}, {"type": "medium", "ior": 1.3, "thickness": 1, "sigma_t": 2.0}, {"type": "dielectric"}]})");
    EXPECT_EQ(stack.slab(0).albedo, Spectrum(1.0));
    // Grey, smooth, non-absorbing: every walk leaves with weight exactly 1.
    const AlbedoEstimate a = test::run_albedo(stack, direction_from_degrees(20, 0), 1 << 14, 5);
    EXPECT_TRUE(test::agree(test::Measured(a.R.mean + a.T.mean, a.R.stderr_ + a.T.stderr_), Spectrum(1.0)));
}
