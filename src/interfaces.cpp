#include "strata/interfaces.h"

#include <algorithm>
#include <cmath>

#include "strata/constants.h"
#include "strata/fresnel.h"
#include "strata/sampling.h"

namespace strata {

namespace {
constexpr double sqr(double x) { return x * x; }
bool same_side(const Vec3& a, const Vec3& b) { return a.z * b.z > 0; }

// Probability of choosing reflection among the allowed lobes, given F.
struct LobeChoice {
    double pr, pt;
    double p_reflect() const { return pr / (pr + pt); }
    bool none() const { return pr + pt <= 0; }
};
LobeChoice choose(double F, Lobes lobes) {
    return {has(lobes, Lobes::Reflection) ? F : 0.0, has(lobes, Lobes::Transmission) ? 1.0 - F : 0.0};
}

// Generalised half vector of a reflection or refraction pair, oriented to +z;
// empty when the configuration is degenerate or back-facing.
std::optional<Vec3> half_vector(const Vec3& wo, const Vec3& wi, double etap) {
    Vec3 wm = wi * etap + wo;
    const double len2 = dot(wm, wm);
    if (len2 == 0 || !std::isfinite(len2)) return std::nullopt;
    wm = wm / std::sqrt(len2);
    if (wm.z < 0) wm = -wm;
    if (dot(wm, wi) * wi.z < 0 || dot(wm, wo) * wo.z < 0) return std::nullopt;
    return wm;
}

// Density of a mirror-reflected direction under visible-normal sampling from
// w, D_visible(w, m) / (4 |w.m|) = G1(w) D(m) / (4 |w.z|), from D(m) and Lambda(w).
double reflection_pdf(double D, double lambda_w, double w_z) { return D / ((1.0 + lambda_w) * 4.0 * std::abs(w_z)); }

// The microsurface walk from the caller's generator, or without one from a
// stream seeded by the arguments, so that the sample is a function of them.
microsurface::WalkSample walk_sample(const MicrofacetDistribution& d, const microsurface::Facets& f, const Vec3& wo,
                                     double uc, double u1, double u2, Rng* rng) {
    if (rng) return microsurface::sample(d, f, wo, uc, u1, u2, *rng);
    Rng local(hash_doubles({wo.x, wo.y, wo.z}), hash_doubles({uc, u1, u2}));
    return microsurface::sample(d, f, wo, uc, u1, u2, local);
}

// The stand-in density of a multiple-scattering interface mixes the
// single-scattering sampler's density with a cosine lobe, which keeps it
// positive wherever the walk can land (where no single microfacet reflects
// or refracts, several can). The lobe's share grows with the roughness, as
// the share of multiply scattered light does; any deterministic choice keeps
// MIS unbiased, this one only aims at low variance (docs/microsurface.md).
double multiple_diffuse_share(const MicrofacetDistribution& d) {
    return std::clamp(0.5 * std::sqrt(d.alpha_x() * d.alpha_y()), 0.02, 0.5);
}
}  // namespace

// ---------------------------------------------------------------- dielectric

InterfaceEval DielectricInterface::evaluate_single(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes,
                                                   Lobes rev_lobes, bool density_only) const {
    InterfaceEval e;
    if (delta() || wo.z == 0 || wi.z == 0) return e;
    const double eta = eta_for(wo);  // relative IOR seen from wo's side
    const bool reflect = same_side(wo, wi);
    const Lobes lobe = reflect ? Lobes::Reflection : Lobes::Transmission;
    if (density_only && !has(lobes, lobe)) return e;
    const double etap = reflect ? 1.0 : eta;
    const auto wm = half_vector(wo, wi, etap);
    if (!wm) return e;
    const double cos_o = dot(wo, *wm), cos_i = dot(wi, *wm);
    // F is the same seen from either end: a refracted pair has equal transmittance.
    const double F = fresnel_dielectric(std::abs(cos_o), eta);
    const double D = distrib_.D(*wm);
    const double lambda_o = distrib_.Lambda(wo);
    const double denom = reflect ? 0.0 : sqr(cos_i + cos_o / etap);
    // The visible-normal density seen from wo (G1 = 1 / (1 + Lambda)), times the lobe's choice.
    const auto c = choose(F, lobes);
    if (has(lobes, lobe) && !c.none())
        e.pdf_fwd = reflect ? reflection_pdf(D, lambda_o, wo.z) * c.p_reflect()
                            : D * std::abs(cos_o) / ((1.0 + lambda_o) * std::abs(wo.z)) * std::abs(cos_i) / denom *
                                  (1.0 - c.p_reflect());
    if (density_only) return e;  // pdf(): neither the value nor the reverse density, nor Lambda(wi)
    const double lambda_i = distrib_.Lambda(wi);
    const double G = distrib_.G_from_lambdas(lambda_o, lambda_i);
    const auto rc = choose(F, rev_lobes);
    if (reflect) {
        e.f = Spectrum(D * G * F / std::abs(4.0 * wi.z * wo.z));
        if (has(rev_lobes, lobe) && !rc.none()) e.pdf_rev = reflection_pdf(D, lambda_i, wi.z) * rc.p_reflect();
        return e;
    }
    double ft = D * G * (1.0 - F) * std::abs(cos_i * cos_o / (denom * wi.z * wo.z));
    // Radiance is compressed into the denser side: f carries (eta_o/eta_i)^2.
    if (mode == TransportMode::Radiance) ft /= sqr(etap);
    e.f = Spectrum(ft);
    // The same density seen from wi.
    const double dvis_i = D * std::abs(cos_i) / ((1.0 + lambda_i) * std::abs(wi.z));
    if (has(rev_lobes, lobe) && !rc.none())
        e.pdf_rev = dvis_i * std::abs(cos_o) / sqr(cos_o + cos_i * etap) * (1.0 - rc.p_reflect());
    return e;
}

SpecularLobes DielectricInterface::specular(double cos_wo, TransportMode mode) const {
    if (index_matched()) return {Spectrum(0.0), Spectrum(1.0)};
    const double eta = cos_wo > 0 ? eta_below_ / eta_above_ : eta_above_ / eta_below_;
    const double F = fresnel_dielectric(std::abs(cos_wo), eta);
    double t = 1.0 - F;
    // Radiance is compressed into the denser side: the transmitted coefficient carries 1 / eta^2.
    if (mode == TransportMode::Radiance) t /= sqr(eta);
    return {Spectrum(F), Spectrum(t)};
}

double DielectricInterface::diffuse_share() const { return multiple_scattering() ? multiple_diffuse_share(distrib_) : 0.0; }

double DielectricInterface::diffuse_reflection_share(const Vec3& wo) const {
    // Never 0 or 1: beyond the critical angle the walk still leaves through
    // the other side, where no single microfacet may refract.
    return std::clamp(fresnel_dielectric(std::abs(wo.z), eta_for(wo)), 0.1, 0.9);
}

double DielectricInterface::mis_pdf(const Vec3& wo, const Vec3& wi, double single_pdf, Lobes lobes) const {
    if (!multiple_scattering() || wo.z == 0 || wi.z == 0) return single_pdf;
    // The cosine lobe splits between the sides as the macro-surface's Fresnel
    // reflectance does, and a restricted lobe set keeps its own share only.
    const double R = diffuse_reflection_share(wo);
    const bool reflect = same_side(wo, wi);
    const double share_r = has(lobes, Lobes::Reflection) ? (has(lobes, Lobes::Transmission) ? R : 1.0) : 0.0;
    const double share_t = has(lobes, Lobes::Transmission) ? (has(lobes, Lobes::Reflection) ? 1.0 - R : 1.0) : 0.0;
    const double m = diffuse_share();
    return (1.0 - m) * single_pdf + m * (reflect ? share_r : share_t) * std::abs(wi.z) * kInvPi;
}

InterfaceEval DielectricInterface::evaluate(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes,
                                            Lobes rev_lobes, Rng& rng) const {
    InterfaceEval e = evaluate_single(wo, wi, mode, lobes, rev_lobes);
    if (!multiple_scattering() || wo.z == 0 || wi.z == 0) return e;
    // The walk's first bounce is the exact height-correlated Smith model: the
    // single model's reflection, but for a refraction the correlated G2 is
    // B(1 + Lambda_o, 1 + Lambda_i) (light must escape below from the height
    // it met the surface at), where the single model, like Walter et al. and
    // pbrt-v4, uses the reflection's 1 / (1 + Lambda_o + Lambda_i).
    if (!same_side(wo, wi) && !e.f.is_black()) {
        const double lambda_o = distrib_.Lambda(wo), lambda_i = distrib_.Lambda(wi);
        e.f *= microsurface::transmission_shadowing(lambda_o, lambda_i) / distrib_.G_from_lambdas(lambda_o, lambda_i);
    }
    e.pdf_fwd = mis_pdf(wo, wi, e.pdf_fwd, lobes);
    e.pdf_rev = mis_pdf(wi, wo, e.pdf_rev, rev_lobes);
    // Bounces 2 and up, estimated by one walk (importance transport).
    Spectrum higher = microsurface::estimate(distrib_, facets(), wo, wi, rng) / std::abs(wi.z);
    if (mode == TransportMode::Radiance && !same_side(wo, wi)) higher /= sqr(eta_for(wo));
    e.f += higher;
    return e;
}

Spectrum DielectricInterface::f(const Vec3& wo, const Vec3& wi, TransportMode mode, Rng& rng) const {
    return evaluate(wo, wi, mode, Lobes::All, Lobes::All, rng).f;
}

double DielectricInterface::pdf(const Vec3& wo, const Vec3& wi, Lobes lobes) const {
    return mis_pdf(wo, wi, evaluate_single(wo, wi, TransportMode::Radiance, lobes, Lobes::All, true).pdf_fwd, lobes);
}

std::optional<InterfaceSample> DielectricInterface::sample(const Vec3& wo, double uc, double u1, double u2,
                                                           TransportMode mode, Lobes lobes, Rng* rng) const {
    if (wo.z == 0) return std::nullopt;
    const double eta = eta_for(wo);
    if (multiple_scattering()) {
        const auto w = walk_sample(distrib_, facets(), wo, uc, u1, u2, rng);
        if (!w.ok) return std::nullopt;
        const Lobes lobe = same_side(wo, w.wi) ? Lobes::Reflection : Lobes::Transmission;
        // Restricting the lobes keeps the walk's law and drops the rest: unbiased.
        if (!has(lobes, lobe)) return std::nullopt;
        const double pdf = this->pdf(wo, w.wi, lobes);
        Spectrum weight = w.energy;
        if (mode == TransportMode::Radiance && lobe == Lobes::Transmission) weight /= sqr(eta);
        if (!(pdf > 0)) return std::nullopt;
        return InterfaceSample{w.wi, weight * (pdf / std::abs(w.wi.z)), pdf, false};
    }
    if (index_matched()) {
        if (!has(lobes, Lobes::Transmission)) return std::nullopt;
        return InterfaceSample{-wo, Spectrum(1.0 / std::abs(wo.z)), 1.0, true};
    }
    if (distrib_.smooth()) {
        const SpecularLobes lobe = specular(wo.z, mode);
        const double F = lobe.R[0];
        const auto c = choose(F, lobes);
        if (c.none()) return std::nullopt;
        if (uc < c.p_reflect()) {
            const Vec3 wi(-wo.x, -wo.y, wo.z);
            return InterfaceSample{wi, lobe.R / std::abs(wi.z), c.p_reflect(), true, c.p_reflect()};
        }
        const Vec3 n(0, 0, wo.z > 0 ? 1.0 : -1.0);
        const auto wi = refract(wo, n, eta);
        if (!wi || wi->z == 0) return std::nullopt;
        return InterfaceSample{*wi, lobe.T / std::abs(wi->z), 1.0 - c.p_reflect(), true, 1.0 - c.p_reflect()};
    }
    const Vec3 wm = distrib_.sample_visible(wo, u1, u2);
    const double cos_om = dot(wo, wm);
    const double F = fresnel_dielectric(std::abs(cos_om), eta);
    const auto c = choose(F, lobes);
    if (c.none()) return std::nullopt;
    // D and Lambda(wo) serve both the density and the value.
    const double D = distrib_.D(wm), lambda_o = distrib_.Lambda(wo);
    const double dvis = D * std::abs(cos_om) / ((1.0 + lambda_o) * std::abs(wo.z));
    if (uc < c.p_reflect()) {
        const Vec3 wi = reflect(wo, wm);
        if (!same_side(wo, wi)) return std::nullopt;
        const double pdf = reflection_pdf(D, lambda_o, wo.z) * c.p_reflect();
        const Spectrum f(D * distrib_.G_from_lambdas(lambda_o, distrib_.Lambda(wi)) * F / std::abs(4.0 * wi.z * wo.z));
        return InterfaceSample{wi, f, pdf, false, c.p_reflect()};
    }
    const Vec3 n = cos_om > 0 ? wm : -wm;
    const auto wi = refract(wo, n, eta);
    if (!wi || same_side(wo, *wi) || wi->z == 0) return std::nullopt;
    const double denom = sqr(dot(*wi, wm) + cos_om / eta);
    const double pdf = dvis * std::abs(dot(*wi, wm)) / denom * (1.0 - c.p_reflect());
    double ft = D * distrib_.G_from_lambdas(lambda_o, distrib_.Lambda(*wi)) * (1.0 - F) *
                std::abs(dot(*wi, wm) * cos_om / (denom * wi->z * wo.z));
    if (mode == TransportMode::Radiance) ft /= sqr(eta);
    return InterfaceSample{*wi, Spectrum(ft), pdf, false, 1.0 - c.p_reflect()};
}

// ----------------------------------------------------------------- conductor

Spectrum ConductorInterface::fresnel(double cos_i) const { return fresnel_conductor(cos_i, eta_, k_); }

double ConductorInterface::diffuse_share() const { return multiple_scattering() ? multiple_diffuse_share(distrib_) : 0.0; }

double ConductorInterface::mis_pdf(const Vec3& wo, const Vec3& wi, double single_pdf) const {
    if (!multiple_scattering() || wo.z <= 0 || wi.z <= 0) return single_pdf;
    const double m = diffuse_share();
    return (1.0 - m) * single_pdf + m * wi.z * kInvPi;
}

Spectrum ConductorInterface::f(const Vec3& wo, const Vec3& wi, TransportMode mode, Rng& rng) const {
    return evaluate(wo, wi, mode, Lobes::All, Lobes::All, rng).f;
}

double ConductorInterface::pdf(const Vec3& wo, const Vec3& wi, Lobes lobes) const {
    // Not through evaluate(): the density alone needs no Fresnel term.
    if (delta() || !has(lobes, Lobes::Reflection) || wo.z <= 0 || wi.z <= 0) return 0;
    const auto wm = half_vector(wo, wi, 1.0);
    const double single = wm ? reflection_pdf(distrib_.D(*wm), distrib_.Lambda(wo), wo.z) : 0.0;
    return mis_pdf(wo, wi, single);
}

InterfaceEval ConductorInterface::evaluate_single(const Vec3& wo, const Vec3& wi, Lobes lobes, Lobes rev_lobes) const {
    // One half vector, D and pair of Lambdas serve f and both densities.
    InterfaceEval e;
    if (delta() || wo.z <= 0 || wi.z <= 0) return e;
    const auto wm = half_vector(wo, wi, 1.0);
    if (!wm) return e;
    const double D = distrib_.D(*wm);
    const double lambda_o = distrib_.Lambda(wo), lambda_i = distrib_.Lambda(wi);
    e.f = fresnel(dot(wo, *wm)) * (D * distrib_.G_from_lambdas(lambda_o, lambda_i) / (4.0 * wi.z * wo.z));
    if (has(lobes, Lobes::Reflection)) e.pdf_fwd = reflection_pdf(D, lambda_o, wo.z);
    if (has(rev_lobes, Lobes::Reflection)) e.pdf_rev = reflection_pdf(D, lambda_i, wi.z);
    return e;
}

InterfaceEval ConductorInterface::evaluate(const Vec3& wo, const Vec3& wi, TransportMode, Lobes lobes,
                                           Lobes rev_lobes, Rng& rng) const {
    InterfaceEval e = evaluate_single(wo, wi, lobes, rev_lobes);
    if (!multiple_scattering() || wo.z <= 0 || wi.z <= 0) return e;
    if (has(lobes, Lobes::Reflection)) e.pdf_fwd = mis_pdf(wo, wi, e.pdf_fwd);
    if (has(rev_lobes, Lobes::Reflection)) e.pdf_rev = mis_pdf(wi, wo, e.pdf_rev);
    // Bounces 2 and up, estimated by one walk; a reflection needs no eta^2.
    e.f += microsurface::estimate(distrib_, facets(), wo, wi, rng) / wi.z;
    return e;
}

SpecularLobes ConductorInterface::specular(double cos_wo, TransportMode) const {
    if (!(cos_wo > 0)) return {};
    return {fresnel(cos_wo), Spectrum(0.0)};
}

std::optional<InterfaceSample> ConductorInterface::sample(const Vec3& wo, double uc, double u1, double u2,
                                                          TransportMode mode, Lobes lobes, Rng* rng) const {
    if (!has(lobes, Lobes::Reflection) || wo.z <= 0) return std::nullopt;
    if (distrib_.smooth()) {
        const Vec3 wi(-wo.x, -wo.y, wo.z);
        return InterfaceSample{wi, specular(wo.z, mode).R / wi.z, 1.0, true};
    }
    if (multiple_scattering()) {
        const auto w = walk_sample(distrib_, facets(), wo, uc, u1, u2, rng);
        if (!w.ok || w.wi.z <= 0) return std::nullopt;
        const double pdf = this->pdf(wo, w.wi, lobes);
        if (!(pdf > 0)) return std::nullopt;
        return InterfaceSample{w.wi, w.energy * (pdf / w.wi.z), pdf, false};
    }
    const Vec3 wm = distrib_.sample_visible(wo, u1, u2);
    const Vec3 wi = reflect(wo, wm);
    if (wi.z <= 0) return std::nullopt;
    const double cos_om = dot(wo, wm);
    const double D = distrib_.D(wm), lambda_o = distrib_.Lambda(wo);
    const double pdf = reflection_pdf(D, lambda_o, wo.z);
    const Spectrum f = fresnel(cos_om) * (D * distrib_.G_from_lambdas(lambda_o, distrib_.Lambda(wi)) / (4.0 * wi.z * wo.z));
    return InterfaceSample{wi, f, pdf, false};
}

// ---------------------------------------------------------------- lambertian

Spectrum LambertianInterface::f(const Vec3& wo, const Vec3& wi, TransportMode, Rng&) const {
    if (wo.z <= 0 || wi.z <= 0) return Spectrum(0.0);
    return reflectance_ * kInvPi;
}

double LambertianInterface::pdf(const Vec3& wo, const Vec3& wi, Lobes lobes) const {
    if (!has(lobes, Lobes::Reflection) || wo.z <= 0 || wi.z <= 0) return 0;
    return cosine_hemisphere_pdf(wi.z);
}

InterfaceEval LambertianInterface::evaluate(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes,
                                            Lobes rev_lobes, Rng& rng) const {
    return {f(wo, wi, mode, rng), pdf(wo, wi, lobes), pdf(wi, wo, rev_lobes)};
}

std::optional<InterfaceSample> LambertianInterface::sample(const Vec3& wo, double, double u1, double u2,
                                                           TransportMode, Lobes lobes, Rng*) const {
    if (!has(lobes, Lobes::Reflection) || wo.z <= 0) return std::nullopt;
    const Vec3 wi = sample_cosine_hemisphere(u1, u2);
    if (wi.z <= 0) return std::nullopt;
    return InterfaceSample{wi, reflectance_ * kInvPi, cosine_hemisphere_pdf(wi.z), false};
}

}  // namespace strata
