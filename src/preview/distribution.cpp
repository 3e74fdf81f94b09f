#include "strata/preview/distribution.h"

#include <algorithm>

namespace strata::preview {

Distribution1D::Distribution1D(const double* weights, int n) : w_(weights, weights + n), cdf_(std::size_t(n) + 1) {
    cdf_[0] = 0;
    for (int i = 0; i < n; ++i) cdf_[std::size_t(i) + 1] = cdf_[std::size_t(i)] + std::max(0.0, w_[std::size_t(i)]) / n;
    integral_ = cdf_[std::size_t(n)];
    if (integral_ > 0)
        for (double& c : cdf_) c /= integral_;
    else
        for (int i = 0; i <= n; ++i) cdf_[std::size_t(i)] = double(i) / n;  // degenerate: uniform
}

double Distribution1D::sample(double u, int& cell, double& pdf) const {
    const int n = size();
    // Last cdf entry <= u, skipping empty cells.
    const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
    cell = std::clamp(int(it - cdf_.begin()) - 1, 0, n - 1);
    const double c0 = cdf_[std::size_t(cell)], c1 = cdf_[std::size_t(cell) + 1];
    const double t = c1 > c0 ? (u - c0) / (c1 - c0) : 0.5;
    pdf = integral_ > 0 ? std::max(0.0, w_[std::size_t(cell)]) / integral_ : 1.0;
    return std::min((cell + t) / n, 1.0 - 1e-12);
}

Distribution2D::Distribution2D(const std::vector<double>& weights, int nu, int nv) : nu_(nu), nv_(nv) {
    rows_.reserve(std::size_t(nv));
    std::vector<double> marg(static_cast<std::size_t>(nv));
    for (int v = 0; v < nv; ++v) {
        rows_.emplace_back(&weights[std::size_t(v) * std::size_t(nu)], nu);
        marg[std::size_t(v)] = rows_.back().integral();
    }
    marginal_ = Distribution1D(marg.data(), nv);
}

void Distribution2D::sample(double u1, double u2, double& u, double& v, double& pdf) const {
    int row = 0, col = 0;
    double pv = 0, pu = 0;
    v = marginal_.sample(u2, row, pv);
    u = rows_[std::size_t(row)].sample(u1, col, pu);
    pdf = pv * pu;
}

double Distribution2D::pdf(double u, double v) const {
    const int col = std::clamp(int(u * nu_), 0, nu_ - 1), row = std::clamp(int(v * nv_), 0, nv_ - 1);
    if (marginal_.integral() <= 0) return 1.0;
    return marginal_.pdf(row) * rows_[std::size_t(row)].pdf(col);
}

}  // namespace strata::preview
