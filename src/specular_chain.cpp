#include "strata/specular_chain.h"

#include <algorithm>
#include <cmath>

namespace strata {

namespace {
// 1 - r g per channel, bounded away from 0: the series converges for every
// reachable state (r < 1 there: light that reached a slab can leave it the
// way it came), so the bound only guards round-off.
Spectrum one_minus(const Spectrum& r, const Spectrum& g) {
    Spectrum d;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) d[c] = std::max(1.0 - r[c] * g[c], 1e-300);
    return d;
}
}  // namespace

void SpecularChain::solve(const Stack& stack, bool source_top, double mx, double my, TransportMode mode,
                          bool source_reflects) {
    source_top_ = source_top;
    num_slabs_ = stack.num_slabs();
    mx_ = mx;
    my_ = my;
    entries_.clear();
    const int m = num_slabs_, n = stack.num_interfaces();
    const double q2 = mx * mx + my * my;
    // Outward sweep: the slabs reached through delta interfaces, with their
    // interfaces' coefficients. wo.z of light heading away from the source,
    // arriving at a far interface, is +mu for a top source.
    for (int p = 0; p < m; ++p) {
        const int k = source_top ? p : m - 1 - p;
        const Slab& S = stack.slab(k);
        const double sin2 = q2 / (S.ior * S.ior);
        if (!(sin2 < 1.0)) break;  // no real direction here: total internal reflection before it
        Entry e;
        e.mu = std::sqrt(1.0 - sin2);
        const double c_away = source_top ? e.mu : -e.mu;
        const int near = source_top ? k : k + 1, far = source_top ? k + 1 : k;
        if (p > 0 || source_reflects) {
            const SpecularLobes l = stack.interface(near).specular(-c_away, mode);
            e.near_R = l.R;
            e.near_T = l.T;
        }
        if (S.infinite()) {  // nothing comes back from a semi-infinite slab
            entries_.push_back(e);
            break;
        }
        e.tau = stack.transmittance(k, stack.depth(k), k, stack.depth(k + 1), e.mu);
        const Interface& F = stack.interface(far);
        if (F.delta()) {
            const SpecularLobes l = F.specular(c_away, mode);
            e.far_R = l.R;
            e.far_T = l.T;
        }
        entries_.push_back(e);
        if (!F.delta() || far == 0 || far == n - 1) break;  // the chain ends at a scattering or outer interface
    }
    if (entries_.empty()) return;
    // Inward sweep: Rb, the reflectance of everything beyond each slab.
    const int P = int(entries_.size());
    entries_[std::size_t(P - 1)].Rb = entries_[std::size_t(P - 1)].far_R;
    for (int p = P - 2; p >= 0; --p) {
        Entry& e = entries_[std::size_t(p)];
        const Entry& b = entries_[std::size_t(p + 1)];
        const Spectrum g = b.tau * b.tau * b.Rb;
        e.Rb = e.far_R + e.far_T * g * b.near_T / one_minus(b.near_R, g);
    }
    // Outward again: the weights, each slab's series of bounces summed.
    Entry& first = entries_[0];
    first.A = Spectrum(1.0) / one_minus(first.near_R, first.tau * first.tau * first.Rb);
    for (int p = 0; p < P; ++p) {
        Entry& e = entries_[std::size_t(p)];
        e.B = e.Rb * e.tau * e.A;
        if (p + 1 < P) {
            Entry& b = entries_[std::size_t(p + 1)];
            b.A = e.far_T * e.tau * e.A / one_minus(b.near_R, b.tau * b.tau * b.Rb);
        }
    }
}

Vec3 SpecularChain::direction(const Stack& stack, int slab, bool away) const {
    const Entry& e = entries_[std::size_t(position(slab))];
    const double eta = stack.slab(slab).ior;
    const bool down = away == source_top_;
    return {mx_ / eta, my_ / eta, down ? -e.mu : e.mu};
}

Spectrum SpecularChain::weight(const Stack& stack, int slab, double z, bool away) const {
    const int p = position(slab);
    if (p < 0 || p >= int(entries_.size())) return Spectrum(0.0);
    const Entry& e = entries_[std::size_t(p)];
    const Spectrum& w = away ? e.A : e.B;
    if (w.is_black()) return w;
    // From the boundary the light enters the slab through, heading that way, to z.
    const int from = (away == source_top_) ? slab : slab + 1;
    return w * stack.transmittance(slab, stack.depth(from), slab, z, e.mu);
}

}  // namespace strata
