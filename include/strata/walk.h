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
    const Slab& s = stack.slab(slab_a);
    const double sigma = s.sigma_t[0];
    const double sigma_mu = sigma / std::abs(d.z);
    const double tr = sigma > 0 ? std::exp(-sigma_mu * std::abs(z_a - z_b)) : 1.0;
    // A non-scattering slab is crossed with probability 1 (flight_pdf).
    const double pass = s.scatters() ? tr : 1.0;
    SegmentTransport st;
    st.tr = Spectrum(tr);
    st.pdf_ab = b_medium ? sigma_mu * tr : pass;
    st.pdf_ba = a_medium ? sigma_mu * tr : pass;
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

/// What a walk samples. There is one walk (random_walk below) under every
/// estimator and the sampler; only these lobe rules differ:
///  * Estimate: the entrance transmits and the outer interfaces reflect from
///    inside, so the walk never leaves the stack. Light leaving toward the
///    query counts through the estimator's connections (and the entrance's
///    own reflection through its direct term); light leaving elsewhere is lost.
///  * Sample: every lobe everywhere; the walk ends by leaving the stack (a
///    sampled direction) or by dying.
enum class WalkPurpose : std::uint8_t { Estimate, Sample };

/// The lobes the walk samples at interface i reached from inside: estimating
/// f, an outer interface's reflection only (light leaving is counted by the
/// connections); sampling a direction, every lobe.
inline Lobes inner_lobes(const Stack& stack, int i, WalkPurpose purpose) {
    const bool outer = i == 0 || i == stack.num_interfaces() - 1;
    return outer && purpose == WalkPurpose::Estimate ? Lobes::Reflection : Lobes::All;
}

/// A vertex of a walk, as the walk reaches it.
struct WalkVertex {
    Spectrum beta{1.0};        ///< throughput on arrival, before this vertex scatters
    double z = 0;              ///< depth
    int iface = -1;            ///< interface index, or -1 for a medium vertex
    int slab = -1;             ///< slab of a medium vertex
    Vec3 w_in;                 ///< propagation direction of arrival (-w_start at the entrance)
    Lobes lobes = Lobes::All;  ///< lobes sampled here
    bool delta = false;        ///< a delta interface: it scatters only into discrete directions
    double pdf_depth = 1;      ///< density (medium) or probability (interface) of the flight to it; 1 at the entrance
    bool medium() const { return iface < 0; }
};

/// The direction a vertex sampled.
struct WalkScatter {
    Vec3 w_out;            ///< propagation direction
    Spectrum f{0.0};       ///< interface f (for a delta lobe its coefficient over |cos|), or the phase function
    double pdf = 0;        ///< its density (for a delta lobe, the lobe's probability)
    bool delta = false;    ///< a delta lobe
    Spectrum beta{0.0};    ///< throughput after the vertex: beta f |cos| / pdf (beta for a phase sample)
    int slab = -1;         ///< slab w_out enters, -1 when it leaves the stack
};

/// The walk: from the entrance of w_start (the direction it arrives from,
/// pointing away from the surface) through flights and vertices until it
/// dies, leaves or reaches `cap` vertices. The visitor sees every vertex
/// before it scatters (at_vertex: what connections start from) and every
/// sampled direction (scattered). A template, so the per-vertex calls are
/// static: no virtual dispatch in the walk.
/// A vertex that scatters diffusely: a medium event or a diffuse interface
/// (what a renderer's lobe flags call Diffuse; other non-delta vertices are
/// glossy).
inline bool scatters_diffusely(const Stack& stack, const WalkVertex& v) {
    return v.medium() || stack.interface(v.iface).diffuse();
}

/// Sample values for the walk's first interface event (lobe choice, then
/// the 2-D sample), given by a renderer's sampler instead of drawn from the
/// walk's Rng, so that its stratification reaches the entrance.
struct EntranceSample {
    double uc = 0, u1 = 0, u2 = 0;
};

/// `survivor`: the throughput a walk carries on after surviving Russian
/// roulette (russian_roulette below).
template <class Visitor>
void random_walk(const Stack& stack, const Vec3& w_start, TransportMode mode, WalkPurpose purpose, Rng& rng,
                 const WalkOptions& opt, std::uint32_t cap, Diagnostics* diag, Visitor& visitor,
                 const EntranceSample* entrance = nullptr, double survivor = 1.0);

/// Russian roulette starts after four vertices, when the throughput's
/// largest channel falls below this.
inline constexpr double kRouletteThreshold = 0.25;
/// Survivor weights: the classic rule (survive with probability max(beta),
/// carry 1 on), and the one that keeps survivors at the threshold (survive
/// with probability max(beta) / kRouletteThreshold): longer walks, far
/// smaller weights (docs/unidirectional.md, "Russian roulette").
inline constexpr double kClassicSurvivor = 1.0;
inline constexpr double kThresholdSurvivor = kRouletteThreshold;

/// Russian roulette on the throughput: below kRouletteThreshold the walk
/// survives with probability max(beta) / survivor (survivor >=
/// kRouletteThreshold) and beta is divided by it. Returns false when the
/// walk dies. Unbiased for any survivor.
bool russian_roulette(Spectrum& beta, int depth, Rng& rng, double survivor = kClassicSurvivor);

/// Whether a walk that has made `depth` vertices goes on: the optional
/// max_depth, the safety cap `cap` (both counted in diag when they stop it)
/// and Russian roulette, in that order. Every walk ends through here.
bool walk_continues(Spectrum& beta, std::uint32_t depth, std::uint32_t cap, const WalkOptions& opt, Rng& rng,
                    Diagnostics* diag, double survivor = kClassicSurvivor);

// ------------------------------------------------------------------ the walk

template <class Visitor>
void random_walk(const Stack& stack, const Vec3& w_start, TransportMode mode, WalkPurpose purpose, Rng& rng,
                 const WalkOptions& opt, std::uint32_t cap, Diagnostics* diag, Visitor& visitor,
                 const EntranceSample* entrance, double survivor) {
    const int n = stack.num_interfaces();
    const bool estimate = purpose == WalkPurpose::Estimate;
    if (diag) ++diag->walks;
    SpectralPath spectral = SpectralPath::start(stack, rng);
    WalkVertex v;
    v.iface = w_start.z > 0 ? 0 : n - 1;
    v.z = stack.depth(v.iface);
    v.w_in = -w_start;
    v.lobes = estimate ? Lobes::Transmission : Lobes::All;
    v.delta = stack.interface(v.iface).delta();
    for (std::uint32_t depth = 0;; ++depth) {
        if (diag) ++diag->vertices;
        visitor.at_vertex(v);
        WalkScatter s;
        if (v.medium()) {
            const HenyeyGreenstein& phase = stack.slab(v.slab).phase;
            const double u1 = rng.next(), u2 = rng.next();
            s.w_out = phase.sample(v.w_in, u1, u2);
            s.pdf = phase.pdf(v.w_in, s.w_out);
            s.f = Spectrum(s.pdf);  // the phase function is its own density
            s.beta = v.beta;
            s.slab = v.slab;
        } else {
            EntranceSample u;
            if (depth == 0 && entrance) u = *entrance;
            else u = {rng.next(), rng.next(), rng.next()};
            const auto is = stack.interface(v.iface).sample(-v.w_in, u.uc, u.u1, u.u2, mode, v.lobes, &rng);
            if (!is || !(is->pdf > 0) || is->wi.z == 0) return;
            s.w_out = is->wi;
            s.f = is->f;
            s.pdf = is->pdf;
            s.delta = is->delta;
            s.beta = v.beta * is->f * (std::abs(is->wi.z) / is->pdf);
            s.slab = slab_toward(stack, v.iface, is->wi);
        }
        visitor.scattered(v, s);
        if (s.slab < 0 || s.beta.is_black()) return;
        Spectrum beta = s.beta;
        if (!walk_continues(beta, depth, cap, opt, rng, diag, survivor)) return;
        const Flight fl = sample_flight(stack, s.slab, v.z, s.w_out, rng, spectral);
        if (fl.kind == Flight::Kind::Lost) return;
        v.beta = beta * fl.weight;
        v.z = fl.z;
        v.w_in = s.w_out;
        v.pdf_depth = fl.pdf;
        if (fl.kind == Flight::Kind::Interface) {
            v.iface = fl.interface;
            v.slab = -1;
            v.lobes = inner_lobes(stack, fl.interface, purpose);
            v.delta = stack.interface(fl.interface).delta();
        } else {
            v.iface = -1;
            v.slab = fl.slab;
            v.lobes = Lobes::All;
            v.delta = false;
        }
    }
}

}  // namespace strata
