// Gauss-Legendre quadrature nodes and weights on [a, b] (Newton iteration on
// the Legendre recurrence), for the tests' reference integrals.
#pragma once

#include <cmath>
#include <vector>

namespace ref {

struct Quadrature {
    std::vector<double> x, w;
};

inline Quadrature gauss_legendre(int n, double a = 0.0, double b = 1.0) {
    Quadrature q;
    q.x.resize(std::size_t(n));
    q.w.resize(std::size_t(n));
    const double pi = 3.14159265358979323846;
    for (int k = 0; k < n; ++k) {
        double t = std::cos(pi * (k + 0.75) / (n + 0.5));  // initial guess of the k-th root
        double dp = 1;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1, p1 = t;  // P_0, P_1
            for (int j = 2; j <= n; ++j) {
                const double p2 = ((2.0 * j - 1) * t * p1 - (j - 1.0) * p0) / j;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (t * p1 - p0) / (t * t - 1);  // P_n'(t)
            const double step = p1 / dp;
            t -= step;
            if (std::abs(step) < 1e-15) break;
        }
        const double wt = 2.0 / ((1 - t * t) * dp * dp);
        q.x[std::size_t(k)] = 0.5 * (a + b) + 0.5 * (b - a) * t;
        q.w[std::size_t(k)] = 0.5 * (b - a) * wt;
    }
    return q;
}

}  // namespace ref
