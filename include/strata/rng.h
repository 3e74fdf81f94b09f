// PCG random number generator (O'Neill 2014), 64-bit state and output (RXS M
// XS): small state, fast, and independent streams (the LCG's increment), so
// every thread and every chunk owns its own generator.
#pragma once

#include <cstdint>
#include <cstring>
#include <initializer_list>

namespace strata {

class Rng {
public:
    explicit Rng(std::uint64_t seed = 0x853c49e6748fea9bULL, std::uint64_t stream = 0xda3e39cb94b95bdbULL) {
        seed_stream(seed, stream);
    }
    void seed_stream(std::uint64_t seed, std::uint64_t stream) {
        state_ = 0;
        prefix_left_ = 0;
        inc_ = (stream << 1u) | 1u;
        next_u32();
        state_ += seed;
        next_u32();
    }
    /// 64 random bits: one step of the 64-bit LCG with PCG's RXS M XS output
    /// permutation (O'Neill 2014). A double then costs one step, not two.
    std::uint64_t next_u64() {
        const std::uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + inc_;
        const std::uint64_t word = ((old >> ((old >> 59u) + 5u)) ^ old) * 12605985483714917081ULL;
        return (word >> 43u) ^ word;
    }
    std::uint32_t next_u32() { return static_cast<std::uint32_t>(next_u64() >> 32); }
    /// Uniform double in [0, 1) with 53 random bits (the top 53 of one
    /// step), or the next value of a prefix (set_prefix).
    double next() {
        if (prefix_left_ > 0) {
            --prefix_left_;
            return *prefix_++;
        }
        return double(next_u64() >> 11) * (1.0 / 9007199254740992.0);
    }
    double operator()() { return next(); }

    /// The next n draws of next() return u[0], ..., u[n-1], then the stream
    /// resumes where it was: the leading dimensions of a randomised
    /// quasi-Monte Carlo point (strata/qmc.h), the rest of the walk from the
    /// stream. u must outlive those draws.
    void set_prefix(const double* u, std::uint32_t n) {
        prefix_ = u;
        prefix_left_ = n;
    }

private:
    std::uint64_t state_ = 0, inc_ = 1;
    const double* prefix_ = nullptr;
    std::uint32_t prefix_left_ = 0;
};

/// splitmix64's finaliser: a good 64-bit mix of the bits it is given.
inline std::uint64_t mix64(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}
/// A hash of the values' bits (0 and -0 alike): seeds and streams for a
/// generator whose output must be a function of those values.
inline std::uint64_t hash_doubles(std::initializer_list<double> values) {
    std::uint64_t h = 0;
    for (double v : values) {
        const double x = v == 0 ? 0.0 : v;
        std::uint64_t bits;
        std::memcpy(&bits, &x, sizeof bits);  // bit_cast, in C++17 (the public headers are)
        h = mix64(h ^ bits);
    }
    return h;
}

}  // namespace strata
