/* One fire-particle candidate (thesis 4.4 step 4, 4.7 and Algorithm 5.6): the
 * loop body shared by every backend. */
#ifndef DF_FIRE_H
#define DF_FIRE_H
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
 * radius at height i / (n - 1), linearly interpolated in between. */
DF_INLINE df_i32 df_fire_accept(DF_GLOBAL_CONST float* profile, df_u32 n, float cx, float cy, float cz)
{
    float t = cy * (float)(n - 1u);
    df_i32 i = df_clampi((df_i32)t, 0, (df_i32)n - 2);
    float f = t - (float)i;
    float radius = profile[i] * (1.0f - f) + profile[i + 1] * f;
    return (cx * cx + cz * cz) <= radius * radius;
}

/* Maps an accepted candidate into the spline's space: height cy becomes the
 * arc-length fraction, (cx, cz) the offset in the rotation-minimizing frame.
 * cos(theta) * r = cx and sin(theta) * r = cz, so no trigonometry is needed. */
DF_INLINE void df_fire_map(DF_GLOBAL_CONST float* table, float radius, float cx, float cy, float cz,
                           float* x, float* y, float* z, float* temperature, float* age)
{
    float s = cy * (float)(DF_TABLE_SIZE - 1);
    df_i32 j = df_clampi((df_i32)s, 0, DF_TABLE_SIZE - 2);
    float f = s - (float)j;
    float g = 1.0f - f;
    /* Indices, not row pointers: GCC vectorizes indexed loads as gathers. */
    df_i32 a = j * DF_TABLE_STRIDE;
    df_i32 b = a + DF_TABLE_STRIDE;
    float ox = radius * cx, oz = radius * cz;
    float nx = table[a + DF_T_NX] * g + table[b + DF_T_NX] * f, ny = table[a + DF_T_NY] * g + table[b + DF_T_NY] * f,
          nz = table[a + DF_T_NZ] * g + table[b + DF_T_NZ] * f;
    float bx = table[a + DF_T_BX] * g + table[b + DF_T_BX] * f, by = table[a + DF_T_BY] * g + table[b + DF_T_BY] * f,
          bz = table[a + DF_T_BZ] * g + table[b + DF_T_BZ] * f;
    *x = (table[a + DF_T_PX] * g + table[b + DF_T_PX] * f) + ox * nx + oz * bx;
    *y = (table[a + DF_T_PY] * g + table[b + DF_T_PY] * f) + ox * ny + oz * by;
    *z = (table[a + DF_T_PZ] * g + table[b + DF_T_PZ] * f) + ox * nz + oz * bz;
    *temperature = table[a + DF_T_TEMPERATURE] * g + table[b + DF_T_TEMPERATURE] * f;
    *age = table[a + DF_T_AGE] * g + table[b + DF_T_AGE] * f;
}

/* The whole candidate: returns 1 and fills the particle when accepted. */
DF_INLINE df_i32 df_fire_candidate(DF_GLOBAL_CONST float* tables, DF_GLOBAL_CONST float* profiles,
                                   const df_fire_spline* sp, df_u32 candidate,
                                   float* x, float* y, float* z, float* temperature, float* age)
{
    float cx, cy, cz;
    df_fire_candidate_point(sp->key, candidate, &cx, &cy, &cz);
    df_i32 ok = df_fire_accept(profiles + sp->profile_offset, sp->profile_size, cx, cy, cz);
    df_fire_map(tables + sp->table_offset, sp->radius, cx, cy, cz, x, y, z, temperature, age);
    return ok;
}

#endif
