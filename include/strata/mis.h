// Multiple importance sampling heuristics.
#pragma once

#include <cmath>

namespace strata {

/// Power heuristic (beta = 2) weight of a strategy with density a against one with density b.
inline double power_heuristic(double a, double b) {
    if (std::isinf(a)) return 1.0;
    const double a2 = a * a, b2 = b * b;
    if (a2 + b2 == 0) return 0.0;
    return a2 / (a2 + b2);
}

}  // namespace strata
