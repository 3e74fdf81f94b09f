// Microfacet normal distributions (GGX / Trowbridge-Reitz and Beckmann),
// isotropic or anisotropic, with Smith shadowing-masking and visible-normal
// sampling. All directions are in the interface's local frame (normal +z).
#pragma once

#include "strata/vector.h"

namespace strata {

enum class Distribution { GGX, Beckmann };
enum class Shadowing { HeightCorrelated, Separable };

/// Roughness below this is treated as a perfectly smooth (delta) interface:
/// such lobes are narrower than any double-precision evaluation can resolve.
inline constexpr double kSmoothAlpha = 1e-4;

class MicrofacetDistribution {
public:
    MicrofacetDistribution() = default;
    MicrofacetDistribution(Distribution type, double alpha_x, double alpha_y, Shadowing shadowing)
        : type_(type), ax_(alpha_x), ay_(alpha_y), shadowing_(shadowing) {
        // A rough surface with one axis below the smooth threshold (e.g.
        // roughness [0.1, 0]) would divide by a zero alpha in D and Lambda:
        // such an axis is as narrow as double precision resolves anyway.
        if (!smooth()) {
            ax_ = ax_ < kSmoothAlpha ? kSmoothAlpha : ax_;
            ay_ = ay_ < kSmoothAlpha ? kSmoothAlpha : ay_;
        }
    }

    bool smooth() const { return ax_ < kSmoothAlpha && ay_ < kSmoothAlpha; }
    double alpha_x() const { return ax_; }
    double alpha_y() const { return ay_; }
    Distribution type() const { return type_; }
    Shadowing shadowing() const { return shadowing_; }

    /// Normal distribution D(m), normalised so that the integral of D(m) m.z dm is 1.
    double D(const Vec3& m) const;
    /// Smith's auxiliary function Lambda(w).
    double Lambda(const Vec3& w) const;
    double G1(const Vec3& w) const { return 1.0 / (1.0 + Lambda(w)); }
    /// Shadowing-masking of the pair (height-correlated or separable).
    double G(const Vec3& wo, const Vec3& wi) const { return G_from_lambdas(Lambda(wo), Lambda(wi)); }
    double G_from_lambdas(double lambda_o, double lambda_i) const {
        if (shadowing_ == Shadowing::HeightCorrelated) return 1.0 / (1.0 + lambda_o + lambda_i);
        return 1.0 / ((1.0 + lambda_o) * (1.0 + lambda_i));
    }
    /// Density of visible normals seen from w: G1(w) max(0, w.m) D(m) / |w.z|.
    double D_visible(const Vec3& w, const Vec3& m) const;
    /// Sample a normal from D_visible(w, .) (w may lie in either hemisphere;
    /// the returned m always has m.z > 0).
    Vec3 sample_visible(const Vec3& w, double u1, double u2) const;
    /// Sample a normal from the distribution of normals visible from w,
    /// max(0, w.m) D(m) / ((1 + Lambda_signed(w)) w.z), for w in either
    /// hemisphere without mirroring it: a ray inside the microsurface's
    /// height field can meet it while heading up (multiple scattering,
    /// microsurface.h). m.z > 0 always.
    Vec3 sample_visible_from(const Vec3& w, double u1, double u2) const;
    /// Smith's Lambda extended to downward directions: Lambda(w) for w.z > 0,
    /// -1 - Lambda(-w) for w.z < 0 (the ray is certain to meet the surface).
    double Lambda_signed(const Vec3& w) const { return w.z > 0 ? Lambda(w) : -1.0 - Lambda(w); }
    /// Density of sample_visible_from(w, ., .) at m (0 when m is not visible from w).
    double D_visible_from(const Vec3& w, const Vec3& m) const { return D_visible_from(w, m, Lambda_signed(w)); }
    /// The same from lambda_signed = Lambda_signed(w), for a caller that has it.
    double D_visible_from(const Vec3& w, const Vec3& m, double lambda_signed) const;

private:
    Distribution type_ = Distribution::GGX;
    double ax_ = 0, ay_ = 0;
    Shadowing shadowing_ = Shadowing::HeightCorrelated;
};

}  // namespace strata
