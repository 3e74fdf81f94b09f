// Chandrasekhar's H-function for isotropic scattering with single-scattering
// albedo omega (Radiative Transfer, 1950, ch. V), and the exact BRDF of an
// index-matched semi-infinite isotropic half-space it gives:
//     f(mu_i, mu_o) = omega / (4 pi) * H(mu_i) H(mu_o) / (mu_i + mu_o).
// H solves 1/H(mu) = sqrt(1 - omega) + (omega/2) int_0^1 mu' H(mu') / (mu + mu') dmu',
// iterated to a fixed point on Gauss-Legendre nodes and evaluated elsewhere
// by the same integral (Nystrom interpolation).
#pragma once

#include <cmath>
#include <stdexcept>

#include "reference/gauss_legendre.h"

namespace ref {

class HFunction {
public:
    HFunction(double omega, int nodes = 96) : omega_(omega), q_(gauss_legendre(nodes, 0.0, 1.0)), h_(q_.x.size(), 1.0) {
        for (int it = 0; it < 10000; ++it) {
            double change = 0;
            std::vector<double> next(h_.size());
            for (std::size_t a = 0; a < h_.size(); ++a) {
                next[a] = 1.0 / inverse_rhs(q_.x[a]);
                change = std::max(change, std::abs(next[a] - h_[a]));
            }
            h_ = next;
            if (change < 1e-15) return;
        }
        throw std::runtime_error("H-function iteration did not converge");
    }
    double operator()(double mu) const { return 1.0 / inverse_rhs(mu); }
    double omega() const { return omega_; }
    /// Zeroth moment int_0^1 H(mu) dmu, which must equal (2/omega)(1 - sqrt(1 - omega)).
    double moment0() const {
        double s = 0;
        for (std::size_t a = 0; a < h_.size(); ++a) s += q_.w[a] * h_[a];
        return s;
    }
    /// The half-space BRDF for cosines mu_i, mu_o > 0.
    double brdf(double mu_i, double mu_o) const {
        return omega_ / (4.0 * 3.14159265358979323846) * (*this)(mu_i) * (*this)(mu_o) / (mu_i + mu_o);
    }

private:
    double inverse_rhs(double mu) const {
        double s = 0;
        for (std::size_t a = 0; a < h_.size(); ++a) s += q_.w[a] * q_.x[a] * h_[a] / (mu + q_.x[a]);
        return std::sqrt(1.0 - omega_) + 0.5 * omega_ * s;
    }
    double omega_;
    Quadrature q_;
    std::vector<double> h_;
};

}  // namespace ref
