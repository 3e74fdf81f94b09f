#include "strata/sampling.h"

#include <limits>

namespace strata {

double erf_inv(double y) {
    if (y <= -1) return -std::numeric_limits<double>::infinity();
    if (y >= 1) return std::numeric_limits<double>::infinity();
    // Initial guess from Giles' single-precision approximation, then Newton
    // steps on erf(x) - y, which converge quadratically to double precision.
    const double w = -std::log((1.0 - y) * (1.0 + y));
    double x;
    if (w < 5.0) {
        const double t = w - 2.5;
        double p = 2.81022636e-08;
        p = 3.43273939e-07 + p * t;
        p = -3.5233877e-06 + p * t;
        p = -4.39150654e-06 + p * t;
        p = 0.00021858087 + p * t;
        p = -0.00125372503 + p * t;
        p = -0.00417768164 + p * t;
        p = 0.246640727 + p * t;
        p = 1.50140941 + p * t;
        x = p * y;
    } else {
        const double t = std::sqrt(w) - 3.0;
        double p = -0.000200214257;
        p = 0.000100950558 + p * t;
        p = 0.00134934322 + p * t;
        p = -0.00367342844 + p * t;
        p = 0.00573950773 + p * t;
        p = -0.0076224613 + p * t;
        p = 0.00943887047 + p * t;
        p = 1.00167406 + p * t;
        p = 2.83297682 + p * t;
        x = p * y;
    }
    constexpr double k2OverSqrtPi = 1.1283791670955126;
    for (int i = 0; i < 2; ++i) {
        const double err = std::erf(x) - y;
        x -= err / (k2OverSqrtPi * std::exp(-x * x));
    }
    return x;
}

}  // namespace strata
