/* Volume rendering (render.mode "volume", docs/rendering.md "Volume
 * rendering"): emission-absorption ray marching of a frame's medium, the
 * per-pixel body shared by every backend.
 *
 * The medium (core/render/volume_medium.h) is two lattices shaded on the
 * host: the fire, the frame's volume grid at its voxel size with
 * DF_MARCH_CHANNELS floats per voxel, and the soot, one float per voxel of a
 * lattice DF_MARCH_SOOT_SCALE times coarser (smoke puffs are far larger than a
 * fire voxel), over a box that holds the fire's and every puff. Both are x
 * fastest. One byte per brick (DF_MARCH_BRICK fire voxels a side) of the box
 * says what a sample inside may read: soot (DF_BRICK_SMOKE), fire
 * (DF_BRICK_FIRE), both, or nothing.
 *
 * Determinism: the code uses only +, -, *, conversions, selects and bit casts
 * (reciprocal, square root and exp are the portable forms of df_splat.h and
 * below), so with contraction off it rounds identically on the host and on any
 * OpenCL device: every backend gives the serial reference's bits.
 *
 * Empty-space skipping is exact: a brick is marked by every voxel a sample
 * inside it can read (the trilinear footprint reaches half a voxel out; the
 * marking takes a whole one), so the samples a skip passes over would each
 * have added exactly nothing. Where a brick holds soot but no fire, one sample
 * stands for up to DF_MARCH_SMOKE_STRIDE steps: soot is smooth on the scale
 * of its lattice, fire is not. */
#ifndef DF_MARCH_H
#define DF_MARCH_H
#include "df_splat.h"
#include "df_rng.h"

/* Floats per fire voxel. The beauty reads the first five, the passes the rest. */
#define DF_MARCH_CHANNELS 8
#define DF_MC_ABSORPTION 0  /* sigma_a, 1/m: how the fire dims the light behind it */
#define DF_MC_LIGHT 1       /* three floats: the fire's emitted light per metre (r, g, b) */
#define DF_MC_COVERAGE 4    /* 1/m: the fire's coverage density (the alpha, as the splatter's) */
#define DF_MC_TEMPERATURE 5 /* K/m: the grid's temperature times the coverage (the temperature pass's numerator) */
#define DF_MC_MOTION 6      /* two floats, px/m: the screen motion per frame (+x right, +y up) times the coverage; passes only */

/* Fire voxels per soot voxel edge. */
#define DF_MARCH_SOOT_SCALE 4

/* Fire voxels per brick edge, and the bits of a brick: what its samples may
 * read. Entering a brick costs a slab test; on the campfire 16 ran 6 % faster
 * than 8 (4: 25 % slower, 32: 12 % slower). */
#define DF_MARCH_BRICK 16
#define DF_BRICK_EMPTY 0
#define DF_BRICK_SMOKE 1
#define DF_BRICK_FIRE 2
#define DF_MARCH_SMOKE_STRIDE 4

#define DF_STREAM_MARCH 0x3a5c40u /* per-pixel start offset: df_key(seed, stream, x, y) */

/* A lattice of voxels: voxel (i, j, k) has its centre at origin + (i + 1/2, j + 1/2, k + 1/2) size. */
typedef struct {
    float origin[3];
    float size;
    float inv_size;
    df_i32 nx, ny, nz;
} df_march_lattice;

typedef struct {
    df_march_lattice fire;   /* the volume grid's lattice (no voxels: no fire) */
    df_march_lattice soot;   /* the coarse soot lattice (no voxels: no smoke) */
    df_march_lattice bricks; /* over the box rays are clipped to */
    float step;              /* m along the ray between samples */
    float inv_step;
    float smoke_color[3];    /* linear RGB the soot scatters towards the camera */
    float exposure;          /* multiplies the light (render.exposure) */
    df_u32 seed;             /* keys the per-pixel start offsets */
    df_i32 passes;           /* 1: also the depth, temperature, emission and smoke passes */
    df_i32 skip_empty;       /* 1: skip empty bricks (0 only to test that skipping changes nothing) */
    float cutoff_optical_depth; /* stop once both the light's and the alpha's optical depth pass this */
    float pad0, pad1;        /* to 36 floats, a multiple of 16 bytes */
} df_march_params;

/* One pixel's result. */
typedef struct {
    float rgba[4];     /* scene-linear, premultiplied: the light reaching the camera, alpha = coverage */
    float depth;       /* fire and soot coverage-weighted depth along the view axis, m; none: DF_MARCH_NO_DEPTH */
    float temperature; /* fire coverage-weighted temperature, K; 0 where no fire */
    float emission[3]; /* the fire's light before the soot dims it */
    float smoke;       /* soot coverage 1 - exp(-tau) */
    float motion[2];   /* fire coverage-weighted screen motion, px per frame, +x right, +y up; 0 where no fire */
} df_march_pixel;

#define DF_MARCH_NO_DEPTH 1.0e10f /* as core/render/image.h kEmptyDepth */

/* Entry and exit of the ray o + t d against the slab [lo, hi] of one axis,
 * with r = 1 / d (0 where the ray is parallel to the slab). */
DF_INLINE void df_march_slab(float o, float d, float r, float lo, float hi, float* t0, float* t1)
{
    if (r == 0.0f) {
        int inside = o >= lo && o <= hi;
        *t0 = inside ? *t0 : 1.0e30f;
        *t1 = inside ? *t1 : -1.0e30f;
        return;
    }
    float a = (lo - o) * r;
    float b = (hi - o) * r;
    *t0 = df_maxf(*t0, d > 0.0f ? a : b);
    *t1 = df_minf(*t1, d > 0.0f ? b : a);
}

/* 1 / d, 0 for |d| below 1e-20 (the ray is then taken as parallel). */
DF_INLINE float df_march_inverse(float d)
{
    float m = d < 0.0f ? -d : d;
    if (!(m >= 1.0e-20f)) return 0.0f;
    float r = df_splat_rcp(m);
    return d < 0.0f ? -r : r;
}

/* Trilinear sample of channels [first, first + count) of `channels` floats
 * per voxel at world point x; voxels outside the lattice are empty. Samples
 * whose eight voxels are all inside (nearly all) skip the bounds tests. */
DF_INLINE void df_march_sample(DF_GLOBAL_CONST float* voxels, const df_march_lattice* l, int channels,
                               const float* x, int first, int count, float* out)
{
    float u = (x[0] - l->origin[0]) * l->inv_size - 0.5f;
    float v = (x[1] - l->origin[1]) * l->inv_size - 0.5f;
    float w = (x[2] - l->origin[2]) * l->inv_size - 0.5f;
    df_i32 i0 = df_splat_floor_i(u), j0 = df_splat_floor_i(v), k0 = df_splat_floor_i(w);
    float fu = u - (float)i0, fv = v - (float)j0, fw = w - (float)k0;
    float wx[2] = {1.0f - fu, fu}, wy[2] = {1.0f - fv, fv}, wz[2] = {1.0f - fw, fw};
    DF_UNROLL
    for (int c = 0; c < count; ++c) out[c] = 0.0f;
    size_t sx = (size_t)channels, sy = (size_t)l->nx * sx, sz = (size_t)l->ny * sy;
    if (i0 >= 0 && j0 >= 0 && k0 >= 0 && i0 + 1 < l->nx && j0 + 1 < l->ny && k0 + 1 < l->nz) {
        DF_GLOBAL_CONST float* base = voxels + (size_t)i0 * sx + (size_t)j0 * sy + (size_t)k0 * sz + (size_t)first;
        DF_UNROLL
        for (int corner = 0; corner < 8; ++corner) {
            float weight = wx[corner & 1] * wy[(corner >> 1) & 1] * wz[corner >> 2];
            DF_GLOBAL_CONST float* voxel =
                base + (size_t)(corner & 1) * sx + (size_t)((corner >> 1) & 1) * sy + (size_t)(corner >> 2) * sz;
            DF_UNROLL
            for (int c = 0; c < count; ++c) out[c] = out[c] + weight * voxel[c];
        }
        return;
    }
    DF_UNROLL
    for (int corner = 0; corner < 8; ++corner) {
        df_i32 i = i0 + (corner & 1), j = j0 + ((corner >> 1) & 1), k = k0 + (corner >> 2);
        if (i < 0 || j < 0 || k < 0 || i >= l->nx || j >= l->ny || k >= l->nz) continue;
        float weight = wx[corner & 1] * wy[(corner >> 1) & 1] * wz[corner >> 2];
        DF_GLOBAL_CONST float* voxel = voxels + (size_t)i * sx + (size_t)j * sy + (size_t)k * sz + (size_t)first;
        DF_UNROLL
        for (int c = 0; c < count; ++c) out[c] = out[c] + weight * voxel[c];
    }
}

/* (1 - exp(-sigma s)) / sigma for a stretch s with tau = sigma s and e =
 * exp(-tau): the exact integral of a constant stretch, its limit
 * s (1 - tau / 2) where tau is tiny. */
DF_INLINE float df_march_span(float sigma, float stretch, float tau, float e)
{
    return tau > 1.0e-4f ? (1.0f - e) * df_splat_rcp(sigma) : stretch * (1.0f - 0.5f * tau);
}

/* Marches the ray of pixel (px, py) (centre (px + 0.5, py + 0.5), top-left
 * origin) through the medium. Each sample stands for the stretch after it,
 * inside which the medium is taken as constant: light adds as
 * E (1 - exp(-sigma_a s)) / sigma_a and transmittance multiplies by
 * exp(-sigma_a s). */
DF_INLINE void df_march_ray(DF_GLOBAL_CONST float* fire, DF_GLOBAL_CONST float* soot,
                            DF_GLOBAL_CONST unsigned char* bricks, const df_march_params* p,
                            const df_render_params* rp, df_i32 px, df_i32 py, df_march_pixel* out)
{
    const df_camera* cam = &rp->camera;
    const df_march_lattice* bl = &p->bricks;
    out->rgba[0] = out->rgba[1] = out->rgba[2] = out->rgba[3] = 0.0f;
    out->depth = DF_MARCH_NO_DEPTH;
    out->temperature = 0.0f;
    out->emission[0] = out->emission[1] = out->emission[2] = 0.0f;
    out->smoke = 0.0f;
    out->motion[0] = out->motion[1] = 0.0f;
    if (bl->nx <= 0 || bl->ny <= 0 || bl->nz <= 0 || !(cam->focal_px > 0.0f) || !(p->step > 0.0f)) return;

    /* The pixel's direction, as df_splat_prepare projects: x right, y up. */
    float inv_focal = df_splat_rcp(cam->focal_px);
    float su = (((float)px + 0.5f) - (float)cam->width * 0.5f) * inv_focal;
    float sv = ((float)cam->height * 0.5f - ((float)py + 0.5f)) * inv_focal;
    float d[3], o[3], r[3];
    DF_UNROLL
    for (int a = 0; a < 3; ++a) {
        d[a] = cam->forward[a] + su * cam->right[a] + sv * cam->up[a];
        o[a] = cam->position[a];
    }
    /* |d| >= 1 (an orthonormal basis), so the inverse length is in range. */
    float inv_length = df_splat_rsqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    DF_UNROLL
    for (int a = 0; a < 3; ++a) {
        d[a] = d[a] * inv_length;
        r[a] = df_march_inverse(d[a]);
    }

    float t0 = 0.0f, t1 = 1.0e30f;
    df_i32 count[3] = {bl->nx, bl->ny, bl->nz};
    DF_UNROLL
    for (int a = 0; a < 3; ++a)
        df_march_slab(o[a], d[a], r[a], bl->origin[a], bl->origin[a] + (float)count[a] * bl->size, &t0, &t1);
    /* Depth along the view axis is t * inv_length; nothing nearer than the near plane. */
    t0 = df_maxf(t0, rp->near_plane * df_splat_rcp(inv_length));
    if (!(t0 < t1)) return;

    float jitter = df_uniform(df_key(p->seed, DF_STREAM_MARCH, (df_u32)px, (df_u32)py));
    float light[3] = {0.0f, 0.0f, 0.0f};
    float fire_light[3] = {0.0f, 0.0f, 0.0f};
    float transmittance = 1.0f;      /* of the light: exp(-int sigma_a) */
    float fire_transmittance = 1.0f; /* the same without the soot, for the emission pass */
    float light_depth = 0.0f;        /* int sigma_a */
    float alpha_depth = 0.0f;        /* int (coverage + soot) */
    float soot_depth = 0.0f;         /* int soot */
    float weight_sum = 0.0f, depth_sum = 0.0f, fire_weight_sum = 0.0f, temperature_sum = 0.0f;
    float motion_sum[2] = {0.0f, 0.0f};
    float step = p->step;

    df_i32 k = 0;
    df_i32 kind = DF_BRICK_EMPTY;
    df_i32 past = -1; /* the first sample past the current brick; -1: none yet */
    for (;;) {
        float t = t0 + ((float)k + jitter) * step;
        if (!(t < t1)) break;
        float x[3];
        DF_UNROLL
        for (int a = 0; a < 3; ++a) x[a] = o[a] + t * d[a];
        if (k >= past) {
            /* A new brick: what it holds, and where the ray leaves it. */
            df_i32 b[3];
            DF_UNROLL
            for (int a = 0; a < 3; ++a)
                b[a] = df_clampi(df_splat_floor_i((x[a] - bl->origin[a]) * bl->inv_size), 0, count[a] - 1);
            kind = bricks[(size_t)b[0] + (size_t)bl->nx * ((size_t)b[1] + (size_t)bl->ny * (size_t)b[2])];
            float exit_t = 1.0e30f, enter_t = -1.0e30f;
            DF_UNROLL
            for (int a = 0; a < 3; ++a) {
                float lo = bl->origin[a] + (float)b[a] * bl->size;
                df_march_slab(o[a], d[a], r[a], lo, lo + bl->size, &enter_t, &exit_t);
            }
            past = df_splat_floor_i(df_minf((exit_t - t0) * p->inv_step - jitter, 2.0e9f)) + 1;
            past = past > k ? past : k + 1;
            if (kind == DF_BRICK_EMPTY && p->skip_empty) {
                k = past;
                continue;
            }
        }
        /* Samples this one stands for: 1, or up to the stride in soot alone,
         * never past the brick's far side. */
        df_i32 n = kind == DF_BRICK_SMOKE ? df_clampi(past - k, 1, DF_MARCH_SMOKE_STRIDE) : 1;
        float stretch = (float)n * step;
        float f[5] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
        if (kind & DF_BRICK_FIRE) df_march_sample(fire, &p->fire, DF_MARCH_CHANNELS, x, DF_MC_ABSORPTION, 5, f);
        float s[1] = {0.0f};
        if (kind & DF_BRICK_SMOKE) df_march_sample(soot, &p->soot, 1, x, 0, 1, s);
        float sigma = f[DF_MC_ABSORPTION] + s[0];
        if (sigma == 0.0f && f[1] == 0.0f && f[2] == 0.0f && f[3] == 0.0f && f[4] == 0.0f) {
            k += n; /* nothing here: the sums would each add exactly 0 */
            continue;
        }
        float tau = sigma * stretch;
        float e = df_splat_exp_neg(df_clampf(tau, 0.0f, 87.0f));
        float span = df_march_span(sigma, stretch, tau, e);
        DF_UNROLL
        for (int c = 0; c < 3; ++c)
            light[c] = light[c] + transmittance * (f[DF_MC_LIGHT + c] + s[0] * p->smoke_color[c]) * span;
        if (p->passes) {
            float heat[3] = {0.0f, 0.0f, 0.0f}; /* temperature, motion x and y, each times the coverage */
            if (kind & DF_BRICK_FIRE) df_march_sample(fire, &p->fire, DF_MARCH_CHANNELS, x, DF_MC_TEMPERATURE, 3, heat);
            /* the coverage this sample adds to the alpha, seen through what is in front:
             * fire and soot weigh the depth, the fire alone the temperature */
            float front = df_splat_exp_neg(df_clampf(alpha_depth, 0.0f, 87.0f));
            float fire_seen = front * (f[DF_MC_COVERAGE] * stretch);
            float seen = fire_seen + front * (s[0] * stretch);
            weight_sum = weight_sum + seen;
            depth_sum = depth_sum + seen * (t * inv_length);
            fire_weight_sum = fire_weight_sum + fire_seen;
            temperature_sum = temperature_sum + front * (heat[0] * stretch);
            motion_sum[0] = motion_sum[0] + front * (heat[1] * stretch);
            motion_sum[1] = motion_sum[1] + front * (heat[2] * stretch);
            float fire_tau = f[DF_MC_ABSORPTION] * stretch;
            float fe = df_splat_exp_neg(df_clampf(fire_tau, 0.0f, 87.0f));
            float fire_span = df_march_span(f[DF_MC_ABSORPTION], stretch, fire_tau, fe);
            DF_UNROLL
            for (int c = 0; c < 3; ++c) fire_light[c] = fire_light[c] + fire_transmittance * f[DF_MC_LIGHT + c] * fire_span;
            fire_transmittance = fire_transmittance * fe;
            soot_depth = soot_depth + s[0] * stretch;
        }
        transmittance = transmittance * e;
        light_depth = light_depth + tau;
        alpha_depth = alpha_depth + (f[DF_MC_COVERAGE] + s[0]) * stretch;
        /* Early ray termination: nothing behind shows through the light or the alpha. */
        if (light_depth > p->cutoff_optical_depth && alpha_depth > p->cutoff_optical_depth) break;
        k += n;
    }
    DF_UNROLL
    for (int c = 0; c < 3; ++c) out->rgba[c] = light[c] * p->exposure;
    out->rgba[3] = 1.0f - df_splat_exp_neg(df_clampf(alpha_depth, 0.0f, 87.0f));
    if (p->passes) {
        if (weight_sum > 0.0f) out->depth = depth_sum * df_splat_rcp(weight_sum);
        if (fire_weight_sum > 0.0f) {
            float inv_weight = df_splat_rcp(fire_weight_sum);
            out->temperature = temperature_sum * inv_weight;
            out->motion[0] = motion_sum[0] * inv_weight;
            out->motion[1] = motion_sum[1] * inv_weight;
        }
        DF_UNROLL
        for (int c = 0; c < 3; ++c) out->emission[c] = fire_light[c] * p->exposure;
        out->smoke = 1.0f - df_splat_exp_neg(df_clampf(soot_depth, 0.0f, 87.0f));
    }
}

#endif
