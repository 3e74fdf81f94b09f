// STRATA_TEST_SCALE (default 1): the factor by which the tests that honour it
// multiply their sample counts. The sanitizer stage sets 0.05: there a
// statistical test still checks agreement within its own standard error, and
// skips the checks of its power (how small that error is), which the normal
// stage makes. No gtest here: the fuzzers share robust_common.h.
#pragma once

#include <cstdint>
#include <cstdlib>

namespace strata::test {

inline double test_scale() {
    const char* s = std::getenv("STRATA_TEST_SCALE");
    if (!s) return 1.0;
    const double v = std::atof(s);
    return v > 0 && v <= 1000 ? v : 1.0;
}
/// n times test_scale(), at least `at_least`.
inline std::uint64_t scaled(std::uint64_t n, std::uint64_t at_least = 1) {
    const auto v = std::uint64_t(double(n) * test_scale());
    return v < at_least ? at_least : v;
}
/// Whether the tests run at their full sample counts (the power checks).
inline bool full_scale() { return test_scale() >= 1.0; }

}  // namespace strata::test
