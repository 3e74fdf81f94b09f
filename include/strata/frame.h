// Orthonormal frames around a direction (used by phase-function sampling).
#pragma once

#include <cmath>

#include "strata/vector.h"

namespace strata {

struct Frame {
    Vec3 s, t, n;

    /// A right-handed frame whose n is the given unit vector (Duff et al. 2017).
    static Frame from_normal(const Vec3& n) {
        const double sign = std::copysign(1.0, n.z);
        const double a = -1.0 / (sign + n.z);
        const double b = n.x * n.y * a;
        return {{1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x},
                {b, sign + n.y * n.y * a, -n.y},
                n};
    }
    Vec3 to_world(const Vec3& v) const { return s * v.x + t * v.y + n * v.z; }
    Vec3 to_local(const Vec3& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
};

}  // namespace strata
