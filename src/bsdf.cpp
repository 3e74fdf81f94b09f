// The renderer-facing layered BSDF: thin wrappers over the estimators, plus
// the fitted deterministic pdf, the lobe flags and the direction conventions
// (normalisation, invalid directions, two-sided opaque stacks).
#include "strata/bsdf.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <initializer_list>

namespace strata {

namespace {

double unit_interval(double u) {
    constexpr double kBelowOne = 0x1.fffffffffffffp-1;
    return u >= 0 ? std::min(u, kBelowOne) : 0.0;  // NaN and negatives to 0
}
// A finite, non-zero direction off the surface plane, normalised; else nothing.
std::optional<Vec3> surface_direction(const Vec3& w) {
    const auto u = unit_direction(w);
    if (!u || u->z == 0) return std::nullopt;
    return u;
}
Vec3 mirrored(Vec3 w, bool flip) {
    if (flip) w.z = -w.z;
    return w;
}

}  // namespace

BSDFFlags stack_flags(const Stack& stack) {
    // Interfaces below a semi-infinite slab are never met.
    const int n = last_reachable_interface(stack) + 1, m = std::min(stack.num_slabs(), n);
    BSDFFlags f = BSDFFlags::None;
    bool reflects = false, all_delta = true;
    for (int i = 0; i < n; ++i) {
        const Interface& I = stack.interface(i);
        reflects = reflects || !I.index_matched();
        if (I.delta()) continue;
        all_delta = false;
        f |= I.diffuse() ? BSDFFlags::Diffuse : BSDFFlags::Glossy;
    }
    for (int k = 0; k < m; ++k)
        if (stack.slab(k).scatters()) {
            reflects = true;
            f |= BSDFFlags::Diffuse;
        }
    if (reflects) f |= BSDFFlags::Reflection;
    if (stack.transmissive()) f |= BSDFFlags::Transmission;
    // Delta paths: a delta reflection reached from outside through delta
    // interfaces and finite slabs (crossed unscattered), or a transmission
    // through delta interfaces only.
    auto specular_reflection_from = [&](bool top) {
        for (int j = 0; j < n; ++j) {
            const int i = top ? j : n - 1 - j;
            const Interface& I = stack.interface(i);
            if (!I.delta()) return false;
            if (!I.index_matched()) return true;
            const int slab = top ? i : i - 1;
            if (slab < 0 || slab >= m || stack.slab(slab).infinite()) return false;
        }
        return false;
    };
    if (specular_reflection_from(true) || (stack.transmissive() && specular_reflection_from(false)))
        f |= BSDFFlags::Specular;
    if (stack.transmissive() && all_delta) f |= BSDFFlags::Specular;
    return f;
}

LayeredBSDF::LayeredBSDF(Stack stack, BSDFOptions options)
    : stack_(std::move(stack)), options_(options), model_(stack_, options_.pdf), flags_(stack_flags(stack_)) {}

const PdfModel& LayeredBSDF::albedo_model() const noexcept {
    std::call_once(albedo_->once, [&] {
        PdfModelOptions o = options_.pdf;
        o.rows = 16;
        o.walks_per_row = std::max<std::uint64_t>(1, options_.albedo_walks_per_row);
        albedo_->model.emplace(stack_, o);
    });
    return *albedo_->model;
}

BSDFFlags LocalBSDF::flags() const { return &stack_ == &material_.stack() ? material_.flags() : stack_flags(stack_); }

LocalBSDF::Local LocalBSDF::local(const Vec3& w) const noexcept {
    const auto u = surface_direction(w);
    if (!u) return {};
    if (u->z < 0 && !stack_.transmissive()) {
        if (!material_.options().two_sided) return {};
        return {mirrored(*u, true), true, true};
    }
    return {*u, false, true};
}

Spectrum LocalBSDF::eval(const Vec3& wi, const Vec3& wo, Rng& rng, TransportMode mode) const noexcept {
    // The adjoint BSDF is f with its arguments exchanged: light from wo, seen along wi.
    if (mode == TransportMode::Importance) return eval(wo, wi, rng, TransportMode::Radiance);
    const Local o = local(wo);
    const auto i = surface_direction(wi);
    if (!o.ok || !i) return Spectrum(0.0);
    return eval_sample(material_.options().method, stack_, mirrored(*i, o.flip), o.w, rng, material_.options().walk);
}

std::optional<BSDFSample> LocalBSDF::sample(const Vec3& wo, Rng& rng, TransportMode mode) const noexcept {
    // A walk entering along -wo samples wi: its throughput is an unbiased
    // estimate of f |cos wi| / p (of the adjoint f in Importance mode) for the
    // direction it leaves along.
    const Local o = local(wo);
    if (!o.ok) return std::nullopt;
    const auto s = scatter_walk(stack_, o.w, mode, rng, material_.options().walk);
    if (!s) return std::nullopt;
    return to_bsdf_sample(o.w, *s, o.flip);
}

std::optional<BSDFSample> LocalBSDF::sample(const Vec3& wo, double uc, double u1, double u2,
                                              TransportMode mode) const noexcept {
    const Local o = local(wo);
    if (!o.ok) return std::nullopt;
    const EntranceSample entrance{unit_interval(uc), unit_interval(u1), unit_interval(u2)};
    Rng rng(hash_doubles({o.w.x, o.w.y, o.w.z}), hash_doubles({entrance.uc, entrance.u1, entrance.u2}));
    const auto s = scatter_walk(stack_, o.w, mode, rng, material_.options().walk, nullptr, &entrance);
    if (!s) return std::nullopt;
    return to_bsdf_sample(o.w, *s, o.flip);
}

// `wo` in the stack's frame (already mirrored when `flip`).
BSDFSample LocalBSDF::to_bsdf_sample(const Vec3& wo, const ScatteredDirection& s, bool flip) const {
    BSDFSample b;
    b.wi = mirrored(s.w, flip);
    b.weight = s.weight;
    b.delta = s.delta;
    b.reflection = s.w.z * wo.z > 0;
    b.pdf = s.delta ? 0.0 : material_.pdf_model().pdf(wo, s.w);
    b.flags = (b.reflection ? BSDFFlags::Reflection : BSDFFlags::Transmission) |
              (s.delta ? BSDFFlags::Specular : s.diffuse ? BSDFFlags::Diffuse : BSDFFlags::Glossy);
    if (!b.reflection) b.eta = stack_.exterior_ior(s.w) / stack_.exterior_ior(wo);
    return b;
}

double LocalBSDF::pdf(const Vec3& wo, const Vec3& wi, TransportMode) const noexcept {
    const Local o = local(wo);
    const auto i = surface_direction(wi);
    if (!o.ok || !i) return 0.0;
    return material_.pdf_model().pdf(o.w, mirrored(*i, o.flip));
}

double LocalBSDF::delta_probability(const Vec3& wo) const noexcept {
    const Local o = local(wo);
    return o.ok ? material_.pdf_model().delta_probability(o.w) : 0.0;
}

std::optional<LocalBSDF::EntranceReflection> LocalBSDF::entrance_reflection(const Vec3& wo,
                                                                             TransportMode mode) const noexcept {
    const Local o = local(wo);
    if (!o.ok) return std::nullopt;
    const Interface& entrance = stack_.interface(o.w.z > 0 ? 0 : stack_.num_interfaces() - 1);
    if (!entrance.delta()) return std::nullopt;
    // The walk's own first event with uc = 0: the reflection whenever it can
    // be chosen, so the lobe rule stays the interface's.
    const auto s = entrance.sample(o.w, 0.0, 0.5, 0.5, mode, Lobes::All);
    if (!s || !s->delta || !(s->pdf > 0) || s->wi.z * o.w.z <= 0) return std::nullopt;
    return EntranceReflection{mirrored(s->wi, o.flip), s->f * std::abs(s->wi.z), std::min(1.0, s->pdf)};
}

PdfModel::Albedo LocalBSDF::albedo(const Vec3& wo) const noexcept {
    const Local o = local(wo);
    return o.ok ? material_.albedo_model().albedo(o.w) : PdfModel::Albedo{};
}

LocalBSDF::EvalAndSample LocalBSDF::eval_and_sample(const Vec3& wi_light, const Vec3& wo,
                                                        Rng& rng) const noexcept {
    EvalAndSample r;
    const Local o = local(wo);
    if (!o.ok) return r;
    if (material_.options().method != Method::Uni) {  // the bidirectional estimator has no walk to share
        r.f = eval(wi_light, wo, rng);
        r.sample = sample(wo, rng);
        return r;
    }
    const auto i = surface_direction(wi_light);
    // A light no path can reach (invalid, or behind an opaque stack: the
    // shared walk would not start): f is 0, and the sample is sample()'s.
    if (!i || (!stack_.transmissive() && mirrored(*i, o.flip).z < 0)) {
        r.sample = sample(wo, rng);
        return r;
    }
    std::optional<ScatteredDirection> s;
    r.f = eval_and_scatter(stack_, mirrored(*i, o.flip), o.w, rng, s, material_.options().walk);
    if (s) r.sample = to_bsdf_sample(o.w, *s, o.flip);
    return r;
}

}  // namespace strata
