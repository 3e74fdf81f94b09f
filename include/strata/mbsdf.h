// NVIDIA MDL measured BSDF files (.mbsdf, MDL Language Specification 1.10,
// appendix B "MBSDF file format"): a reader that evaluates f as an MDL
// renderer does, a writer, and the bake of a stack into one
// (docs/interchange.md, "Bake: MDL measured BSDF", has every convention and
// the MDL-SDK sources each one comes from).
//
// A table holds f (per steradian, no cosine) in RGB for an isotropic BSDF on
// a regular (theta_i, theta_o, delta_phi) grid: theta in [0, pi/2] in n_theta
// equal steps, delta_phi in [0, pi] in n_phi equal steps, one value per cell
// at the cell's centre. Reflection has light and viewer above the surface;
// transmission has the viewer above and the light below, its theta_i measured
// from -z.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "strata/estimators.h"
#include "strata/spectrum.h"
#include "strata/stack.h"
#include "strata/vector.h"

namespace strata {

/// A file that is not a valid MBSDF (or cannot be read or written), with the reason.
struct MbsdfError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// The grid coordinates of a direction pair: theta_i (of wi, or of its mirror
/// image above the surface for transmission), theta_o, and delta_phi in [0, pi].
struct MbsdfAngles {
    double theta_i = 0, theta_o = 0, delta_phi = 0;
};
/// wo must be above the surface (wo.z >= 0); wi above is reflection, below transmission.
MbsdfAngles mbsdf_angles(const Vec3& wi, const Vec3& wo);

/// One data block: RGB f at cell centres.
struct MbsdfTable {
    int n_theta = 0, n_phi = 0;
    /// 3 floats (R, G, B) per cell, cell (ti, to, p) at
    /// offset ti * n_phi * n_theta + to * n_phi + p (the file's order).
    std::vector<float> rgb;

    MbsdfTable() = default;
    MbsdfTable(int n_theta_, int n_phi_)
        : n_theta(n_theta_), n_phi(n_phi_), rgb(std::size_t(n_theta_) * std::size_t(n_theta_) * std::size_t(n_phi_) * 3, 0.0f) {}
    std::size_t cells() const { return std::size_t(n_theta) * std::size_t(n_theta) * std::size_t(n_phi); }
    std::size_t offset(int ti, int to, int p) const {
        return (std::size_t(ti) * std::size_t(n_theta) + std::size_t(to)) * std::size_t(n_phi) + std::size_t(p);
    }
    float* at(int ti, int to, int p) { return &rgb[offset(ti, to, p) * 3]; }
    const float* at(int ti, int to, int p) const { return &rgb[offset(ti, to, p) * 3]; }
    Spectrum value(int ti, int to, int p) const;
    void set(int ti, int to, int p, const Spectrum& s);

    /// Centres of the cells: theta_j = (j + 1/2) (pi/2) / n_theta, delta_phi_k = (k + 1/2) pi / n_phi.
    double theta(int j) const;
    double delta_phi(int k) const;
    /// Trilinear interpolation between cell centres, clamped to the first and
    /// last centre on every axis (a texture's linear filter with clamp addressing).
    Spectrum lookup(const MbsdfAngles& a) const;
};

struct Mbsdf {
    /// Header metadata, in file order (key, unescaped value).
    std::vector<std::pair<std::string, std::string>> metadata;
    bool has_reflection = false, has_transmission = false;
    MbsdfTable reflection, transmission;

    /// f(wi, wo) as an MDL renderer reads the file: wo above the surface;
    /// the reflection table for wi above, the transmission table for wi
    /// below; 0 for a missing block or a viewer below.
    Spectrum eval(const Vec3& wi, const Vec3& wo) const;
    /// The metadata value for `key`, or "" when absent.
    std::string meta(const std::string& key) const;
};

/// Parse a file's bytes; `source` names it in errors. Refuses a wrong header
/// or tag, a truncated or over-long file, a zero resolution, a size that
/// does not match, and NaN, infinite or negative values (MbsdfError).
Mbsdf parse_mbsdf(const std::string& bytes, const std::string& source = "<mbsdf>");
Mbsdf read_mbsdf(const std::string& path);
/// The file's bytes. Metadata values are escaped (\n, \", \\); characters
/// outside printable ASCII become '?'. Keys must be non-empty printable ASCII
/// without '=', '"' or spaces (MbsdfError otherwise).
std::string serialize_mbsdf(const Mbsdf& m);
/// Write through a temporary file and a rename: never a half-written file.
void write_mbsdf(const std::string& path, const Mbsdf& m);

/// A bake: every table value an estimate_eval.
struct MbsdfBakeOptions {
    int n_theta = 32, n_phi = 64;  // the CLI's defaults (docs/interchange.md: why)
    /// Samples per table value. Reflection is reciprocal, so one value serves
    /// both (ti, to) and (to, ti): its samples are split between the two
    /// orders of the directions (ceil and floor of half).
    std::uint64_t samples = 256;
    std::uint64_t seed = 1;
    Method method = Method::Uni;
    WalkOptions walk;
    ProgressFn progress = nullptr;  ///< fraction of cells done, from one thread at a time
    void* progress_user = nullptr;
};
struct MbsdfBake {
    Mbsdf mbsdf;  ///< tables only; the caller adds metadata
    /// Per-cell standard errors, the same layout as the tables.
    MbsdfTable reflection_stderr, transmission_stderr;
    Diagnostics diag;
    double seconds = 0;
};
/// Bake `stack` (transmission only when it is transmissive). In parallel;
/// the result depends on the seed only, not on the number of threads: each
/// estimate has its own seed, from the seed and the estimate's index.
/// Throws MbsdfError for an anisotropic stack (the format is isotropic).
MbsdfBake bake_mbsdf(const Stack& stack, const MbsdfBakeOptions& opt);
/// Why the stack cannot be baked into an isotropic table ("" when it can).
std::string mbsdf_anisotropy(const Stack& stack);

}  // namespace strata
