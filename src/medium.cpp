#include "strata/medium.h"

#include <algorithm>
#include <cmath>

#include "strata/constants.h"
#include "strata/frame.h"
#include "strata/sampling.h"

namespace strata {

double HenyeyGreenstein::eval_cos(double cos_theta) const {
    if (g_ == 0) return kInv4Pi;  // isotropic, the common case of connections
    const double denom = 1.0 + g_ * g_ - 2.0 * g_ * cos_theta;
    return kInv4Pi * (1.0 - g_ * g_) / (denom * safe_sqrt(denom));
}

Vec3 HenyeyGreenstein::sample(const Vec3& d_in, double u1, double u2) const {
    double cos_t;
    if (g_ == 0) {
        cos_t = 1.0 - 2.0 * u1;
    } else {
        const double s = (1.0 - g_ * g_) / (1.0 - g_ + 2.0 * g_ * u1);
        cos_t = (1.0 + g_ * g_ - s * s) / (2.0 * g_);
    }
    cos_t = std::clamp(cos_t, -1.0, 1.0);
    const double sin_t = safe_sqrt(1.0 - cos_t * cos_t);
    const CosSin phi = cos_sin_turns(u2);
    const Frame frame = Frame::from_normal(d_in);
    return normalize(frame.to_world(Vec3(sin_t * phi.c, sin_t * phi.s, cos_t)));
}

}  // namespace strata
