/* Fire-particle candidates (thesis 4.4 step 4) and their ordered compaction.
 *
 * Work-group g covers DF_FIRE_GROUP consecutive candidates of one spline
 * (group_spline[g], starting at candidate group_first[g]); the host pads each
 * spline's candidates to whole groups. Four passes keep the output in the
 * serial order (spline by spline, candidate by candidate) without one global
 * atomic per particle:
 *   1. df_fire_candidates: every candidate writes its particle (redrawn or
 *      coherent, as the spline's flags say) to its own slot
 *      and an accepted flag (no barrier, no atomics: the kernel vectorizes);
 *   2. df_fire_group_ranks: per group, the rank of each accepted candidate and
 *      the group's count;
 *   3. df_exclusive_scan (scan.cl) turns the counts into offsets;
 *   4. df_fire_compact: every accepted slot is copied to offset + rank. */
#include "df_fire.h"

#ifndef DF_FIRE_GROUP
#define DF_FIRE_GROUP 256
#endif
/* Rank of a rejected candidate (DF_FIRE_GROUP <= 0xffff). */
#define DF_FIRE_REJECTED 0xffffu

__kernel __attribute__((reqd_work_group_size(DF_FIRE_GROUP, 1, 1)))
void df_fire_candidates(__global const df_fire_spline* splines, __global const uint* group_spline,
                        __global const uint* group_first, __global const float* tables,
                        __global const float* profiles, __global float* x, __global float* y,
                        __global float* z, __global float* temperature, __global float* age,
                        __global uint* id_low, __global uchar* accepted)
{
    const uint group = get_group_id(0);
    const uint slot = get_global_id(0);
    df_fire_spline sp = splines[group_spline[group]];
    sp.flags &= ~DF_FIRE_VELOCITY; /* velocities: df_fire_compact, accepted ones only */
    const uint candidate = group_first[group] + get_local_id(0);
    float px, py, pz, pt, pa, pvx, pvy, pvz;
    uint low;
    const df_i32 ok =
        df_fire_particle(tables, profiles, &sp, candidate, &px, &py, &pz, &pt, &pa, &pvx, &pvy, &pvz, &low);
    x[slot] = px;
    y[slot] = py;
    z[slot] = pz;
    temperature[slot] = pt;
    age[slot] = pa;
    id_low[slot] = low;
    accepted[slot] = (ok && candidate < sp.candidates) ? (uchar)1 : (uchar)0;
}

/* One work-item per candidate group: the rank of every accepted candidate
 * within its group (an exclusive prefix sum of the flags) and the group's
 * count. A loop per work-item rather than a work-group scan: on CPU devices
 * every barrier of a log-step scan saves each work-item's state. */
__kernel void df_fire_group_ranks(__global const uchar* accepted, __global ushort* rank,
                                  __global uint* group_count, const uint groups)
{
    const uint group = get_global_id(0);
    if (group >= groups) return;
    const uint base = group * DF_FIRE_GROUP;
    uint running = 0u;
    for (uint i = 0u; i < DF_FIRE_GROUP; ++i) {
        const uint f = accepted[base + i];
        rank[base + i] = f ? (ushort)running : (ushort)DF_FIRE_REJECTED;
        running += f;
    }
    group_count[group] = running;
}

/* Copies every accepted slot to its place in the output, with its velocity
 * (computed here, for accepted candidates only); the id's high half is the
 * spline's id. */
__kernel __attribute__((reqd_work_group_size(DF_FIRE_GROUP, 1, 1)))
void df_fire_compact(__global const float* x, __global const float* y, __global const float* z,
                     __global const float* temperature, __global const float* age, __global const uint* id_low,
                     __global const ushort* rank, __global const uint* offset,
                     __global const df_fire_spline* splines, __global const uint* group_spline,
                     __global const uint* group_first, __global const float* tables,
                     __global float* out_x, __global float* out_y, __global float* out_z,
                     __global float* out_temperature, __global float* out_age, __global float* out_vx,
                     __global float* out_vy, __global float* out_vz, __global ulong* out_id)
{
    const uint slot = get_global_id(0);
    const uint r = rank[slot];
    if (r != DF_FIRE_REJECTED) {
        const uint group = get_group_id(0);
        const uint o = offset[group] + r;
        const df_fire_spline sp = splines[group_spline[group]];
        float vx, vy, vz;
        df_fire_particle_velocity(tables, &sp, group_first[group] + get_local_id(0), &vx, &vy, &vz);
        out_x[o] = x[slot];
        out_y[o] = y[slot];
        out_z[o] = z[slot];
        out_temperature[o] = temperature[slot];
        out_age[o] = age[slot];
        out_vx[o] = vx;
        out_vy[o] = vy;
        out_vz[o] = vz;
        out_id[o] = ((ulong)sp.spline_id << 32) | (ulong)id_low[slot];
    }
}
