// Fresnel reflectance and refraction for dielectrics and conductors.
#pragma once

#include <optional>

#include "strata/spectrum.h"
#include "strata/vector.h"

namespace strata {

/// Unpolarised Fresnel reflectance of a dielectric boundary. cos_i is the
/// cosine with the normal on the incident side's convention: cos_i < 0 means
/// the ray arrives from the other side, in which case eta is inverted.
/// eta = eta_transmitted / eta_incident for cos_i > 0.
double fresnel_dielectric(double cos_i, double eta);

/// Unpolarised Fresnel reflectance of a conductor with relative complex IOR
/// eta + i k (relative to the medium above it), for |cos_i|. eta = +inf gives 1.
double fresnel_conductor(double cos_i, double eta, double k);
Spectrum fresnel_conductor(double cos_i, const Spectrum& eta, const Spectrum& k);

/// Real IOR (k = 0) with the given normal-incidence reflectance; +inf for 1.
double ior_from_reflectance(double r);

/// A conductor's complex index eta + i k, relative to the medium above it.
struct ComplexIor {
    double eta = 1, k = 0;
};
/// An artist's conductor: normal-incidence reflectance and edge tint.
struct ArtistConductor {
    double reflectance = 1, edge_tint = 1;
};
/// Gulbrandsen, "Artist Friendly Metallic Fresnel", JCGT 3(4), 2014: the
/// index whose Fresnel reflectance is r at normal incidence, with the edge
/// tint g (both clamped to [0, 1]) choosing n between n_min = (1-r)/(1+r)
/// (g = 1) and the k = 0 index n_max = (1+sqrt r)/(1-sqrt r) (g = 0), and
/// k from r and n. r = 1 is the perfect mirror eta = +inf, k = 0 for any g.
ComplexIor conductor_ior_from_artist(double r, double g);
/// The inverse: r from the Fresnel formula at normal incidence, g from where
/// eta lies between n_min and n_max (in [0, 1] for eta in that range).
ArtistConductor artist_from_conductor_ior(double eta, double k);

/// Refraction of w (pointing away from the surface, on the side of n) with
/// eta = eta_transmitted / eta_incident. Empty on total internal reflection.
std::optional<Vec3> refract(const Vec3& w, const Vec3& n, double eta);

/// Hemispherical average 2 * integral of F(mu) mu dmu of a dielectric
/// boundary seen from the side whose relative IOR is eta (eta_other / eta_this):
/// the diffuse (internal, when eta < 1) Fresnel reflectance.
double fresnel_diffuse_reflectance(double eta);

}  // namespace strata
