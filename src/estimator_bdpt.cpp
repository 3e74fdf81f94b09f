// TEMPORARY placeholder: not committed until the bidirectional estimator lands.
#include "strata/estimators.h"
namespace strata {
Spectrum eval_bdpt(const Stack& s, const Vec3& wi, const Vec3& wo, Rng& r, const WalkOptions& o, Diagnostics* d) { return eval_uni(s, wi, wo, r, o, d); }
Spectrum eval_bdpt_naive(const Stack& s, const Vec3& wi, const Vec3& wo, Rng& r, const WalkOptions& o, Diagnostics* d) { return eval_uni(s, wi, wo, r, o, d); }
}
