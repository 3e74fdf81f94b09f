// The renderer-facing layered BSDF: thin wrappers over the estimators, plus
// the fitted deterministic pdf.
#include "strata/bsdf.h"

#include <cmath>

namespace strata {

LayeredBSDF::LayeredBSDF(Stack stack, BSDFOptions options)
    : stack_(std::move(stack)), options_(options), model_(stack_, options_.pdf) {}

Spectrum LayeredBSDF::eval(const Vec3& wi, const Vec3& wo, Rng& rng) const {
    return eval_sample(options_.method, stack_, wi, wo, rng, options_.walk);
}

std::optional<BSDFSample> LayeredBSDF::sample(const Vec3& wo, Rng& rng) const {
    // A radiance-mode walk entering along -wo samples wi: its throughput is
    // an unbiased estimate of f |cos wi| / p for the direction it leaves along.
    const auto s = scatter_walk(stack_, wo, TransportMode::Radiance, rng, options_.walk);
    if (!s) return std::nullopt;
    return to_bsdf_sample(wo, *s);
}

BSDFSample LayeredBSDF::to_bsdf_sample(const Vec3& wo, const ScatteredDirection& s) const {
    BSDFSample b;
    b.wi = s.w;
    b.weight = s.weight;
    b.delta = s.delta;
    b.reflection = s.w.z * wo.z > 0;
    b.pdf = s.delta ? 0.0 : model_.pdf(wo, s.w);
    return b;
}

double LayeredBSDF::pdf(const Vec3& wo, const Vec3& wi) const { return model_.pdf(wo, wi); }

double LayeredBSDF::delta_probability(const Vec3& wo) const { return model_.delta_probability(wo); }

LayeredBSDF::EvalAndSample LayeredBSDF::eval_and_sample(const Vec3& wi_light, const Vec3& wo, Rng& rng) const {
    EvalAndSample r;
    if (options_.method != Method::Uni) {  // the bidirectional estimator has no walk to share
        r.f = eval(wi_light, wo, rng);
        r.sample = sample(wo, rng);
        return r;
    }
    std::optional<ScatteredDirection> s;
    r.f = eval_and_scatter(stack_, wi_light, wo, rng, s, options_.walk);
    if (s) r.sample = to_bsdf_sample(wo, *s);
    return r;
}

}  // namespace strata
