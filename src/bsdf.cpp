// The renderer-facing layered BSDF: thin wrappers over the estimators, plus
// the fitted deterministic pdf.
#include "strata/bsdf.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <initializer_list>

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

namespace {
// splitmix64's finaliser: a good 64-bit mix of the bits it is given.
std::uint64_t mix64(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}
std::uint64_t hash_doubles(std::initializer_list<double> values) {
    std::uint64_t h = 0;
    for (double v : values) h = mix64(h ^ std::bit_cast<std::uint64_t>(v == 0 ? 0.0 : v));
    return h;
}
double unit_interval(double u) {
    constexpr double kBelowOne = 0x1.fffffffffffffp-1;
    return u >= 0 ? std::min(u, kBelowOne) : 0.0;  // NaN and negatives to 0
}
}  // namespace

std::optional<BSDFSample> LayeredBSDF::sample(const Vec3& wo, double uc, double u1, double u2) const {
    const EntranceSample entrance{unit_interval(uc), unit_interval(u1), unit_interval(u2)};
    Rng rng(hash_doubles({wo.x, wo.y, wo.z}), hash_doubles({entrance.uc, entrance.u1, entrance.u2}));
    const auto s = scatter_walk(stack_, wo, TransportMode::Radiance, rng, options_.walk, nullptr, &entrance);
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
