/* Ordered compaction of accept flags into indices, for fire_loops.cl's
 * write kernel. OpenCL C only (vector types); the OpenMP backend's form is
 * backends/openmp/compact_flags.h.
 *
 * set_bits is DF_COMPACT_TABLE_BYTES bytes from the host
 * (backends/opencl/compact_table.h): for each mask of 8 flags, the positions
 * of its set bits in order, then zeros. */
#ifndef DF_COMPACT_FLAGS_H
#define DF_COMPACT_FLAGS_H
#include "df_common.h"

#define DF_COMPACT_TABLE_BYTES (256 * 8)

/* The indices i < n whose flag (0 or 1) is set, in order, into index;
 * returns their count. 8 flags at a time: read as the bytes of one 64-bit
 * word, the product with 0x0102...80 gathers them into a mask's bits (no
 * carries: every flag lands on its own bit), and set_bits[mask] lists that
 * mask's set bits (8 bytes, built by the host), stored as 8 indices at once;
 * the next store starts at the count. A flag at a time, the loop-carried
 * count held PoCL's write kernel to a cycle or two a flag. */
DF_INLINE uint df_compact_flags(__global const uchar* restrict flag, uint n, __global const uchar* restrict set_bits,
                                uint* index)
{
    uint m = 0u, i = 0u;
    for (; i + 8u <= n; i += 8u) {
        const ulong w = as_ulong(vload8(0, flag + i));
        const uint mask = (uint)((w * 0x0102040810204080ul) >> 56);
        vstore8(convert_uint8(vload8(mask, set_bits)) + i, 0, index + m); /* m <= i: within index[n] */
        m += popcount(mask);
    }
    for (; i < n; ++i) { /* every candidate writes its index, only the accepted ones advance */
        index[m] = i;
        m += flag[i];
    }
    return m;
}

#endif
