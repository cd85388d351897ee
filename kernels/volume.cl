/* Volume rasterization (docs/volumes.md) with the shared bodies of
 * df_volume.h: one work-item per particle adds its eight corners' 64-bit
 * integer deposits to the per-voxel sums with atomics, so any order of
 * additions gives the serial reference's sums, bit for bit. The host reads the
 * sums back and turns them into floats with df_volume_finish. */
#include "df_volume.h"

#ifdef cl_khr_int64_base_atomics
#pragma OPENCL EXTENSION cl_khr_int64_base_atomics : enable
DF_INLINE void df_volume_atomic_add(__global ulong* sum, ulong increment) { atom_add(sum, increment); }
#else
/* Two 32-bit atomics (low word first, little-endian): the carry out of the
 * low word goes into the high word, so the sum is exact modulo 2^64 in any
 * order. */
DF_INLINE void df_volume_atomic_add(__global ulong* sum, ulong increment)
{
    __global uint* words = (__global uint*)sum;
    const uint lo = (uint)increment;
    const uint hi = (uint)(increment >> 32);
    const uint old = atomic_add(words, lo);
    const uint carry = (uint)(old + lo < old);
    if (hi + carry) atomic_add(words + 1, hi + carry);
}
#endif

/* Sums first..last of every in-grid corner of a prepared particle. */
DF_INLINE void df_volume_deposit(const df_volume_particle* s, const df_volume_params* p, int first, int last,
                                 __global ulong* sums)
{
    for (df_i32 c = 0; c < 8; ++c) {
        df_i32 w;
        const df_i32 v = df_volume_corner(s, c, p, &w);
        if (v < 0) continue;
        __global ulong* sum = sums + (size_t)v * DF_VOLUME_SUMS;
        for (int q = first; q <= last; ++q) {
            const ulong increment = (ulong)((df_i64)w * (df_i64)s->value[q]);
            if (increment) df_volume_atomic_add(sum + q, increment);
        }
    }
}

__kernel void df_volume_fire(__global const float* x, __global const float* y, __global const float* z,
                             __global const float* temperature, __global const float* vx,
                             __global const float* vy, __global const float* vz, const uint count,
                             const df_volume_params params, __global ulong* sums)
{
    const uint i = get_global_id(0);
    if (i >= count) return;
    df_volume_particle s;
    if (!df_volume_prepare_fire(x[i], y[i], z[i], temperature[i], vx[i], vy[i], vz[i], &params, &s)) return;
    df_volume_deposit(&s, &params, DF_VS_WEIGHT, DF_VS_VZ, sums);
}

__kernel void df_volume_soot(__global const float* x, __global const float* y, __global const float* z,
                             __global const float* density, const uint count, const df_volume_params params,
                             __global ulong* sums)
{
    const uint i = get_global_id(0);
    if (i >= count) return;
    df_volume_particle s;
    if (!df_volume_prepare_soot(x[i], y[i], z[i], density[i], &params, &s)) return;
    df_volume_deposit(&s, &params, DF_VS_SOOT, DF_VS_SOOT, sums);
}
