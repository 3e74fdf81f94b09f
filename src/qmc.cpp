#include "strata/qmc.h"

#include <algorithm>
#include <array>
#include <bit>

namespace strata::qmc {

namespace {

// sobol_dim1's generator columns, bit-reversed: bit j of the index adds
// kDim1Reversed[j] to the reversed fraction.
constexpr std::array<std::uint32_t, 32> dim1_reversed_columns() {
    std::array<std::uint32_t, 32> c{};
    std::uint32_t v = 1u << 31;
    for (int j = 0; j < 32; ++j, v ^= v >> 1) {
        std::uint32_t r = 0;
        for (int b = 0; b < 32; ++b)
            if (v & (1u << b)) r |= 1u << (31 - b);
        c[std::size_t(j)] = r;
    }
    return c;
}
constexpr std::array<std::uint32_t, 32> kDim1Reversed = dim1_reversed_columns();

// The same sum for each byte value of the index's low two bytes: two
// lookups instead of a loop whose length (the index's popcount) the branch
// predictor cannot know.
using ByteTable = std::array<std::uint32_t, 256>;
constexpr ByteTable dim1_byte_table(int byte) {
    ByteTable t{};
    for (std::uint32_t v = 0; v < 256; ++v)
        for (int b = 0; b < 8; ++b)
            if (v & (1u << b)) t[v] ^= kDim1Reversed[std::size_t(8 * byte + b)];
    return t;
}
constexpr ByteTable kDim1Byte0 = dim1_byte_table(0), kDim1Byte1 = dim1_byte_table(1);

std::uint32_t dim1_reversed(std::uint32_t i) {
    std::uint32_t y = kDim1Byte0[i & 0xffu] ^ kDim1Byte1[(i >> 8) & 0xffu];
    for (std::uint32_t b = i >> 16; b; b &= b - 1) y ^= kDim1Reversed[std::size_t(16 + std::countr_zero(b))];
    return y;
}

}  // namespace

std::uint32_t sobol_dim1(std::uint32_t i) { return reverse_bits(dim1_reversed(i)); }

ScrambledSequence::ScrambledSequence(std::uint64_t seed, std::uint32_t dims) : dims_(std::min(dims, kMaxDims)) {
    std::uint64_t h = mix64(seed ^ 0x5eed5eed5eedULL);
    for (auto& s : seeds_) {
        s.shuffle = std::uint32_t(h);
        s.x = std::uint32_t(h >> 32);
        h = mix64(h);
        s.y = std::uint32_t(h);
        h = mix64(h);
    }
}

void ScrambledSequence::point_bits(std::uint32_t index, std::uint32_t* bits) const {
    // The index shuffle, a nested scramble of the index's own bits (Burley
    // 2020), makes the pairs' orders independent while each aligned block of
    // 2^m indices stays a block: a (0,m,2)-net in every pair. The shuffled
    // index keeps index's width (higher bits would only pick another aligned
    // block), so that the generator sum below stays short.
    const std::uint32_t width = index < (1u << 16) ? 0xffffu : 0xffffffffu;
    for (std::uint32_t d = 0; d < dims_; d += 2) {
        const PairSeeds& s = seeds_[d / 2];
        const std::uint32_t i = owen_scramble(index, s.shuffle) & width;
        // Both axes are scrambled in bit-reversed form (owen_scramble without
        // its outer reversals): the van der Corput fraction reversed is i itself.
        bits[d] = reverse_bits(owen_permute_reversed(i, s.x));
        if (d + 1 == dims_) break;
        bits[d + 1] = reverse_bits(owen_permute_reversed(dim1_reversed(i), s.y));
    }
}

void ScrambledSequence::fill(std::uint32_t index, double* u, Rng& rng) const {
    std::uint32_t bits[kMaxDims];
    point_bits(index, bits);
    // 32 bits of the point, 21 of jitter: 53 bits, exact in a double and below 1.
    for (std::uint32_t d = 0; d < dims_; ++d) {
        const std::uint64_t v = (std::uint64_t(bits[d]) << 21) | (rng.next_u32() >> 11);
        u[d] = double(v) * (1.0 / 9007199254740992.0);
    }
}

}  // namespace strata::qmc
