// A walk that samples its way through the stack until it leaves: the basis of
// albedo estimation and of BSDF sampling.
#include <cmath>

#include "strata/estimators.h"

namespace strata {

std::optional<ScatteredDirection> scatter_walk(const Stack& stack, const Vec3& w_start, TransportMode mode, Rng& rng,
                                               const WalkOptions& opt, Diagnostics* diag) {
    if (!(w_start.z != 0) || !is_finite(w_start)) return std::nullopt;
    const int n = stack.num_interfaces();
    if (w_start.z < 0 && !stack.transmissive()) return std::nullopt;
    if (diag) ++diag->walks;
    Spectrum beta(1.0);
    SpectralPath spectral = SpectralPath::start(stack, rng);
    bool delta = true;
    int j = w_start.z > 0 ? 0 : n - 1;
    Vec3 wb = w_start, d;
    double z = stack.depth(j);
    int slab = -1;
    for (std::uint32_t depth = 0;; ++depth) {
        // Interface vertex at j, arrived along -wb.
        const Interface& I = stack.interface(j);
        const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
        const auto s = I.sample(wb, uc, u1, u2, mode, Lobes::All);
        if (!s || !(s->pdf > 0)) return std::nullopt;
        beta *= s->f * (std::abs(s->wi.z) / s->pdf);
        delta = delta && s->delta;
        d = s->wi;
        if (diag) ++diag->vertices;
        slab = slab_toward(stack, j, d);
        if (slab < 0) {
            if (!beta.is_finite()) {
                if (diag) ++diag->invalid;
                return std::nullopt;
            }
            return ScatteredDirection{d, beta, delta};
        }
        // Flights and medium vertices until the next interface.
        for (;; ++depth) {
            if (!walk_continues(beta, depth, opt.safety_cap, opt, rng, diag)) return std::nullopt;
            const Flight fl = sample_flight(stack, slab, z, d, rng, spectral);
            if (fl.kind == Flight::Kind::Lost) return std::nullopt;
            beta *= fl.weight;
            z = fl.z;
            if (fl.kind == Flight::Kind::Interface) {
                j = fl.interface;
                wb = -d;
                break;
            }
            slab = fl.slab;
            delta = false;
            if (diag) ++diag->vertices;
            const double u1m = rng.next(), u2m = rng.next();
            d = stack.slab(slab).phase.sample(d, u1m, u2m);
        }
    }
}

}  // namespace strata
