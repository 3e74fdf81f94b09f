#include "strata/stack.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "strata/fresnel.h"

namespace strata {

namespace {
MicrofacetDistribution make_distribution(const InterfaceDesc& d) {
    return MicrofacetDistribution(d.distribution, d.alpha_x, d.alpha_y, d.shadowing);
}
}  // namespace

Stack::Stack(const StackDesc& desc) { assign(desc); }

void Stack::assign(const StackDesc& desc) {
    // Every check before anything changes: a throw leaves the stack as it was.
    const std::size_t n = desc.interfaces.size();
    if (n == 0) throw std::invalid_argument("a stack needs at least one interface");
    if (desc.slabs.size() + 1 != n)
        throw std::invalid_argument("a stack of " + std::to_string(n) + " interfaces needs " +
                                    std::to_string(n - 1) + " slabs");
    for (std::size_t i = 0; i + 1 < n; ++i)
        if (desc.interfaces[i].kind != InterfaceDesc::Kind::Dielectric)  // conductors and diffuse are opaque
            throw std::invalid_argument("interface " + std::to_string(i) + " is opaque but not the last layer");
    for (std::size_t i = 0; i < n; ++i)
        if (desc.interfaces[i].microsurface == Microsurface::Multiple &&
            desc.interfaces[i].kind != InterfaceDesc::Kind::Diffuse &&
            desc.interfaces[i].shadowing != Shadowing::HeightCorrelated)
            throw std::invalid_argument("interface " + std::to_string(i) +
                                        ": a multiple-scattering microsurface needs height-correlated shadowing");
    for (std::size_t k = 0; k + 1 < desc.slabs.size(); ++k)
        if (desc.slabs[k].infinite())
            throw std::invalid_argument("slab " + std::to_string(k) + " is semi-infinite but not the last slab");

    // Assignments and clear() keep the vectors' storage: rebuilding a stack of
    // the same shape (a textured material at another shading point) allocates
    // nothing once the storage has grown.
    desc_ = desc;
    interfaces_.clear();
    interfaces_.reserve(n);
    slabs_ = desc.slabs;
    transmissive_ = chromatic_ = scatters_ = false;
    delta_run_[0] = delta_run_[1] = DeltaRun{};
    for (std::size_t i = 0; i < n; ++i) {
        const InterfaceDesc& d = desc.interfaces[i];
        const double eta_above = i == 0 ? desc.top_ior : slabs_[i - 1].ior;
        const double eta_below = i + 1 == n ? desc.bottom_ior : slabs_[i].ior;
        switch (d.kind) {
            case InterfaceDesc::Kind::Dielectric:
                interfaces_.emplace_back(DielectricInterface(eta_above, eta_below, make_distribution(d), d.microsurface));
                break;
            case InterfaceDesc::Kind::Conductor: {
                Spectrum eta = d.eta / eta_above, k = d.k / eta_above;
                if (d.conductor_from_reflectance) {
                    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
                        const ComplexIor n = conductor_ior_from_artist(d.reflectance[c], d.edge_tint[c]);
                        eta[c] = n.eta;
                        k[c] = n.k;
                    }
                }
                interfaces_.emplace_back(ConductorInterface(eta, k, make_distribution(d), d.microsurface));
                break;
            }
            case InterfaceDesc::Kind::Diffuse:
                interfaces_.emplace_back(LambertianInterface(d.reflectance));
                break;
        }
    }

    depth_.resize(n);
    depth_[0] = 0;
    for (std::size_t i = 1; i < n; ++i) depth_[i] = depth_[i - 1] - slabs_[i - 1].thickness;

    const std::size_t m = slabs_.size();
    region_.resize(m);
    region_top_.resize(m);
    region_bottom_.resize(m);
    tau_top_.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
        const bool joined = k > 0 && interfaces_[k].index_matched();
        region_[k] = joined ? region_[k - 1] : (k == 0 ? 0 : region_[k - 1] + 1);
        region_top_[k] = joined ? region_top_[k - 1] : int(k);
        tau_top_[k] = k == 0 ? Spectrum(0.0) : tau_top_[k - 1] + slabs_[k - 1].sigma_t * slabs_[k - 1].thickness;
    }
    for (std::size_t k = m; k-- > 0;) {
        const bool joined = k + 1 < m && interfaces_[k + 1].index_matched();
        region_bottom_[k] = joined ? region_bottom_[k + 1] : int(k + 1);
    }
    const bool semi_infinite = m > 0 && slabs_.back().infinite();
    transmissive_ = !interfaces_.back().opaque() && !semi_infinite;
    for (const Slab& s : slabs_) chromatic_ = chromatic_ || !s.sigma_t.is_grey();
    for (const Slab& s : slabs_) scatters_ = scatters_ || s.scatters();
    for (const Interface& i : interfaces_) scatters_ = scatters_ || !i.delta();
    if (m > 0) {
        delta_run_[0] = delta_run_from(0, true);
        delta_run_[1] = delta_run_from(int(m) - 1, false);
    }
}

Stack::DeltaRun Stack::delta_run_from(int slab, bool down) const {
    DeltaRun r;
    const int m = num_slabs(), n = num_interfaces();
    for (int k = slab; k >= 0 && k < m; k += down ? 1 : -1) {
        ++r.slabs;
        if (slabs_[std::size_t(k)].infinite()) return r;
        const int far = down ? k + 1 : k;
        const bool delta = interfaces_[std::size_t(far)].delta();
        if (!delta || far == 0 || far == n - 1) {
            r.closed = delta;
            r.end = far;
            return r;
        }
    }
    return r;
}

Spectrum Stack::optical_depth(int slab, double z) const {
    const Slab& s = slabs_[std::size_t(slab)];
    const double into = depth_[std::size_t(slab)] - z;
    Spectrum tau = tau_top_[std::size_t(slab)];
    for (std::size_t c = 0; c < Spectrum::size(); ++c)
        if (s.sigma_t[c] > 0) tau[c] += s.sigma_t[c] * into;
    return tau;
}

Spectrum Stack::transmittance(int slab_a, double z_a, int slab_b, double z_b, double abs_cos) const {
    if (slab_a == slab_b) {
        // One slab: skip the cumulative optical depths (and, when grey, two exponentials).
        const Spectrum& sig = slabs_[std::size_t(slab_a)].sigma_t;
        const double dz = std::abs(z_a - z_b);
        if (sig.is_grey()) {
            const double dt = sig[0] * dz;
            return Spectrum(dt == 0 ? 1.0 : (abs_cos > 0 ? std::exp(-dt / abs_cos) : 0.0));
        }
    }
    const Spectrum ta = optical_depth(slab_a, z_a), tb = optical_depth(slab_b, z_b);
    Spectrum tr;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
        const double dt = std::abs(ta[c] - tb[c]);
        tr[c] = dt == 0 ? 1.0 : (abs_cos > 0 ? std::exp(-dt / abs_cos) : 0.0);
    }
    return tr;
}

bool operator==(const InterfaceDesc& a, const InterfaceDesc& b) {
    return a.kind == b.kind && a.distribution == b.distribution && a.shadowing == b.shadowing &&
           a.microsurface == b.microsurface && a.alpha_x == b.alpha_x && a.alpha_y == b.alpha_y && a.eta == b.eta && a.k == b.k &&
           a.conductor_from_reflectance == b.conductor_from_reflectance && a.reflectance == b.reflectance &&
           a.edge_tint == b.edge_tint;
}

bool operator==(const Slab& a, const Slab& b) {
    return a.ior == b.ior && a.thickness == b.thickness && a.sigma_t == b.sigma_t && a.albedo == b.albedo &&
           a.phase.g() == b.phase.g();
}

bool operator==(const StackDesc& a, const StackDesc& b) {
    return a.name == b.name && a.top_ior == b.top_ior && a.bottom_ior == b.bottom_ior &&
           a.interfaces == b.interfaces && a.slabs == b.slabs;
}

namespace {
// FNV-1a over the values' bits; -0 is folded into 0 so that equal values
// (operator== compares doubles by value) hash equally.
struct Hasher {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    void bits(std::uint64_t v) {
        for (int i = 0; i < 8; ++i, v >>= 8) h = (h ^ (v & 0xff)) * 0x100000001b3ULL;
    }
    void add(double d) { bits(std::bit_cast<std::uint64_t>(d == 0 ? 0.0 : d)); }
    void add(const Spectrum& s) {
        for (double v : s) add(v);
    }
    void add(std::uint64_t v) { bits(v); }
};
}  // namespace

std::size_t hash_value(const StackDesc& d) {
    Hasher h;
    h.add(std::uint64_t(std::hash<std::string>{}(d.name)));
    h.add(d.top_ior);
    h.add(d.bottom_ior);
    h.add(std::uint64_t(d.interfaces.size()));
    for (const InterfaceDesc& i : d.interfaces) {
        h.add(std::uint64_t(i.kind) | std::uint64_t(i.distribution) << 8 | std::uint64_t(i.shadowing) << 16 |
              std::uint64_t(i.conductor_from_reflectance) << 24 | std::uint64_t(i.microsurface) << 32);
        h.add(i.alpha_x);
        h.add(i.alpha_y);
        h.add(i.eta);
        h.add(i.k);
        h.add(i.reflectance);
        h.add(i.edge_tint);
    }
    for (const Slab& k : d.slabs) {
        h.add(k.ior);
        h.add(k.thickness);
        h.add(k.sigma_t);
        h.add(k.albedo);
        h.add(k.phase.g());
    }
    return std::size_t(h.h);
}

int last_reachable_interface(const Stack& stack) {
    for (int k = 0; k < stack.num_slabs(); ++k)
        if (stack.slab(k).infinite()) return k;  // nothing below a semi-infinite slab is ever met
    return stack.num_interfaces() - 1;
}

double min_roughness(const Stack& stack) {
    double r = 1.0;
    for (int i = 0; i <= last_reachable_interface(stack); ++i) {
        const InterfaceDesc& f = stack.desc().interfaces[std::size_t(i)];
        if (f.kind == InterfaceDesc::Kind::Diffuse || stack.interface(i).index_matched()) continue;
        if (stack.interface(i).delta()) return 0.0;  // smooth, whatever tiny alpha it was given
        r = std::min({r, f.alpha_x, f.alpha_y});
    }
    return r;
}

bool mirror_symmetric(const Stack& stack) {
    const StackDesc& d = stack.desc();
    if (!stack.transmissive() || d.top_ior != d.bottom_ior) return false;
    const std::size_t n = d.interfaces.size(), m = d.slabs.size();
    for (std::size_t i = 0; i < n; ++i)
        if (d.interfaces[i].kind != InterfaceDesc::Kind::Dielectric || d.interfaces[i] != d.interfaces[n - 1 - i])
            return false;
    for (std::size_t k = 0; k < m; ++k)
        if (d.slabs[k] != d.slabs[m - 1 - k]) return false;
    return true;
}

StackDesc regularized(const StackDesc& desc, double alpha) {
    if (!(alpha >= 0 && alpha <= 1)) throw std::invalid_argument("regularized: alpha must be in [0, 1]");
    StackDesc d = desc;
    for (InterfaceDesc& f : d.interfaces) {
        if (f.kind == InterfaceDesc::Kind::Diffuse) continue;
        f.alpha_x = std::max(f.alpha_x, alpha);
        f.alpha_y = std::max(f.alpha_y, alpha);
    }
    return d;
}

}  // namespace strata
