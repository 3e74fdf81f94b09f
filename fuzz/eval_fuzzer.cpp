// libFuzzer target: eval and sample on fuzzed stacks and directions.
//
// The input bytes drive the same wild stack generator as the property
// tests (extreme roughness, thickness, extinction, albedo, g, IORs,
// conductors, up to 64 interfaces) and two directions (grazing and
// horizontal included). Properties, for every estimator:
//  * eval samples are finite and non-negative, nothing is counted invalid;
//  * scatter walks (BSDF sampling, radiance mode; albedo, importance mode)
//    return finite, non-negative weights and unit, off-horizon directions;
//  * energy: in achromatic media an importance-mode walk carries at most 1
//    (every vertex weight is G/G1, F/F or an albedo; roulette rescales to 1),
//    so R + T <= 1 holds sample by sample;
//  * LayeredBSDF (when the input asks for it): eval, sample, pdf finite.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "robustness/random_stacks.h"
#include "robustness/robust_common.h"

using namespace strata;
using namespace strata::robust;

namespace {
[[noreturn]] void bug(const std::string& what, const StackDesc& desc, const Vec3& wi, const Vec3& wo) {
    std::fprintf(stderr, "eval_fuzzer: %s\nwi = (%.17g, %.17g, %.17g)  wo = (%.17g, %.17g, %.17g)\n%s\n", what.c_str(),
                 wi.x, wi.y, wi.z, wo.x, wo.y, wo.z, describe(desc).c_str());
    std::abort();
}
bool achromatic_media(const StackDesc& d) {
    for (const Slab& s : d.slabs)
        if (!(s.sigma_t[0] == s.sigma_t[1] && s.sigma_t[1] == s.sigma_t[2])) return false;
    return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 4) return 0;
    ByteSource src(data, size);
    // Building a LayeredBSDF fits its pdf model (~2M interface samples, a
    // second under ASan): only one input in 64 pays for it.
    const bool with_bsdf = (data[0] & 0x3f) == 0;
    StackLimits lim;
    lim.p_many = 0.02;
    lim.p_extreme = 0.4;
    const StackDesc desc = wild_stack(src, lim);
    const Vec3 wi = wild_direction(src), wo = wild_direction(src);
    const Stack stack(desc);
    WalkOptions opt;
    opt.safety_cap = 1u << 14;  // bounded work per input; the cap path is exercised too
    Rng rng(size, data[size - 1]);
    Diagnostics diag;
    static const auto estimators = eval_estimators();
    for (const auto& est : estimators)
        for (int k = 0; k < 4; ++k) {
            const Spectrum f = est.eval(stack, wi, wo, rng, opt, &diag);
            if (!finite_non_negative(f)) bug(est.name + " gave a non-finite or negative value", desc, wi, wo);
        }
    const bool achromatic = achromatic_media(desc);
    for (int k = 0; k < 4; ++k) {
        for (TransportMode mode : {TransportMode::Radiance, TransportMode::Importance}) {
            const Vec3 w = mode == TransportMode::Radiance ? wo : wi;
            const auto s = scatter_walk(stack, w, mode, rng, opt, &diag);
            if (!s) continue;
            if (!finite_non_negative(s->weight)) bug("scatter_walk weight not finite/non-negative", desc, wi, wo);
            if (!is_finite(s->w) || std::abs(length(s->w) - 1) > 1e-9 || s->w.z == 0)
                bug("scatter_walk direction not a unit off-horizon vector", desc, wi, wo);
            if (mode == TransportMode::Importance && achromatic && s->weight.max() > 1 + 1e-9)
                bug("importance walk carries more than 1 (energy): " + std::to_string(s->weight.max()), desc, wi, wo);
        }
    }
    if (diag.invalid) bug("invalid samples were counted", desc, wi, wo);
    if (with_bsdf) {
        const LayeredBSDF bsdf(stack, cheap_bsdf_options());
        if (const std::string err = check_bsdf(bsdf, wi, wo, rng); !err.empty()) bug(err, desc, wi, wo);
    }
    return 0;
}
