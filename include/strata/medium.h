// Homogeneous slabs and their Henyey-Greenstein phase function.
#pragma once

#include <cmath>
#include <limits>

#include "strata/spectrum.h"
#include "strata/vector.h"

namespace strata {

/// Henyey-Greenstein phase function over propagation directions: the
/// argument is the cosine between the direction of travel before and after
/// scattering, so g > 0 scatters forward. Symmetric, hence mode-free.
class HenyeyGreenstein {
public:
    // |g| below 1e-6 is exactly isotropic: the inverse-CDF sampler loses
    // precision there, and eval and sample must describe the same density.
    explicit HenyeyGreenstein(double g = 0) : g_(std::abs(g) < 1e-6 ? 0.0 : g) {}
    double g() const { return g_; }
    double eval(const Vec3& d_in, const Vec3& d_out) const { return eval_cos(dot(d_in, d_out)); }
    double eval_cos(double cos_theta) const;
    double pdf(const Vec3& d_in, const Vec3& d_out) const { return eval(d_in, d_out); }
    /// Sample an outgoing propagation direction; the weight eval/pdf is 1.
    Vec3 sample(const Vec3& d_in, double u1, double u2) const;

private:
    double g_;
};

/// A homogeneous slab between two interfaces. Extinction is per unit of
/// thickness; sigma_t = 0 in every channel makes it clear.
struct Slab {
    double ior = 1.5;
    double thickness = 1.0;  ///< may be +inf for a semi-infinite last slab
    Spectrum sigma_t{0.0};
    Spectrum albedo{1.0};
    HenyeyGreenstein phase{0.0};

    bool clear() const { return sigma_t.is_black(); }
    /// Light can scatter in the slab. A non-scattering slab (clear, or albedo
    /// 0: absorbing only) holds no vertex: walks cross it with its
    /// transmittance as a weight, never sampling an absorption that would end them.
    bool scatters() const { return !clear() && !albedo.is_black(); }
    bool infinite() const { return thickness == std::numeric_limits<double>::infinity(); }
};

}  // namespace strata
