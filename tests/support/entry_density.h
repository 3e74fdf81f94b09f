// Directions drawn with the law of an interface's pdf(wo, .), for tests that
// integrate or histogram the first-exit lobe of a layered BSDF's pdf model
// (the entry interface's own density, possibly very sharp) by sampling it.
// A single-scattering interface's sample() draws exactly its pdf(); a
// multiple-scattering one's sample() is the microsurface walk, whose density
// is not its pdf() but a deterministic stand-in (interfaces.h,
// docs/microsurface.md). For those, half the directions come from the
// single-scattering twin's sampler and half uniformly from the sphere, each
// weighted by pdf / (the mixture's density): the weighted law is pdf(wo, .)
// again, with weights bounded by a few (the stand-in is the twin's density
// plus a cosine lobe).
#pragma once

#include "strata/constants.h"
#include "strata/interfaces.h"
#include "strata/rng.h"
#include "strata/sampling.h"

namespace strata::test {

/// n draws; add(w, weight) for each direction kept (E[sum of weights over a
/// set] / n = the integral of entry.pdf(wo, .) over it). Single-scattering
/// interfaces: their own samples with weight 1, as sample() draws them.
template <class Add>
void sample_entry_density(const Interface& entry, const Vec3& wo, int n, Rng& rng, Add&& add) {
    if (!entry.multiple_scattering()) {
        for (int i = 0; i < n; ++i) {
            const auto s = entry.sample(wo, rng.next(), rng.next(), rng.next(), TransportMode::Radiance);
            if (s && s->pdf > 0) add(s->wi, 1.0);
        }
        return;
    }
    const Interface twin = entry.single_scattering();
    for (int i = 0; i < n; ++i) {
        const double pick = rng.next(), u0 = rng.next(), u1 = rng.next(), u2 = rng.next();
        Vec3 w;
        if (pick < 0.5) {
            const auto s = twin.sample(wo, u0, u1, u2, TransportMode::Radiance);
            if (!s || !(s->pdf > 0)) continue;
            w = s->wi;
        } else {
            w = sample_uniform_sphere(u1, u2);
        }
        const double q = 0.5 * twin.pdf(wo, w) + 0.5 * kInv4Pi;
        const double p = entry.pdf(wo, w);
        if (p > 0) add(w, p / q);
    }
}

}  // namespace strata::test
