// Independent reference microfacet BSDFs for the tests, written from the
// formulas of Walter et al. 2007 ("Microfacet models for refraction through
// rough surfaces") and Heitz 2014 ("Understanding the masking-shadowing
// function"), in their own notation: i is the direction toward the light, o
// toward the viewer, n = +z, both pointing away from the surface. Nothing
// here calls or mirrors src/: angles are handled in spherical form and the
// conductor Fresnel uses the real-arithmetic closed form, not complex numbers.
#pragma once

#include <cmath>
#include <complex>

#include "strata/vector.h"

namespace ref {

using strata::Vec3;

inline constexpr double kPi = 3.14159265358979323846;

enum class Ndf { GGX, Beckmann };
// HeightCorrelatedBeta: height-correlated for a reflection, and for a
// refraction Heitz 2014's height-correlated form B(1 + Lambda_i, 1 + Lambda_o)
// (the light must escape on the other side from the height it met the
// surface at), which is what a multiple-scattering microsurface's first
// order is; Walter et al. and HeightCorrelated use 1 / (1 + Lambda_i + Lambda_o)
// for both.
enum class Masking { HeightCorrelated, Separable, HeightCorrelatedBeta };

struct Roughness {
    double ax, ay;
};

// Polar quantities of a direction relative to n = +z.
inline double cos2_phi(const Vec3& w) {
    const double r2 = w.x * w.x + w.y * w.y;
    return r2 > 0 ? w.x * w.x / r2 : 1.0;
}
inline double sin2_phi(const Vec3& w) { return 1.0 - cos2_phi(w); }
inline double tan2_theta(const Vec3& w) { return (w.x * w.x + w.y * w.y) / (w.z * w.z); }

/// D(m): Walter eq. 33 (GGX) / eq. 25 (Beckmann), anisotropic form of Heitz
/// 2014 eq. 83 / 85. Zero for m below the surface.
inline double ndf(Ndf type, Roughness a, const Vec3& m) {
    if (m.z <= 0) return 0;
    const double cos4 = m.z * m.z * m.z * m.z;
    const double e = tan2_theta(m) * (cos2_phi(m) / (a.ax * a.ax) + sin2_phi(m) / (a.ay * a.ay));
    if (type == Ndf::GGX) return 1.0 / (kPi * a.ax * a.ay * cos4 * (1 + e) * (1 + e));
    return std::exp(-e) / (kPi * a.ax * a.ay * cos4);
}

/// Smith Lambda (Heitz 2014 eq. 72 GGX, eq. 69 Beckmann), with the
/// direction's projected roughness alpha(phi) = sqrt(cos^2 ax^2 + sin^2 ay^2).
inline double smith_lambda(Ndf type, Roughness r, const Vec3& w) {
    const double t2 = tan2_theta(w);
    if (t2 == 0) return 0;
    const double alpha = std::sqrt(cos2_phi(w) * r.ax * r.ax + sin2_phi(w) * r.ay * r.ay);
    const double a = 1.0 / (alpha * std::sqrt(t2));
    if (type == Ndf::GGX) return 0.5 * (-1.0 + std::sqrt(1.0 + 1.0 / (a * a)));
    return 0.5 * (std::erf(a) - 1.0) + std::exp(-a * a) / (2.0 * a * std::sqrt(kPi));
}

/// Smith Lambda extended below the horizon (Heitz et al. 2016): a ray heading
/// down is certain to meet the surface, Lambda(w) = -1 - Lambda(-w) there.
inline double smith_lambda_signed(Ndf type, Roughness r, const Vec3& w) {
    const double l = smith_lambda(type, r, w);  // even in w
    return w.z > 0 ? l : -1.0 - l;
}

/// Density of the normals visible from w, for w in either hemisphere:
/// max(0, w.m) D(m) / ((1 + Lambda_signed(w)) w.z) (Heitz et al. 2016; the
/// denominator is the surface's projected area seen from w).
inline double visible_normal_density(Ndf type, Roughness r, const Vec3& w, const Vec3& m) {
    const double c = strata::dot(w, m);
    if (c <= 0 || m.z <= 0) return 0;
    return c * ndf(type, r, m) / ((1.0 + smith_lambda_signed(type, r, w)) * w.z);
}

/// Masking-shadowing of the pair, with Walter's chi+ tests on the microfacet m.
inline double smith_g2(Ndf type, Masking masking, Roughness r, const Vec3& i, const Vec3& o, const Vec3& m) {
    if (strata::dot(i, m) / i.z <= 0 || strata::dot(o, m) / o.z <= 0) return 0;
    const double li = smith_lambda(type, r, i), lo = smith_lambda(type, r, o);
    // std::beta (C++17 special functions), not the library's lgamma form.
    if (masking == Masking::HeightCorrelatedBeta && i.z * o.z < 0) return std::beta(1.0 + li, 1.0 + lo);
    if (masking != Masking::Separable) return 1.0 / (1.0 + li + lo);
    return 1.0 / ((1.0 + li) * (1.0 + lo));
}

/// Unpolarised Fresnel reflectance between absolute indices n1 (incident
/// side, cosine cos1 > 0 there) and n2, from the s and p amplitude ratios.
inline double fresnel_dielectric_exact(double cos1, double n1, double n2) {
    cos1 = std::abs(cos1);
    const double sin1 = std::sqrt(std::max(0.0, 1.0 - cos1 * cos1));
    const double sin2 = n1 / n2 * sin1;
    if (sin2 >= 1.0) return 1.0;  // total internal reflection
    const double cos2 = std::sqrt(1.0 - sin2 * sin2);
    const double rs = (n1 * cos1 - n2 * cos2) / (n1 * cos1 + n2 * cos2);
    const double rp = (n2 * cos1 - n1 * cos2) / (n2 * cos1 + n1 * cos2);
    return 0.5 * (rs * rs + rp * rp);
}

/// Unpolarised reflectance of a conductor of relative complex index eta + i k:
/// the complex amplitude coefficients with Snell's law in complex numbers
/// (the library uses the real-arithmetic a^2 + b^2 form, so the two are
/// independent derivations).
inline double fresnel_conductor_exact(double cos_t, double eta, double k) {
    const double c = std::abs(cos_t);
    const std::complex<double> n(eta, k);
    const std::complex<double> cos_tr = std::sqrt(1.0 - (1.0 - c * c) / (n * n));
    const std::complex<double> rs = (c - n * cos_tr) / (c + n * cos_tr);
    const std::complex<double> rp = (n * c - cos_tr) / (n * c + cos_tr);
    return 0.5 * (std::norm(rs) + std::norm(rp));
}

struct RoughSurface {
    Ndf type = Ndf::GGX;
    Masking masking = Masking::HeightCorrelated;
    Roughness r{0.3, 0.3};
};

/// Radiance-convention rough dielectric BSDF (Walter eqs. 20 and 21): light
/// along i, viewer along o; eta_above / eta_below are the absolute indices
/// on the +z and -z sides. The BTDF carries eta_o^2 / (eta_i i.h + eta_o o.h)^2.
inline double dielectric_bsdf(const RoughSurface& s, double eta_above, double eta_below, const Vec3& i,
                              const Vec3& o) {
    if (i.z == 0 || o.z == 0) return 0;
    const double eta_i = i.z > 0 ? eta_above : eta_below;
    const double eta_o = o.z > 0 ? eta_above : eta_below;
    if (i.z * o.z > 0) {
        // Reflection: h_r = sign(i.n) (i + o), normalised.
        Vec3 h = strata::normalize(i + o);
        if (h.z < 0) h = -h;
        const double F = fresnel_dielectric_exact(strata::dot(o, h), eta_o, o.z > 0 ? eta_below : eta_above);
        return F * smith_g2(s.type, s.masking, s.r, i, o, h) * ndf(s.type, s.r, h) / (4.0 * std::abs(i.z * o.z));
    }
    // Transmission: h_t = -(eta_i i + eta_o o), normalised, oriented to +z.
    Vec3 h = strata::normalize(-(eta_i * i + eta_o * o));
    if (h.z < 0) h = -h;
    const double ih = strata::dot(i, h), oh = strata::dot(o, h);
    if (ih * oh >= 0) return 0;  // i and o must lie on opposite sides of the microfacet
    const double F = fresnel_dielectric_exact(ih, eta_i, eta_o);
    const double denom = eta_i * ih + eta_o * oh;
    return std::abs(ih * oh / (i.z * o.z)) * eta_o * eta_o * (1.0 - F) * smith_g2(s.type, s.masking, s.r, i, o, h) *
           ndf(s.type, s.r, h) / (denom * denom);
}

/// Rough conductor BRDF (Cook-Torrance form with the exact Fresnel).
inline double conductor_brdf(const RoughSurface& s, double eta, double k, const Vec3& i, const Vec3& o) {
    if (i.z <= 0 || o.z <= 0) return 0;
    const Vec3 h = strata::normalize(i + o);
    return fresnel_conductor_exact(strata::dot(i, h), eta, k) * smith_g2(s.type, s.masking, s.r, i, o, h) *
           ndf(s.type, s.r, h) / (4.0 * i.z * o.z);
}

}  // namespace ref
