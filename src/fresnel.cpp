#include "strata/fresnel.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strata {

double fresnel_dielectric(double cos_i, double eta) {
    cos_i = std::clamp(cos_i, -1.0, 1.0);
    if (cos_i < 0) { eta = 1.0 / eta; cos_i = -cos_i; }
    if (eta == 1.0) return 0.0;
    // With g = eta cos_t = sqrt(eta^2 - 1 + cos_i^2) (g^2 <= 0: total internal
    // reflection), r_par = (eta^2 cos_i - g) / (eta^2 cos_i + g) and r_perp =
    // (cos_i - g) / (cos_i + g): one square root and, summing the two ratios
    // over a common denominator, one division (the walk's hot path: every
    // microfacet event of a dielectric evaluates this).
    const double e2 = eta * eta;
    const double g2 = e2 - 1.0 + cos_i * cos_i;
    if (g2 <= 0) return 1.0;
    const double g = std::sqrt(g2);
    const double a = e2 * cos_i - g, b = e2 * cos_i + g;
    const double c = cos_i - g, d = cos_i + g;
    const double b2 = b * b, d2 = d * d;
    return 0.5 * (a * a * d2 + c * c * b2) / (b2 * d2);
}

double fresnel_conductor(double cos_i, double eta, double k) {
    if (!(eta < std::numeric_limits<double>::infinity())) return 1.0;
    cos_i = std::clamp(std::abs(cos_i), 0.0, 1.0);
    // The complex index n = eta + i k in real arithmetic (the textbook form
    // with a^2 + b^2 = |n^2 - sin^2|): complex division and square roots
    // through libgcc cost several times more, and this is the hot path of
    // every conductor evaluation.
    const double c2 = cos_i * cos_i, s2 = 1.0 - c2;
    const double t0 = eta * eta - k * k - s2;
    const double a2b2 = std::sqrt(t0 * t0 + 4.0 * eta * eta * k * k);
    const double a = std::sqrt(std::max(0.0, 0.5 * (a2b2 + t0)));
    const double t1 = a2b2 + c2, t2 = 2.0 * a * cos_i;
    const double rs = (t1 - t2) / (t1 + t2);
    const double t3 = c2 * a2b2 + s2 * s2, t4 = t2 * s2;
    const double rp = rs * (t3 - t4) / (t3 + t4);
    const double F = 0.5 * (rs + rp);
    return std::isfinite(F) ? std::clamp(F, 0.0, 1.0) : 1.0;
}

Spectrum fresnel_conductor(double cos_i, const Spectrum& eta, const Spectrum& k) {
    Spectrum r;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) r[c] = fresnel_conductor(cos_i, eta[c], k[c]);
    return r;
}

double ior_from_reflectance(double r) {
    r = std::clamp(r, 0.0, 1.0);
    if (r >= 1.0) return std::numeric_limits<double>::infinity();
    const double s = std::sqrt(r);
    return (1.0 + s) / (1.0 - s);
}

ComplexIor conductor_ior_from_artist(double r, double g) {
    r = std::clamp(r, 0.0, 1.0);
    g = std::clamp(g, 0.0, 1.0);
    // At r = 1 both bounds degenerate (n_max = inf, k^2 = 0/0); the limit of
    // every g is a reflectance of 1 at all angles, which eta = inf gives exactly.
    if (r >= 1.0) return {std::numeric_limits<double>::infinity(), 0.0};
    const double n_min = (1.0 - r) / (1.0 + r);
    const double n_max = ior_from_reflectance(r);
    const double n = g * n_min + (1.0 - g) * n_max;
    // Gulbrandsen's k^2 = (r (n+1)^2 - (n-1)^2) / (1 - r), factored (with
    // s = sqrt r, 1 - r = (1 - s)(1 + s) and r (n+1)^2 - (n-1)^2 =
    // (1 - s)(n_max - n)(s (n+1) + n - 1)) so that it has no cancellation:
    // k = 0 exactly at g = 0, where the difference form leaves ~1e-6.
    const double s = std::sqrt(r);
    const double k2 = g * (n_max - n_min) * (s * (n + 1.0) + n - 1.0) / (1.0 + s);
    return {n, std::sqrt(std::max(0.0, k2))};
}

ArtistConductor artist_from_conductor_ior(double eta, double k) {
    if (!(eta < std::numeric_limits<double>::infinity())) return {1.0, 1.0};
    const double r = ((eta - 1) * (eta - 1) + k * k) / ((eta + 1) * (eta + 1) + k * k);
    if (r >= 1.0) return {1.0, 1.0};
    const double n_min = (1.0 - r) / (1.0 + r);
    const double n_max = ior_from_reflectance(r);
    // r = 0 is eta = 1, k = 0, where n_min = n_max: any g; say 1.
    const double g = n_max > n_min ? (n_max - eta) / (n_max - n_min) : 1.0;
    return {r, g};
}

std::optional<Vec3> refract(const Vec3& w, const Vec3& n, double eta) {
    const double cos_i = dot(n, w);
    const double sin2_i = std::max(0.0, 1.0 - cos_i * cos_i);
    const double sin2_t = sin2_i / (eta * eta);
    if (sin2_t >= 1.0) return std::nullopt;
    const double cos_t = std::sqrt(1.0 - sin2_t);
    return -w / eta + n * (cos_i / eta - cos_t);
}

double fresnel_diffuse_reflectance(double eta) {
    // 2 * int_0^1 F(mu) mu dmu by composite Simpson on a fine grid; the
    // integrand has a kink at the critical angle, so use many intervals.
    constexpr int kN = 20000;
    double sum = 0;
    for (int i = 0; i <= kN; ++i) {
        const double mu = double(i) / kN;
        const double w = (i == 0 || i == kN) ? 1 : (i % 2 ? 4 : 2);
        sum += w * fresnel_dielectric(mu, eta) * mu;
    }
    return 2.0 * sum / (3.0 * kN);
}

}  // namespace strata
