// Hemispherical (diffuse) Fresnel reflectance 2 int_0^1 F(mu) mu dmu of a
// smooth dielectric seen from the side of index n1 (the other has n2).
// Seen from the denser side, F = 1 below the critical cosine mu_c and the
// rest has a square-root kink at mu_c; the substitution mu = mu_c + (1 - mu_c) u^2
// makes that part smooth so Gauss-Legendre converges fast.
#pragma once

#include <cmath>

#include "reference/gauss_legendre.h"
#include "reference/microfacet_reference.h"

namespace ref {

inline double diffuse_fresnel_reflectance(double n1, double n2, int nodes = 200) {
    const double s_crit = n2 / n1;  // sine of the critical angle (>= 1: none)
    const double mu_c = s_crit < 1 ? std::sqrt(1.0 - s_crit * s_crit) : 0.0;
    const Quadrature q = gauss_legendre(nodes, 0.0, 1.0);
    double part = 0;
    for (std::size_t a = 0; a < q.x.size(); ++a) {
        const double u = q.x[a];
        const double mu = mu_c + (1.0 - mu_c) * u * u;
        const double dmu = 2.0 * (1.0 - mu_c) * u;
        part += q.w[a] * fresnel_dielectric_exact(mu, n1, n2) * mu * dmu;
    }
    return mu_c * mu_c + 2.0 * part;  // 2 int_0^mu_c mu dmu = mu_c^2 (total internal reflection)
}

/// The classic closed form of a smooth coat (relative index eta) over a
/// clear slab and a Lambertian base of reflectance rho:
/// f = rho (1 - F_i)(1 - F_o) / (pi eta^2 (1 - rho F_int)), with F_i, F_o the
/// coat's Fresnel reflectance at the two directions and F_int its diffuse
/// reflectance seen from inside.
inline double smooth_coat_over_lambertian(double rho, double Fi, double Fo, double eta, double f_int) {
    return rho * (1 - Fi) * (1 - Fo) / (kPi * eta * eta * (1 - rho * f_int));
}

}  // namespace ref
