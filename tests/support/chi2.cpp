#include "support/chi2.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace strata::test {

namespace {
constexpr int kMaxIter = 100000;
constexpr double kEps = 1e-15;

double gamma_p_series(double a, double x) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < kMaxIter; ++n) {
        term *= x / (a + n);
        sum += term;
        if (std::abs(term) < std::abs(sum) * kEps) break;
    }
    return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Modified Lentz evaluation of the continued fraction for Q(a, x).
double gamma_q_fraction(double a, double x) {
    const double tiny = std::numeric_limits<double>::min() / kEps;
    double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
    for (int i = 1; i < kMaxIter; ++i) {
        const double an = -i * (i - a);
        b += 2;
        d = an * d + b;
        if (std::abs(d) < tiny) d = tiny;
        c = b + an / c;
        if (std::abs(c) < tiny) c = tiny;
        d = 1 / d;
        const double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1) < kEps) break;
    }
    return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}
}  // namespace

double gamma_p(double a, double x) {
    if (x <= 0) return 0;
    return x < a + 1 ? gamma_p_series(a, x) : 1 - gamma_q_fraction(a, x);
}

double gamma_q(double a, double x) {
    if (x <= 0) return 1;
    return x < a + 1 ? 1 - gamma_p_series(a, x) : gamma_q_fraction(a, x);
}

double chi2_survival(double statistic, double dof) { return gamma_q(dof / 2, statistic / 2); }

std::string Chi2Result::summary() const {
    std::ostringstream s;
    s << "chi2 = " << statistic << ", dof = " << dof << ", p = " << p_value << " (" << cells << " cells, " << pooled
      << " pooled)";
    if (!problem.empty()) s << "; " << problem;
    return s.str();
}

Chi2Result chi2_test(const std::vector<double>& observed, const std::vector<double>& expected, double min_expected) {
    Chi2Result r;
    std::vector<std::size_t> order(expected.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return expected[a] < expected[b]; });
    double pool_o = 0, pool_e = 0;
    int pool_n = 0;
    auto add_cell = [&](double o, double e) {
        r.statistic += (o - e) * (o - e) / e;
        ++r.cells;
    };
    for (std::size_t i : order) {
        const double o = observed[i], e = expected[i];
        if (e <= 0) {
            if (o > 0 && r.problem.empty()) {
                std::ostringstream s;
                s << "cell " << i << " has " << o << " samples but expected 0";
                r.problem = s.str();
            }
            continue;
        }
        if (e >= min_expected && pool_n == 0) {
            add_cell(o, e);
            continue;
        }
        pool_o += o;
        pool_e += e;
        ++pool_n;
        if (pool_e >= min_expected) {
            add_cell(pool_o, pool_e);
            r.pooled += pool_n - 1;
            pool_o = pool_e = 0;
            pool_n = 0;
        }
    }
    if (pool_n > 0) {  // a small remainder: fold it into a cell of its own if no other exists
        add_cell(pool_o, pool_e);
        r.pooled += pool_n - 1;
    }
    r.dof = std::max(1, r.cells - 1);
    r.p_value = r.problem.empty() ? chi2_survival(r.statistic, r.dof) : 0.0;
    return r;
}

}  // namespace strata::test
