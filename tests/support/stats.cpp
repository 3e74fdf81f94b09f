#include "support/stats.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace strata::test {

std::string to_string(const Spectrum& s) {
    std::ostringstream os;
    os.precision(10);
    os << "[";
    for (std::size_t c = 0; c < s.size(); ++c) os << (c ? ", " : "") << s[c];
    os << "]";
    return os.str();
}

namespace {
// One channel's verdict: the allowed gap and the z-score of the observed one.
struct ChannelCheck {
    double diff, sigma, allowed, zscore;
};
ChannelCheck check_channel(const Measured& a, const Measured& b, std::size_t c, const Tolerance& tol) {
    const double diff = a.mean[c] - b.mean[c];
    const double sigma = std::sqrt(a.stderr_[c] * a.stderr_[c] + b.stderr_[c] * b.stderr_[c]);
    const double scale = std::max(std::abs(a.mean[c]), std::abs(b.mean[c]));
    const double allowed = tol.z * sigma + tol.abs_floor + tol.rel_floor * scale;
    const double zscore = sigma > 0 ? diff / sigma : (diff == 0 ? 0.0 : INFINITY);
    return {diff, sigma, allowed, zscore};
}
::testing::AssertionResult report(bool ok, const char* what, const Measured& a, const Measured& b,
                                  const Tolerance& tol, std::size_t c, const ChannelCheck& k) {
    if (ok) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << what << " fails in channel " << c << ": a = " << a.mean[c] << " +- " << a.stderr_[c]
           << ", b = " << b.mean[c] << " +- " << b.stderr_[c] << ", a - b = " << k.diff << ", sigma = " << k.sigma
           << ", z-score = " << k.zscore << " (allowed " << tol.z << " sigma + floor = " << k.allowed << ")"
           << "\n  a = " << to_string(a.mean) << " +- " << to_string(a.stderr_) << "\n  b = " << to_string(b.mean)
           << " +- " << to_string(b.stderr_);
}
}  // namespace

::testing::AssertionResult agree(const Measured& a, const Measured& b, const Tolerance& tol) {
    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
        const ChannelCheck k = check_channel(a, b, c, tol);
        const bool ok = std::isfinite(a.mean[c]) && std::isfinite(b.mean[c]) && std::abs(k.diff) <= k.allowed;
        if (!ok) return report(false, "agreement", a, b, tol, c, k);
    }
    return ::testing::AssertionSuccess();
}

::testing::AssertionResult at_most(const Measured& a, const Measured& b, const Tolerance& tol) {
    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
        const ChannelCheck k = check_channel(a, b, c, tol);
        const bool ok = std::isfinite(a.mean[c]) && std::isfinite(b.mean[c]) && k.diff <= k.allowed;
        if (!ok) return report(false, "a <= b", a, b, tol, c, k);
    }
    return ::testing::AssertionSuccess();
}

::testing::AssertionResult close_relative(const Spectrum& a, const Spectrum& b, double rel, double abs) {
    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
        const double scale = std::max(std::abs(a[c]), std::abs(b[c]));
        const double diff = std::abs(a[c] - b[c]);
        if (!(std::isfinite(a[c]) && std::isfinite(b[c]) && diff <= rel * scale + abs))
            return ::testing::AssertionFailure()
                   << "channel " << c << ": " << a[c] << " vs " << b[c] << " (relative difference "
                   << (scale > 0 ? diff / scale : 0.0) << ", allowed " << rel << " + abs " << abs << ")\n  a = "
                   << to_string(a) << "\n  b = " << to_string(b);
    }
    return ::testing::AssertionSuccess();
}

void Accumulator::add(const Spectrum& x) {
    ++n_;
    const Spectrum delta = x - mean_;
    mean_ += delta / double(n_);
    m2_ += delta * (x - mean_);
}

void Accumulator::merge(const Accumulator& o) {
    if (o.n_ == 0) return;
    const double na = double(n_), nb = double(o.n_), nt = na + nb;
    const Spectrum delta = o.mean_ - mean_;
    mean_ += delta * (nb / nt);
    m2_ += o.m2_ + delta * delta * (na * nb / nt);
    n_ += o.n_;
}

Spectrum Accumulator::standard_error() const {
    if (n_ < 2) return Spectrum(0.0);
    return sqrt(m2_ / (double(n_) * double(n_ - 1)));
}

RunOptions fixed_run(std::uint64_t samples, std::uint64_t seed) {
    RunOptions opt;
    opt.samples = samples;
    opt.seed = seed;
    opt.method = Method::Uni;
    return opt;
}

Estimate run_eval(const Stack& stack, const Vec3& wi, const Vec3& wo, std::uint64_t samples, std::uint64_t seed) {
    return estimate_eval(stack, wi, wo, fixed_run(samples, seed));
}

AlbedoEstimate run_albedo(const Stack& stack, const Vec3& wi, std::uint64_t samples, std::uint64_t seed) {
    return estimate_albedo(stack, wi, fixed_run(samples, seed));
}

}  // namespace strata::test
