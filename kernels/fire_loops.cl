/* Fire-particle candidates (thesis 4.4 step 4) on CPU devices: the same
 * groups as fire.cl (DF_FIRE_GROUP consecutive candidates of one spline,
 * group_spline[g] from candidate group_first[g]), but one work-item per group
 * with a loop over its candidates, the way the OpenMP backend runs a block.
 * PoCL's loop vectorizer then sees a plain counted loop with the spline's
 * record loop-invariant, as GCC does; in fire.cl's one-candidate-per-work-item
 * kernels the record is loaded per lane and PoCL left them scalar.
 * Two passes keep the serial order:
 *   1. df_fire_place_groups: every candidate of the group is placed (a hash,
 *      the age map, the profile) into an accepted flag, and the group's
 *      count is written;
 *   2. (df_exclusive_scan, scan.cl, turns the counts into offsets)
 *   3. df_fire_write_groups: the accepted candidates are compacted into a
 *      private index list, then placed again and mapped (position,
 *      temperature, age, velocity) straight into output[offset + rank].
 * DF_FIRE_FORM is the splines' flags as a build-time constant, so each form's
 * program holds only its arithmetic (the OpenMP backend's kFlags template);
 * work-items of splines of another form return at once. */
#include "df_fire.h"

#ifndef DF_FIRE_GROUP
#define DF_FIRE_GROUP 256
#endif
#ifndef DF_FIRE_LANES
#define DF_FIRE_LANES 8
#endif
#ifndef DF_FIRE_FORM
#define DF_FIRE_FORM 0u
#endif

/* Candidates of group g that exist (the last group of a spline is partial). */
DF_INLINE uint df_group_candidates(const df_fire_spline* sp, uint first)
{
    return min((uint)DF_FIRE_GROUP, sp->candidates - first);
}

__kernel void df_fire_place_groups(__global const df_fire_spline* restrict splines,
                                   __global const uint* restrict group_spline,
                                   __global const uint* restrict group_first, __global const float* restrict tables,
                                   __global const float* restrict profiles, __global uchar* restrict accepted,
                                   __global uint* restrict group_count, const uint groups)
{
    const uint g = get_global_id(0);
    if (g >= groups) return;
    df_fire_spline sp = splines[group_spline[g]];
    if (sp.flags != DF_FIRE_FORM) return;
    sp.flags = DF_FIRE_FORM;
    const uint first = group_first[g];
    const uint n = df_group_candidates(&sp, first);
    __global uchar* restrict flag = accepted + (size_t)g * DF_FIRE_GROUP;
    uint count = 0u;
    /* As many lanes as the device's float vectors hold (DF_FIRE_LANES, from
     * the host): LLVM's own choice for these loops of table reads is
     * narrower and slower. On AVX-512, 16 lanes ran about 10 % faster than 8;
     * on AVX2, 16 lanes ran about 20 % slower. */
#pragma clang loop vectorize_width(DF_FIRE_LANES)
    for (uint i = 0u; i < n; ++i) {
        float cx, u, cz, gas_age;
        const df_i32 ok = df_fire_place(tables, profiles, &sp, first + i, &cx, &u, &cz, &gas_age);
        flag[i] = (uchar)ok;
        count += (uint)ok;
    }
    group_count[g] = count;
}

__kernel void df_fire_write_groups(__global const df_fire_spline* restrict splines,
                                   __global const uint* restrict group_spline,
                                   __global const uint* restrict group_first, __global const float* restrict tables,
                                   __global const float* restrict profiles, __global const uchar* restrict accepted,
                                   __global const uint* restrict offset, const uint groups,
                                   __global float* restrict out_x, __global float* restrict out_y,
                                   __global float* restrict out_z, __global float* restrict out_temperature,
                                   __global float* restrict out_age, __global float* restrict out_vx,
                                   __global float* restrict out_vy, __global float* restrict out_vz,
                                   __global ulong* restrict out_id)
{
    const uint g = get_global_id(0);
    if (g >= groups) return;
    df_fire_spline sp = splines[group_spline[g]];
    if (sp.flags != DF_FIRE_FORM) return;
    sp.flags = DF_FIRE_FORM;
    const uint first = group_first[g];
    const uint n = df_group_candidates(&sp, first);
    __global const uchar* restrict flag = accepted + (size_t)g * DF_FIRE_GROUP;
    /* Branch-free compaction: every candidate writes its index, only the
     * accepted ones advance. */
    uint index[DF_FIRE_GROUP];
    uint m = 0u;
    for (uint i = 0u; i < n; ++i) {
        index[m] = i;
        m += flag[i];
    }
    const uint o = offset[g];
    /* The id's high half is the spline's id, its low half the particle index
     * (coherent) or the candidate's. */
    const ulong high = (ulong)sp.spline_id << 32;
    const uint low0 = ((DF_FIRE_FORM & DF_FIRE_COHERENT) ? sp.first : 0u) + first;
#pragma clang loop vectorize_width(DF_FIRE_LANES) /* as in df_fire_place_groups */
    for (uint j = 0u; j < m; ++j) {
        const uint c = first + index[j];
        float cx, u, cz, gas_age, x, y, z, t, a, vx, vy, vz;
        df_fire_place(tables, profiles, &sp, c, &cx, &u, &cz, &gas_age);
        df_fire_finish(tables, &sp, cx, u, cz, gas_age, &x, &y, &z, &t, &a, &vx, &vy, &vz);
        const uint p = o + j;
        out_x[p] = x;
        out_y[p] = y;
        out_z[p] = z;
        out_temperature[p] = t;
        out_age[p] = a;
        out_vx[p] = vx;
        out_vy[p] = vy;
        out_vz[p] = vz;
        out_id[p] = high | (ulong)(low0 + index[j]);
    }
}
