// The interfaces of a layered stack. Every interface is horizontal, so all
// directions are in the stack's own frame: +z points up, out of the top.
//
// Conventions (pbrt-v4's, see docs/conventions.md): f(wo, wi, mode) with both
// directions pointing away from the interface. wo is the direction the walk
// arrived from (reversed) and wi the one it leaves along. In Radiance mode wo
// points toward the viewer and wi toward the light; Importance mode is the
// adjoint, f*(wo, wi) = f(wi, wo), which differs only for refraction.
// Delta lobes never appear in f or pdf; sample() returns them, flagged.
#pragma once

#include <cstdint>
#include <optional>
#include <variant>

#include "strata/microfacet.h"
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
    DielectricInterface(double eta_above, double eta_below, const MicrofacetDistribution& distrib)
        : eta_above_(eta_above), eta_below_(eta_below), distrib_(distrib) {}

    /// Equal indices: light passes straight through, whatever the roughness.
    bool index_matched() const { return eta_above_ == eta_below_; }
    bool delta() const { return distrib_.smooth() || index_matched(); }
    bool opaque() const { return false; }
    double eta_above() const { return eta_above_; }
    double eta_below() const { return eta_below_; }
    const MicrofacetDistribution& distribution() const { return distrib_; }

    Spectrum f(const Vec3& wo, const Vec3& wi, TransportMode mode) const;
    double pdf(const Vec3& wo, const Vec3& wi, Lobes lobes = Lobes::All) const;
    InterfaceEval evaluate(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes, Lobes rev_lobes) const;
    std::optional<InterfaceSample> sample(const Vec3& wo, double uc, double u1, double u2,
                                          TransportMode mode, Lobes lobes = Lobes::All) const;
    /// Delta interfaces only (smooth or index-matched); cos_wo = wo.z.
    SpecularLobes specular(double cos_wo, TransportMode mode) const;

private:
    double eta_for(const Vec3& wo) const { return wo.z > 0 ? eta_below_ / eta_above_ : eta_above_ / eta_below_; }
    double eta_above_, eta_below_;
    MicrofacetDistribution distrib_;
};

/// Opaque conductor; eta and k are relative to the medium above it.
class ConductorInterface {
public:
    ConductorInterface(const Spectrum& eta, const Spectrum& k, const MicrofacetDistribution& distrib)
        : eta_(eta), k_(k), distrib_(distrib) {}

    bool delta() const { return distrib_.smooth(); }
    bool opaque() const { return true; }
    Spectrum fresnel(double cos_i) const;
    const MicrofacetDistribution& distribution() const { return distrib_; }

    Spectrum f(const Vec3& wo, const Vec3& wi, TransportMode mode) const;
    double pdf(const Vec3& wo, const Vec3& wi, Lobes lobes = Lobes::All) const;
    InterfaceEval evaluate(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes, Lobes rev_lobes) const;
    std::optional<InterfaceSample> sample(const Vec3& wo, double uc, double u1, double u2,
                                          TransportMode mode, Lobes lobes = Lobes::All) const;
    /// Smooth conductors only: the mirror's Fresnel reflectance (lit from above).
    SpecularLobes specular(double cos_wo, TransportMode mode) const;

private:
    Spectrum eta_, k_;
    MicrofacetDistribution distrib_;
};

/// Opaque Lambertian base, lit from above.
class LambertianInterface {
public:
    explicit LambertianInterface(const Spectrum& reflectance) : reflectance_(reflectance) {}

    bool delta() const { return false; }
    bool opaque() const { return true; }
    const Spectrum& reflectance() const { return reflectance_; }

    Spectrum f(const Vec3& wo, const Vec3& wi, TransportMode mode) const;
    double pdf(const Vec3& wo, const Vec3& wi, Lobes lobes = Lobes::All) const;
    InterfaceEval evaluate(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes, Lobes rev_lobes) const;
    std::optional<InterfaceSample> sample(const Vec3& wo, double uc, double u1, double u2,
                                          TransportMode mode, Lobes lobes = Lobes::All) const;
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
    Spectrum f(const Vec3& wo, const Vec3& wi, TransportMode mode) const {
        return std::visit([&](const auto& i) { return i.f(wo, wi, mode); }, v_);
    }
    double pdf(const Vec3& wo, const Vec3& wi, Lobes lobes = Lobes::All) const {
        return std::visit([&](const auto& i) { return i.pdf(wo, wi, lobes); }, v_);
    }
    InterfaceEval evaluate(const Vec3& wo, const Vec3& wi, TransportMode mode, Lobes lobes = Lobes::All,
                           Lobes rev_lobes = Lobes::All) const {
        return std::visit([&](const auto& i) { return i.evaluate(wo, wi, mode, lobes, rev_lobes); }, v_);
    }
    std::optional<InterfaceSample> sample(const Vec3& wo, double uc, double u1, double u2,
                                          TransportMode mode, Lobes lobes = Lobes::All) const {
        return std::visit([&](const auto& i) { return i.sample(wo, uc, u1, u2, mode, lobes); }, v_);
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
