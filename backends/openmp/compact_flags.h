// The indices of a block's accepted candidates, in order, from its 0/1 flags:
// the fire loops' compaction between placing candidates and writing them.
//
// Done a flag at a time, this was about 4 % of the thesis step on Zen 3. With
// AVX2, 8 flags become an 8-bit mask, a table turns the mask into the
// positions of its set bits, and one widening store writes them.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace dragonfire::core {

// Room compact_flags may write past the last index it returns.
constexpr int kCompactSlack = 8;

namespace compact_detail {

// Entry b: the positions of b's set bits, lowest first, one per byte.
constexpr std::array<std::uint64_t, 256> set_bit_positions()
{
    std::array<std::uint64_t, 256> table{};
    for (unsigned b = 0; b < 256; ++b) {
        int k = 0;
        for (unsigned bit = 0; bit < 8; ++bit)
            if ((b >> bit) & 1u) table[b] |= std::uint64_t{bit} << (8 * k++);
    }
    return table;
}
inline constexpr std::array<std::uint64_t, 256> kSetBitPositions = set_bit_positions();

}  // namespace compact_detail

// Writes to index[0, m) the i < n whose accepted[i] is 1, in increasing
// order, and returns m. Every flag must be 0 or 1. index needs room for
// n + kCompactSlack entries: whole groups of 8 are stored.
inline int compact_flags(const std::uint8_t* accepted, int n, std::uint32_t* index)
{
    int m = 0, i = 0;
#if defined(__AVX2__)
    for (; i + 8 <= n; i += 8) {
        std::uint64_t flags;
        std::memcpy(&flags, accepted + i, sizeof flags);
        // Each byte is 0 or 1: the product collects byte k's bit into bit
        // 56 + k, and no two partial products share a bit, so none carry.
        const unsigned mask = static_cast<unsigned>((flags * 0x0102040810204080ull) >> 56);
        const __m128i positions = _mm_cvtsi64_si128(static_cast<long long>(compact_detail::kSetBitPositions[mask]));
        const __m256i at = _mm256_add_epi32(_mm256_cvtepu8_epi32(positions), _mm256_set1_epi32(i));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(index + m), at);
        m += __builtin_popcount(mask);
    }
#endif
    for (; i < n; ++i) {
        index[m] = static_cast<std::uint32_t>(i);
        m += accepted[i];
    }
    return m;
}

}  // namespace dragonfire::core
