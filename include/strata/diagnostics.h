// Counters a caller can read after an estimate: nothing is dropped silently.
#pragma once

#include <cstdint>

namespace strata {

struct Diagnostics {
    std::uint64_t walks = 0;          ///< random walks started
    std::uint64_t vertices = 0;       ///< scattering vertices created
    std::uint64_t depth_limited = 0;  ///< walks stopped by the optional max depth (bias)
    std::uint64_t safety_capped = 0;  ///< walks stopped by the hard safety cap (bias)
    std::uint64_t invalid = 0;        ///< samples discarded as non-finite (should stay 0)
    std::uint64_t connections = 0;    ///< bidirectional connections that contributed (evaluated and weighted)
    std::uint64_t disagreements = 0;  ///< choose_method pilot pairs where uni and bdpt disagreed beyond noise (a bug)

    Diagnostics& operator+=(const Diagnostics& o) {
        walks += o.walks;
        vertices += o.vertices;
        depth_limited += o.depth_limited;
        safety_capped += o.safety_capped;
        invalid += o.invalid;
        connections += o.connections;
        disagreements += o.disagreements;
        return *this;
    }
};

}  // namespace strata
