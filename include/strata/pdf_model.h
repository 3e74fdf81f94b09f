// A deterministic density over sampled directions, fitted once per material,
// for multiple importance sampling in renderers.
//
// sample() (a radiance-mode scatter walk from wo) draws wi from a density
// nobody can evaluate exactly. The model splits that density by the walk's
// first vertex:
//  * the walk leaves at its first vertex (reflection off the entry interface,
//    or either lobe of a single-interface stack): that part is the interface's
//    own sampling density, evaluated exactly; its mass, the probability of
//    leaving there, is tabulated over |cos wo| (and, for an anisotropic entry,
//    over the azimuth of wo);
//  * the walk enters the stack and comes back out: that part is tabulated
//    from fit walks with a fixed seed, per row of |cos wo|, as a piecewise
//    constant density over (radius sqrt(1 - |cos wi|), azimuth relative to
//    wo folded into [0, pi]), per hemisphere, each exit spread bilinearly
//    over its four nearest bins, mixed with a small uniform defensive
//    density so that it is positive wherever f can be. The defaults cost
//    2-17 ms of CPU a material (docs/sampling.md).
// Both parts are divided by the probability that a walk succeeds, so the
// model describes the directions sample() actually returns. A
// mirror-symmetric stack (stack.h) fits the side above only and serves light
// from below with it: every table is relative to wo.
//
// Normalisation: the integral of pdf(wo, .) over the sphere is
// 1 - delta_probability(wo). Delta samples (whole walk specular) have no
// density; their share is delta_probability(wo). Every table row integrates
// to one by construction and rows are blended linearly in |cos wo|, so the
// only normalisation error is Monte Carlo noise in the lobe weights.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "strata/stack.h"
#include "strata/vector.h"
#include "strata/walk.h"

namespace strata {

struct PdfModelOptions {
    int rows = 8;                           ///< rows over |cos wo| in (0, 1]
    std::uint64_t walks_per_row = 768;      ///< fit walks per row
    int radial_bins = 12;                   ///< bins in sqrt(1 - |cos wi|)
    int azimuth_bins = 12;                  ///< bins of |phi_i - phi_o| in [0, pi]
    int smoothing_passes = 1;               ///< [1 2 1] blur passes over the table (noise vs. detail)
    double defensive = 0.05;                ///< uniform share of the inner part (positivity)
    std::uint64_t seed = 0x5eedf17ULL;
    WalkOptions walk;

    /// Round 1's default: 16 rows x 32768 walks on 24 x 24 bins, 0.1-0.5 s a
    /// material for a closer pdf (L1 0.08-0.18 on the examples against
    /// 0.12-0.27; the MIS variance it buys was within 4% in our measurements).
    static PdfModelOptions large() {
        PdfModelOptions o;
        o.rows = 16;
        o.walks_per_row = 1 << 15;
        o.radial_bins = o.azimuth_bins = 24;
        return o;
    }
};

class PdfModel {
public:
    PdfModel(const Stack& stack, const PdfModelOptions& options = {});

    /// Density (per steradian) of non-delta directions wi returned by a
    /// radiance-mode scatter walk from wo. Zero where no sample can land.
    double pdf(const Vec3& wo, const Vec3& wi) const;
    /// Probability that a successful sample is a delta (fully specular) one.
    double delta_probability(const Vec3& wo) const;
    /// Probability that a walk from wo returns a direction at all (model).
    double success_probability(const Vec3& wo) const;
    /// Directional albedo seen from wo, split by side: the mean sample
    /// weight, that is the integral of f(wi, wo) |cos wi| over wi on wo's side
    /// (R) and on the other (T), delta lobes included. Tabulated from the fit
    /// walks per row of |cos wo| and interpolated linearly in |cos wo|
    /// (extrapolated from the two end rows beyond them, never below 0), with
    /// the rows' standard errors carried the same way; zero for an invalid wo
    /// or one below an opaque stack.
    struct Albedo {
        Spectrum R{0.0}, T{0.0};
        Spectrum R_stderr{0.0}, T_stderr{0.0};
    };
    Albedo albedo(const Vec3& wo) const;

    const PdfModelOptions& options() const { return opt_; }

private:
    struct Side {  // wo above (entry = top interface) or below (entry = bottom)
        bool enabled = false;
        std::optional<Interface> entry;  // a copy: the model outlives no stack
        // Per row: inner non-delta and inner delta fractions of all walks,
        // and the inner density table [hemisphere][radial][azimuth].
        std::vector<double> p_inner, p_inner_delta;
        std::vector<std::vector<double>> table;
        // Table over sqrt|cos wo| of the probability of leaving at the first
        // vertex, one column per azimuth of wo in [0, pi/2] (one column for
        // an isotropic entry, whose probability ignores the azimuth).
        std::vector<std::vector<double>> p_first;
        // Per row: the fit walks' mean weight returned on wo's side and on the other.
        std::vector<Albedo> albedo;
    };
    struct Lookup {
        int row0 = 0, row1 = 0;
        double t = 0;
    };
    void fit_side(const Stack& stack, Side& side, bool top);
    Lookup row_lookup(double mu) const;
    double first_exit_mass(const Side& side, const Vec3& wo) const;
    double inner_density(const Side& side, const Lookup& l, const Vec3& wo, const Vec3& wi) const;
    int bin_of(const Vec3& wo, const Vec3& wi) const;  // -1 when outside the allowed hemispheres
    double bin_solid_angle(int radial, int azimuth) const;
    // Where wi falls in the table, in units of bins (radial, azimuth); hemisphere -1 outside it.
    struct TableCoordinates {
        int hemisphere = -1;
        double radial = 0, azimuth = 0;
    };
    TableCoordinates table_coordinates(const Vec3& wo, const Vec3& wi) const;
    bool splat(std::vector<double>& table, const Vec3& wo, const Vec3& wi) const;  // false outside the table

    PdfModelOptions opt_;
    int num_interfaces_ = 1;
    bool transmissive_ = false;
    bool can_scatter_diffusely_ = false;
    int hemis_ = 1;
    Side top_, bottom_;
};

}  // namespace strata
