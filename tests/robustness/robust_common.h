// Shared pieces of the robustness tests: the estimators under test, a
// sample-count scale for sanitizer builds, and checks of one sample.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "strata/bsdf.h"
#include "strata/estimators.h"
#include "strata/stack.h"
#include "support/scale.h"

namespace strata::robust {

/// STRATA_TEST_SCALE (support/stats.h) multiplies the sample and stack
/// counts, so that the sanitizer builds of the suite run the same tests faster.
using test::scaled;
using test::test_scale;

/// One estimator of f(wi, wo) as the tests call it.
struct EvalEstimator {
    std::string name;
    std::function<Spectrum(const Stack&, const Vec3& wi, const Vec3& wo, Rng&, const WalkOptions&, Diagnostics*)> eval;
};

/// Every eval estimator the library offers right now. The bidirectional
/// ones join automatically once parse_method() accepts their names (their
/// helper enables them there when they land), so these tests cover them
/// with no edit. LayeredBSDF::eval joins here once src/bsdf.cpp exists.
inline std::vector<EvalEstimator> eval_estimators() {
    std::vector<EvalEstimator> out;
    out.push_back({"uni", [](const Stack& s, const Vec3& wi, const Vec3& wo, Rng& r, const WalkOptions& o,
                             Diagnostics* d) { return eval_uni(s, wi, wo, r, o, d); }});
    out.push_back({"walk-importance", [](const Stack& s, const Vec3& wi, const Vec3& wo, Rng& r, const WalkOptions& o,
                                         Diagnostics* d) {
                       return eval_walk(s, wi, wo, TransportMode::Importance, r, o, d);
                   }});
    // The bidirectional estimators cost O(n_i n_o) per sample (the naive
    // oracle O(n^3)) in their subpath lengths: at the default 2^20 safety
    // cap one sample on an albedo-1, optical-depth-1e4 slab would take hours.
    // Until they bound their own subpaths, the tests run them with a smaller
    // cap (counted in Diagnostics like any cap). See docs/reliability.md.
    for (const auto& [name, cap] : {std::pair{"bdpt", 1u << 10}, std::pair{"bdpt-naive", 1u << 7}}) {
        if (const auto m = parse_method(name)) {
            const Method method = *m;
            const std::uint32_t c = cap;
            out.push_back({name, [method, c](const Stack& s, const Vec3& wi, const Vec3& wo, Rng& r, const WalkOptions& o,
                                             Diagnostics* d) {
                               WalkOptions capped = o;
                               capped.safety_cap = std::min(o.safety_cap, c);
                               return eval_sample(method, s, wi, wo, r, capped, d);
                           }});
        }
    }
    return out;
}

inline bool finite_non_negative(const Spectrum& f) {
    for (double v : f)
        if (!(std::isfinite(v) && v >= 0)) return false;
    return true;
}

/// Running mean and standard error per channel (Welford).
class Accum {
public:
    void add(const Spectrum& x) {
        ++n_;
        const Spectrum d = x - mean_;
        mean_ += d / double(n_);
        m2_ += d * (x - mean_);
    }
    double mean(std::size_t c) const { return mean_[c]; }
    double stderr_(std::size_t c) const { return n_ > 1 ? std::sqrt(m2_[c] / (double(n_) * double(n_ - 1))) : 0.0; }
    std::uint64_t count() const { return n_; }

private:
    std::uint64_t n_ = 0;
    Spectrum mean_{0.0}, m2_{0.0};
};

/// LayeredBSDF options with a small pdf-model fit, so that building one per
/// random stack stays cheap (the fit's robustness is what is tested here,
/// not its accuracy).
inline BSDFOptions cheap_bsdf_options() {
    BSDFOptions o;
    o.pdf.rows = 2;
    o.pdf.walks_per_row = 64;
    o.pdf.radial_bins = 4;
    o.pdf.azimuth_bins = 4;
    o.albedo_walks_per_row = 64;
    return o;
}

/// Everything the renderer-facing LayeredBSDF returns for one (wi, wo),
/// checked: eval, sample (weight, direction, pdf), pdf and delta_probability
/// finite and non-negative. Returns an empty string or what went wrong.
inline std::string check_bsdf(const LayeredBSDF& bsdf, const Vec3& wi, const Vec3& wo, Rng& rng) {
    const Spectrum f = bsdf.eval(wi, wo, rng);
    if (!finite_non_negative(f)) return "LayeredBSDF::eval not finite/non-negative";
    const double p = bsdf.pdf(wo, wi);
    if (!(std::isfinite(p) && p >= 0)) return "LayeredBSDF::pdf = " + std::to_string(p);
    const double pd = bsdf.delta_probability(wo);
    if (!(pd >= 0 && pd <= 1 + 1e-12)) return "LayeredBSDF::delta_probability = " + std::to_string(pd);
    if (const auto s = bsdf.sample(wo, rng)) {
        if (!finite_non_negative(s->weight)) return "LayeredBSDF::sample weight not finite/non-negative";
        if (!is_finite(s->wi) || std::abs(length(s->wi) - 1) > 1e-9 || s->wi.z == 0)
            return "LayeredBSDF::sample direction not a unit off-horizon vector";
        if (!(std::isfinite(s->pdf) && s->pdf >= 0)) return "LayeredBSDF::sample pdf = " + std::to_string(s->pdf);
        if (!s->delta && !(s->pdf > 0)) return "LayeredBSDF::sample returned a non-delta direction with pdf 0";
    }
    const auto es = bsdf.eval_and_sample(wi, wo, rng);
    if (!finite_non_negative(es.f)) return "LayeredBSDF::eval_and_sample f not finite/non-negative";
    return {};
}

/// A compact, pasteable description of a stack for failure messages.
inline std::string describe(const StackDesc& d) {
    std::string s = "top_ior=" + std::to_string(d.top_ior) + " bottom_ior=" + std::to_string(d.bottom_ior);
    for (std::size_t i = 0; i < d.interfaces.size(); ++i) {
        const InterfaceDesc& f = d.interfaces[i];
        s += "\n  [" + std::to_string(i) + "] kind=" + std::to_string(int(f.kind)) + " alpha=" + std::to_string(f.alpha_x) +
             "," + std::to_string(f.alpha_y) + " distrib=" + std::to_string(int(f.distribution)) + " ms=" + std::to_string(int(f.microsurface)) +
             " refl=" + std::to_string(f.reflectance[0]) + " eta=" + std::to_string(f.eta[0]) + " k=" + std::to_string(f.k[0]) +
             (f.conductor_from_reflectance ? " (from reflectance)" : "");
        if (i < d.slabs.size()) {
            const Slab& b = d.slabs[i];
            s += "\n   slab ior=" + std::to_string(b.ior) + " thick=" + std::to_string(b.thickness) +
                 " sigma_t=" + std::to_string(b.sigma_t[0]) + "," + std::to_string(b.sigma_t[1]) + "," +
                 std::to_string(b.sigma_t[2]) + " albedo=" + std::to_string(b.albedo[0]) + "," +
                 std::to_string(b.albedo[1]) + "," + std::to_string(b.albedo[2]) + " g=" + std::to_string(b.phase.g());
        }
    }
    return s;
}

}  // namespace strata::robust
