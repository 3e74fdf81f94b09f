// Multiple scattering on a rough interface's microsurface (Heitz, Hanika,
// d'Eon and Dachsbacher, "Multiple-Scattering Microfacet BSDFs with the
// Smith Model", SIGGRAPH 2016): a random walk in height and direction over
// the same Smith microsurface that the single-scattering model describes,
// so that light bouncing between microfacets is kept instead of lost.
// The derivation is in docs/microsurface.md.
//
// Frames: directions are in the interface's frame (+z up) and point the way
// light propagates inside the walk; the functions below take and return the
// BSDF's directions, pointing away from the interface. A dielectric
// microsurface has two sides: seen from below it is the same height field
// mirrored (every direction and height negated), so one set of formulas in
// a "side frame" serves both.
#pragma once

#include <cstdint>

#include "strata/microfacet.h"
#include "strata/rng.h"
#include "strata/spectrum.h"
#include "strata/vector.h"

namespace strata {

/// Which microfacet model a rough dielectric or conductor uses.
///  * Single: light scatters once on the microsurface (Walter et al. 2007;
///    pbrt-v4, Mitsuba, layerlab); what bounces more than once is lost.
///  * Multiple: the Heitz et al. 2016 random walk, every order of bounces.
///    Its first order is the exact height-correlated Smith model: the Single
///    model's reflection, and for refraction the correlated G2 =
///    B(1 + Lambda_o, 1 + Lambda_i) where Single (like Walter et al. and
///    pbrt-v4) uses 1 / (1 + Lambda_o + Lambda_i); the two agree at normal
///    incidence and low roughness (docs/microsurface.md).
enum class Microsurface : std::uint8_t { Single, Multiple };

namespace microsurface {

/// The height-correlated shadowing-masking of a refraction, the share of
/// light met at a random height that escapes below along the other
/// direction: B(1 + Lambda_o, 1 + Lambda_i), from a log-gamma of our own
/// (std::lgamma writes the global signgam, a data race between threads).
/// 0 when either Lambda is infinite (a grazing direction).
double transmission_shadowing(double lambda_o, double lambda_i);

/// ln Gamma(x) for x > 0, thread-safe (Stirling's series after shifting x
/// to 12 or more; within 2e-14 of libm's lgamma, relative where |ln Gamma|
/// exceeds 1, as tests/core/microsurface_test.cpp checks).
double log_gamma(double x);

/// The walk's safety bound on bounces: far beyond any walk that happens
/// (at alpha 1 from grazing incidence the mean is ~3 and the tail geometric);
/// a walk that reaches it is lost (counted as absorbed).
inline constexpr int kMaxBounces = 256;

/// Heights are uniform on [-1, 1] (any height distribution gives the same
/// BSDF under Smith's model; this one has closed forms). C1 is its CDF.
inline double height_cdf(double h) { return h <= -1 ? 0.0 : h >= 1 ? 1.0 : 0.5 * (h + 1.0); }
inline double height_from_cdf(double c) { return 2.0 * c - 1.0; }
/// A height above the microsurface: where every walk starts.
inline constexpr double kAbove = 2.0;

/// Probability that a ray at height h heading along w (w.z > 0, up) leaves
/// without meeting the microsurface again: C1(h)^Lambda(w).
double escape_probability(const MicrofacetDistribution& D, const Vec3& w, double h);
/// The same from lambda = Lambda(w).
double escape_probability_from(double lambda, const Vec3& w, double h);

/// The height at which a ray from height h along w next meets the
/// microsurface, or +infinity when it escapes (only possible heading up).
double sample_height(const MicrofacetDistribution& D, const Vec3& w, double h, double u);
/// The same from lambda = Lambda(w), which a walk that needs it elsewhere
/// computes once.
double sample_height_from(double lambda, const Vec3& w, double h, double u);

/// What a microfacet is made of. Dielectric: eta_above and eta_below are
/// the media on either side of the (macro) interface. Conductor: eta and k
/// relative to the medium above; it has no lower side.
struct Facets {
    bool dielectric = true;
    double eta_above = 1, eta_below = 1.5;
    Spectrum eta{1.0}, k{0.0};
};

/// One walk's outcome: the direction it leaves along (away from the
/// interface) and its energy, the product of the facets' reflectances
/// (1 for a dielectric, which only chooses reflection or refraction by
/// Fresnel). In importance transport: a radiance-mode caller divides a
/// transmission by (eta_wi / eta_wo)^2.
struct WalkSample {
    Vec3 wi;
    Spectrum energy{0.0};
    int bounces = 0;
    bool ok = false;
};

/// The walk from wo (light arriving along -wo). uc, u1 and u2 drive the
/// first bounce (its Fresnel choice and its normal, so a caller's
/// stratification reaches it); everything else comes from rng.
WalkSample sample(const MicrofacetDistribution& D, const Facets& facets, const Vec3& wo, double uc, double u1,
                  double u2, Rng& rng);

/// An unbiased estimate, from one walk, of the density with which light
/// arriving along -wo leaves along wi after `min_bounces` bounces or more,
/// times the walk's energy: f(wo, wi) |cos wi| of those orders in
/// importance transport. Next-event estimation at every bounce from
/// min_bounces on (the facet's scattering density toward wi times the
/// probability of escaping along wi from that height). With `only` > 0, only
/// the bounce of that order contributes (the tests of each order).
Spectrum estimate(const MicrofacetDistribution& D, const Facets& facets, const Vec3& wo, const Vec3& wi, Rng& rng,
                  int min_bounces = 2, int only = 0);

}  // namespace microsurface
}  // namespace strata
