#include "strata/walk.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strata {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Per-channel transmittance over a depth segment of length `seg` at |cos| mu
// (one exponential when the extinction is grey, the common case).
Spectrum segment_transmittance(const Slab& s, double seg, double mu) {
    if (s.sigma_t.is_grey()) return Spectrum(s.sigma_t[0] > 0 ? std::exp(-s.sigma_t[0] * seg / mu) : 1.0);
    Spectrum tr;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) tr[c] = s.sigma_t[c] > 0 ? std::exp(-s.sigma_t[c] * seg / mu) : 1.0;
    return tr;
}

// The spectral-MIS probability of crossing a segment, and the density of
// scattering at its end (per unit depth): averages over the channels.
// A non-scattering slab is crossed with probability 1 (its transmittance is a
// weight, not a density) and holds no vertex.
double pass_probability(const Slab& s, double seg, double mu) {
    return s.scatters() ? segment_transmittance(s, seg, mu).average() : 1.0;
}
double scatter_density(const Slab& s, double seg, double mu) {
    return s.scatters() ? (s.sigma_t * segment_transmittance(s, seg, mu)).average() / mu : 0.0;
}

// Next slab along d after crossing interface i (interior index-matched only).
int next_slab(int slab, const Vec3& d) { return d.z < 0 ? slab + 1 : slab - 1; }
int boundary_interface(int slab, const Vec3& d) { return d.z < 0 ? slab + 1 : slab; }
bool crosses_freely(const Stack& stack, int i) {
    return i > 0 && i + 1 < stack.num_interfaces() && stack.interface(i).index_matched();
}
}  // namespace

Flight sample_flight(const Stack& stack, int slab, double z, const Vec3& d, Rng& rng, SpectralPath& path) {
    Flight fl;
    const double mu = std::abs(d.z);
    if (!(mu > 0) || slab < 0) return fl;  // horizontal: measure zero, contributes nothing
    fl.weight = Spectrum(1.0);
    fl.pdf = 1.0;
    // Folds one event with per-channel densities p (and integrand g = albedo * p
    // for a scatter, p for a crossing) into the path's channel MIS state.
    auto fold = [&](const Spectrum& p, const Spectrum& g) {
        // Grey densities leave the ratios alone (their average is 1 after every
        // fold), so the channel MIS density is p itself.
        if (p.is_grey()) {
            fl.weight *= g / p[0];
            fl.pdf *= p[0];
            return;
        }
        const double m = (path.ratio * p).average();
        fl.weight *= g / m;
        path.ratio = path.ratio * p / m;
        fl.pdf *= p.average();
    };
    for (;;) {
        const Slab& s = stack.slab(slab);
        const int b = boundary_interface(slab, d);
        const double zb = stack.depth(b);
        const double seg = std::abs(z - zb);
        if (s.scatters()) {
            const double sig = s.sigma_t[path.hero];
            const double u = rng.next();
            const double t = sig > 0 ? -std::log1p(-u) * mu / sig : kInf;
            if (t < seg) {
                // Grey extinction: the transmittance to the sampled distance is 1 - u.
                const Spectrum tr = s.sigma_t.is_grey() ? Spectrum(1.0 - u) : segment_transmittance(s, t, mu);
                const Spectrum p = s.sigma_t * tr / mu;
                fold(p, s.albedo * p);
                fl.kind = Flight::Kind::Scatter;
                fl.slab = slab;
                fl.z = d.z < 0 ? z - t : z + t;
                return fl;
            }
            if (seg == kInf) { fl.kind = Flight::Kind::Lost; return fl; }
            const Spectrum tr = segment_transmittance(s, seg, mu);
            fold(tr, tr);
        } else if (seg == kInf) {
            fl.kind = Flight::Kind::Lost;
            return fl;
        } else if (!s.clear()) {
            // Absorbing only: the transmittance is applied, not sampled.
            fl.weight *= segment_transmittance(s, seg, mu);
            if (fl.weight.is_black()) { fl.kind = Flight::Kind::Lost; return fl; }
        }
        z = zb;
        if (crosses_freely(stack, b)) { slab = next_slab(slab, d); continue; }
        fl.kind = Flight::Kind::Interface;
        fl.interface = b;
        fl.slab = slab;
        fl.z = zb;
        return fl;
    }
}

SpectralPath SpectralPath::start(const Stack& stack, Rng& rng) {
    SpectralPath p;
    if (stack.chromatic())
        p.hero = std::min<std::size_t>(Spectrum::size() - 1, std::size_t(rng.next() * double(Spectrum::size())));
    return p;
}

double flight_pdf(const Stack& stack, int slab_a, double z_a, int slab_b, double z_b, const Vec3& d,
                  bool to_interface) {
    const double mu = std::abs(d.z);
    if (!(mu > 0)) return 0;
    double pdf = 1.0;
    int slab = slab_a;
    double z = z_a;
    for (int guard = 0; guard <= stack.num_slabs(); ++guard) {
        const Slab& s = stack.slab(slab);
        if (slab == slab_b) {
            const double seg = std::abs(z - z_b);
            return pdf * (to_interface ? pass_probability(s, seg, mu) : scatter_density(s, seg, mu));
        }
        const int b = boundary_interface(slab, d);
        pdf *= pass_probability(s, std::abs(z - stack.depth(b)), mu);
        if (!crosses_freely(stack, b)) return 0;
        z = stack.depth(b);
        slab = next_slab(slab, d);
        if (slab < 0 || slab >= stack.num_slabs()) return 0;
    }
    return 0;
}

SegmentTransport segment_transport_general(const Stack& stack, int slab_a, double z_a, int slab_b, double z_b,
                                           const Vec3& d, bool a_medium, bool b_medium) {
    SegmentTransport st;
    st.tr = stack.transmittance(slab_a, z_a, slab_b, z_b, std::abs(d.z));
    st.pdf_ab = flight_pdf(stack, slab_a, z_a, slab_b, z_b, d, !b_medium);
    st.pdf_ba = flight_pdf(stack, slab_b, z_b, slab_a, z_a, -d, !a_medium);
    return st;
}

double delta_lobe_probability(const Interface& I, const Vec3& wo, const Vec3& wi, Lobes lobes) {
    const bool reflect = wo.z * wi.z > 0;
    // uc = 0 selects reflection whenever it has positive probability, uc just
    // below 1 selects transmission likewise.
    const double uc = reflect ? 0.0 : 0.99999999999999989;
    const auto s = I.sample(wo, uc, 0.5, 0.5, TransportMode::Radiance, lobes);
    if (!s || !s->delta || (wo.z * s->wi.z > 0) != reflect) return 0;
    return s->pdf;
}

bool russian_roulette(Spectrum& beta, int depth, Rng& rng, double survivor) {
    const double m = beta.max();
    if (depth < 4 || m >= kRouletteThreshold) return true;
    const double p = std::min(1.0, m / std::max(survivor, kRouletteThreshold));  // survival probability
    if (rng.next() < 1.0 - p) return false;
    beta /= p;
    return true;
}

bool walk_continues(Spectrum& beta, std::uint32_t depth, std::uint32_t cap, const WalkOptions& opt, Rng& rng,
                    Diagnostics* diag, double survivor) {
    if (opt.max_depth > 0 && depth >= std::uint32_t(opt.max_depth)) {
        if (diag) ++diag->depth_limited;
        return false;
    }
    if (depth >= cap) {
        if (diag) ++diag->safety_capped;
        return false;
    }
    return !opt.russian_roulette || russian_roulette(beta, int(depth), rng, survivor);
}

}  // namespace strata
