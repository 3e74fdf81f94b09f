// Reference stacks shared by several benchmark files.
#pragma once

#include "strata/stack.h"

namespace strata_bench {

/// The README's reference coated diffuse, M1: a rough coat (GGX alpha 0.3,
/// IOR 1.5), a scattering slab of optical depth 0.5 (albedo 0.8, g 0.3), a
/// diffuse base of reflectance 0.6. `coat`: the coat's microsurface.
inline strata::StackDesc m1_coated_diffuse(strata::Microsurface coat = strata::Microsurface::Single) {
    using namespace strata;
    StackDesc d;
    InterfaceDesc top;
    top.alpha_x = top.alpha_y = 0.3;
    top.microsurface = coat;
    InterfaceDesc base;
    base.kind = InterfaceDesc::Kind::Diffuse;
    base.reflectance = Spectrum(0.6);
    Slab slab;
    slab.ior = 1.5;
    slab.thickness = 0.5;
    slab.sigma_t = Spectrum(1.0);
    slab.albedo = Spectrum(0.8);
    slab.phase = HenyeyGreenstein(0.3);
    d.interfaces = {top, base};
    d.slabs = {slab};
    return d;
}

/// A slab's medium: thickness, extinction, single-scattering albedo and HG g.
inline void set_medium(strata::Slab& s, double thickness, strata::Spectrum sigma_t, strata::Spectrum albedo, double g) {
    s.thickness = thickness;
    s.sigma_t = sigma_t;
    s.albedo = albedo;
    s.phase = strata::HenyeyGreenstein(g);
}

/// M2, smooth plastic: a smooth coat (IOR 1.5) over a clear slab and a
/// coloured diffuse base (0.7, 0.2, 0.1).
inline strata::StackDesc m2_smooth_plastic() {
    using namespace strata;
    StackDesc d = m1_coated_diffuse();
    d.interfaces[0].alpha_x = d.interfaces[0].alpha_y = 0;
    d.interfaces[1].reflectance = Spectrum({0.7, 0.2, 0.1});
    set_medium(d.slabs[0], 0.1, Spectrum(0.0), Spectrum(1.0), 0.0);
    return d;
}

/// M3, coated conductor (pbrt-v4's coatedconductor shape): a GGX alpha 0.2
/// coat of IOR 1.5, an absorbing-only slab of optical depth 0.1, a GGX alpha
/// 0.2 copper-like conductor (eta 0.2, 0.92, 1.1; k 3.9, 2.45, 2.14).
inline strata::StackDesc m3_coated_conductor() {
    using namespace strata;
    StackDesc d = m1_coated_diffuse();
    d.interfaces[0].alpha_x = d.interfaces[0].alpha_y = 0.2;
    InterfaceDesc metal;
    metal.kind = InterfaceDesc::Kind::Conductor;
    metal.alpha_x = metal.alpha_y = 0.2;
    metal.eta = Spectrum({0.2, 0.92, 1.1});
    metal.k = Spectrum({3.9, 2.45, 2.14});
    d.interfaces[1] = metal;
    set_medium(d.slabs[0], 0.1, Spectrum(1.0), Spectrum(0.0), 0.0);
    return d;
}

/// M4, thick bright coat: M1 with a slab of optical depth 4 and albedo 0.95
/// (isotropic) under the alpha 0.3 coat, over the diffuse 0.6.
inline strata::StackDesc m4_thick_bright() {
    using namespace strata;
    StackDesc d = m1_coated_diffuse();
    set_medium(d.slabs[0], 4.0, Spectrum(1.0), Spectrum(0.95), 0.0);
    return d;
}

}  // namespace strata_bench
