// Random layered stacks and directions for robustness tests and fuzzers.
//
// Every parameter is drawn from a "wild" distribution: with some probability
// an extreme value from the issue-6 list (roughness 0 / 1e-6 / 1, thickness 0
// and 1e6, sigma_t 0 and 1e6, albedo exactly 1, |g| = 0.999, IOR ratios
// 1.0001 to 4, conductors with k = 0 and reflectance 1, up to 64
// interfaces, grazing and exactly horizontal directions), otherwise a
// typical value. The generator is a template over its source of uniforms so
// that a fuzzer can drive it from its input bytes and a test from an Rng.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "strata/rng.h"
#include "strata/stack.h"
#include "strata/vector.h"

namespace strata::robust {

/// Uniforms from a fuzzer's bytes (zeros once the bytes run out).
class ByteSource {
public:
    ByteSource(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
    double next() {
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v = (v << 8) | (pos_ < size_ ? data_[pos_++] : 0u);
        return double(v) * (1.0 / 4294967296.0);
    }
    bool exhausted() const { return pos_ >= size_; }

private:
    const std::uint8_t* data_;
    std::size_t size_, pos_ = 0;
};

/// Uniforms from a seeded PCG stream.
class RngSource {
public:
    explicit RngSource(std::uint64_t seed, std::uint64_t stream = 7) : rng_(seed, stream) {}
    double next() { return rng_.next(); }

private:
    Rng rng_;
};

struct StackLimits {
    int max_interfaces = 8;       ///< typical stacks: 1..max_interfaces
    double p_many = 0.01;         ///< probability of a 64-interface stack
    double p_extreme = 0.25;      ///< probability of an extreme value per parameter
    bool equal_exteriors = false; ///< top and bottom IOR equal (plain transmission reciprocity)
    double min_alpha = 1e-3;      ///< lower end of the typical (non-extreme) roughness range
};

template <class Src>
double uniform(Src& src, double lo, double hi) {
    return lo + (hi - lo) * src.next();
}
template <class Src>
double log_uniform(Src& src, double lo, double hi) {
    return std::exp(uniform(src, std::log(lo), std::log(hi)));
}
template <class Src>
std::size_t pick(Src& src, std::size_t n) {
    return std::min(n - 1, std::size_t(src.next() * double(n)));
}
template <class Src, std::size_t N>
double pick_of(Src& src, const double (&values)[N]) {
    return values[pick(src, N)];
}

template <class Src>
double wild_ior(Src& src, const StackLimits& lim) {
    static constexpr double kExtreme[] = {1.0, 1.0001, 1.5, 4.0};
    return src.next() < lim.p_extreme ? pick_of(src, kExtreme) : uniform(src, 1.0, 4.0);
}

template <class Src>
void wild_roughness(Src& src, const StackLimits& lim, InterfaceDesc& d) {
    static constexpr double kExtreme[] = {0.0, 1e-6, 1e-4, 1.0};
    auto one = [&] { return src.next() < lim.p_extreme ? pick_of(src, kExtreme) : log_uniform(src, lim.min_alpha, 1.0); };
    d.alpha_x = one();
    d.alpha_y = src.next() < 0.2 ? one() : d.alpha_x;
    d.distribution = src.next() < 0.5 ? Distribution::GGX : Distribution::Beckmann;
    d.shadowing = src.next() < 0.5 ? Shadowing::HeightCorrelated : Shadowing::Separable;
    // Half the height-correlated interfaces scatter multiply on their
    // microsurface (it needs height-correlated shadowing). Chosen from a digit
    // of the roughness, not by a draw, so every stack the tests drew before
    // this option existed is drawn again, parameter for parameter.
    if (d.shadowing == Shadowing::HeightCorrelated && std::fmod(d.alpha_x * 1e6, 1.0) < 0.5)
        d.microsurface = Microsurface::Multiple;
}

template <class Src>
Spectrum wild_spectrum(Src& src, double p_chromatic, auto one) {
    if (src.next() >= p_chromatic) return Spectrum(one());
    Spectrum s;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) s[c] = one();
    return s;
}

template <class Src>
InterfaceDesc wild_interface(Src& src, const StackLimits& lim, bool last) {
    InterfaceDesc d;
    const double u = src.next();
    d.kind = !last || u < 0.5 ? InterfaceDesc::Kind::Dielectric
                              : (u < 0.8 ? InterfaceDesc::Kind::Conductor : InterfaceDesc::Kind::Diffuse);
    if (d.kind != InterfaceDesc::Kind::Diffuse) wild_roughness(src, lim, d);
    if (d.kind == InterfaceDesc::Kind::Conductor) {
        if (src.next() < 0.5) {
            d.conductor_from_reflectance = true;
            static constexpr double kR[] = {0.0, 1.0, 0.999999};
            d.reflectance = wild_spectrum(src, 0.3, [&] {
                return src.next() < lim.p_extreme ? pick_of(src, kR) : uniform(src, 0.0, 1.0);
            });
        } else {
            d.eta = wild_spectrum(src, 0.3, [&] { return log_uniform(src, 0.05, 4.0); });
            d.k = wild_spectrum(src, 0.3, [&] { return src.next() < lim.p_extreme ? 0.0 : uniform(src, 0.0, 6.0); });
        }
    } else if (d.kind == InterfaceDesc::Kind::Diffuse) {
        static constexpr double kR[] = {0.0, 1.0};
        d.reflectance = wild_spectrum(src, 0.3, [&] {
            return src.next() < lim.p_extreme ? pick_of(src, kR) : uniform(src, 0.0, 1.0);
        });
    }
    return d;
}

template <class Src>
Slab wild_slab(Src& src, const StackLimits& lim, bool last) {
    Slab s;
    s.ior = wild_ior(src, lim);
    static constexpr double kThick[] = {0.0, 1e-6, 1e6};
    s.thickness = src.next() < lim.p_extreme ? pick_of(src, kThick) : log_uniform(src, 1e-3, 10.0);
    if (last && src.next() < 0.05) s.thickness = std::numeric_limits<double>::infinity();
    static constexpr double kSigma[] = {0.0, 1e-6, 1e6};
    s.sigma_t = wild_spectrum(src, 0.3, [&] {
        return src.next() < lim.p_extreme ? pick_of(src, kSigma) : (src.next() < 0.2 ? 0.0 : log_uniform(src, 1e-3, 100.0));
    });
    static constexpr double kAlbedo[] = {0.0, 1.0, 0.999};
    s.albedo = wild_spectrum(src, 0.3, [&] {
        return src.next() < lim.p_extreme ? pick_of(src, kAlbedo) : uniform(src, 0.0, 1.0);
    });
    static constexpr double kG[] = {0.0, 0.999, -0.999, 0.9};
    s.phase = HenyeyGreenstein(src.next() < lim.p_extreme ? pick_of(src, kG) : uniform(src, -0.999, 0.999));
    return s;
}

/// A structurally valid random stack (the Stack constructor accepts it).
template <class Src>
StackDesc wild_stack(Src& src, const StackLimits& lim = {}) {
    StackDesc desc;
    desc.name = "wild";
    const int n = src.next() < lim.p_many ? 64 : 1 + int(pick(src, std::size_t(std::max(1, lim.max_interfaces))));
    desc.top_ior = src.next() < 0.7 ? 1.0 : wild_ior(src, lim);
    desc.bottom_ior = lim.equal_exteriors ? desc.top_ior : (src.next() < 0.7 ? 1.0 : wild_ior(src, lim));
    for (int i = 0; i < n; ++i) {
        desc.interfaces.push_back(wild_interface(src, lim, i + 1 == n));
        if (i + 1 < n) desc.slabs.push_back(wild_slab(src, lim, i + 2 == n));
    }
    if (lim.equal_exteriors && n > 1 && desc.slabs.back().infinite()) desc.slabs.back().thickness = 1.0;
    return desc;
}

/// A unit direction with |z| drawn wild: exactly 0, 1e-9, 1e-6, 1, or uniform.
/// `side`: +1 upper hemisphere, -1 lower, 0 either.
template <class Src>
Vec3 wild_direction(Src& src, int side = 0) {
    static constexpr double kZ[] = {0.0, 1e-9, 1e-6, 1.0, 1e-3};
    double z = src.next() < 0.2 ? pick_of(src, kZ) : src.next();
    const int sgn = side != 0 ? side : (src.next() < 0.5 ? 1 : -1);
    z *= sgn;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = 6.283185307179586 * src.next();
    return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace strata::robust
