// A cone of directions around an axis: membership, solid angle and uniform
// sampling, for tests that integrate eval over a cone and count walks in it.
#pragma once

#include <algorithm>
#include <cmath>

#include "strata/constants.h"
#include "strata/frame.h"
#include "strata/vector.h"

namespace strata::test {

struct Cone {
    Vec3 axis;
    double cos_half;
    bool contains(const Vec3& w) const { return dot(w, axis) >= cos_half; }
    double solid_angle() const { return 2 * kPi * (1 - cos_half); }
    /// Uniform in solid angle over the cone.
    Vec3 sample(double u1, double u2) const {
        const double c = 1 - u1 * (1 - cos_half), s = std::sqrt(std::max(0.0, 1 - c * c));
        const double phi = 2 * kPi * u2;
        return Frame::from_normal(axis).to_world({s * std::cos(phi), s * std::sin(phi), c});
    }
};
/// The cone around (theta, phi) in degrees with the given half-angle in degrees.
inline Cone cone_deg(double theta, double phi, double half_angle_deg) {
    return {direction_from_degrees(theta, phi), std::cos(half_angle_deg * kPi / 180)};
}

}  // namespace strata::test
