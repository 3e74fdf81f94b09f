// Chi-square goodness of fit for Monte Carlo samplers: observed counts
// against expected counts, with adaptive pooling of low-expectation cells,
// and a p-value from the regularised upper incomplete gamma function.
#pragma once

#include <string>
#include <vector>

namespace strata::test {

/// Regularised lower and upper incomplete gamma functions P(a, x), Q(a, x)
/// (series below a + 1, Lentz continued fraction above).
double gamma_p(double a, double x);
double gamma_q(double a, double x);
/// Upper tail of the chi-square distribution with dof degrees of freedom.
double chi2_survival(double statistic, double dof);

struct Chi2Result {
    double statistic = 0;
    int dof = 0;
    double p_value = 1;
    int cells = 0;         ///< cells after pooling
    int pooled = 0;        ///< original cells pooled into others
    std::string problem;   ///< non-empty when a count landed where nothing was expected
    std::string summary() const;
};

/// Cells whose expected count is below min_expected are pooled together (in
/// order of increasing expectation) until each pool reaches it. dof = cells - 1:
/// the expected counts must sum to the observed total.
Chi2Result chi2_test(const std::vector<double>& observed, const std::vector<double>& expected,
                     double min_expected = 5.0);

}  // namespace strata::test
