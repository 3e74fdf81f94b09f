#include "strata/microfacet.h"

#include <algorithm>
#include <cmath>

#include "strata/constants.h"
#include "strata/sampling.h"

namespace strata {

namespace {
constexpr double kSqrtPi = 1.7724538509055160;

// Sample the x slope of the standard (alpha = 1) Beckmann distribution of
// visible normals for a direction at angle theta from the normal, seen in
// the x-z plane: density proportional to exp(-x^2) (cos - x sin) for
// x < cot(theta). Inverts its closed-form CDF by safeguarded Newton steps.
// Valid for theta in (0, pi): beyond pi / 2 (cos_t < 0) only slopes below a
// negative cot are visible.
double sample_beckmann_slope_x(double cos_t, double sin_t, double u) {
    if (sin_t < 1e-9) return erf_inv(2 * u - 1);
    const double cot = cos_t / sin_t;
    // exp(-x^2) underflows below -26: the visible slopes then crowd just under
    // cot, whose projected area is below 1e-290 (a ray meets it never in practice).
    if (cot < -26) return cot - 1e-3;
    auto cdf = [&](double x) { return cos_t * 0.5 * kSqrtPi * (1 + std::erf(x)) + 0.5 * sin_t * std::exp(-x * x); };
    const double target = u * cdf(cot);
    double lo = std::min(-8.0, cot - 8.0), hi = std::min(cot, 8.0);
    double x = std::clamp(erf_inv(2 * u - 1), lo, hi);
    for (int it = 0; it < 60; ++it) {
        const double c = cdf(x) - target;
        if (c > 0) hi = x; else lo = x;
        const double dens = std::exp(-x * x) * (cos_t - x * sin_t);
        double next = dens > 0 ? x - c / dens : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - x) < 1e-12 * std::max(1.0, std::abs(x))) return next;
        x = next;
    }
    return x;
}
// Heitz & d'Eon 2014: a normal visible from the stretched direction wh (alpha
// = 1) by sampling visible slopes for its angle and rotating them to its azimuth.
Vec3 beckmann_visible_normal(const Vec3& wh, double u1, double u2) {
    const double cos_t = std::clamp(wh.z, -1.0, 1.0);
    const double sin_t = safe_sqrt(1.0 - cos_t * cos_t);
    const double sx = sample_beckmann_slope_x(cos_t, sin_t, u1);
    const double sy = erf_inv(2.0 * std::clamp(u2, 1e-12, 1.0 - 1e-12) - 1.0);
    double cphi = 1, sphi = 0;
    if (sin_t > 1e-12) { cphi = wh.x / sin_t; sphi = wh.y / sin_t; }
    const double rx = cphi * sx - sphi * sy, ry = sphi * sx + cphi * sy;
    return normalize(Vec3(-rx, -ry, 1.0));
}
}  // namespace

double MicrofacetDistribution::D(const Vec3& m) const {
    if (m.z <= 0) return 0;
    const double x = m.x / ax_, y = m.y / ay_, z2 = m.z * m.z;
    if (type_ == Distribution::GGX) {
        const double t = x * x + y * y + z2;
        return 1.0 / (kPi * ax_ * ay_ * t * t);
    }
    return std::exp(-(x * x + y * y) / z2) / (kPi * ax_ * ay_ * z2 * z2);
}

double MicrofacetDistribution::Lambda(const Vec3& w) const {
    const double z2 = w.z * w.z;
    const double a2t2 = (ax_ * ax_ * w.x * w.x + ay_ * ay_ * w.y * w.y);  // alpha^2 tan^2 times z^2
    if (a2t2 <= 0) return 0;
    if (z2 == 0) return std::numeric_limits<double>::infinity();
    if (type_ == Distribution::GGX) return 0.5 * (std::sqrt(1.0 + a2t2 / z2) - 1.0);
    const double a = std::abs(w.z) / std::sqrt(a2t2);
    if (a > 30) return 0;  // exp(-a^2) underflows; erf(a) == 1
    return 0.5 * (std::erf(a) - 1.0) + std::exp(-a * a) / (2.0 * a * kSqrtPi);
}

double MicrofacetDistribution::D_visible(const Vec3& w, const Vec3& m) const {
    if (w.z == 0) return 0;
    return G1(w) / std::abs(w.z) * D(m) * std::abs(dot(w, m));
}

Vec3 MicrofacetDistribution::sample_visible(const Vec3& w_in, double u1, double u2) const {
    // Stretch to the alpha = 1 configuration, seen from the upper hemisphere.
    Vec3 wh = normalize(Vec3(ax_ * w_in.x, ay_ * w_in.y, w_in.z));
    if (wh.z < 0) wh = -wh;
    Vec3 n;
    if (type_ == Distribution::GGX) {
        // Heitz 2018: sample the projected hemisphere of the stretched ellipsoid.
        const double lensq = wh.x * wh.x + wh.y * wh.y;
        const Vec3 t1 = lensq > 0 ? Vec3(-wh.y, wh.x, 0) / std::sqrt(lensq) : Vec3(1, 0, 0);
        const Vec3 t2 = cross(wh, t1);
        const double r = std::sqrt(u1);
        const CosSin phi = cos_sin_turns(u2);
        const double p1 = r * phi.c;
        double p2 = r * phi.s;
        const double s = 0.5 * (1.0 + wh.z);
        p2 = (1.0 - s) * safe_sqrt(1.0 - p1 * p1) + s * p2;
        n = t1 * p1 + t2 * p2 + wh * safe_sqrt(1.0 - p1 * p1 - p2 * p2);
    } else {
        n = beckmann_visible_normal(wh, u1, u2);
    }
    return normalize(Vec3(ax_ * n.x, ay_ * n.y, std::max(1e-12, n.z)));
}

Vec3 MicrofacetDistribution::sample_visible_from(const Vec3& w_in, double u1, double u2) const {
    const Vec3 wh = normalize(Vec3(ax_ * w_in.x, ay_ * w_in.y, w_in.z));
    Vec3 n;
    if (type_ == Distribution::GGX) {
        // Dupuy & Benyoub 2023: in the stretched (alpha = 1) configuration the
        // visible normals are the half vectors between wh and a direction
        // uniform on the spherical cap z > -wh.z, for wh in either hemisphere.
        const double z = (1.0 - u1) * (1.0 + wh.z) - wh.z;
        const double s = safe_sqrt(1.0 - z * z);
        const CosSin phi = cos_sin_turns(u2);
        n = Vec3(s * phi.c, s * phi.s, z) + wh;  // unnormalised: the unstretching below normalises
    } else {
        n = beckmann_visible_normal(wh, u1, u2);  // slope space, for theta up to pi
    }
    return normalize(Vec3(ax_ * n.x, ay_ * n.y, std::max(1e-12, n.z)));
}

double MicrofacetDistribution::D_visible_from(const Vec3& w, const Vec3& m, double lambda_signed) const {
    const double c = dot(w, m);
    const double projected = (1.0 + lambda_signed) * w.z;  // Lambda(-w) |w.z| below the horizon
    if (!(c > 0) || !(projected > 0)) return 0;
    return c * D(m) / projected;
}

}  // namespace strata
