/* df_fetch_rows.h and df_compact_flags.h on a device, so
 * tests/test_opencl_loops.cpp can check them against their contracts. Not
 * part of the backend: the test builds this file itself. */
#include "df_compact_flags.h"
#include "df_fetch_rows.h"

#define DF_TEST_LANES 64
#define DF_TEST_ROWS 24 /* DF_FETCHED_WIDTH of the widest run tried (18 -> 20) and more */

/* Work-item c: lanes index[c * 64 + j], j < n (a multiple of 8, <= 64), fetched
 * as runs of `width` floats (2, 5, 6, 8, 16 or 18: fixed at build time in the
 * backend, so each is its own call here) into out[c * 24 * 64 ...], row-major
 * as df_fetch_rows writes them. */
__kernel void df_loops_test_fetch_rows(__global const float* src, uint size, __global const int* index, int n,
                                       int width, __global float* out)
{
    const size_t c = get_global_id(0);
    int at[DF_TEST_LANES];
    float dst[DF_TEST_ROWS * DF_TEST_LANES];
    for (int j = 0; j < DF_TEST_LANES; ++j) at[j] = index[c * DF_TEST_LANES + j];
    for (int i = 0; i < DF_TEST_ROWS * DF_TEST_LANES; ++i) dst[i] = -1.0f;
    switch (width) {
    case 2: df_fetch_rows(src, size, at, n, 2, dst, DF_TEST_LANES); break;
    case 5: df_fetch_rows(src, size, at, n, 5, dst, DF_TEST_LANES); break;
    case 6: df_fetch_rows(src, size, at, n, 6, dst, DF_TEST_LANES); break;
    case 8: df_fetch_rows(src, size, at, n, 8, dst, DF_TEST_LANES); break;
    case 16: df_fetch_rows(src, size, at, n, 16, dst, DF_TEST_LANES); break;
    default: df_fetch_rows(src, size, at, n, 18, dst, DF_TEST_LANES); break;
    }
    for (int i = 0; i < DF_TEST_ROWS * DF_TEST_LANES; ++i) out[c * DF_TEST_ROWS * DF_TEST_LANES + i] = dst[i];
}

/* Work-item c: the n[c] flags from flags[c * 256] compacted; out[c * 257] gets
 * the count, then the indices. */
__kernel void df_loops_test_compact(__global const uchar* flags, __global const uint* n,
                                    __global const uchar* set_bits, __global uint* out)
{
    const size_t c = get_global_id(0);
    uint index[256];
    const uint m = df_compact_flags(flags + c * 256, n[c], set_bits, index);
    out[c * 257] = m;
    for (uint j = 0; j < m; ++j) out[c * 257 + 1 + j] = index[j];
}
