/* One fire particle (thesis 4.4 step 4, 4.7 and Algorithm 5.6), redrawn or
 * coherent: the loop body shared by every backend. */
#ifndef DF_FIRE_H
#define DF_FIRE_H
#include "df_noise.h"
#include "df_rng.h"
#include "df_types.h"

/* The candidate's point in the normalized profile cube: x, z in [-1, 1] across,
 * y in [0, 1] up the flame. */
DF_INLINE void df_fire_candidate_point(df_u32 key, df_u32 candidate, float* cx, float* cy, float* cz)
{
    df_u32 h = df_mix(key, candidate);
    df_u32 h1 = df_hash(h ^ 0x68e31da4u);
    df_u32 h2 = df_hash(h ^ 0xb5297a4du);
    *cx = 2.0f * df_uniform(h) - 1.0f;
    *cy = df_uniform(h1);
    *cz = 2.0f * df_uniform(h2) - 1.0f;
}

/* Rejection test against the rotated 2D profile: profile[i] is the normalized
 * radius at height i / (n - 1), linearly interpolated in between. In halves,
 * so a backend can read a row shared by many candidates once:
 * df_profile_row gives the sample below height cy (f: the weight of the one
 * above), df_fire_inside tests against the radius blended from r0 and r1. */
DF_INLINE df_i32 df_profile_row(df_u32 n, float cy, float* f)
{
    float t = cy * (float)(n - 1u);
    df_i32 i = df_clampi((df_i32)t, 0, (df_i32)n - 2);
    *f = t - (float)i;
    return i;
}
DF_INLINE df_i32 df_fire_inside(float r0, float r1, float f, float cx, float cz)
{
    float radius = r0 * (1.0f - f) + r1 * f;
    return (cx * cx + cz * cz) <= radius * radius;
}
DF_INLINE df_i32 df_fire_accept(DF_GLOBAL_CONST float* profile, df_u32 n, float cx, float cy, float cz)
{
    float f;
    df_i32 i = df_profile_row(n, cy, &f);
    return df_fire_inside(profile[i], profile[i + 1], f, cx, cz);
}

/* Maps an accepted candidate into the spline's space: height cy becomes the
 * arc-length fraction, (cx, cz) the offset in the rotation-minimizing frame.
 * cos(theta) * r = cx and sin(theta) * r = cz, so no trigonometry is needed.
 * The arc table starts at tables[table]: an offset, not a pointer, so that the
 * whole index is one signed 32-bit sum, which GCC gathers 16 at a time (a
 * pointer plus an unsigned offset made it gather 8 at a time with 64-bit
 * indices, at about twice the cost). */
DF_INLINE void df_fire_map(DF_GLOBAL_CONST float* tables, df_i32 table, float radius, float growth, float cx,
                           float cy, float cz, float* x, float* y, float* z, float* temperature, float* age)
{
    float s = cy * (float)(DF_TABLE_SIZE - 1);
    df_i32 j = df_clampi((df_i32)s, 0, DF_TABLE_SIZE - 2);
    float f = s - (float)j;
    float g = 1.0f - f;
    /* Indices, not row pointers: GCC vectorizes indexed loads as gathers. */
    df_i32 a = table + j * DF_TABLE_STRIDE;
    df_i32 b = a + DF_TABLE_STRIDE;
    /* A jet widens along its arc (fire.spread_rate); growth 0 adds exactly 0. */
    float r = radius + growth * cy;
    float ox = r * cx, oz = r * cz;
    float nx = tables[a + DF_T_NX] * g + tables[b + DF_T_NX] * f, ny = tables[a + DF_T_NY] * g + tables[b + DF_T_NY] * f,
          nz = tables[a + DF_T_NZ] * g + tables[b + DF_T_NZ] * f;
    float bx = tables[a + DF_T_BX] * g + tables[b + DF_T_BX] * f, by = tables[a + DF_T_BY] * g + tables[b + DF_T_BY] * f,
          bz = tables[a + DF_T_BZ] * g + tables[b + DF_T_BZ] * f;
    *x = (tables[a + DF_T_PX] * g + tables[b + DF_T_PX] * f) + ox * nx + oz * bx;
    *y = (tables[a + DF_T_PY] * g + tables[b + DF_T_PY] * f) + ox * ny + oz * by;
    *z = (tables[a + DF_T_PZ] * g + tables[b + DF_T_PZ] * f) + ox * nz + oz * bz;
    *temperature = tables[a + DF_T_TEMPERATURE] * g + tables[b + DF_T_TEMPERATURE] * f;
    *age = tables[a + DF_T_AGE] * g + tables[b + DF_T_AGE] * f;
}

/* The table row below arc fraction cy; f gets the weight of the row above. */
DF_INLINE df_i32 df_table_row(float cy, float* f)
{
    float s = cy * (float)(DF_TABLE_SIZE - 1);
    df_i32 j = df_clampi((df_i32)s, 0, DF_TABLE_SIZE - 2);
    *f = s - (float)j;
    return j;
}

/* A coherent particle's place between two smoothed frames: rows holds frame
 * rows j and j + 1 (2 * DF_FRAME_STRIDE floats), f is the weight of j + 1. Its
 * centre is on the smoothed centreline at arc fraction cy, its offset (cx, cz)
 * in the smoothed frame (m, k). It reads nothing else, so a backend may fetch
 * the rows its own way. */
DF_INLINE void df_fire_frame_blend(const float* rows, float f, float radius, float growth, float cx, float cy,
                                   float cz, float* x, float* y, float* z)
{
    float g = 1.0f - f;
    const float* ra = rows;
    const float* rb = rows + DF_FRAME_STRIDE;
    /* A jet widens along its arc (fire.spread_rate); growth 0 adds exactly 0. */
    float r = radius + growth * cy;
    float ox = r * cx, oz = r * cz;
    float mx = ra[DF_F_MX] * g + rb[DF_F_MX] * f, my = ra[DF_F_MX + 1] * g + rb[DF_F_MX + 1] * f,
          mz = ra[DF_F_MX + 2] * g + rb[DF_F_MX + 2] * f;
    float kx = ra[DF_F_KX] * g + rb[DF_F_KX] * f, ky = ra[DF_F_KX + 1] * g + rb[DF_F_KX + 1] * f,
          kz = ra[DF_F_KX + 2] * g + rb[DF_F_KX + 2] * f;
    *x = (ra[DF_F_PX] * g + rb[DF_F_PX] * f) + ox * mx + oz * kx;
    *y = (ra[DF_F_PX + 1] * g + rb[DF_F_PX + 1] * f) + ox * my + oz * ky;
    *z = (ra[DF_F_PX + 2] * g + rb[DF_F_PX + 2] * f) + ox * mz + oz * kz;
}

/* Temperature and age between table rows j and j + 1: heat holds row j's
 * temperature and age, then row j + 1's; f is the weight of j + 1. */
DF_INLINE void df_fire_heat_blend(const float* heat, float f, float* temperature, float* age)
{
    float g = 1.0f - f;
    *temperature = heat[0] * g + heat[2] * f;
    *age = heat[1] * g + heat[3] * f;
}

/* Maps a coherent particle (df_fire_frame_blend, df_fire_heat_blend). The arc
 * table and the frames start at tables[table] and tables[frames] (offsets, as
 * df_fire_map). */
DF_INLINE void df_fire_map_coherent(DF_GLOBAL_CONST float* tables, df_i32 table, df_i32 frames, float radius,
                                    float growth, float cx, float cy, float cz, float* x, float* y, float* z,
                                    float* temperature, float* age)
{
    float f;
    df_i32 j = df_table_row(cy, &f);
    df_i32 a = frames + j * DF_FRAME_STRIDE;
    float rows[2 * DF_FRAME_STRIDE];
    DF_UNROLL
    for (int k = 0; k < 2 * DF_FRAME_STRIDE; ++k) rows[k] = tables[a + k];
    df_fire_frame_blend(rows, f, radius, growth, cx, cy, cz, x, y, z);
    df_i32 ta = table + j * DF_TABLE_STRIDE;
    float heat[4];
    heat[0] = tables[ta + DF_T_TEMPERATURE];
    heat[1] = tables[ta + DF_T_AGE];
    heat[2] = tables[ta + DF_TABLE_STRIDE + DF_T_TEMPERATURE];
    heat[3] = tables[ta + DF_TABLE_STRIDE + DF_T_AGE];
    df_fire_heat_blend(heat, f, temperature, age);
}

/* Pseudo-angle of (x, z) in turns, in [0, 1): the diamond angle, which grows
 * monotonically with the true angle and agrees with it on the axes, without
 * trigonometry. It only labels places around the flame for the level-2
 * lattice, so its uneven pace (up to 1.27x) just stretches the eddies a bit. */
DF_INLINE float df_diamond_turns(float x, float z)
{
    float d = (x < 0.0f ? -x : x) + (z < 0.0f ? -z : z);
    float p = d > 0.0f ? z / d : 0.0f;
    float a = x >= 0.0f ? p : 2.0f - p; /* -1 at -z, 0 at +x, 1 at +z, 2 at -x */
    float turns = 0.25f * a;
    return turns < 0.0f ? turns + 1.0f : turns;
}

/* Level 2 (docs/model.md "Noise levels") in two halves, which a backend may
 * run apart: the lattice cell (df_turbulence_cell) that displaces a coherent
 * particle at arc fraction u and (cx, cz) across a flame of arc length
 * `length`, */
DF_INLINE df_i32 df_fire_turbulence_cell(df_i32 heights, df_i32 angles, float spacing, float length, float cx,
                                         float u, float cz, float* a, float* b)
{
    return df_turbulence_cell(heights, angles, spacing, u * length, DF_TWO_PI * df_diamond_turns(cx, cz), a, b);
}
/* and the move by the lattice's (along the arc, around, outward)
 * displacement d across a flame of local radius r (m). */
DF_INLINE void df_fire_turbulence_move(const float* d, float length, float r, float* cx, float* u, float* cz)
{
    float x = *cx, z = *cz;
    /* (x, z) / rho is the outward unit vector and (-z, x) / rho the one around;
     * offsets are in units of r. Near the axis rho is held at 0.05, where the
     * directions stop meaning much and the step stays bounded. */
    float rho = df_maxf(DF_SQRT(x * x + z * z), 0.05f);
    float k = 1.0f / (df_maxf(r, 1e-6f) * rho);
    *cx = x + (d[2] * x - d[1] * z) * k;
    *cz = z + (d[2] * z + d[1] * x) * k;
    *u = df_clampf(*u + d[0] / df_maxf(length, 1e-6f), 0.0f, 1.0f);
}

/* Both halves at once. */
DF_INLINE void df_fire_turbulence(DF_GLOBAL_CONST float* lattice, df_i32 heights, df_i32 angles, float spacing,
                                  float length, float r, float* cx, float* u, float* cz)
{
    float d[3];
    df_turbulence_lookup(lattice, heights, angles, spacing, *u * length, DF_TWO_PI * df_diamond_turns(*cx, *cz), d);
    df_fire_turbulence_move(d, length, r, cx, u, cz);
}

/* The record's own lattice, or its previous frame's, applied to a particle. */
DF_INLINE void df_fire_turbulence_now(DF_GLOBAL_CONST float* tables, const df_fire_spline* sp, float* cx, float* u,
                                      float* cz)
{
    df_fire_turbulence(tables + sp->turb_offset, sp->turb_heights, sp->turb_angles, sp->turb_spacing, sp->length,
                       sp->radius + sp->growth * *u, cx, u, cz);
}
DF_INLINE void df_fire_turbulence_prev(DF_GLOBAL_CONST float* tables, const df_fire_spline* sp, float* cx, float* u,
                                       float* cz)
{
    df_fire_turbulence(tables + sp->prev_turb_offset, sp->prev_turb_heights, sp->prev_turb_angles,
                       sp->prev_turb_spacing, sp->prev_length, sp->radius + sp->prev_growth * *u, cx, u, cz);
}

/* The arc fraction where the gas is `age` old, from the age map at
 * tables[map] (an offset, as df_fire_map); ages outside the spline clamp to
 * its base or tip. df_age_row gives the entry below the age (f: the weight of
 * the one above), df_arc_between blends the two entries. */
DF_INLINE df_i32 df_age_row(float lo, float scale, float age, float* f)
{
    float s = df_clampf((age - lo) * scale, 0.0f, (float)(DF_AGE_MAP_SIZE - 1));
    df_i32 j = df_clampi((df_i32)s, 0, DF_AGE_MAP_SIZE - 2);
    *f = s - (float)j;
    return j;
}
DF_INLINE float df_arc_between(float u0, float u1, float f) { return u0 * (1.0f - f) + u1 * f; }
DF_INLINE float df_fire_arc_at_age(DF_GLOBAL_CONST float* tables, df_i32 map, float lo, float scale, float age)
{
    float f;
    df_i32 j = df_age_row(lo, scale, age, &f);
    return df_arc_between(tables[map + j], tables[map + j + 1], f);
}

/* The profile row (n samples) that every arc fraction df_arc_between(u0, u1,
 * f) reads, for f between f_first and f_last, or -1 when they may read two
 * rows: then a backend reads the row's two radii once for a block of
 * candidates instead of per candidate. The exact blend is linear in f, and
 * the computed one lies within 4 ulps of max(|u0|, |u1|) of it, so every
 * computed fraction lies between the ends' blends widened by the margin (8 or
 * more such ulps); df_profile_row's row is monotonic in the fraction, so when
 * both widened ends read one row, every fraction reads it. */
DF_INLINE df_i32 df_shared_profile_row(float u0, float u1, float f_first, float f_last, df_u32 n)
{
    const float scale = df_maxf(u0 < 0.0f ? -u0 : u0, u1 < 0.0f ? -u1 : u1);
    if (n < 2u || !(scale < 1e6f)) return -1; /* NaN fails too */
    const float margin = scale * 0x1p-20f + 0x1p-126f;
    const float a = df_arc_between(u0, u1, f_first), b = df_arc_between(u0, u1, f_last);
    const float lo = df_minf(a, b) - margin, hi = df_maxf(a, b) + margin;
    /* (df_i32) of the scaled ends stays defined */
    if (!((lo < 0.0f ? -lo : lo) * (float)n < 1e9f && (hi < 0.0f ? -hi : hi) * (float)n < 1e9f)) return -1;
    float f;
    const df_i32 row = df_profile_row(n, lo, &f);
    return row == df_profile_row(n, hi, &f) ? row : -1;
}

/* Velocity (m/s) of a particle at (cx, cz) across the flame in gas of age
 * `age`: the motion of that gas over the coming frame, estimated without the
 * next skeleton. In a steady flame the gas will then be where the gas one
 * frame older is now, and that gas was where ours is one frame earlier: so
 *   v dt = p(age + aging dt) - p_prev(age),
 * the last step of the gas one frame older (one gas parcel's step; a
 * difference of two parcels at one instant would add their independent
 * Brownian offsets). Zero when the request carries no age maps. */
DF_INLINE void df_fire_velocity(DF_GLOBAL_CONST float* tables, const df_fire_spline* sp, float age, float cx,
                                float cz, float* vx, float* vy, float* vz)
{
    if (!(sp->flags & DF_FIRE_VELOCITY)) {
        *vx = 0.0f;
        *vy = 0.0f;
        *vz = 0.0f;
        return;
    }
    float u = df_fire_arc_at_age(tables, (df_i32)sp->map_offset, sp->age_lo, sp->age_scale, age + sp->aging * sp->dt);
    float up = df_fire_arc_at_age(tables, (df_i32)sp->prev_map_offset, sp->prev_age_lo, sp->prev_age_scale, age);
    float ax, ay, az, px, py, pz, t, a;
    if (sp->flags & DF_FIRE_COHERENT) {
        /* each frame's position with that frame's level-2 displacement */
        float acx = cx, acz = cz, pcx = cx, pcz = cz;
        if (sp->flags & DF_FIRE_TURBULENCE) {
            df_fire_turbulence_now(tables, sp, &acx, &u, &acz);
            df_fire_turbulence_prev(tables, sp, &pcx, &up, &pcz);
        }
        df_fire_map_coherent(tables, (df_i32)sp->table_offset, (df_i32)sp->frame_offset, sp->radius, sp->growth, acx, u,
                             acz, &ax, &ay, &az, &t, &a);
        df_fire_map_coherent(tables, (df_i32)sp->prev_table_offset, (df_i32)sp->prev_frame_offset, sp->radius,
                             sp->prev_growth, pcx, up, pcz, &px, &py, &pz, &t, &a);
    } else {
        df_fire_map(tables, (df_i32)sp->table_offset, sp->radius, sp->growth, cx, u, cz, &ax, &ay, &az, &t, &a);
        df_fire_map(tables, (df_i32)sp->prev_table_offset, sp->radius, sp->prev_growth, cx, up, cz, &px, &py, &pz, &t, &a);
    }
    float inv = 1.0f / sp->dt;
    *vx = (ax - px) * inv;
    *vy = (ay - py) * inv;
    *vz = (az - pz) * inv;
}

/* Coherent particle i's fixed place across the flame (cx, cz), hashed from
 * its index, and the age of its gas now, aged from its birth. */
DF_INLINE void df_fire_seat(const df_fire_spline* sp, df_u32 i, float* cx, float* cz, float* gas_age)
{
    df_u32 h = df_mix(sp->key, sp->first + i);
    *cx = 2.0f * df_uniform(h) - 1.0f;
    *cz = 2.0f * df_uniform(df_hash(h ^ 0xb5297a4du)) - 1.0f;
    float tau = sp->tau_first - (float)i * sp->birth_interval;
    *gas_age = sp->start_age + sp->aging * tau;
}

/* How a block of coherent candidates c0 .. c0 + n - 1 (n >= 1) may read its
 * rows. A particle's gas age is monotonic in its index, so its age-map row is
 * too: when the block's first and last candidates share a row (most blocks:
 * a row spans thousands), every candidate blends that row's entries u0, u1
 * (returns 1), and when df_shared_profile_row proves they also read one
 * profile row, that row's radii r0, r1 (returns 2); else 0, every candidate
 * reads its own rows (df_fire_place). */
DF_INLINE df_i32 df_fire_block_rows(DF_GLOBAL_CONST float* tables, DF_GLOBAL_CONST float* profiles,
                                    const df_fire_spline* sp, df_u32 c0, df_u32 n, float* u0, float* u1, float* r0,
                                    float* r1)
{
    float f_first, f_last, x, z, first_age, last_age;
    df_fire_seat(sp, c0, &x, &z, &first_age);
    df_fire_seat(sp, c0 + n - 1u, &x, &z, &last_age);
    const df_i32 row = df_age_row(sp->age_lo, sp->age_scale, first_age, &f_first);
    if (row != df_age_row(sp->age_lo, sp->age_scale, last_age, &f_last)) return 0;
    *u0 = tables[(df_i32)sp->map_offset + row];
    *u1 = tables[(df_i32)sp->map_offset + row + 1];
    const df_i32 shared = df_shared_profile_row(*u0, *u1, f_first, f_last, sp->profile_size);
    if (shared < 0) return 1;
    *r0 = profiles[sp->profile_offset + (df_u32)shared];
    *r1 = profiles[sp->profile_offset + (df_u32)shared + 1u];
    return 2;
}

/* Candidate i of such a block placed (rows 1 or 2, as df_fire_block_rows
 * returned): df_fire_place's result from the block's shared reads. */
DF_INLINE df_i32 df_fire_place_in_block(DF_GLOBAL_CONST float* profiles, const df_fire_spline* sp, df_u32 i,
                                        df_i32 rows, float u0, float u1, float r0, float r1)
{
    float cx, cz, gas_age, f;
    df_fire_seat(sp, i, &cx, &cz, &gas_age);
    df_age_row(sp->age_lo, sp->age_scale, gas_age, &f);
    const float u = df_arc_between(u0, u1, f);
    if (rows == 1) return df_fire_accept(profiles + sp->profile_offset, sp->profile_size, cx, u, cz);
    float fp;
    df_profile_row(sp->profile_size, u, &fp);
    return df_fire_inside(r0, r1, fp, cx, cz);
}

/* The three maps of a coherent particle for backends that run them in
 * stages: k = 0 places it, k = 1 and 2 are the velocity's maps on this frame
 * and on the previous one (df_fire_velocity). Map k reads its level-2
 * lattice, table and frames from maps[k], its arc fraction from the age map
 * of ages[k], at the age the gas reaches over the frame (ahead) or at the
 * particle's own. */
typedef struct {
    df_i32 lattice, heights, angles;
    float spacing, length, growth;
    df_i32 table, frames;
} df_fire_map_source;
typedef struct {
    df_i32 map;
    float lo, scale;
    df_i32 ahead;
} df_fire_age_source;

DF_INLINE void df_fire_sources(const df_fire_spline* sp, df_fire_map_source* maps, df_fire_age_source* ages)
{
    const df_fire_map_source now = {(df_i32)sp->turb_offset,  sp->turb_heights, sp->turb_angles,
                                    sp->turb_spacing,         sp->length,       sp->growth,
                                    (df_i32)sp->table_offset, (df_i32)sp->frame_offset};
    const df_fire_map_source prev = {(df_i32)sp->prev_turb_offset,  sp->prev_turb_heights, sp->prev_turb_angles,
                                     sp->prev_turb_spacing,         sp->prev_length,       sp->prev_growth,
                                     (df_i32)sp->prev_table_offset, (df_i32)sp->prev_frame_offset};
    const df_fire_age_source own = {(df_i32)sp->map_offset, sp->age_lo, sp->age_scale, 0};
    const df_fire_age_source ahead = {(df_i32)sp->map_offset, sp->age_lo, sp->age_scale, 1};
    const df_fire_age_source before = {(df_i32)sp->prev_map_offset, sp->prev_age_lo, sp->prev_age_scale, 0};
    maps[0] = now;
    maps[1] = now;
    maps[2] = prev;
    ages[0] = own;
    ages[1] = ahead;
    ages[2] = before;
}

/* The gas age that age source s reads for a particle whose gas is gas_age old. */
DF_INLINE float df_fire_source_age(const df_fire_age_source* s, const df_fire_spline* sp, float gas_age)
{
    return s->ahead ? gas_age + sp->aging * sp->dt : gas_age;
}

/* Whether every particle between coherent particles first and last (their
 * gas ages bound the others', being monotonic in the index) reads one row of
 * each of the first `count` age sources; arc0[k] and arc1[k] get source k's
 * two entries of the row the first one reads. */
DF_INLINE df_i32 df_fire_pass_rows(DF_GLOBAL_CONST float* tables, const df_fire_spline* sp,
                                   const df_fire_age_source* ages, int count, df_u32 first, df_u32 last,
                                   float* arc0, float* arc1)
{
    float x, z, first_age, last_age;
    df_fire_seat(sp, first, &x, &z, &first_age);
    df_fire_seat(sp, last, &x, &z, &last_age);
    df_i32 same = 1;
    DF_UNROLL
    for (int k = 0; k < count; ++k) {
        float f;
        const df_i32 row = df_age_row(ages[k].lo, ages[k].scale, df_fire_source_age(&ages[k], sp, first_age), &f);
        same = same && row == df_age_row(ages[k].lo, ages[k].scale, df_fire_source_age(&ages[k], sp, last_age), &f);
        arc0[k] = tables[ages[k].map + row];
        arc1[k] = tables[ages[k].map + row + 1];
    }
    return same;
}

/* A particle in two halves, so a backend can drop the rejected ones before
 * the costly part. The place: where the particle sits in the profile cube
 * (cx, cz across, u the arc fraction) and the gas age its velocity reads;
 * returns 1 when the profile holds it. Reads only the age map and the profile.
 * Redraw: a fresh candidate point, its age comes from the table later. */
DF_INLINE df_i32 df_fire_place(DF_GLOBAL_CONST float* tables, DF_GLOBAL_CONST float* profiles,
                               const df_fire_spline* sp, df_u32 i, float* cx, float* u, float* cz, float* gas_age)
{
    if (sp->flags & DF_FIRE_COHERENT) {
        df_fire_seat(sp, i, cx, cz, gas_age);
        *u = df_fire_arc_at_age(tables, (df_i32)sp->map_offset, sp->age_lo, sp->age_scale, *gas_age);
    } else {
        df_fire_candidate_point(sp->key, i, cx, u, cz);
        *gas_age = 0.0f;
    }
    return df_fire_accept(profiles + sp->profile_offset, sp->profile_size, *cx, *u, *cz);
}

/* The other half: the placed particle mapped to the world, with its velocity
 * (zero without DF_FIRE_VELOCITY). A redrawn particle's gas age is the
 * table's at its height. */
DF_INLINE void df_fire_finish(DF_GLOBAL_CONST float* tables, const df_fire_spline* sp, float cx, float u, float cz,
                              float gas_age, float* x, float* y, float* z, float* temperature, float* age,
                              float* vx, float* vy, float* vz)
{
    if (sp->flags & DF_FIRE_COHERENT) {
        /* displaced after the profile test, so level 2 moves particles without
         * making them pop in and out of the flame */
        float mcx = cx, mu = u, mcz = cz;
        if (sp->flags & DF_FIRE_TURBULENCE) df_fire_turbulence_now(tables, sp, &mcx, &mu, &mcz);
        df_fire_map_coherent(tables, (df_i32)sp->table_offset, (df_i32)sp->frame_offset, sp->radius, sp->growth, mcx, mu,
                             mcz, x, y, z, temperature, age);
    } else {
        df_fire_map(tables, (df_i32)sp->table_offset, sp->radius, sp->growth, cx, u, cz, x, y, z, temperature, age);
        gas_age = *age;
    }
    df_fire_velocity(tables, sp, gas_age, cx, cz, vx, vy, vz);
}

/* The redrawn candidate without velocity or id (thesis form). */
DF_INLINE df_i32 df_fire_candidate(DF_GLOBAL_CONST float* tables, DF_GLOBAL_CONST float* profiles,
                                   const df_fire_spline* sp, df_u32 candidate,
                                   float* x, float* y, float* z, float* temperature, float* age)
{
    float cx, cy, cz;
    df_fire_candidate_point(sp->key, candidate, &cx, &cy, &cz);
    df_i32 ok = df_fire_accept(profiles + sp->profile_offset, sp->profile_size, cx, cy, cz);
    df_fire_map(tables, (df_i32)sp->table_offset, sp->radius, sp->growth, cx, cy, cz, x, y, z, temperature, age);
    return ok;
}

/* Candidate i of a spline, either form as its flags say (docs/model.md
 * "Coherent fire particles"). A coherent particle's place across the flame,
 * (cx, cz) in [-1, 1]^2, is hashed from (key, particle index) and never
 * changes; its height is where the gas of its age is on this frame's curve. It
 * exists while that height lies inside the rotated profile, so the set matches
 * the thesis' rejection sampling at every instant. Returns 1 when the particle
 * exists this frame; its id's low half is the particle (or candidate) index. */
DF_INLINE df_i32 df_fire_particle(DF_GLOBAL_CONST float* tables, DF_GLOBAL_CONST float* profiles,
                                  const df_fire_spline* sp, df_u32 i, float* x, float* y, float* z,
                                  float* temperature, float* age, float* vx, float* vy, float* vz, df_u32* id_low)
{
    float cx, u, cz, gas_age;
    df_i32 ok = df_fire_place(tables, profiles, sp, i, &cx, &u, &cz, &gas_age);
    df_fire_finish(tables, sp, cx, u, cz, gas_age, x, y, z, temperature, age, vx, vy, vz);
    *id_low = (sp->flags & DF_FIRE_COHERENT) ? sp->first + i : i;
    return ok;
}

/* The velocity of candidate i alone, from the same inputs df_fire_particle
 * derives (so the same bits): backends that compute it only for the accepted
 * candidates, after compaction, call this. */
DF_INLINE void df_fire_particle_velocity(DF_GLOBAL_CONST float* tables, const df_fire_spline* sp, df_u32 i,
                                         float* vx, float* vy, float* vz)
{
    float cx, cy, cz, age;
    if (sp->flags & DF_FIRE_COHERENT) {
        df_fire_seat(sp, i, &cx, &cz, &age);
    } else {
        df_fire_candidate_point(sp->key, i, &cx, &cy, &cz);
        DF_GLOBAL_CONST float* table = tables + sp->table_offset;
        float s = cy * (float)(DF_TABLE_SIZE - 1);
        df_i32 j = df_clampi((df_i32)s, 0, DF_TABLE_SIZE - 2);
        float f = s - (float)j;
        age = table[j * DF_TABLE_STRIDE + DF_T_AGE] * (1.0f - f) + table[(j + 1) * DF_TABLE_STRIDE + DF_T_AGE] * f;
    }
    df_fire_velocity(tables, sp, age, cx, cz, vx, vy, vz);
}

#endif
