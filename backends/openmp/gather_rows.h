// Short runs of floats, one run per lane, read into columns: the fire loops'
// table lookups fetched a row at a time instead of a float at a time.
//
// A coherent fire particle reads about 100 table floats in runs of 2 to 18.
// As gathers, each float costs about a cycle on AVX2 CPUs such as Zen 3,
// which retire about one gathered element a cycle. Loaded as rows of 8 or 4
// and transposed 8 lanes at a time, a float costs a fraction of a shuffle.
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace dragonfire::core {

// The floats gather_rows writes per lane for a run of `width`: whole loads of
// 8, and one of 4 for a last piece of at most 4.
constexpr int gathered_width(int width)
{
    const int rest = width % 8;
    return rest == 0 ? width : width - rest + (rest <= 4 ? 4 : 8);
}

namespace gather_detail {

// An index as an offset: a negative one (a caller's bug) becomes one past any
// src, so it is read as 0 instead of before src.
inline std::size_t offset(std::int32_t i) { return static_cast<std::uint32_t>(i); }

// A float at a time, 0 past src + size: for lanes near the end of src, and
// for builds without AVX2.
template <int kWidth>
inline void gather_lanes(const float* src, std::size_t size, const std::int32_t* index, int j0, int n, float* dst,
                         int ld)
{
    for (int c = 0; c < gathered_width(kWidth); ++c)
        for (int j = j0; j < j0 + n; ++j) {
            const std::size_t at = gather_detail::offset(index[j]) + static_cast<std::size_t>(c);
            dst[c * ld + j] = at < size ? src[at] : 0.0f;
        }
}

#if defined(__AVX2__)
// Eight rows of 8 floats in, eight columns out: out[c * ld + l] is row l's
// float c (unpack, shuffle, then swap 128-bit halves).
inline void transpose8(const __m256* r, float* out, int ld)
{
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    const __m256 s0 = _mm256_shuffle_ps(t0, t2, 0x44), s1 = _mm256_shuffle_ps(t0, t2, 0xee);
    const __m256 s2 = _mm256_shuffle_ps(t1, t3, 0x44), s3 = _mm256_shuffle_ps(t1, t3, 0xee);
    const __m256 s4 = _mm256_shuffle_ps(t4, t6, 0x44), s5 = _mm256_shuffle_ps(t4, t6, 0xee);
    const __m256 s6 = _mm256_shuffle_ps(t5, t7, 0x44), s7 = _mm256_shuffle_ps(t5, t7, 0xee);
    _mm256_store_ps(out + 0 * ld, _mm256_permute2f128_ps(s0, s4, 0x20));
    _mm256_store_ps(out + 1 * ld, _mm256_permute2f128_ps(s1, s5, 0x20));
    _mm256_store_ps(out + 2 * ld, _mm256_permute2f128_ps(s2, s6, 0x20));
    _mm256_store_ps(out + 3 * ld, _mm256_permute2f128_ps(s3, s7, 0x20));
    _mm256_store_ps(out + 4 * ld, _mm256_permute2f128_ps(s0, s4, 0x31));
    _mm256_store_ps(out + 5 * ld, _mm256_permute2f128_ps(s1, s5, 0x31));
    _mm256_store_ps(out + 6 * ld, _mm256_permute2f128_ps(s2, s6, 0x31));
    _mm256_store_ps(out + 7 * ld, _mm256_permute2f128_ps(s3, s7, 0x31));
}

// Eight rows of 4 floats in, four columns out: rows l and l + 4 share a
// register, then each 128-bit half is a 4 x 4 transpose.
inline void transpose4(const __m128* r, float* out, int ld)
{
    const __m256 r0 = _mm256_set_m128(r[4], r[0]), r1 = _mm256_set_m128(r[5], r[1]);
    const __m256 r2 = _mm256_set_m128(r[6], r[2]), r3 = _mm256_set_m128(r[7], r[3]);
    const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);
    const __m256 t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
    _mm256_store_ps(out + 0 * ld, _mm256_shuffle_ps(t0, t2, 0x44));
    _mm256_store_ps(out + 1 * ld, _mm256_shuffle_ps(t0, t2, 0xee));
    _mm256_store_ps(out + 2 * ld, _mm256_shuffle_ps(t1, t3, 0x44));
    _mm256_store_ps(out + 3 * ld, _mm256_shuffle_ps(t1, t3, 0xee));
}
#endif

}  // namespace gather_detail

// dst[c * ld + j] = src[index[j] + c] for each lane j < n and c < kWidth, for
// a src of `size` floats. Rows c in [kWidth, gathered_width(kWidth)) get the
// floats after the run (0 past the end), and columns in [n, n rounded up to
// 8) may be overwritten. So dst holds gathered_width(kWidth) rows of ld
// floats, ld a multiple of 8 and >= n, and is 32-byte aligned. Indices must
// be >= 0; a negative one reads as 0.
template <int kWidth>
inline void gather_rows(const float* src, std::size_t size, const std::int32_t* index, int n, float* dst, int ld)
{
    static_assert(kWidth > 0);
    constexpr int kRead = gathered_width(kWidth);
#if defined(__AVX2__)
    for (int j0 = 0; j0 < n; j0 += 8) {
        const int lanes = n - j0 < 8 ? n - j0 : 8;
        std::size_t at[8], last = 0;
        for (int l = 0; l < 8; ++l) {
            at[l] = gather_detail::offset(index[j0 + (l < lanes ? l : 0)]);
            last = at[l] > last ? at[l] : last;
        }
        if (last + kRead > size) {  // a load would pass the end
            gather_detail::gather_lanes<kWidth>(src, size, index, j0, lanes, dst, ld);
            continue;
        }
        const float* row[8];
        for (int l = 0; l < 8; ++l) row[l] = src + at[l];
        int c = 0;
        for (; c + 8 <= kRead; c += 8) {
            __m256 r[8];
            for (int l = 0; l < 8; ++l) r[l] = _mm256_loadu_ps(row[l] + c);
            gather_detail::transpose8(r, dst + c * ld + j0, ld);
        }
        if (c < kRead) {
            __m128 r[8];
            for (int l = 0; l < 8; ++l) r[l] = _mm_loadu_ps(row[l] + c);
            gather_detail::transpose4(r, dst + c * ld + j0, ld);
        }
    }
#else
    gather_detail::gather_lanes<kWidth>(src, size, index, 0, n, dst, ld);
#endif
}

}  // namespace dragonfire::core
