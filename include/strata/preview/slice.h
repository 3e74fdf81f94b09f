// BSDF slices: f(wi, wo) |cos theta_o| along the plane of incidence, the
// reflection and transmission halves, per estimator, with standard errors.
// `strata slice` writes them as CSV; the Python module returns them as arrays.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "strata/estimators.h"
#include "strata/stack.h"

namespace strata::preview {

struct SliceSettings {
    double theta_i = 0;     ///< polar angle of wi in degrees (> 90: light from below)
    double plane = 0;       ///< azimuth of the plane of incidence in degrees (wi lies at it)
    double step = 2;        ///< angular step in degrees, in [0.05, 45]
    std::vector<Method> methods{Method::Uni};
    std::uint64_t samples = 1 << 14;  ///< eval samples per point
    std::uint64_t seed = 1;
    ProgressFn progress = nullptr;
    void* progress_user = nullptr;
};

/// One point: the signed outgoing angle t in [-90, 90] (t > 0 lies on the
/// far side from wi, so the mirror direction is t = theta_i), on the side of
/// wi (reflection) or the other (transmission). Values at t = +-90 and on
/// the transmission side of an opaque stack are exactly 0.
struct SlicePoint {
    Method method = Method::Uni;
    bool transmission = false;
    double theta_o = 0;
    Spectrum value{0.0}, stderr_{0.0};  ///< f |cos theta_o| and its standard error, per channel
};

/// The outgoing direction of a slice point.
Vec3 slice_direction(double t_deg, double plane_deg, bool transmission, bool wi_above);

/// Every point, method by method, reflection then transmission, t ascending:
/// floor(180 / step) + 1 points per half. Point k's estimate has seed
/// settings.seed + k * 0x9e3779b97f4a7c15, so it depends on the seed and
/// its place only. `seconds` (when given) receives the estimators' time and
/// `diag` their counters.
std::vector<SlicePoint> compute_slice(const Stack& stack, const SliceSettings& settings, double* seconds = nullptr,
                                      Diagnostics* diag = nullptr);

/// The delta lobes a slice cannot show (eval leaves them out): their energy
/// (delta_lobe_energy, lobe.h) and where they point as
/// signed slice angles: the mirror direction at +theta_i, the transmitted
/// one by Snell's law between the exterior indices (NaN when nothing passes).
struct SliceDeltaLobes {
    Spectrum reflection{0.0}, transmission{0.0};
    double theta_reflection = 0, theta_transmission = 0;
};
SliceDeltaLobes slice_delta_lobes(const Stack& stack, double theta_i, std::uint64_t seed);

}  // namespace strata::preview
