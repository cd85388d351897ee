/* Volume rasterization (docs/volumes.md): fire and smoke particles deposited
 * into a dense voxel grid with a trilinear (2x2x2 tent) kernel, the loop
 * bodies shared by every backend.
 *
 * Determinism: a particle's per-axis weights are integers that sum to
 * DF_VOLUME_AXIS exactly, its values are quantized once, and every deposit is
 * a 64-bit integer product added to a 64-bit integer sum. Integer addition is
 * associative (modulo 2^64 even where it wraps), so serial loops, threads in
 * any order and device atomics give identical sums, and the grid's density
 * sums to the particle count exactly. The float code uses only +, -, *,
 * conversions and selects, which round identically on the host and on any
 * OpenCL device when contraction is off.
 *
 * Use: df_volume_prepare_fire / df_volume_prepare_soot once per particle;
 * where it returns 1, for c in 0..7 df_volume_corner gives a voxel index (or
 * -1 outside the grid) and its weight, and that voxel's DF_VOLUME_SUMS sums
 * get weight * value[s] for the particle's channels. df_volume_finish (host
 * only) turns one voxel's sums into the grid's floats. */
#ifndef DF_VOLUME_H
#define DF_VOLUME_H
#include "df_common.h"

#ifdef DF_OPENCL
typedef long df_i64;
typedef ulong df_u64;
#else
typedef int64_t df_i64;
typedef uint64_t df_u64;
#endif

/* Integer weight of one axis: the two taps of a particle sum to this, so the
 * eight corners' products sum to DF_VOLUME_AXIS^3 = 2^24 per particle. */
#define DF_VOLUME_AXIS 256
#define DF_VOLUME_WEIGHT_SCALE 16777216.0 /* 2^24 */

/* The sums kept per voxel, 8 x 64 bits (one cache line): */
#define DF_VOLUME_SUMS 8
#define DF_VS_WEIGHT 0      /* fire: sum w (density) */
#define DF_VS_TEMPERATURE 1 /* fire: sum w T */
#define DF_VS_FLAME 2       /* fire: sum w t, t the normalised temperature */
#define DF_VS_VX 3          /* fire: sum w v, three components */
#define DF_VS_VY 4
#define DF_VS_VZ 5
#define DF_VS_SOOT 6        /* smoke: sum w d, d a puff's density */
#define DF_VS_UNUSED 7      /* keeps a voxel at 64 bytes */

/* Quantization of the values (counts per unit) and their clamps. With the
 * 2^24 of a whole particle's weight, a voxel holds 2^63 / (2^24 * value
 * counts) full particles before a sum wraps: at 2000 K, 4 million; at 10 m/s,
 * 5 million; at density 1, 8 million. */
#define DF_VOLUME_T_SCALE 64.0f      /* 1/64 K */
#define DF_VOLUME_T_MAX 65000.0f     /* K */
#define DF_VOLUME_FLAME_SCALE 65536.0f
#define DF_VOLUME_V_SCALE 4096.0f    /* 1/4096 m/s */
#define DF_VOLUME_V_MAX 4096.0f      /* m/s */
#define DF_VOLUME_SOOT_SCALE 65536.0f
#define DF_VOLUME_SOOT_MAX 1024.0f

/* The grid's lattice and what the values need. Voxel (i, j, k), i fastest in
 * memory, has its centre at origin + (i + 1/2, j + 1/2, k + 1/2) voxel_size. */
typedef struct {
    float origin[3];             /* m: the grid's minimum corner */
    float voxel_size;            /* m */
    float inv_voxel_size;        /* 1 / voxel_size */
    df_i32 nx, ny, nz;           /* voxels per axis, >= 0 */
    float ambient_temperature;   /* T0, K: the temperature of empty voxels */
    float inv_temperature_range; /* as df_render_params: 1 / (Ti - T0), 0 when Ti <= T0 */
    float temperature_bias;      /* as df_render_params: 0, or 1 when Ti <= T0 */
    float pad0;                  /* to 12 members, a multiple of 16 bytes */
} df_volume_params;

/* One particle, prepared for its eight corners. */
typedef struct {
    df_i32 i0, j0, k0;       /* the corner with the smallest indices (may be -1) */
    df_i32 wx[2], wy[2], wz[2]; /* per-axis integer weights, each pair sums to DF_VOLUME_AXIS */
    df_i32 value[DF_VOLUME_SUMS]; /* quantized value per sum (0 for sums the particle does not feed) */
} df_volume_particle;

/* floor(v) for |v| < 2^31 without a library call. */
DF_INLINE df_i32 df_volume_floor_i(float v)
{
    df_i32 i = (df_i32)v;
    return (float)i > v ? i - 1 : i;
}

DF_INLINE df_i32 df_volume_quantize(float v, float lo, float hi, float scale)
{
    float q = df_clampf(v, lo, hi) * scale;
    return (df_i32)(q + (q >= 0.0f ? 0.5f : -0.5f));
}

/* Position coordinate v on the axis of origin o, n voxels, in voxel units
 * relative to the first voxel's centre; clamped so the conversion to an
 * integer stays defined far outside the grid. */
DF_INLINE float df_volume_axis(float v, float o, df_i32 n, const df_volume_params* p)
{
    return df_clampf((v - o) * p->inv_voxel_size - 0.5f, -2.0f, (float)n + 1.0f);
}

/* The base layer along y (j of the lower corners) or z (k) of a particle:
 * the values df_volume_place gives s->j0 and s->k0, for binning particles. */
DF_INLINE df_i32 df_volume_base_j(float y, const df_volume_params* p)
{
    return df_volume_floor_i(df_volume_axis(y, p->origin[1], p->ny, p));
}

DF_INLINE df_i32 df_volume_base_k(float z, const df_volume_params* p)
{
    return df_volume_floor_i(df_volume_axis(z, p->origin[2], p->nz, p));
}

/* The lattice part: the base corner and the integer weights of position
 * (x, y, z). Returns 0 for non-finite positions and for particles whose eight
 * corners all lie outside the grid. */
DF_INLINE df_i32 df_volume_place(float x, float y, float z, const df_volume_params* p, df_volume_particle* s)
{
    float sum = x + y + z;
    if (!((sum - sum) == 0.0f)) return 0; /* NaN or Inf */
    float u[3];
    u[0] = df_volume_axis(x, p->origin[0], p->nx, p);
    u[1] = df_volume_axis(y, p->origin[1], p->ny, p);
    u[2] = df_volume_axis(z, p->origin[2], p->nz, p);
    df_i32 base[3];
    df_i32 upper[3];
    for (int a = 0; a < 3; ++a) {
        base[a] = df_volume_floor_i(u[a]);
        float f = u[a] - (float)base[a]; /* in [0, 1] */
        upper[a] = df_clampi((df_i32)(f * (float)DF_VOLUME_AXIS + 0.5f), 0, DF_VOLUME_AXIS);
    }
    s->i0 = base[0];
    s->j0 = base[1];
    s->k0 = base[2];
    s->wx[1] = upper[0];
    s->wx[0] = DF_VOLUME_AXIS - upper[0];
    s->wy[1] = upper[1];
    s->wy[0] = DF_VOLUME_AXIS - upper[1];
    s->wz[1] = upper[2];
    s->wz[0] = DF_VOLUME_AXIS - upper[2];
    return s->i0 + 1 >= 0 && s->i0 < p->nx && s->j0 + 1 >= 0 && s->j0 < p->ny && s->k0 + 1 >= 0 && s->k0 < p->nz;
}

/* A fire particle: weight 1 (density), its temperature, its emission (the
 * splatter's normalised temperature t) and its velocity. */
DF_INLINE df_i32 df_volume_prepare_fire(float x, float y, float z, float temperature, float vx, float vy, float vz,
                                        const df_volume_params* p, df_volume_particle* s)
{
    if (!df_volume_place(x, y, z, p, s)) return 0;
    float t = df_clampf((temperature - p->ambient_temperature) * p->inv_temperature_range + p->temperature_bias,
                        0.0f, 1.0f);
    /* A NaN temperature counts as ambient (it has no emission either). */
    float tk = temperature == temperature ? temperature : p->ambient_temperature;
    s->value[DF_VS_WEIGHT] = 1;
    s->value[DF_VS_TEMPERATURE] = df_volume_quantize(tk, 0.0f, DF_VOLUME_T_MAX, DF_VOLUME_T_SCALE);
    s->value[DF_VS_FLAME] = df_volume_quantize(t == t ? t : 0.0f, 0.0f, 1.0f, DF_VOLUME_FLAME_SCALE);
    s->value[DF_VS_VX] = df_volume_quantize(vx == vx ? vx : 0.0f, -DF_VOLUME_V_MAX, DF_VOLUME_V_MAX, DF_VOLUME_V_SCALE);
    s->value[DF_VS_VY] = df_volume_quantize(vy == vy ? vy : 0.0f, -DF_VOLUME_V_MAX, DF_VOLUME_V_MAX, DF_VOLUME_V_SCALE);
    s->value[DF_VS_VZ] = df_volume_quantize(vz == vz ? vz : 0.0f, -DF_VOLUME_V_MAX, DF_VOLUME_V_MAX, DF_VOLUME_V_SCALE);
    s->value[DF_VS_SOOT] = 0;
    s->value[DF_VS_UNUSED] = 0;
    return 1;
}

/* A smoke particle: only soot, its density. Returns 0 where it adds nothing. */
DF_INLINE df_i32 df_volume_prepare_soot(float x, float y, float z, float density, const df_volume_params* p,
                                        df_volume_particle* s)
{
    if (!df_volume_place(x, y, z, p, s)) return 0;
    for (int c = 0; c < DF_VOLUME_SUMS; ++c) s->value[c] = 0;
    s->value[DF_VS_SOOT] = df_volume_quantize(density == density ? density : 0.0f, 0.0f, DF_VOLUME_SOOT_MAX,
                                              DF_VOLUME_SOOT_SCALE);
    return s->value[DF_VS_SOOT] > 0;
}

/* Corner c (bit 0: +x, bit 1: +y, bit 2: +z) of a prepared particle: its
 * voxel index, or -1 outside the grid, and its weight (0..2^24). */
DF_INLINE df_i32 df_volume_corner(const df_volume_particle* s, df_i32 c, const df_volume_params* p, df_i32* weight)
{
    df_i32 dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    df_i32 i = s->i0 + dx, j = s->j0 + dy, k = s->k0 + dz;
    *weight = s->wx[dx] * s->wy[dy] * s->wz[dz];
    if (i < 0 || i >= p->nx || j < 0 || j >= p->ny || k < 0 || k >= p->nz || *weight == 0) return -1;
    return i + p->nx * (j + p->ny * k);
}

#ifndef DF_OPENCL
/* One voxel's sums -> density (particles), temperature (K; T0 where no fire),
 * flame (sum of t), velocity (m/s, 0 where no fire) and soot. Host only (it
 * divides in double): device backends read the sums back and finish here. */
DF_INLINE void df_volume_finish(const df_i64* sums, const df_volume_params* p, float* density, float* temperature,
                                float* flame, float* vx, float* vy, float* vz, float* soot)
{
    const double inv_weight_scale = 1.0 / DF_VOLUME_WEIGHT_SCALE;
    df_i64 w = sums[DF_VS_WEIGHT];
    *density = (float)((double)w * inv_weight_scale);
    *flame = (float)((double)sums[DF_VS_FLAME] * (inv_weight_scale / (double)DF_VOLUME_FLAME_SCALE));
    *soot = (float)((double)sums[DF_VS_SOOT] * (inv_weight_scale / (double)DF_VOLUME_SOOT_SCALE));
    if (w > 0) {
        double inv_w = 1.0 / (double)w;
        *temperature = (float)((double)sums[DF_VS_TEMPERATURE] * inv_w * (1.0 / (double)DF_VOLUME_T_SCALE));
        *vx = (float)((double)sums[DF_VS_VX] * inv_w * (1.0 / (double)DF_VOLUME_V_SCALE));
        *vy = (float)((double)sums[DF_VS_VY] * inv_w * (1.0 / (double)DF_VOLUME_V_SCALE));
        *vz = (float)((double)sums[DF_VS_VZ] * inv_w * (1.0 / (double)DF_VOLUME_V_SCALE));
    } else {
        *temperature = p->ambient_temperature;
        *vx = 0.0f;
        *vy = 0.0f;
        *vz = 0.0f;
    }
}
#endif

#endif
