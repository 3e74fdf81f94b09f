// The position-free random walk: depths and directions, no positions.
// Its pieces (free flight, vertex sampling, connection transmittance) are
// shared by every estimator.
#pragma once

#include <cmath>
#include <cstdint>

#include "strata/diagnostics.h"
#include "strata/rng.h"
#include "strata/stack.h"

namespace strata {

/// Walk controls. Russian roulette is on by default (unbiased). max_depth is an
/// optional, biased cap (0 = off); safety_cap bounds the work of one walk and
/// is counted in Diagnostics whenever it triggers.
struct WalkOptions {
    int max_depth = 0;
    /// Turning roulette off is unbiased too, only slower; benchmarks use it
    /// (with max_depth) to make walks of an exact length.
    bool russian_roulette = true;
    std::uint32_t safety_cap = 1u << 20;
};

/// Outcome of one free flight from depth z in slab `slab` along propagation direction d.
struct Flight {
    enum class Kind { Scatter, Interface, Lost } kind = Kind::Lost;
    int slab = -1;       ///< slab of a scattering vertex
    int interface = -1;  ///< interface reached
    double z = 0;        ///< depth of the new vertex
    Spectrum weight{0.0};  ///< integrand / pdf, per channel (albedo included at a scatter)
    double pdf = 0;        ///< depth density (scatter) or discrete probability (interface)
};

/// Path-level one-sample spectral MIS for chromatic extinction: one "hero"
/// channel, drawn uniformly per walk, samples every free flight, and the
/// path's density is the average over channels of the densities the walk
/// would have had with each channel as hero (the balance heuristic over
/// channels). Path weights then stay bounded by the channel count; drawing a
/// channel afresh per flight instead multiplies such ratios along the walk
/// and has heavy-tailed (practically infinite) variance in thick media.
struct SpectralPath {
    std::size_t hero = 0;
    Spectrum ratio{1.0};  ///< per-channel path density over their mean
    static SpectralPath start(const Stack& stack, Rng& rng);
};

/// Sample the next vertex along d, updating the walk's spectral state.
/// Flight::weight is the throughput factor; Flight::pdf is the per-segment
/// channel-averaged density (flight_pdf), a deterministic proxy used by the
/// bidirectional MIS weights.
Flight sample_flight(const Stack& stack, int slab, double z, const Vec3& d, Rng& rng, SpectralPath& path);

/// The density sample_flight() would give to the move from (slab_a, z_a) to
/// (slab_b, z_b) along d: a depth density if `to_interface` is false, the
/// probability of reaching the interface at z_b otherwise. Both depths must be
/// in one region, with z_b ahead of z_a along d.
double flight_pdf(const Stack& stack, int slab_a, double z_a, int slab_b, double z_b, const Vec3& d,
                  bool to_interface);

/// A connection between two depths of one region along d (from a to b): the
/// per-channel transmittance and the flight densities of each end as seen
/// from the other (a depth density when that end is a medium vertex, the
/// probability of reaching it when it lies on an interface). Equal to
/// transmittance() and flight_pdf() both ways, from one set of exponentials
/// in the common case of a single grey slab.
struct SegmentTransport {
    Spectrum tr{0.0};
    double pdf_ab = 0, pdf_ba = 0;
};
SegmentTransport segment_transport_general(const Stack& stack, int slab_a, double z_a, int slab_b, double z_b,
                                           const Vec3& d, bool a_medium, bool b_medium);
// Inline: bidirectional connections call it O(n_i n_o) times per sample.
inline SegmentTransport segment_transport(const Stack& stack, int slab_a, double z_a, int slab_b, double z_b,
                                          const Vec3& d, bool a_medium, bool b_medium) {
    if (slab_a != slab_b || !stack.slab(slab_a).sigma_t.is_grey())
        return segment_transport_general(stack, slab_a, z_a, slab_b, z_b, d, a_medium, b_medium);
    const double sigma = stack.slab(slab_a).sigma_t[0];
    const double sigma_mu = sigma / std::abs(d.z);
    const double tr = sigma > 0 ? std::exp(-sigma_mu * std::abs(z_a - z_b)) : 1.0;
    SegmentTransport st;
    st.tr = Spectrum(tr);
    st.pdf_ab = b_medium ? sigma_mu * tr : tr;
    st.pdf_ba = a_medium ? sigma_mu * tr : tr;
    return st;
}

/// The slab a direction leaving interface i enters (-1 for an exterior).
inline int slab_toward(const Stack& stack, int i, const Vec3& d) {
    return d.z > 0 ? stack.slab_above(i) : stack.slab_below(i);
}

/// The probability that I.sample(wo, ..., lobes) picks the delta lobe
/// taking wo to wi (reflection or transmission, chosen by the sides of wo and
/// wi), for a delta interface: the discrete "pdf" of a specular vertex in
/// MIS. Asks the sampler itself, so it can never disagree with it.
double delta_lobe_probability(const Interface& I, const Vec3& wo, const Vec3& wi, Lobes lobes);

/// Russian roulette on the throughput; returns false when the walk dies.
bool russian_roulette(Spectrum& beta, int depth, Rng& rng);

/// Whether a walk that has made `depth` vertices goes on: the optional
/// max_depth, the safety cap `cap` (both counted in diag when they stop it)
/// and Russian roulette, in that order. Every walk ends through here.
bool walk_continues(Spectrum& beta, std::uint32_t depth, std::uint32_t cap, const WalkOptions& opt, Rng& rng,
                    Diagnostics* diag);

}  // namespace strata
