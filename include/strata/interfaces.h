// The interfaces of a layered stack. Every interface is horizontal, so all
// directions are in the stack's own frame: +z points up, out of the top.
//
// Conventions (pbrt-v4's, see docs/conventions.md): f(wo, wi, mode) with both
// directions pointing away from the interface. wo is the direction the walk
// arrived from (reversed) and wi the one it leaves along. In Radiance mode wo
// points toward the viewer and wi toward the light; Importance mode is the
// adjoint, f*(wo, wi) = f(wi, wo), which differs only for refraction.
// Delta lobes never appear in f or pdf; sample() returns them, flagged.
//
// Stochastic interfaces: a rough interface with a multiple-scattering
// microsurface (microsurface.h) has no closed-form f. Its f and evaluate()
// return an unbiased estimate, drawing from the Rng they are given (the
// single-scattering order exactly, the higher orders by one microsurface
// walk); sample() is the microsurface walk itself, whose weight
// f |cos wi| / pdf is exact. Its pdf is not the walk's density, which has no
// closed form, but a deterministic stand-in (docs/microsurface.md, "Densities
// for MIS"): sample() reports it and sets f so that f |cos wi| / pdf is the
// walk's weight, and pdf() and evaluate() return the same function, so MIS
// weights built from it still sum to one over the strategies. The other
// interfaces ignore the Rng.
#pragma once

#include <cstdint>
#include <optional>
#include <variant>

#include "strata/microfacet.h"
#include "strata/microsurface.h"
#include "strata/rng.h"
#include "strata/spectrum.h"
#include "strata/vector.h"

namespace strata {

enum class TransportMode : std::uint8_t { Radiance, Importance };
constexpr TransportMode adjoint(TransportMode m) {
    return m == TransportMode::Radiance ? TransportMode::Importance : TransportMode::Radiance;
}

/// Which lobes a sampling routine may produce (the density is that of the
/// restricted sampler, so restricting stays unbiased).
enum class Lobes : std::uint8_t { Reflection = 1, Transmission = 2, All = 3 };
constexpr bool has(Lobes set, Lobes l) { return (std::uint8_t(set) & std::uint8_t(l)) != 0; }

struct InterfaceSample {
    Vec3 wi;
    Spectrum f;       ///< BSDF value; for a delta lobe its coefficient over |cos wi|
    double pdf = 0;   ///< solid-angle density, or the discrete probability of a delta lobe
    bool delta = false;
    /// The probability with which the sampler chose this sample's lobe by
    /// uc, given the other numbers (pdf is this times the lobe's own
    /// density). 1 where nothing is chosen by uc: one lobe only, or a
    /// multiple-scattering walk, whose every bounce decides.
    double lobe_probability = 1;
};

/// The two lobes of a delta interface for light arriving along -wo: the
/// reflection and transmission coefficients f |cos| (Fresnel weights, the
/// transmission with its eta^2 factor in Radiance mode). Delta sample()s carry
/// these values, and the walk's specular chains (specular_chain.h) sum them.
struct SpecularLobes {
    Spectrum R{0.0}, T{0.0};
};

/// f(wo, wi) with the densities of sampling that pair both ways, from one
/// evaluation (what connections need: the walk's MIS weights use the
/// reverse density, the bidirectional weights both).
struct InterfaceEval {
    Spectrum f{0.0};
    double pdf_fwd = 0;  ///< pdf(wo, wi, lobes)
    double pdf_rev = 0;  ///< pdf(wi, wo, rev_lobes)
};

/// Dielectric boundary between eta_above (z > 0 side) and eta_below.
class DielectricInterface {
public:
    DielectricInterface(double eta_above, double eta_below, const MicrofacetDistribution& distrib,
                        Microsurface microsurface = Microsurface::Single)
        : eta_above_(eta_above), eta_below_(eta_below), distrib_(distrib), microsurface_(microsurface) {}

    /// Equal indices: light passes straight through, whatever the roughness.
    bool index_matched() const { return eta_above_ == eta_below_; }
    bool delta() const { return distrib_.smooth() || index_matched(); }
    bool opaque() const { return false; }
    double eta_above() const { return eta_above_; }
    double eta_below() const { return eta_below_; }
    const MicrofacetDistribution& distribution() const { return distrib_; }
    /// A rough interface that scatters on its microsurface more than once
    /// (stochastic f; a smooth or index-matched one is a delta either way).
    bool multiple_scattering() const { return microsurface_ == Microsurface::Multiple && !delta(); }
    /// The same interface with the single-scattering microsurface.
    DielectricInterface single_scattering() const { return {eta_above_, eta_below_, distrib_}; }
    /// Share of the multiple-scattering stand-in density that is a cosine
    /// lobe (0 for a single-scattering interface; docs/microsurface.md).
    double diffuse_share() const;
    /// The cosine lobe's share of reflection seen from wo: the Fresnel
    /// reflectance there, kept within [0.1, 0.9] so both sides stay covered.
    double diffuse_reflection_share(const Vec3& wo) const;

    Spectrum f(const Vec3& wo, const Vec3& wi, TransportMode mode, Rng& rng) const;
    double pdf(const Vec3& wo, const Vec3& wi, Lobes lobes = Lobes::All) const;
    InterfaceEval evaluate(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes, Lobes rev_lobes,
                           Rng& rng) const;
    /// rng feeds a multiple-scattering walk after its first bounce; without
    /// one, a stream seeded by a hash of wo and (uc, u1, u2) does, so the
    /// result is a function of the arguments.
    std::optional<InterfaceSample> sample(const Vec3& wo, double uc, double u1, double u2, TransportMode mode,
                                          Lobes lobes = Lobes::All, Rng* rng = nullptr) const;
    /// Delta interfaces only (smooth or index-matched); cos_wo = wo.z.
    SpecularLobes specular(double cos_wo, TransportMode mode) const;

private:
    double eta_for(const Vec3& wo) const { return wo.z > 0 ? eta_below_ / eta_above_ : eta_above_ / eta_below_; }
    /// density_only: pdf_fwd alone (what pdf() needs).
    InterfaceEval evaluate_single(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes,
                                  Lobes rev_lobes, bool density_only = false) const;
    double mis_pdf(const Vec3& wo, const Vec3& wi, double single_pdf, Lobes lobes) const;
    microsurface::Facets facets() const { return {true, eta_above_, eta_below_, Spectrum(1.0), Spectrum(0.0)}; }
    double eta_above_, eta_below_;
    MicrofacetDistribution distrib_;
    Microsurface microsurface_ = Microsurface::Single;
};

/// Opaque conductor; eta and k are relative to the medium above it.
class ConductorInterface {
public:
    ConductorInterface(const Spectrum& eta, const Spectrum& k, const MicrofacetDistribution& distrib,
                       Microsurface microsurface = Microsurface::Single)
        : eta_(eta), k_(k), distrib_(distrib), microsurface_(microsurface) {}

    bool delta() const { return distrib_.smooth(); }
    bool opaque() const { return true; }
    Spectrum fresnel(double cos_i) const;
    const MicrofacetDistribution& distribution() const { return distrib_; }
    /// As DielectricInterface's.
    bool multiple_scattering() const { return microsurface_ == Microsurface::Multiple && !delta(); }
    ConductorInterface single_scattering() const { return {eta_, k_, distrib_}; }
    double diffuse_share() const;
    double diffuse_reflection_share(const Vec3&) const { return 1.0; }

    Spectrum f(const Vec3& wo, const Vec3& wi, TransportMode mode, Rng& rng) const;
    double pdf(const Vec3& wo, const Vec3& wi, Lobes lobes = Lobes::All) const;
    InterfaceEval evaluate(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes, Lobes rev_lobes,
                           Rng& rng) const;
    std::optional<InterfaceSample> sample(const Vec3& wo, double uc, double u1, double u2, TransportMode mode,
                                          Lobes lobes = Lobes::All, Rng* rng = nullptr) const;
    /// Smooth conductors only: the mirror's Fresnel reflectance (lit from above).
    SpecularLobes specular(double cos_wo, TransportMode mode) const;

private:
    InterfaceEval evaluate_single(const Vec3& wo, const Vec3& wi, Lobes lobes, Lobes rev_lobes) const;
    double mis_pdf(const Vec3& wo, const Vec3& wi, double single_pdf) const;
    microsurface::Facets facets() const { return {false, 1.0, 1.0, eta_, k_}; }
    Spectrum eta_, k_;
    MicrofacetDistribution distrib_;
    Microsurface microsurface_ = Microsurface::Single;
};

/// Opaque Lambertian base, lit from above.
class LambertianInterface {
public:
    explicit LambertianInterface(const Spectrum& reflectance) : reflectance_(reflectance) {}

    bool delta() const { return false; }
    bool opaque() const { return true; }
    const Spectrum& reflectance() const { return reflectance_; }

    bool multiple_scattering() const { return false; }
    double diffuse_share() const { return 0.0; }
    double diffuse_reflection_share(const Vec3&) const { return 1.0; }
    LambertianInterface single_scattering() const { return *this; }
    Spectrum f(const Vec3& wo, const Vec3& wi, TransportMode mode, Rng& rng) const;
    double pdf(const Vec3& wo, const Vec3& wi, Lobes lobes = Lobes::All) const;
    InterfaceEval evaluate(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes, Lobes rev_lobes,
                           Rng& rng) const;
    std::optional<InterfaceSample> sample(const Vec3& wo, double uc, double u1, double u2, TransportMode mode,
                                          Lobes lobes = Lobes::All, Rng* rng = nullptr) const;
    /// Never a delta: no specular lobes.
    SpecularLobes specular(double, TransportMode) const { return {}; }

private:
    Spectrum reflectance_;
};

/// One interface of a stack. A variant, not a virtual base: the walk visits
/// an interface at every vertex and a switch is cheaper than a vtable there.
class Interface {
public:
    using Variant = std::variant<DielectricInterface, ConductorInterface, LambertianInterface>;
    template <class T>
    Interface(T&& v) : v_(std::forward<T>(v)) {}  // NOLINT: implicit by design

    bool delta() const { return std::visit([](const auto& i) { return i.delta(); }, v_); }
    bool opaque() const { return std::visit([](const auto& i) { return i.opaque(); }, v_); }
    bool index_matched() const {
        const auto* d = std::get_if<DielectricInterface>(&v_);
        return d && d->index_matched();
    }
    /// A Lambertian interface (a diffuse base).
    bool diffuse() const { return std::holds_alternative<LambertianInterface>(v_); }
    /// A stochastic interface (multiple_scattering): f and evaluate are estimates.
    bool multiple_scattering() const { return std::visit([](const auto& i) { return i.multiple_scattering(); }, v_); }
    /// The same interface with a single-scattering microsurface.
    Interface single_scattering() const {
        return std::visit([](const auto& i) { return Interface(i.single_scattering()); }, v_);
    }
    /// The cosine lobe's share of the stand-in density (0 unless multiple_scattering).
    double diffuse_share() const { return std::visit([](const auto& i) { return i.diffuse_share(); }, v_); }
    double diffuse_reflection_share(const Vec3& wo) const {
        return std::visit([&](const auto& i) { return i.diffuse_reflection_share(wo); }, v_);
    }
    Spectrum f(const Vec3& wo, const Vec3& wi, TransportMode mode, Rng& rng) const {
        return std::visit([&](const auto& i) { return i.f(wo, wi, mode, rng); }, v_);
    }
    double pdf(const Vec3& wo, const Vec3& wi, Lobes lobes = Lobes::All) const {
        return std::visit([&](const auto& i) { return i.pdf(wo, wi, lobes); }, v_);
    }
    InterfaceEval evaluate(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes, Lobes rev_lobes,
                           Rng& rng) const {
        return std::visit([&](const auto& i) { return i.evaluate(wo, wi, mode, lobes, rev_lobes, rng); }, v_);
    }
    std::optional<InterfaceSample> sample(const Vec3& wo, double uc, double u1, double u2, TransportMode mode,
                                          Lobes lobes = Lobes::All, Rng* rng = nullptr) const {
        return std::visit([&](const auto& i) { return i.sample(wo, uc, u1, u2, mode, lobes, rng); }, v_);
    }
    /// The delta lobes' coefficients (zero for a non-delta interface).
    SpecularLobes specular(double cos_wo, TransportMode mode) const {
        return std::visit([&](const auto& i) { return i.specular(cos_wo, mode); }, v_);
    }
    const Variant& variant() const { return v_; }

private:
    Variant v_;
};

}  // namespace strata
