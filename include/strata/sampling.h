// Warping functions from [0,1)^2 to directions, with their densities.
#pragma once

#include <algorithm>
#include <cmath>

#include "strata/constants.h"
#include "strata/vector.h"

namespace strata {

inline double safe_sqrt(double x) { return std::sqrt(std::max(0.0, x)); }

inline Vec3 sample_cosine_hemisphere(double u1, double u2) {
    // Concentric disk mapping (Shirley-Chiu), then lift to the hemisphere.
    const double a = 2 * u1 - 1, b = 2 * u2 - 1;
    double r = 0, phi = 0;
    if (a == 0 && b == 0) return {0, 0, 1};
    if (a * a > b * b) { r = a; phi = (kPi / 4) * (b / a); }
    else { r = b; phi = kPi / 2 - (kPi / 4) * (a / b); }
    const double x = r * std::cos(phi), y = r * std::sin(phi);
    return {x, y, safe_sqrt(1 - x * x - y * y)};
}
inline double cosine_hemisphere_pdf(double cos_theta) { return std::max(0.0, cos_theta) * kInvPi; }

inline Vec3 sample_uniform_sphere(double u1, double u2) {
    const double z = 1 - 2 * u1;
    const double r = safe_sqrt(1 - z * z);
    const double phi = kTwoPi * u2;
    return {r * std::cos(phi), r * std::sin(phi), z};
}
inline constexpr double uniform_sphere_pdf() { return kInv4Pi; }

/// Inverse error function: rational initial guess refined by Newton steps.
double erf_inv(double x);

}  // namespace strata
