/* Short runs of floats, one run per lane, read into private columns: the
 * OpenCL form of backends/openmp/gather_rows.h, for fire_loops.cl's stages.
 * OpenCL C only (vector types).
 *
 * LLVM turns a table lookup in a vectorized loop into a gather, a float at a
 * time. A run loaded as whole rows of 8 or 4 floats and transposed 8 lanes
 * at a time costs a fraction of a shuffle per float. */
#ifndef DF_FETCH_ROWS_H
#define DF_FETCH_ROWS_H
#include "df_common.h"

/* Floats df_fetch_rows writes per lane for a run of w: whole loads of 8, and
 * one of 4 for a last piece of at most 4. */
#define DF_FETCHED_WIDTH(w) ((w) % 8 == 0 ? (w) : (w) - (w) % 8 + ((w) % 8 <= 4 ? 4 : 8))

#if defined(__clang__)
#define DF_ROW_LOADS 1
#define DF_SHUFFLE(a, b, ...) __builtin_shufflevector(a, b, __VA_ARGS__)
/* 128-bit halves: unpack low, unpack high, pairs low, pairs high, halves low,
 * halves high (as AVX's unpcklps, unpckhps, shufps 0x44 and 0xee, vperm2f128
 * 0x20 and 0x31). */
#define DF_UNPACK_LO(a, b) DF_SHUFFLE(a, b, 0, 8, 1, 9, 4, 12, 5, 13)
#define DF_UNPACK_HI(a, b) DF_SHUFFLE(a, b, 2, 10, 3, 11, 6, 14, 7, 15)
#define DF_PAIRS_LO(a, b) DF_SHUFFLE(a, b, 0, 1, 8, 9, 4, 5, 12, 13)
#define DF_PAIRS_HI(a, b) DF_SHUFFLE(a, b, 2, 3, 10, 11, 6, 7, 14, 15)
#define DF_HALVES_LO(a, b) DF_SHUFFLE(a, b, 0, 1, 2, 3, 8, 9, 10, 11)
#define DF_HALVES_HI(a, b) DF_SHUFFLE(a, b, 4, 5, 6, 7, 12, 13, 14, 15)

/* Eight rows of 8 floats in, eight columns out: out[c * ld + l] is row l's float c. */
DF_INLINE void df_transpose8(const float8* r, float* out, int ld)
{
    float8 t0 = DF_UNPACK_LO(r[0], r[1]), t1 = DF_UNPACK_HI(r[0], r[1]);
    float8 t2 = DF_UNPACK_LO(r[2], r[3]), t3 = DF_UNPACK_HI(r[2], r[3]);
    float8 t4 = DF_UNPACK_LO(r[4], r[5]), t5 = DF_UNPACK_HI(r[4], r[5]);
    float8 t6 = DF_UNPACK_LO(r[6], r[7]), t7 = DF_UNPACK_HI(r[6], r[7]);
    float8 s0 = DF_PAIRS_LO(t0, t2), s1 = DF_PAIRS_HI(t0, t2);
    float8 s2 = DF_PAIRS_LO(t1, t3), s3 = DF_PAIRS_HI(t1, t3);
    float8 s4 = DF_PAIRS_LO(t4, t6), s5 = DF_PAIRS_HI(t4, t6);
    float8 s6 = DF_PAIRS_LO(t5, t7), s7 = DF_PAIRS_HI(t5, t7);
    vstore8(DF_HALVES_LO(s0, s4), 0, out + 0 * ld);
    vstore8(DF_HALVES_LO(s1, s5), 0, out + 1 * ld);
    vstore8(DF_HALVES_LO(s2, s6), 0, out + 2 * ld);
    vstore8(DF_HALVES_LO(s3, s7), 0, out + 3 * ld);
    vstore8(DF_HALVES_HI(s0, s4), 0, out + 4 * ld);
    vstore8(DF_HALVES_HI(s1, s5), 0, out + 5 * ld);
    vstore8(DF_HALVES_HI(s2, s6), 0, out + 6 * ld);
    vstore8(DF_HALVES_HI(s3, s7), 0, out + 7 * ld);
}

/* Eight rows of 4 floats in, four columns out: rows l and l + 4 share a
 * vector, then each half is a 4 x 4 transpose. */
DF_INLINE void df_transpose4(const float4* r, float* out, int ld)
{
    float8 r0 = DF_SHUFFLE(r[0], r[4], 0, 1, 2, 3, 4, 5, 6, 7), r1 = DF_SHUFFLE(r[1], r[5], 0, 1, 2, 3, 4, 5, 6, 7);
    float8 r2 = DF_SHUFFLE(r[2], r[6], 0, 1, 2, 3, 4, 5, 6, 7), r3 = DF_SHUFFLE(r[3], r[7], 0, 1, 2, 3, 4, 5, 6, 7);
    float8 t0 = DF_UNPACK_LO(r0, r1), t1 = DF_UNPACK_HI(r0, r1);
    float8 t2 = DF_UNPACK_LO(r2, r3), t3 = DF_UNPACK_HI(r2, r3);
    vstore8(DF_PAIRS_LO(t0, t2), 0, out + 0 * ld);
    vstore8(DF_PAIRS_HI(t0, t2), 0, out + 1 * ld);
    vstore8(DF_PAIRS_LO(t1, t3), 0, out + 2 * ld);
    vstore8(DF_PAIRS_HI(t1, t3), 0, out + 3 * ld);
}
#else
#define DF_ROW_LOADS 0
#endif

/* dst[c * ld + j] = src[index[j] + c] for each lane j < n and c < width, for
 * a src of `size` floats; n is a multiple of 8 (callers pad their lanes).
 * Rows c in [width, DF_FETCHED_WIDTH(width)) get the floats after the run (0
 * past the end). So dst holds DF_FETCHED_WIDTH(width) rows of ld floats, ld
 * a multiple of 8 and >= n. A negative index reads as 0. */
DF_INLINE void df_fetch_rows(DF_GLOBAL_CONST float* src, df_u32 size, const df_i32* index, int n, const int width,
                             float* dst, int ld)
{
    const int read = DF_FETCHED_WIDTH(width);
#pragma clang loop vectorize(disable)
    for (int j0 = 0; j0 < n; j0 += 8) {
        const uint8 at8 = as_uint8(vload8(0, index + j0));
        const uint4 most4 = max(at8.lo, at8.hi);
        const uint2 most2 = max(most4.lo, most4.hi);
        df_u32 at[8];
        vstore8(at8, 0, at);
        /* A float at a time where a load would pass the end, and without
         * clang's shuffles. */
        if (!DF_ROW_LOADS || (ulong)max(most2.x, most2.y) + (ulong)read > (ulong)size) {
            for (int c = 0; c < read; ++c)
                for (int l = 0; l < 8; ++l) {
                    const ulong i = (ulong)at[l] + (ulong)c;
                    dst[c * ld + j0 + l] = i < (ulong)size ? src[i] : 0.0f;
                }
            continue;
        }
#if DF_ROW_LOADS
        int c = 0;
        DF_UNROLL
        for (; c + 8 <= read; c += 8) {
            float8 r[8];
            DF_UNROLL
            for (int l = 0; l < 8; ++l) r[l] = vload8(0, src + at[l] + c);
            df_transpose8(r, dst + c * ld + j0, ld);
        }
        if (c < read) {
            float4 r[8];
            DF_UNROLL
            for (int l = 0; l < 8; ++l) r[l] = vload4(0, src + at[l] + c);
            df_transpose4(r, dst + c * ld + j0, ld);
        }
#endif
    }
}

#endif
