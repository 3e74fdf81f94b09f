// Piecewise-constant densities for importance sampling (1D and 2D).
#pragma once

#include <vector>

namespace strata::preview {

/// A piecewise-constant density on [0, 1) with n cells.
class Distribution1D {
public:
    Distribution1D() = default;
    explicit Distribution1D(const double* weights, int n);
    int size() const { return int(cdf_.size()) - 1; }
    double integral() const { return integral_; }
    /// Continuous sample in [0, 1); sets the cell and the density there.
    double sample(double u, int& cell, double& pdf) const;
    double pdf(int cell) const { return integral_ > 0 ? w_[std::size_t(cell)] / integral_ : 0; }

private:
    std::vector<double> w_, cdf_;
    double integral_ = 0;
};

/// A piecewise-constant density on [0, 1)^2 (rows = v): marginal over rows,
/// conditional within a row.
class Distribution2D {
public:
    Distribution2D() = default;
    Distribution2D(const std::vector<double>& weights, int nu, int nv);
    /// Sample (u, v) and its density with respect to du dv.
    void sample(double u1, double u2, double& u, double& v, double& pdf) const;
    double pdf(double u, double v) const;

private:
    int nu_ = 0, nv_ = 0;
    std::vector<Distribution1D> rows_;
    Distribution1D marginal_;
};

}  // namespace strata::preview
