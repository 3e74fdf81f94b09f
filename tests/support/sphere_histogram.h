// A (theta, phi) grid over the whole sphere for sampler tests: plain counts
// for chi-square tests, and per-bin sums of sample weights (with their
// variance) for weighted-histogram tests; bin integrals of a density or of
// a stochastic function by Gauss-Legendre quadrature in (cos theta, phi).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "reference/gauss_legendre.h"
#include "strata/constants.h"
#include "strata/spectrum.h"
#include "strata/vector.h"

namespace strata::test {

class SphereGrid {
public:
    SphereGrid(int n_theta, int n_phi) : nt_(n_theta), np_(n_phi) {}
    int n_theta() const { return nt_; }
    int n_phi() const { return np_; }
    int size() const { return nt_ * np_; }

    int bin(const Vec3& w) const {
        const double theta = std::acos(std::clamp(w.z, -1.0, 1.0));
        double phi = std::atan2(w.y, w.x);
        if (phi < 0) phi += kTwoPi;
        const int i = std::min(int(theta / kPi * nt_), nt_ - 1);
        const int j = std::min(int(phi / kTwoPi * np_), np_ - 1);
        return i * np_ + j;
    }
    double cos_lo(int i) const { return std::cos(kPi * (i + 1) / nt_); }
    double cos_hi(int i) const { return std::cos(kPi * i / nt_); }
    double solid_angle(int b) const { return (cos_hi(b / np_) - cos_lo(b / np_)) * kTwoPi / np_; }
    /// The bin's centre direction (in theta and phi).
    Vec3 centre(int b) const {
        return spherical_direction(kPi * (b / np_ + 0.5) / nt_, kTwoPi * (b % np_ + 0.5) / np_);
    }

    /// Integral of f over every bin with an n x n Gauss-Legendre rule per bin.
    template <class F>
    std::vector<double> integrate(F&& f, int n) const {
        std::vector<double> out(std::size_t(size()), 0.0);
        for (int b = 0; b < size(); ++b) {
            const int i = b / np_, j = b % np_;
            const auto qc = ref::gauss_legendre(n, cos_lo(i), cos_hi(i));
            const auto qp = ref::gauss_legendre(n, kTwoPi * j / np_, kTwoPi * (j + 1) / np_);
            double s = 0;
            for (int a = 0; a < n; ++a) {
                const double c = qc.x[std::size_t(a)], sn = std::sqrt(std::max(0.0, 1 - c * c));
                for (int k = 0; k < n; ++k) {
                    const double p = qp.x[std::size_t(k)];
                    s += qc.w[std::size_t(a)] * qp.w[std::size_t(k)] * f(Vec3(sn * std::cos(p), sn * std::sin(p), c));
                }
            }
            out[std::size_t(b)] = s;
        }
        return out;
    }
    /// A direction uniformly distributed (in solid angle) over bin b.
    Vec3 uniform_in_bin(int b, double u1, double u2) const {
        const int i = b / np_, j = b % np_;
        const double c = cos_lo(i) + u1 * (cos_hi(i) - cos_lo(i));
        const double p = kTwoPi * (j + u2) / np_;
        const double sn = std::sqrt(std::max(0.0, 1 - c * c));
        return {sn * std::cos(p), sn * std::sin(p), c};
    }

private:
    int nt_, np_;
};

/// Per-bin sums of a spectral sample weight, for means and standard errors
/// of E[weight * 1{w in bin}] over `total` samples (including misses).
class WeightedHistogram {
public:
    explicit WeightedHistogram(const SphereGrid& grid)
        : grid_(grid), sum_(std::size_t(grid.size())), sum2_(std::size_t(grid.size())) {}
    void add(const Vec3& w, const Spectrum& weight) {
        const auto b = std::size_t(grid_.bin(w));
        sum_[b] += weight;
        sum2_[b] += weight * weight;
    }
    void count_sample() { ++total_; }
    std::uint64_t total() const { return total_; }
    /// Mean of weight * 1{w in bin}, and its standard error.
    Spectrum mean(int b) const { return sum_[std::size_t(b)] / double(total_); }
    Spectrum standard_error(int b) const {
        const double n = double(total_);
        const Spectrum m = mean(b);
        Spectrum v = sum2_[std::size_t(b)] / n - m * m;
        return sqrt(map(v, [n](double x) { return std::max(0.0, x) / (n - 1); }));
    }
    const SphereGrid& grid() const { return grid_; }

private:
    SphereGrid grid_;
    std::vector<Spectrum> sum_, sum2_;
    std::uint64_t total_ = 0;
};

}  // namespace strata::test
