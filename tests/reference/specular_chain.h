// Exact reference for chains of parallel smooth dielectric interfaces
// separated by clear or purely absorbing slabs (no scattering), with or
// without a Lambertian base at the bottom. Written from the physics, one RGB
// channel at a time; nothing here calls or mirrors src/.
//
// Derivation.
// 1. One invariant per path. All interfaces are parallel and smooth, so a
//    ray keeps its azimuth and its Snell invariant s = eta_k sin(theta_k) in
//    every slab k it reaches; only the cosine changes, mu_k = sqrt(1 - (s/eta_k)^2).
//    Where s >= eta_k the direction does not exist in slab k: the interface
//    that would lead into it reflects totally (no tunnelling: slabs are
//    thick compared with the wavelength, and phases are ignored, so powers add).
// 2. Elements. At fixed s every element of the chain is a 2x2 scatterer of
//    power (not radiance) on the two one-directional beams at that s:
//    R_top (incident from above, sent back up), T_down, R_bottom, T_up.
//    A smooth interface between eta_a (above) and eta_b (below) has
//    R = F(s) (the unpolarised Fresnel reflectance, equal from both sides)
//    and T = 1 - R (R = 0 exactly when index-matched), or R = 1, T = 0
//    beyond the critical angle. A slab of extinction sigma_t and thickness h
//    has R = 0 and T = exp(-sigma_t h / mu_k) both ways. Power is the right
//    unit: a beam's power is conserved by refraction even though its
//    radiance is scaled by (eta_b / eta_a)^2.
// 3. Adding. Element A on top of element B, with the geometric series of
//    the bounces between them, sum_n (R_A,bottom R_B,top)^n = 1 / (1 - R_A,bottom R_B,top):
//        R_top    = R_A,top + T_A,down R_B,top T_A,up / D
//        T_down   = T_A,down T_B,down / D
//        R_bottom = R_B,bottom + T_B,up R_A,bottom T_B,down / D
//        T_up     = T_B,up T_A,up / D,             D = 1 - R_A,bottom R_B,top.
//    D = 0 only for a clear slab trapped between two totally reflecting
//    interfaces; then every numerator is 0 too (nothing gets in or out) and
//    the series term is dropped. Folding the elements top to bottom gives
//    the chain's R(s), T(s) with every internal reflection included. For an
//    all-smooth transmissive stack these are its only lobes (both delta).
// 4. Lambertian base of reflectance rho at the bottom of the last slab
//    (index eta_b), the chain above it being interfaces 0..n-2 and all slabs.
//    Light of radiance L from wi (cosine mu_i outside, solid angle dw_i)
//    brings the irradiance E_0 = t_down(s_i) L mu_i dw_i onto the base: the
//    chain conserves lateral power, so power fractions carry straight over
//    to irradiance. The base reflects uniformly: its outgoing radiance L_b
//    has exitance pi L_b, of which the fraction
//        r_bar = int_0^1 R_bottom(s(mu_b)) 2 mu_b dmu_b,  s = eta_b sqrt(1 - mu_b^2),
//    comes back down onto it (the chain's cosine-weighted reflectance seen
//    from the base, total internal reflection and absorption included; only
//    the returned total matters, since the base forgets directions). Hence
//        L_b = rho (E_0 + r_bar pi L_b) / pi  =>  L_b = rho E_0 / (pi (1 - rho r_bar)).
//    A beam from the base at s_o leaves the top with power fraction t_up(s_o);
//    its radiance is that fraction times L_b times (eta_top / eta_b)^2, since
//    L / eta^2 is what a lossless refraction conserves (etendue eta^2 mu dw).
//    With f = L_out / (L mu_i dw_i):
//        f(wi, wo) = t_down(s_i) rho / (pi (1 - rho r_bar)) t_up(s_o) (eta_top / eta_b)^2.
//    (The chain's mirror reflection R_top(s_i) is a delta lobe, not part of f.)
//    One interface: t_down = 1 - F(mu_i), t_up = 1 - F(mu_o), r_bar = the
//    internal diffuse Fresnel reflectance, giving the classic
//    rho (1 - F_i)(1 - F_o) / (pi eta^2 (1 - rho F_int)). Energy check: the
//    outgoing cosine-weighted integral of f is t_down rho e_bar / (1 - rho r_bar)
//    with e_bar = int_0^1 t_up(s(mu_b)) 2 mu_b dmu_b (= 1 - r_bar when clear).
// 5. Quadrature. R_bottom(s(mu_b)) has a square-root kink at every critical
//    cosine mu_c = sqrt(1 - (eta_k / eta_b)^2) of a slab (or of the top
//    exterior) with eta_k < eta_b: just above mu_c, mu_k ~ sqrt(mu_b - mu_c),
//    just below it slab k is unreachable and the integrand is smooth. So
//    [0, 1] is cut at every mu_c, and on each piece [a, b] the substitution
//    mu = a + (b - a) u^2 turns sqrt(mu - a) into a multiple of u: the
//    integrand becomes smooth in u and Gauss-Legendre converges fast (an
//    absorbing slab adds exp(-c / mu_k) at its kink, smooth with all
//    derivatives 0 there; the tests check that doubling the nodes changes
//    r_bar by less than 1e-10, and a brute-force midpoint sum).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "reference/gauss_legendre.h"
#include "reference/microfacet_reference.h"

namespace ref {

using ChainSpectrum = std::array<double, 3>;

struct ChainSlab {
    double ior = 1.5;
    double thickness = 0;
    ChainSpectrum sigma_t{0.0, 0.0, 0.0};  ///< pure absorption per unit thickness
};

/// Interface k lies above slab k. Without a base there are slabs + 1 smooth
/// interfaces and `bottom_ior` is the exterior below; with a base there are
/// `slabs` smooth interfaces and the Lambertian base (reflectance `rho`) is
/// the bottom of the last slab.
struct SmoothChain {
    double top_ior = 1.0;
    std::vector<ChainSlab> slabs;
    double bottom_ior = 1.0;
    bool lambertian_base = false;
    ChainSpectrum rho{0.0, 0.0, 0.0};
};

/// Power coefficients of one element or of a whole chain at one Snell invariant.
struct ChainCoefficients {
    double R_top = 0, T_down = 1, R_bottom = 0, T_up = 1;
};

/// Cosine in a medium of index eta for the squared invariant s2, or -1 where
/// the direction does not exist there (s >= eta).
inline double chain_cosine(double s2, double eta) {
    const double c2 = 1.0 - s2 / (eta * eta);
    return c2 > 0 ? std::sqrt(c2) : -1.0;
}

/// Squared Snell invariant (eta sin theta)^2 of a direction of cosine mu in index eta.
inline double snell_invariant_sq(double mu, double eta) { return eta * eta * std::max(0.0, 1.0 - mu * mu); }

inline ChainCoefficients smooth_interface_coefficients(double s2, double eta_above, double eta_below) {
    const double ca = chain_cosine(s2, eta_above), cb = chain_cosine(s2, eta_below);
    ChainCoefficients c;
    if (ca <= 0 || cb <= 0) {  // no refracted direction on at least one side: total reflection
        c.R_top = c.R_bottom = 1.0;
        c.T_down = c.T_up = 0.0;
        return c;
    }
    // The reflectance is the same from both sides; each side uses its own cosine.
    c.R_top = fresnel_dielectric_exact(ca, eta_above, eta_below);
    c.R_bottom = fresnel_dielectric_exact(cb, eta_below, eta_above);
    c.T_down = 1.0 - c.R_top;
    c.T_up = 1.0 - c.R_bottom;
    return c;
}

inline ChainCoefficients slab_coefficients(double s2, double eta, double sigma_t, double thickness) {
    const double mu = chain_cosine(s2, eta);
    ChainCoefficients c;
    c.R_top = c.R_bottom = 0.0;
    const double tau = sigma_t * thickness;
    c.T_down = c.T_up = mu <= 0 ? 0.0 : (tau > 0 ? std::exp(-tau / mu) : 1.0);
    return c;
}

/// Element a on top of element b, every bounce between them summed.
inline ChainCoefficients add_below(const ChainCoefficients& a, const ChainCoefficients& b) {
    const double d = 1.0 - a.R_bottom * b.R_top;
    const double k = d > 0 ? 1.0 / d : 0.0;  // d = 0: trapped light, every numerator is 0 too
    ChainCoefficients c;
    c.R_top = a.R_top + a.T_down * b.R_top * a.T_up * k;
    c.T_down = a.T_down * b.T_down * k;
    c.R_bottom = b.R_bottom + b.T_up * a.R_bottom * b.T_down * k;
    c.T_up = b.T_up * a.T_up * k;
    return c;
}

/// The whole chain at squared invariant s2, one channel: from the top
/// exterior down to the bottom exterior, or to the base plane with a base.
inline ChainCoefficients chain_coefficients(const SmoothChain& chain, double s2, int channel) {
    ChainCoefficients acc;  // the identity: R = 0, T = 1
    double above = chain.top_ior;
    for (const ChainSlab& slab : chain.slabs) {
        acc = add_below(acc, smooth_interface_coefficients(s2, above, slab.ior));
        acc = add_below(acc, slab_coefficients(s2, slab.ior, slab.sigma_t[std::size_t(channel)], slab.thickness));
        above = slab.ior;
    }
    if (!chain.lambertian_base) acc = add_below(acc, smooth_interface_coefficients(s2, above, chain.bottom_ior));
    return acc;
}

/// Delta albedo of an all-smooth transmissive chain for light arriving with
/// cosine mu_signed (> 0: from above, in top_ior; < 0: from below, in
/// bottom_ior). R is what returns to the side the light came from, T what
/// crosses to the other side.
struct ChainAlbedo {
    double R = 0, T = 0;
};
inline ChainAlbedo smooth_chain_albedo(const SmoothChain& chain, double mu_signed, int channel) {
    if (chain.lambertian_base) throw std::invalid_argument("smooth_chain_albedo: the chain has a base");
    const bool from_top = mu_signed > 0;
    const double s2 = snell_invariant_sq(mu_signed, from_top ? chain.top_ior : chain.bottom_ior);
    const ChainCoefficients c = chain_coefficients(chain, s2, channel);
    return from_top ? ChainAlbedo{c.R_top, c.T_down} : ChainAlbedo{c.R_bottom, c.T_up};
}

/// Cosines in the base's slab at which some medium above it (a slab or the
/// top exterior) becomes unreachable, sorted, strictly inside (0, 1).
inline std::vector<double> base_critical_cosines(const SmoothChain& chain) {
    const double eta_b = chain.slabs.back().ior;
    std::vector<double> mu;
    auto add = [&](double eta) {
        if (eta < eta_b) mu.push_back(std::sqrt(1.0 - (eta / eta_b) * (eta / eta_b)));
    };
    add(chain.top_ior);
    for (const ChainSlab& s : chain.slabs) add(s.ior);
    std::sort(mu.begin(), mu.end());
    mu.erase(std::unique(mu.begin(), mu.end()), mu.end());
    return mu;
}

/// int_0^1 g(mu) 2 mu dmu for g(mu_b) = chain coefficient `pick` seen from the
/// base, split at the critical cosines, with mu = a + (b - a) u^2 and `nodes`
/// Gauss-Legendre nodes in u on each piece [a, b].
template <class Pick>
double base_hemispherical(const SmoothChain& chain, int channel, Pick pick, int nodes) {
    const double eta_b = chain.slabs.back().ior;
    std::vector<double> cuts = {0.0};
    for (double m : base_critical_cosines(chain)) cuts.push_back(m);
    cuts.push_back(1.0);
    const Quadrature q = gauss_legendre(nodes, 0.0, 1.0);
    double total = 0;
    for (std::size_t p = 0; p + 1 < cuts.size(); ++p) {
        const double a = cuts[p], b = cuts[p + 1];
        for (std::size_t j = 0; j < q.x.size(); ++j) {
            const double u = q.x[j];
            const double mu = a + (b - a) * u * u, dmu = 2.0 * (b - a) * u;
            // (eta_b sin)^2 from mu directly: 1 - mu^2 = (1 - mu)(1 + mu) keeps precision near 1.
            const double s2 = eta_b * eta_b * (1.0 - mu) * (1.0 + mu);
            total += q.w[j] * pick(chain_coefficients(chain, s2, channel)) * 2.0 * mu * dmu;
        }
    }
    return total;
}

/// f(wi, wo) of a Lambertian base under a smooth chain (section 4 above), per channel.
class LambertianUnderSmoothChain {
public:
    explicit LambertianUnderSmoothChain(SmoothChain chain, int nodes = 96) : chain_(std::move(chain)) {
        if (!chain_.lambertian_base || chain_.slabs.empty())
            throw std::invalid_argument("LambertianUnderSmoothChain: needs a base and at least one slab");
        for (int c = 0; c < 3; ++c) {
            r_bar_[std::size_t(c)] = reflectance_from_base(c, nodes);
            e_bar_[std::size_t(c)] = escape_from_base(c, nodes);
        }
    }
    const SmoothChain& chain() const { return chain_; }
    double base_ior() const { return chain_.slabs.back().ior; }

    /// Cosine-weighted fraction of the base's emission that the chain sends back to it.
    double r_bar(int c) const { return r_bar_[std::size_t(c)]; }
    /// Cosine-weighted fraction of the base's emission that leaves through the top.
    double e_bar(int c) const { return e_bar_[std::size_t(c)]; }
    double reflectance_from_base(int c, int nodes) const {
        return base_hemispherical(chain_, c, [](const ChainCoefficients& k) { return k.R_bottom; }, nodes);
    }
    double escape_from_base(int c, int nodes) const {
        return base_hemispherical(chain_, c, [](const ChainCoefficients& k) { return k.T_up; }, nodes);
    }

    /// Power transmittance from outside (cosine mu > 0 in top_ior) down to
    /// the base, and from the base up to the same outside direction.
    double t_down(double mu, int c) const { return outside(mu, c).T_down; }
    double t_up(double mu, int c) const { return outside(mu, c).T_up; }
    /// Delta reflectance of the chain's top for light from outside (the mirror lobe).
    double r_top(double mu, int c) const { return outside(mu, c).R_top; }

    /// The BRDF (radiance convention, no cosine, delta lobe excluded) for
    /// outside cosines mu_i, mu_o > 0 (it depends on no azimuth).
    double f(double mu_i, double mu_o, int c) const {
        const double rho = chain_.rho[std::size_t(c)], ratio = chain_.top_ior / base_ior();
        return t_down(mu_i, c) * rho / (kPi * (1.0 - rho * r_bar(c))) * t_up(mu_o, c) * ratio * ratio;
    }

private:
    ChainCoefficients outside(double mu, int c) const {
        return chain_coefficients(chain_, snell_invariant_sq(mu, chain_.top_ior), c);
    }
    SmoothChain chain_;
    ChainSpectrum r_bar_{}, e_bar_{};
};

}  // namespace ref
