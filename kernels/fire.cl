/* Fire-particle candidates (thesis 4.4 step 4) and their ordered compaction.
 *
 * Work-group g covers DF_FIRE_GROUP consecutive candidates of one spline
 * (group_spline[g], starting at candidate group_first[g]); the host pads each
 * spline's candidates to whole groups. Five passes keep the output in the
 * serial order (spline by spline, candidate by candidate) without one global
 * atomic per particle, and do the costly mapping for accepted particles only:
 *   1. df_fire_places: every candidate is placed (a hash, the age map, the
 *      profile: cheap) and writes an accepted flag (no barrier, no atomics);
 *   2. df_fire_group_ranks: per group, the rank of each accepted candidate and
 *      the group's count;
 *   3. df_exclusive_scan (scan.cl) turns the counts into offsets;
 *   4. df_fire_scatter: every accepted slot writes its slot index to its
 *      place in the output, offset + rank;
 *   5. df_fire_particles: one work-item per output particle places its
 *      candidate again and maps it (position, temperature, age, velocity),
 *      so every lane of the vectorized kernel does useful work.
 * `form` is the splines' flags as a kernel argument: a uniform value, so the
 * branches on the form stay branches instead of being predicated (the host
 * launches once per form present; other splines' work-items return). */
#include "df_fire.h"

#ifndef DF_FIRE_GROUP
#define DF_FIRE_GROUP 256
#endif
/* Rank of a rejected candidate (DF_FIRE_GROUP <= 0xffff). */
#define DF_FIRE_REJECTED 0xffffu

__kernel __attribute__((reqd_work_group_size(DF_FIRE_GROUP, 1, 1)))
void df_fire_places(__global const df_fire_spline* splines, __global const uint* group_spline,
                    __global const uint* group_first, __global const float* tables,
                    __global const float* profiles, __global uchar* accepted, const uint form)
{
    const uint group = get_group_id(0);
    const uint slot = get_global_id(0);
    df_fire_spline sp = splines[group_spline[group]];
    if (sp.flags != form) return;
    sp.flags = form;
    const uint candidate = group_first[group] + get_local_id(0);
    float cx, u, cz, gas_age;
    const df_i32 ok = df_fire_place(tables, profiles, &sp, candidate, &cx, &u, &cz, &gas_age);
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

/* The output place of every accepted slot: index[offset + rank] = slot. */
__kernel __attribute__((reqd_work_group_size(DF_FIRE_GROUP, 1, 1)))
void df_fire_scatter(__global const ushort* rank, __global const uint* offset, __global uint* index)
{
    const uint slot = get_global_id(0);
    const uint r = rank[slot];
    if (r != DF_FIRE_REJECTED) index[offset[get_group_id(0)] + r] = slot;
}

/* Output particle o of `count`: its candidate (slot index[o]) placed again and
 * mapped, with its velocity; the id's high half is the spline's id. */
__kernel void df_fire_particles(__global const uint* index, const uint count, __global const df_fire_spline* splines,
                                __global const uint* group_spline, __global const uint* group_first,
                                __global const float* tables, __global const float* profiles, const uint form,
                                __global float* out_x, __global float* out_y, __global float* out_z,
                                __global float* out_temperature, __global float* out_age, __global float* out_vx,
                                __global float* out_vy, __global float* out_vz, __global ulong* out_id)
{
    const uint o = get_global_id(0);
    if (o >= count) return;
    const uint slot = index[o];
    const uint group = slot / DF_FIRE_GROUP;
    df_fire_spline sp = splines[group_spline[group]];
    if (sp.flags != form) return;
    sp.flags = form;
    const uint candidate = group_first[group] + slot % DF_FIRE_GROUP;
    float cx, u, cz, gas_age, x, y, z, t, a, vx, vy, vz;
    df_fire_place(tables, profiles, &sp, candidate, &cx, &u, &cz, &gas_age);
    df_fire_finish(tables, &sp, cx, u, cz, gas_age, &x, &y, &z, &t, &a, &vx, &vy, &vz);
    const uint low = (form & DF_FIRE_COHERENT) ? sp.first + candidate : candidate;
    out_x[o] = x;
    out_y[o] = y;
    out_z[o] = z;
    out_temperature[o] = t;
    out_age[o] = a;
    out_vx[o] = vx;
    out_vy[o] = vy;
    out_vz[o] = vz;
    out_id[o] = ((ulong)sp.spline_id << 32) | (ulong)low;
}
