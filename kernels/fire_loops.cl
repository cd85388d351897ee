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
 *      private index list (df_compact_flags), then placed again and mapped
 *      (position, temperature, age, velocity) straight into
 *      output[offset + rank]; coherent ones in stages that fetch table rows
 *      (df_fire_write_staged), as the OpenMP backend's stages do.
 * Coherent groups whose candidates all read one age-map row, and often one
 * profile row, read those once (the OpenMP backend's fire_place_block).
 * DF_FIRE_FORM is the splines' flags as a build-time constant, so each form's
 * program holds only its arithmetic (the OpenMP backend's kFlags template);
 * work-items of splines of another form return at once. */
#include "df_compact_flags.h"
#include "df_fetch_rows.h"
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

/* The output columns (the write kernel's arguments), and particle p stored in them. */
typedef struct {
    __global float *x, *y, *z, *temperature, *age, *vx, *vy, *vz;
    __global ulong* id;
} df_fire_out;
DF_INLINE void df_fire_store(const df_fire_out* out, uint p, float x, float y, float z, float temperature, float age,
                             float vx, float vy, float vz, ulong id)
{
    out->x[p] = x;
    out->y[p] = y;
    out->z[p] = z;
    out->temperature[p] = temperature;
    out->age[p] = age;
    out->vx[p] = vx;
    out->vy[p] = vy;
    out->vz[p] = vz;
    out->id[p] = id;
}

/* Candidates c0 + i, i < n, placed into their flags; returns how many are
 * accepted. rows: 0, every candidate reads its own rows; 1 or 2, the rows the
 * group shares (df_fire_block_rows, coherent forms). */
DF_INLINE uint df_fire_place_loop(__global const float* restrict tables, __global const float* restrict profiles,
                                  const df_fire_spline* sp, uint c0, uint n, const df_i32 rows, float u0, float u1,
                                  float r0, float r1, __global uchar* restrict flag)
{
    uint count = 0u;
    /* As many lanes as the device's float vectors hold (DF_FIRE_LANES, from
     * the host): LLVM's own choice for these loops of table reads is
     * narrower and slower. On AVX-512, 16 lanes ran about 10 % faster than 8;
     * on AVX2, 16 lanes ran about 20 % slower. */
#pragma clang loop vectorize_width(DF_FIRE_LANES)
    for (uint i = 0u; i < n; ++i) {
        float cx, u, cz, gas_age;
        const df_i32 ok = rows == 0 ? df_fire_place(tables, profiles, sp, c0 + i, &cx, &u, &cz, &gas_age)
                                    : df_fire_place_in_block(profiles, sp, c0 + i, rows, u0, u1, r0, r1);
        flag[i] = (uchar)ok;
        count += (uint)ok;
    }
    return count;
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
    float u0 = 0.0f, u1 = 0.0f, r0 = 0.0f, r1 = 0.0f;
#if (DF_FIRE_FORM & DF_FIRE_COHERENT)
    /* Rows the whole group shares are read once (df_fire_block_rows). */
    const df_i32 rows = df_fire_block_rows(tables, profiles, &sp, first, n, &u0, &u1, &r0, &r1);
#else
    const df_i32 rows = 0;
#endif
    /* One loop per case, each with only its reads. */
    group_count[g] = rows == 2   ? df_fire_place_loop(tables, profiles, &sp, first, n, 2, u0, u1, r0, r1, flag)
                     : rows == 1 ? df_fire_place_loop(tables, profiles, &sp, first, n, 1, u0, u1, r0, r1, flag)
                                 : df_fire_place_loop(tables, profiles, &sp, first, n, 0, u0, u1, r0, r1, flag);
}

#if (DF_FIRE_FORM & DF_FIRE_COHERENT)
/* Coherent particles in stages, as the OpenMP backend runs them
 * (backends/openmp/fire_chunks.cpp): one vectorized loop computes where each
 * table lookup reads, df_fetch_rows fetches those rows (row loads and
 * transposes, not gathers), and the next loop works on them. The arithmetic
 * is the shared kernels' (df_fire_turbulence_cell and _move,
 * df_turbulence_blend, df_fire_frame_blend, df_fire_heat_blend), in the order
 * df_fire_finish and df_fire_velocity apply it, so the bits are the same. A
 * coherent particle reads about 100 table floats; as gathers, PoCL's loops
 * spent most of their time on them. */
#define DF_STAGE_LANES 64 /* particles a pass works on: its columns take 37 KB */
#define DF_STAGE_MAPS ((DF_FIRE_FORM & DF_FIRE_VELOCITY) ? 3 : 1)
#define DF_STAGE_EDGE DF_FETCHED_WIDTH(6)
#define DF_STAGE_ROWS DF_FETCHED_WIDTH(2 * DF_FRAME_STRIDE)
/* A pass's lanes are a multiple of this: whole vectors, and whole 8s for df_fetch_rows. */
#define DF_STAGE_PAD (DF_FIRE_LANES > 8 ? DF_FIRE_LANES : 8)
#if DF_STAGE_LANES % DF_STAGE_PAD != 0
#error "DF_STAGE_LANES must be a multiple of DF_STAGE_PAD"
#endif

/* A staged pass's columns, [map][lane] or [map][float][lane]. */
typedef struct {
    float cx[DF_STAGE_LANES], cz[DF_STAGE_LANES];
    float u[3][DF_STAGE_LANES]; /* arc fraction before level 2 */
    df_i32 lo_at[3][DF_STAGE_LANES], hi_at[3][DF_STAGE_LANES];
    float a[3][DF_STAGE_LANES], b[3][DF_STAGE_LANES];
    float lo[3][DF_STAGE_EDGE][DF_STAGE_LANES], hi[3][DF_STAGE_EDGE][DF_STAGE_LANES];
    float mcx[3][DF_STAGE_LANES], mu[3][DF_STAGE_LANES], mcz[3][DF_STAGE_LANES], f[3][DF_STAGE_LANES]; /* after level 2 */
    df_i32 rows_at[3][DF_STAGE_LANES], heat_at[DF_STAGE_LANES];
    float rows[3][DF_STAGE_ROWS][DF_STAGE_LANES];
} df_stage_columns;

/* Stage 1: lanes j < n (candidates c0 + at[j]) seated, each map's arc
 * fraction, level 2's cells. shared: every lane reads map k's age-map
 * entries arc0[k], arc1[k], read once by the caller. */
DF_INLINE void df_stage_seats(DF_GLOBAL_CONST float* tables, const df_fire_spline* sp, df_u32 c0,
                              const df_u32* at, int n, const df_fire_map_source* maps, const df_fire_age_source* ages,
                              const float* arc0, const float* arc1, const int shared, df_stage_columns* w)
{
#pragma clang loop vectorize_width(DF_FIRE_LANES)
    for (int j = 0; j < n; ++j) {
        float cx, cz, gas_age;
        df_fire_seat(sp, c0 + at[j], &cx, &cz, &gas_age);
        w->cx[j] = cx;
        w->cz[j] = cz;
        DF_UNROLL
        for (int k = 0; k < DF_STAGE_MAPS; ++k) {
            const float age = df_fire_source_age(&ages[k], sp, gas_age);
            float u;
            if (shared) {
                float f;
                df_age_row(ages[k].lo, ages[k].scale, age, &f);
                u = df_arc_between(arc0[k], arc1[k], f);
            } else {
                u = df_fire_arc_at_age(tables, ages[k].map, ages[k].lo, ages[k].scale, age);
            }
            w->u[k][j] = u;
#if (DF_FIRE_FORM & DF_FIRE_TURBULENCE)
            float a, b;
            const df_i32 lo = maps[k].lattice + df_fire_turbulence_cell(maps[k].heights, maps[k].angles,
                                                                        maps[k].spacing, maps[k].length, cx, u, cz,
                                                                        &a, &b);
            w->lo_at[k][j] = lo;
            w->hi_at[k][j] = lo + df_turbulence_row_above(maps[k].angles);
            w->a[k][j] = a;
            w->b[k][j] = b;
#endif
        }
    }
}

/* Stage 2: level 2's moves from the fetched cell edges, then where each map's
 * frame rows (and map 0's temperature and age) are. */
DF_INLINE void df_stage_moves(const df_fire_map_source* maps, float radius, int n, df_stage_columns* w)
{
#pragma clang loop vectorize_width(DF_FIRE_LANES)
    for (int j = 0; j < n; ++j) {
        DF_UNROLL
        for (int k = 0; k < DF_STAGE_MAPS; ++k) {
            float cx = w->cx[j], u = w->u[k][j], cz = w->cz[j];
#if (DF_FIRE_FORM & DF_FIRE_TURBULENCE)
            float lo[6], hi[6], d[3];
            DF_UNROLL
            for (int c = 0; c < 6; ++c) {
                lo[c] = w->lo[k][c][j];
                hi[c] = w->hi[k][c][j];
            }
            df_turbulence_blend(lo, hi, w->a[k][j], w->b[k][j], d);
            df_fire_turbulence_move(d, maps[k].length, radius + maps[k].growth * u, &cx, &u, &cz);
#endif
            float f;
            const df_i32 row = df_table_row(u, &f);
            w->mcx[k][j] = cx;
            w->mu[k][j] = u;
            w->mcz[k][j] = cz;
            w->f[k][j] = f;
            w->rows_at[k][j] = maps[k].frames + row * DF_FRAME_STRIDE;
            if (k == 0) w->heat_at[j] = maps[k].table + row * DF_TABLE_STRIDE + DF_T_TEMPERATURE;
        }
    }
}

/* Lane j's place from map k's fetched frame rows (df_fire_frame_blend). */
DF_INLINE void df_stage_place(const df_stage_columns* w, int k, int j, const df_fire_map_source* map, float radius,
                              float* x, float* y, float* z)
{
    float rows[2 * DF_FRAME_STRIDE];
    DF_UNROLL
    for (int c = 0; c < 2 * DF_FRAME_STRIDE; ++c) rows[c] = w->rows[k][c][j];
    df_fire_frame_blend(rows, w->f[k][j], radius, map->growth, w->mcx[k][j], w->mu[k][j], w->mcz[k][j], x, y, z);
}

/* The accepted candidates c0 + index[j], j < m, of a coherent spline,
 * written from output particle o on, DF_STAGE_LANES at a time. index holds
 * DF_STAGE_PAD - 1 more entries, copies of index[m - 1]: the loops run whole
 * vectors (a pass of n particles runs `lanes`, n rounded up), the copies'
 * results are not stored. A scalar remainder took as long as the vectors
 * before it. */
DF_INLINE void df_fire_write_staged(DF_GLOBAL_CONST float* restrict tables, df_u32 table_floats,
                                    const df_fire_spline* sp, df_u32 c0, const df_u32* index, int m, df_u32 o,
                                    const df_fire_out* out)
{
    df_fire_map_source maps[3];
    df_fire_age_source ages[3];
    df_fire_sources(sp, maps, ages);
    const float radius = sp->radius;
    const float inv_dt = 1.0f / sp->dt;
    const ulong high = (ulong)sp->spline_id << 32;
    const df_u32 low0 = sp->first + c0;
    df_stage_columns w;

    for (int g = 0; g < m; g += DF_STAGE_LANES) {
        const int n = min(DF_STAGE_LANES, m - g);
        const int lanes = (n + DF_STAGE_PAD - 1) & -DF_STAGE_PAD;
        const df_u32* at = index + g;
        /* When the pass's particles share each map's age-map row, its two
         * entries are read once instead of gathered (df_fire_pass_rows). */
        float arc0[3], arc1[3];
        const df_i32 same_rows =
            df_fire_pass_rows(tables, sp, ages, DF_STAGE_MAPS, c0 + at[0], c0 + at[n - 1], arc0, arc1);
        if (same_rows)
            df_stage_seats(tables, sp, c0, at, lanes, maps, ages, arc0, arc1, 1, &w);
        else
            df_stage_seats(tables, sp, c0, at, lanes, maps, ages, arc0, arc1, 0, &w);
#if (DF_FIRE_FORM & DF_FIRE_TURBULENCE)
        DF_UNROLL
        for (int k = 0; k < DF_STAGE_MAPS; ++k) {
            df_fetch_rows(tables, table_floats, w.lo_at[k], lanes, 6, &w.lo[k][0][0], DF_STAGE_LANES);
            df_fetch_rows(tables, table_floats, w.hi_at[k], lanes, 6, &w.hi[k][0][0], DF_STAGE_LANES);
        }
#endif
        df_stage_moves(maps, radius, lanes, &w);
        DF_UNROLL
        for (int k = 0; k < DF_STAGE_MAPS; ++k)
            df_fetch_rows(tables, table_floats, w.rows_at[k], lanes, 2 * DF_FRAME_STRIDE, &w.rows[k][0][0],
                          DF_STAGE_LANES);
        /* Stage 3: the maps, temperature and age (runs of 2 floats, gathered),
         * the velocity and the id. */
#pragma clang loop vectorize_width(DF_FIRE_LANES)
        for (int j = 0; j < lanes; ++j) {
            const df_u32 p = o + (df_u32)(g + j);
            float px, py, pz, t, a;
            df_stage_place(&w, 0, j, &maps[0], radius, &px, &py, &pz);
            const df_i32 h = w.heat_at[j];
            const float heat[4] = {tables[h], tables[h + 1], tables[h + DF_TABLE_STRIDE],
                                   tables[h + DF_TABLE_STRIDE + 1]};
            df_fire_heat_blend(heat, w.f[0][j], &t, &a);
            float vx = 0.0f, vy = 0.0f, vz = 0.0f;
#if (DF_FIRE_FORM & DF_FIRE_VELOCITY)
            float ax, ay, az, bx, by, bz;
            df_stage_place(&w, 1, j, &maps[1], radius, &ax, &ay, &az);
            df_stage_place(&w, 2, j, &maps[2], radius, &bx, &by, &bz);
            vx = (ax - bx) * inv_dt;
            vy = (ay - by) * inv_dt;
            vz = (az - bz) * inv_dt;
#endif
            if (j < n) df_fire_store(out, p, px, py, pz, t, a, vx, vy, vz, high | (ulong)(low0 + at[j])); /* masked */
        }
    }
}
#endif

__kernel void df_fire_write_groups(__global const df_fire_spline* restrict splines,
                                   __global const uint* restrict group_spline,
                                   __global const uint* restrict group_first, __global const float* restrict tables,
                                   __global const float* restrict profiles, __global const uchar* restrict accepted,
                                   __global const uint* restrict offset, const uint groups,
                                   __global float* restrict out_x, __global float* restrict out_y,
                                   __global float* restrict out_z, __global float* restrict out_temperature,
                                   __global float* restrict out_age, __global float* restrict out_vx,
                                   __global float* restrict out_vy, __global float* restrict out_vz,
                                   __global ulong* restrict out_id, const uint table_floats,
                                   __global const uchar* restrict set_bits)
{
    const uint g = get_global_id(0);
    if (g >= groups) return;
    df_fire_spline sp = splines[group_spline[g]];
    if (sp.flags != DF_FIRE_FORM) return;
    sp.flags = DF_FIRE_FORM;
    const uint first = group_first[g];
    const uint n = df_group_candidates(&sp, first);
    __global const uchar* restrict flag = accepted + (size_t)g * DF_FIRE_GROUP;
#if (DF_FIRE_FORM & DF_FIRE_COHERENT)
    uint index[DF_FIRE_GROUP + DF_STAGE_PAD];
#else
    uint index[DF_FIRE_GROUP];
#endif
    const uint m = df_compact_flags(flag, n, set_bits, index);
    const uint o = offset[g];
    const df_fire_out out = {out_x, out_y, out_z, out_temperature, out_age, out_vx, out_vy, out_vz, out_id};
#if (DF_FIRE_FORM & DF_FIRE_COHERENT)
    if (m == 0u) return;
    for (uint j = m; j < m + DF_STAGE_PAD - 1u; ++j) index[j] = index[m - 1u];
    df_fire_write_staged(tables, table_floats, &sp, first, index, (int)m, o, &out);
#else
    /* Redrawn particles: the id's high half is the spline's id, its low half
     * the candidate's index. */
    const ulong high = (ulong)sp.spline_id << 32;
#pragma clang loop vectorize_width(DF_FIRE_LANES) /* as in df_fire_place_groups */
    for (uint j = 0u; j < m; ++j) {
        const uint c = first + index[j];
        float cx, u, cz, gas_age, x, y, z, t, a, vx, vy, vz;
        df_fire_place(tables, profiles, &sp, c, &cx, &u, &cz, &gas_age);
        df_fire_finish(tables, &sp, cx, u, cz, gas_age, &x, &y, &z, &t, &a, &vx, &vy, &vz);
        df_fire_store(&out, o + j, x, y, z, t, a, vx, vy, vz, high | (ulong)c);
    }
#endif
}
