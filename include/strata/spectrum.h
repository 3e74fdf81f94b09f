// Spectral quantities: a fixed number of linear channels (RGB by default).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace strata {

/// A value per colour channel. N is a template parameter so that nothing in
/// the library assumes three channels; strata ships with N = 3 (linear RGB).
template <std::size_t N>
class BasicSpectrum {
public:
    static constexpr std::size_t kChannels = N;

    constexpr BasicSpectrum() : c_{} {}
    constexpr explicit BasicSpectrum(double v) { c_.fill(v); }
    // One value broadcasts: brace-initialised members like `Spectrum albedo{1.0}`
    // pick this constructor, and must mean grey 1, not [1, 0, 0].
    constexpr BasicSpectrum(std::initializer_list<double> values) : c_{} {
        if (values.size() == 1) { c_.fill(*values.begin()); return; }
        std::size_t i = 0;
        for (double v : values) if (i < N) c_[i++] = v;
    }

    constexpr double& operator[](std::size_t i) { return c_[i]; }
    constexpr double operator[](std::size_t i) const { return c_[i]; }
    static constexpr std::size_t size() { return N; }

#define STRATA_SPECTRUM_OP(op)                                                       \
    constexpr BasicSpectrum& operator op##=(const BasicSpectrum& o) {                 \
        for (std::size_t i = 0; i < N; ++i) c_[i] op## = o.c_[i];                     \
        return *this;                                                                 \
    }                                                                                 \
    friend constexpr BasicSpectrum operator op(BasicSpectrum a, const BasicSpectrum& b) { \
        return a op## = b;                                                            \
    }                                                                                 \

    STRATA_SPECTRUM_OP(+)
    STRATA_SPECTRUM_OP(-)
    STRATA_SPECTRUM_OP(*)
    STRATA_SPECTRUM_OP(/)
#undef STRATA_SPECTRUM_OP
#define STRATA_SPECTRUM_SCALAR_OP(op)                                                 \
    constexpr BasicSpectrum& operator op##=(double s) {                               \
        for (std::size_t i = 0; i < N; ++i) c_[i] op## = s;                           \
        return *this;                                                                 \
    }                                                                                 \
    friend constexpr BasicSpectrum operator op(BasicSpectrum a, double s) { return a op## = s; }
    STRATA_SPECTRUM_SCALAR_OP(+)
    STRATA_SPECTRUM_SCALAR_OP(-)
    STRATA_SPECTRUM_SCALAR_OP(*)
#undef STRATA_SPECTRUM_SCALAR_OP
    friend constexpr BasicSpectrum operator*(double s, BasicSpectrum a) { return a *= s; }
    // Division by a scalar: one division, N multiplications.
    constexpr BasicSpectrum& operator/=(double s) { return *this *= (1.0 / s); }
    friend constexpr BasicSpectrum operator/(BasicSpectrum a, double s) { return a *= (1.0 / s); }
    friend constexpr BasicSpectrum operator-(BasicSpectrum a) { return a *= -1.0; }

    constexpr double max() const { return *std::max_element(c_.begin(), c_.end()); }
    constexpr double min() const { return *std::min_element(c_.begin(), c_.end()); }
    constexpr double average() const {
        double s = 0;
        for (double v : c_) s += v;
        return s / double(N);
    }
    constexpr bool is_black() const {
        for (double v : c_) if (v != 0) return false;
        return true;
    }
    /// All channels equal (grey): lets hot paths do one channel's work.
    constexpr bool is_grey() const {
        for (double v : c_) if (v != c_[0]) return false;
        return true;
    }
    bool is_finite() const {
        for (double v : c_) if (!std::isfinite(v)) return false;
        return true;
    }
    // Spelled out rather than defaulted: the public headers are C++17 as well.
    constexpr bool operator==(const BasicSpectrum& o) const {
        for (std::size_t i = 0; i < N; ++i)
            if (c_[i] != o.c_[i]) return false;
        return true;
    }
    constexpr bool operator!=(const BasicSpectrum& o) const { return !(*this == o); }

    auto begin() { return c_.begin(); }
    auto end() { return c_.end(); }
    auto begin() const { return c_.begin(); }
    auto end() const { return c_.end(); }

private:
    std::array<double, N> c_;
};

template <std::size_t N, class F>
BasicSpectrum<N> map(const BasicSpectrum<N>& s, F f) {
    BasicSpectrum<N> r;
    for (std::size_t i = 0; i < N; ++i) r[i] = f(s[i]);
    return r;
}
template <std::size_t N>
BasicSpectrum<N> exp(const BasicSpectrum<N>& s) { return map(s, [](double v) { return std::exp(v); }); }
template <std::size_t N>
BasicSpectrum<N> sqrt(const BasicSpectrum<N>& s) { return map(s, [](double v) { return std::sqrt(v); }); }

using Spectrum = BasicSpectrum<3>;
inline constexpr std::size_t kChannels = Spectrum::kChannels;

}  // namespace strata
