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

void SpecularChain::solve_run(const Stack& stack, const Stack::DeltaRun& run, TransportMode mode,
                              bool source_reflects) {
    if (run.slabs == 0) return;
    if (int(entries_.size()) < run.slabs) entries_.resize(std::size_t(run.slabs));
    const double q2 = mx_ * mx_ + my_ * my_;
    // Outward sweep: the slabs of the run that have a real direction, with
    // their interfaces' coefficients. wo.z of light heading away from the
    // source, arriving at a far interface, is +mu for light heading down.
    for (int p = 0; p < run.slabs; ++p) {
        const int k = slab_at(p);
        const Slab& S = stack.slab(k);
        const double sin2 = q2 / (S.ior * S.ior);
        if (!(sin2 < 1.0)) break;  // no real direction here: totally reflected before it
        Entry& e = entries_[std::size_t(p)];
        e.mu = std::sqrt(1.0 - sin2);
        const double c_away = down_ ? e.mu : -e.mu;
        e.near_R = e.near_T = e.far_R = e.far_T = e.tau = Spectrum(0.0);
        if (p > 0 || source_reflects) {
            const SpecularLobes l = stack.interface(down_ ? k : k + 1).specular(-c_away, mode);
            e.near_R = l.R;
            e.near_T = l.T;
        }
        const bool last = p + 1 == run.slabs;
        if (!S.infinite() && (!last || run.closed)) {  // nothing comes back from a semi-infinite slab
            const SpecularLobes l = stack.interface(down_ ? k + 1 : k).specular(c_away, mode);
            e.far_R = l.R;
            e.far_T = l.T;
        }
        ++count_;
    }
    if (count_ == 0) return;
    // The transmittance across a slab matters where light comes back through
    // it or goes on beyond it.
    const int P = count_;
    for (int p = 0; p < P; ++p) {
        Entry& e = entries_[std::size_t(p)];
        const int k = slab_at(p);
        if (!stack.slab(k).infinite() && (p + 1 < P || !e.far_R.is_black()))
            e.tau = stack.transmittance(k, stack.depth(k), k, stack.depth(k + 1), e.mu);
    }
    // Inward sweep: Rb, the reflectance of everything beyond each slab.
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

}  // namespace strata
