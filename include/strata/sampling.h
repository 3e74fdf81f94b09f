// Warping functions from [0,1)^2 to directions, with their densities.
#pragma once

#include <algorithm>
#include <cmath>

#include "strata/constants.h"
#include "strata/vector.h"

namespace strata {

inline double safe_sqrt(double x) { return std::sqrt(std::max(0.0, x)); }

struct CosSin {
    double c, s;
};
/// (cos 2 pi t, sin 2 pi t) to within a few ulp, for |t| < 2^30. Sampling
/// calls it once per vertex, where a general sincos (argument reduction for
/// any angle) was ~10% of a walk: here the reduction is in turns (exact for
/// t in [0, 1)), and Taylor series to x^15 / x^16 are accurate to 1e-16 on
/// [-pi/4, pi/4].
inline CosSin cos_sin_turns(double t) {
    double frac = t - double(int(t));
    if (frac < 0) frac += 1.0;
    const double q4 = 4.0 * frac;       // quarter turns, [0, 4]
    const int q = int(q4 + 0.5);        // nearest quarter
    const double x = (q4 - double(q)) * (kPi / 2);  // |x| <= pi/4
    const double x2 = x * x;
    double sp = -1.0 / 1307674368000.0;  // -1/15!
    sp = sp * x2 + 1.0 / 6227020800.0;
    sp = sp * x2 - 1.0 / 39916800.0;
    sp = sp * x2 + 1.0 / 362880.0;
    sp = sp * x2 - 1.0 / 5040.0;
    sp = sp * x2 + 1.0 / 120.0;
    sp = sp * x2 - 1.0 / 6.0;
    const double sn = x + x * x2 * sp;
    double cp = 1.0 / 20922789888000.0;  // 1/16!
    cp = cp * x2 - 1.0 / 87178291200.0;
    cp = cp * x2 + 1.0 / 479001600.0;
    cp = cp * x2 - 1.0 / 3628800.0;
    cp = cp * x2 + 1.0 / 40320.0;
    cp = cp * x2 - 1.0 / 720.0;
    cp = cp * x2 + 1.0 / 24.0;
    cp = cp * x2 - 0.5;
    const double cs = 1.0 + x2 * cp;
    switch (q & 3) {
        case 0: return {cs, sn};
        case 1: return {-sn, cs};
        case 2: return {-cs, -sn};
        default: return {sn, -cs};
    }
}

inline Vec3 sample_cosine_hemisphere(double u1, double u2) {
    // Concentric disk mapping (Shirley-Chiu), then lift to the hemisphere.
    const double a = 2 * u1 - 1, b = 2 * u2 - 1;
    double r = 0, phi = 0;
    if (a == 0 && b == 0) return {0, 0, 1};
    // phi in turns: (pi / 4) (b / a), or pi / 2 - (pi / 4) (a / b).
    if (a * a > b * b) { r = a; phi = 0.125 * (b / a); }
    else { r = b; phi = 0.25 - 0.125 * (a / b); }
    const CosSin cs = cos_sin_turns(phi);
    const double x = r * cs.c, y = r * cs.s;
    return {x, y, safe_sqrt(1 - x * x - y * y)};
}
inline double cosine_hemisphere_pdf(double cos_theta) { return std::max(0.0, cos_theta) * kInvPi; }

inline Vec3 sample_uniform_sphere(double u1, double u2) {
    const double z = 1 - 2 * u1;
    const double r = safe_sqrt(1 - z * z);
    const CosSin cs = cos_sin_turns(u2);
    return {r * cs.c, r * cs.s, z};
}
inline constexpr double uniform_sphere_pdf() { return kInv4Pi; }

/// Inverse error function: rational initial guess refined by Newton steps.
double erf_inv(double x);

}  // namespace strata
