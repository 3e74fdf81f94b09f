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

}  // namespace strata_bench
