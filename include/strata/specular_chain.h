// Deterministic transport through the delta part of a stack: smooth
// reflections and refractions, index-matched crossings and unscattered
// crossings of slabs.
//
// All interfaces are parallel, so the horizontal momentum eta * d.xy of a
// direction (the Snell invariant) is the same in every slab: a delta event
// or an unscattered flight changes only the sign of d.z and the weight. Light
// injected at an outer interface, heading inward, therefore spreads over the
// states (slab, heading) of the slabs it can reach through delta interfaces,
// and the weight of each state sums every internal reflection. It is a
// geometric series per slab, solved exactly by the adding method in one sweep
// each way (docs/unidirectional.md, "Specular chains"). The unidirectional
// estimator uses it to connect a scattering vertex to the exit through any
// chain of smooth, index-matched and non-scattering layers.
#pragma once

#include <cmath>
#include <vector>

#include "strata/stack.h"

namespace strata {

class SpecularChain {
public:
    /// Light of unit weight enters the slab inside the top (source_top) or
    /// bottom outer interface, heading inward with horizontal momentum
    /// (mx, my) = eta * d.xy, and is transported in `mode`. With
    /// `source_reflects`, light coming back to the source interface is
    /// reflected by its delta lobe (a smooth or index-matched source);
    /// otherwise it stops there (a rough source is not part of the chain).
    /// Light stops at every non-delta interface and never comes back from a
    /// semi-infinite slab. Reuses its storage: no allocation once grown.
    void solve(const Stack& stack, bool source_top, double mx, double my, TransportMode mode, bool source_reflects) {
        const int first = source_top ? 0 : stack.num_slabs() - 1;
        start(first, source_top, mx, my);
        const Stack::DeltaRun& run = stack.outer_delta_run(source_top);
        // Inline, the common case: one slab, a scattering interface beyond it
        // and nothing reflected back at the source. Light only crosses the slab.
        if (run.slabs == 1 && !run.closed && !source_reflects) {
            const double eta = stack.slab(first).ior;
            const double sin2 = (mx * mx + my * my) / (eta * eta);
            if (!(sin2 < 1.0)) return;
            if (entries_.empty()) entries_.resize(1);
            Entry& e = entries_[0];
            e.mu = std::sqrt(1.0 - sin2);
            e.A = Spectrum(1.0);
            e.B = Spectrum(0.0);
            count_ = 1;
            return;
        }
        solve_run(stack, run, mode, source_reflects);
    }
    /// The same for light entering `slab` through the interface above it,
    /// heading down (or through the one below it, heading up): a source
    /// inside the stack.
    void solve_from(const Stack& stack, int slab, bool down, double mx, double my, TransportMode mode,
                    bool source_reflects) {
        start(slab, down, mx, my);
        solve_run(stack, stack.delta_run_from(slab, down), mode, source_reflects);
    }

    /// Whether light from an outer source can ever be found in `slab` heading
    /// away (or back toward it), whatever its momentum: the slab lies in the
    /// source's delta run, and light heading back needs a delta reflection
    /// beyond it. A cheap test before solving.
    static bool may_carry(const Stack& stack, bool source_top, int slab, bool away) {
        const Stack::DeltaRun& run = stack.outer_delta_run(source_top);
        const int p = source_top ? slab : stack.num_slabs() - 1 - slab;
        if (p < 0 || p >= run.slabs) return false;
        return away || p + 1 < run.slabs || run.closed;
    }
    /// True when the light reaches `slab` (through delta interfaces only, and
    /// with a real direction there).
    bool reaches(int slab) const {
        const int p = position(slab);
        return p >= 0 && p < count_;
    }
    /// The light's propagation direction in a reached slab, heading away from
    /// the source (or back toward it, after a reflection).
    Vec3 direction(const Stack& stack, int slab, bool away) const {
        const Entry& e = entries_[std::size_t(position(slab))];
        const double eta = stack.slab(slab).ior;
        return {mx_ / eta, my_ / eta, away == down_ ? -e.mu : e.mu};
    }
    /// Total weight of the light at depth z of `slab` heading away from the
    /// source (or toward it): every delta path from the source to that state,
    /// with the slabs' transmittance along it. Zero where it does not reach.
    Spectrum weight(const Stack& stack, int slab, double z, bool away) const {
        if (!reaches(slab)) return Spectrum(0.0);
        const Entry& e = entries_[std::size_t(position(slab))];
        const Spectrum& w = away ? e.A : e.B;
        if (w.is_black()) return w;
        // From the boundary the light enters the slab through, heading that way, to z.
        const int from = (away == down_) ? slab : slab + 1;
        return w * stack.transmittance(slab, stack.depth(from), slab, z, e.mu);
    }

private:
    struct Entry {
        double mu = 0;           ///< |cos| in the slab
        Spectrum tau{0.0};       ///< transmittance across the slab at mu
        Spectrum near_R{0.0};    ///< reflection back away, of light heading toward the source at the near interface
        Spectrum near_T{0.0};    ///< transmission toward the source there
        Spectrum far_R{0.0};     ///< reflection back, of light heading away at the far interface
        Spectrum far_T{0.0};     ///< transmission away from the source there
        Spectrum Rb{0.0};        ///< reflectance of everything beyond, seen from the slab's far side
        Spectrum A{0.0};         ///< weight heading away, at the near (source-side) boundary
        Spectrum B{0.0};         ///< weight heading toward the source, at the far boundary
    };
    void start(int first, bool down, double mx, double my) {
        first_ = first;
        down_ = down;
        mx_ = mx;
        my_ = my;
        count_ = 0;
    }
    int position(int slab) const { return down_ ? slab - first_ : first_ - slab; }
    int slab_at(int p) const { return down_ ? first_ + p : first_ - p; }
    void solve_run(const Stack& stack, const Stack::DeltaRun& run, TransportMode mode, bool source_reflects);

    int first_ = 0;               ///< the slab the light enters first
    bool down_ = true;            ///< heading away from the source is heading down
    double mx_ = 0, my_ = 0;
    int count_ = 0;               ///< slabs reached, from the source
    std::vector<Entry> entries_;  ///< by position from the source; the first count_ are valid
};

}  // namespace strata
