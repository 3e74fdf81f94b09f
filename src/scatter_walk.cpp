// The sampling walk: the shared random walk with every lobe, followed until it
// leaves the stack. The basis of albedo estimation and of BSDF sampling.
#include <cmath>

#include "strata/estimators.h"

namespace strata {

namespace {
// Keeps the direction the walk leaves along, and whether every vertex was a delta.
struct ExitRecorder {
    std::optional<ScatteredDirection> exit;
    const Stack& stack;
    bool all_delta = true, diffuse = false;
    void at_vertex(const WalkVertex&) {}
    void scattered(const WalkVertex& v, const WalkScatter& s) {
        all_delta = all_delta && s.delta;
        diffuse = diffuse || scatters_diffusely(stack, v);
        if (s.slab < 0) exit = ScatteredDirection{s.w_out, s.beta, all_delta, diffuse};
    }
};
}  // namespace

std::optional<ScatteredDirection> scatter_walk(const Stack& stack, const Vec3& w_start, TransportMode mode, Rng& rng,
                                               const WalkOptions& opt, Diagnostics* diag,
                                               const EntranceSample* entrance) {
    if (!(w_start.z != 0) || !is_finite(w_start)) return std::nullopt;
    if (w_start.z < 0 && !stack.transmissive()) return std::nullopt;
    ExitRecorder rec{{}, stack};
    random_walk(stack, w_start, mode, WalkPurpose::Sample, rng, opt, opt.safety_cap, diag, rec, entrance);
    if (rec.exit && !rec.exit->weight.is_finite()) {
        if (diag) ++diag->invalid;
        return std::nullopt;
    }
    return rec.exit;
}

}  // namespace strata
