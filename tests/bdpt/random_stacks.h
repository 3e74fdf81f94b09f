// Random layered stacks for the bidirectional tests: rough (sometimes
// smooth, anisotropic or Beckmann) dielectrics, scattering slabs with
// chromatic extinction, index-matched joins, and a dielectric, conductor or
// diffuse base.
#pragma once

#include "strata/rng.h"
#include "strata/stack.h"

namespace strata::test {

inline StackDesc random_stack_desc(Rng& rng, bool allow_smooth = true) {
    StackDesc d;
    d.name = "random";
    const int n = 2 + int(rng.next() * 3.0);  // 2..4 interfaces
    auto rough = [&](InterfaceDesc& i) {
        i.distribution = rng.next() < 0.3 ? Distribution::Beckmann : Distribution::GGX;
        if (allow_smooth && rng.next() < 0.2) {
            i.alpha_x = i.alpha_y = 0;
            return;
        }
        i.alpha_x = 0.05 + 0.6 * rng.next();
        i.alpha_y = rng.next() < 0.3 ? 0.05 + 0.6 * rng.next() : i.alpha_x;
    };
    for (int k = 0; k < n; ++k) {
        InterfaceDesc i;
        rough(i);
        if (k == n - 1) {
            const double r = rng.next();
            if (r < 0.35) {
                i.kind = InterfaceDesc::Kind::Diffuse;
                i.reflectance = Spectrum(0.3 + 0.6 * rng.next());
            } else if (r < 0.6) {
                i.kind = InterfaceDesc::Kind::Conductor;
                i.eta = Spectrum(0.2 + rng.next());
                i.k = Spectrum(2.0 + 2.0 * rng.next());
            }
        }
        d.interfaces.push_back(i);
    }
    for (int k = 0; k + 1 < n; ++k) {
        Slab s;
        s.ior = (k > 0 && rng.next() < 0.25) ? d.slabs.back().ior : 1.2 + 0.6 * rng.next();
        s.thickness = 0.2 + 1.3 * rng.next();
        if (rng.next() < 0.8) {
            const double sig = 0.2 + 1.8 * rng.next();
            s.sigma_t = rng.next() < 0.4 ? Spectrum(sig) * Spectrum({0.5, 1.0, 2.0}) : Spectrum(sig);
            s.albedo = Spectrum(0.5 + 0.49 * rng.next());
            s.phase = HenyeyGreenstein(-0.5 + 1.3 * rng.next());
        }
        d.slabs.push_back(s);
    }
    d.bottom_ior = 1.0 + 0.5 * rng.next();
    return d;
}

}  // namespace strata::test
