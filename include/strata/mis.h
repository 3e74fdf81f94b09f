// Multiple importance sampling heuristics.
#pragma once

#include <cmath>

namespace strata {

/// Power heuristic (beta = 2) weight of a strategy with density a against one with density b.
inline double power_heuristic(double a, double b) {
    // Written as a ratio: a^2 overflows to inf for a > 1e154 (a narrow lobe
    // seen at a grazing angle), and inf / inf would be NaN.
    if (std::isinf(a)) return 1.0;
    if (!(a > 0)) return 0.0;
    const double r = b / a;
    return 1.0 / (1.0 + r * r);
}

}  // namespace strata
