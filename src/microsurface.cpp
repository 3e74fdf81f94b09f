#include "strata/microsurface.h"

#include <cmath>
#include <limits>

#include "strata/fresnel.h"

namespace strata::microsurface {

double log_gamma(double x) {
    // Gamma(x) = Gamma(x + n) / (x (x + 1) ... (x + n - 1)), then Stirling's
    // series at x + n >= 12, where its first omitted term is below 3e-15.
    double shift = 1;
    while (x < 12) {
        shift *= x;
        x += 1;
    }
    const double z = 1 / x, z2 = z * z;
    const double series =
        z * (1.0 / 12 - z2 * (1.0 / 360 - z2 * (1.0 / 1260 - z2 * (1.0 / 1680 - z2 * (1.0 / 1188)))));
    constexpr double kHalfLog2Pi = 0.91893853320467274178;
    return (x - 0.5) * std::log(x) - x + kHalfLog2Pi + series - std::log(shift);
}

double transmission_shadowing(double lambda_o, double lambda_i) {
    if (!std::isfinite(lambda_o) || !std::isfinite(lambda_i)) return 0.0;
    const double a = 1.0 + lambda_o, b = 1.0 + lambda_i;
    return std::exp(log_gamma(a) + log_gamma(b) - log_gamma(a + b));
}

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double sqr(double x) { return x * x; }

// The walk's state in the frame of the side it is on: side = +1 above the
// microsurface, -1 below, where every direction and height is negated.
struct State {
    Vec3 w;       // propagation direction, side frame
    double h = 0; // height, side frame
    int side = 1;
    Spectrum energy{1.0};
};

// Relative index seen from a side (the other medium over this one).
double eta_from(const Facets& f, int side) { return side > 0 ? f.eta_below / f.eta_above : f.eta_above / f.eta_below; }

// A facet with normal m (side frame, m.z > 0) scatters light arriving from
// wi (away from it, wi.m > 0): the new propagation direction in the side
// frame, refracted (pointing below the facet) or reflected; u chooses by
// Fresnel for a dielectric, a conductor's reflectance goes into the energy.
Vec3 scatter(const Facets& f, State& s, const Vec3& wi, const Vec3& m, double u, bool& refracted) {
    const double c = dot(wi, m);
    refracted = false;
    if (!f.dielectric) {
        s.energy *= fresnel_conductor(c, f.eta, f.k);
        return reflect(wi, m);
    }
    const double eta = eta_from(f, s.side);
    if (u < fresnel_dielectric(c, eta)) return reflect(wi, m);
    const auto t = refract(wi, m, eta);
    if (!t) return reflect(wi, m);  // total internal reflection: F = 1 (guards round-off)
    refracted = true;
    return *t;
}

// Density (per solid angle of wt, side frame) that a facet event for light
// arriving from wi, with the normal drawn from those visible from wi,
// sends it along wt, times the reflectance (a conductor's energy factor);
// wt.z < 0 is a refraction into the other side.
// lambda_wi is Lambda_signed(wi), which the walk already has.
Spectrum scatter_density(const MicrofacetDistribution& D, const Facets& f, int side, const Vec3& wi, double lambda_wi,
                         const Vec3& wt) {
    if (wt.z > 0 || !f.dielectric) {
        if (!(wt.z > 0)) return Spectrum(0.0);
        const Vec3 m = normalize(wi + wt);
        if (!(m.z > 0)) return Spectrum(0.0);
        const double c = dot(wi, m);
        const double p = D.D_visible_from(wi, m, lambda_wi) / (4.0 * c);
        if (!(p > 0)) return Spectrum(0.0);
        if (!f.dielectric) return fresnel_conductor(c, f.eta, f.k) * p;
        return Spectrum(p * fresnel_dielectric(c, eta_from(f, side)));
    }
    const double eta = eta_from(f, side);  // eta_t / eta_i
    Vec3 m = normalize(wi + wt * eta);
    if (m.z < 0) m = -m;
    const double ci = dot(wi, m), ct = dot(wt, m);
    if (!(ci > 0) || !(ct < 0)) return Spectrum(0.0);
    const double F = fresnel_dielectric(ci, eta);
    const double jacobian = sqr(eta) * -ct / sqr(ci + eta * ct);
    return Spectrum(D.D_visible_from(wi, m, lambda_wi) * (1.0 - F) * jacobian);
}

// The walk, shared by sample() and estimate(): from wo (BSDF direction)
// until the light escapes, with visit(state, bounce, lambda) at every bounce
// before it scatters (lambda: Lambda_signed of the arrival direction -w).
// Returns the state it escaped with (side frame), ok = false when it was
// lost (the bounce bound, or a degenerate direction).
template <class Visit>
bool walk(const MicrofacetDistribution& D, const Facets& f, const Vec3& wo, double uc, double u1, double u2,
          Rng& rng, State& s, int& bounces, Visit&& visit) {
    s.side = wo.z > 0 ? 1 : -1;
    if (!f.dielectric && s.side < 0) return false;
    s.w = -wo * double(s.side);
    s.h = kAbove;
    s.energy = Spectrum(1.0);
    for (bounces = 0; bounces < kMaxBounces; ++bounces) {
        // Lambda is even in the direction: one value serves the height and,
        // as Lambda_signed of -w, the facet densities of the visit.
        const double lambda = D.Lambda(s.w);
        s.h = sample_height_from(lambda, s.w, s.h, rng.next());
        if (s.h == kInf) return true;
        if (!std::isfinite(s.h)) return false;
        visit(s, bounces + 1, s.w.z < 0 ? lambda : -1.0 - lambda);
        const bool first = bounces == 0;
        const Vec3 wi = -s.w;
        const Vec3 m = D.sample_visible_from(wi, first ? u1 : rng.next(), first ? u2 : rng.next());
        if (!(dot(wi, m) > 0)) return false;  // round-off at a grazing tangent: nothing visible
        bool refracted = false;
        const Vec3 w = scatter(f, s, wi, m, first ? uc : rng.next(), refracted);
        if (!is_finite(w)) return false;
        if (refracted) {
            // Into the other side's frame: negate everything.
            s.side = -s.side;
            s.w = -w;
            s.h = -s.h;
        } else {
            s.w = w;
        }
        if (s.energy.is_black()) return false;
    }
    return false;
}
}  // namespace

double escape_probability(const MicrofacetDistribution& D, const Vec3& w, double h) {
    return escape_probability_from(D.Lambda(w), w, h);
}

double escape_probability_from(double lambda, const Vec3& w, double h) {
    return w.z > 0 ? std::pow(height_cdf(h), lambda) : 0.0;
}

double sample_height(const MicrofacetDistribution& D, const Vec3& w, double h, double u) {
    return sample_height_from(D.Lambda(w), w, h, u);
}

double sample_height_from(double lambda, const Vec3& w, double h, double u) {
    // Heading up: the ray is unobstructed up to height h' with probability
    // (C1(h) / C1(h'))^Lambda, so it escapes with C1(h)^Lambda; heading down
    // the same law holds with Lambda_signed < -1, and it always meets the
    // surface. Solving 1 - (C1(h) / C1(h'))^Lambda_signed = u for h' gives
    // C1(h') = C1(h) / (1 - u)^(1 / Lambda_signed); heading up it escapes
    // exactly when that exceeds 1 (u >= 1 - C1(h)^Lambda), so one power
    // decides both.
    const double c1 = height_cdf(h);
    if (w.z > 0) {
        // Nothing above can block it (Beckmann's Lambda rounds to 0 or just
        // below it near the normal, where it escapes with C1^Lambda >= 1).
        if (c1 >= 1 || lambda <= 0) return kInf;
        if (!std::isfinite(lambda)) return h;
        const double c = c1 / std::pow(1.0 - u, 1.0 / lambda);
        return c >= 1 ? kInf : height_from_cdf(c);
    }
    if (!std::isfinite(lambda) || w.z == 0) return h;  // horizontal: meets the surface where it is
    const double c = c1 * std::pow(1.0 - u, 1.0 / (1.0 + lambda));
    return height_from_cdf(std::min(1.0, c));
}

WalkSample sample(const MicrofacetDistribution& D, const Facets& facets, const Vec3& wo, double uc, double u1,
                  double u2, Rng& rng) {
    WalkSample out;
    State s;
    int bounces = 0;
    if (!walk(D, facets, wo, uc, u1, u2, rng, s, bounces, [](const State&, int, double) {})) return out;
    if (bounces == 0) return out;  // cannot happen (light from above always meets the surface), but never pass it on
    out.wi = s.w * double(s.side);
    out.energy = s.energy;
    out.bounces = bounces;
    out.ok = out.wi.z != 0;
    return out;
}

Spectrum estimate(const MicrofacetDistribution& D, const Facets& facets, const Vec3& wo, const Vec3& wi, Rng& rng,
                  int min_bounces, int only) {
    Spectrum sum(0.0);
    State s;
    int bounces = 0;
    // The first bounce's numbers are fresh: no caller stratifies an estimate.
    const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
    const double lambda_target = D.Lambda(wi);  // escaping along wi, from either side (Lambda is even)
    walk(D, facets, wo, uc, u1, u2, rng, s, bounces, [&](const State& st, int bounce, double lambda_arrival) {
        if (bounce < min_bounces || (only > 0 && bounce != only)) return;
        const Vec3 wt = wi * double(st.side);  // the target in the side frame
        const Spectrum p = scatter_density(D, facets, st.side, -st.w, lambda_arrival, wt);
        if (p.is_black()) return;
        // Escaping along wt: from this side (reflection) or, refracted, from
        // the other side's frame, where wt and the height are negated.
        const double esc = wt.z > 0 ? escape_probability_from(lambda_target, wt, st.h)
                                    : escape_probability_from(lambda_target, -wt, -st.h);
        sum += st.energy * p * esc;
    });
    return sum.is_finite() ? sum : Spectrum(0.0);
}

}  // namespace strata::microsurface
