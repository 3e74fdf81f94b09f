// Randomised quasi-Monte Carlo points for estimates at fixed directions
// (docs/rqmc.md): a scrambled (0,2)-sequence for each pair of dimensions,
// the sequence's order shuffled independently per pair (padding), and
// nested uniform (Owen) scrambling by a hash. Each point is uniform on the
// unit cube by itself, so an average of them is unbiased; the points of one
// randomisation are stratified together, so its error is not the i.i.d. one,
// and the standard error comes from independent randomisations (replicates).
#pragma once

#include <cstdint>

#include "strata/rng.h"

namespace strata::qmc {

inline std::uint32_t reverse_bits(std::uint32_t x) {
#if defined(__GNUC__)
    x = __builtin_bswap32(x);
#else
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    x = (x >> 16) | (x << 16);
#endif
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    return ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
}

/// The first two dimensions of Sobol's sequence as 32-bit fractions: the
/// van der Corput sequence and the one from the generator matrix of the
/// polynomial x + 1 (Pascal's triangle mod 2). Together a (0,2)-sequence.
inline std::uint32_t sobol_dim0(std::uint32_t i) { return reverse_bits(i); }
/// (The one implementation ScrambledSequence uses, src/qmc.cpp.)
std::uint32_t sobol_dim1(std::uint32_t i);

/// A hash that permutes the integers so that each bit is flipped as a
/// function of the bits below it only (Laine and Karras 2011, with the
/// constants of Vegdahl's improved variant). Applied to the bit-reversed
/// fraction it is a nested uniform scramble: each digit of the fraction is
/// permuted as a function of the digits above it, which keeps every
/// elementary-interval stratum of the point set.
inline std::uint32_t owen_permute_reversed(std::uint32_t x, std::uint32_t seed) {
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}
inline std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
    return reverse_bits(owen_permute_reversed(reverse_bits(x), seed));
}

/// Maximum number of dimensions of a ScrambledSequence.
inline constexpr std::uint32_t kMaxDims = 32;

/// One randomisation of the padded sequence: dimensions 2k and 2k+1 are
/// the scrambled (0,2)-sequence of pair k, each pair with its own index
/// shuffle and axis scrambles, all drawn (hashed) from one seed. Computing
/// the scramble seeds once per randomisation keeps a point's cost at its
/// hashes.
class ScrambledSequence {
public:
    ScrambledSequence() = default;
    ScrambledSequence(std::uint64_t seed, std::uint32_t dims);
    std::uint32_t dims() const { return dims_; }
    /// Dimension values of point `index` (below 2^32) as 32-bit fractions.
    void point_bits(std::uint32_t index, std::uint32_t* bits) const;
    /// Dimensions 0..dims-1 of point `index` in [0, 1): each 32-bit fraction
    /// followed by 21 bits of jitter from `rng`, so that every value is
    /// uniform at the full resolution of a double (32 bits alone would cut
    /// a flight's exponential tail at 22 mean free paths).
    void fill(std::uint32_t index, double* u, Rng& rng) const;

private:
    struct PairSeeds {
        std::uint32_t shuffle = 0, x = 0, y = 0;
    };
    std::uint32_t dims_ = 0;
    PairSeeds seeds_[kMaxDims / 2];
};

}  // namespace strata::qmc
