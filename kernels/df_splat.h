/* Particle splatting (thesis 4.8): the per-particle and per-pixel loop bodies
 * shared by every backend. A particle is a camera-facing soft disc; fire is
 * emissive, so discs add (order-independent) and alpha accumulates coverage.
 *
 * Determinism: each particle's contribution to a pixel is quantized once to
 * unsigned fixed point and added as an integer, so serial loops, per-thread
 * buffers merged in any order and device atomics give bit-identical sums.
 * The code uses only +, -, *, conversions, selects and bit casts (no
 * division, sqrt, floor or library exp), which round identically on the host
 * and on any OpenCL device when contraction is off.
 *
 * Use: df_splat_prepare once per particle; where it returns 1, for every pixel
 * in [x0, x1] x [y0, y1] add df_splat_weight's four increments to that pixel's
 * df_u32 RGBA accumulator (wrap-free, see DF_SPLAT_SCALE); then
 * df_splat_finish turns each pixel's sums into the scene-linear float RGBA of
 * core/render/image.h. */
#ifndef DF_SPLAT_H
#define DF_SPLAT_H
#include "df_render.h"

/* Fixed point: one unit of accumulated value is DF_SPLAT_SCALE counts. Every
 * single contribution is clamped to [0, 1] before quantization, i.e. at most
 * DF_SPLAT_SCALE counts, so a pixel channel can take 2^32 / 4096 = 1,048,576
 * full-strength contributions before it wraps. Realistic worst cases stay
 * below ~10^4 (the sum is the projected particle area per pixel, independent
 * of distance); the PNG's display curve is saturated at a sum of ~17/exposure. */
#define DF_SPLAT_SCALE 4096.0f
#define DF_SPLAT_INV_SCALE 0.000244140625f /* 1 / 4096, exact */

/* Beyond this depth a particle covers nothing (keeps the reciprocal in range). */
#define DF_SPLAT_FAR 1.0e30f

/* One particle, prepared for its pixels. Screen coordinates are in pixels
 * from the top-left corner, x right, y down; pixel (i, j) has its centre at
 * (i + 0.5, j + 0.5). */
typedef struct {
    float sx, sy;        /* centre of the disc */
    float radius;        /* footprint radius r, px (clamped) */
    float inv_radius2;   /* 1 / r^2 */
    float peak[4];       /* RGBA increments at the centre, in counts (value * DF_SPLAT_SCALE), premultiplied */
    df_i32 x0, y0, x1, y1; /* inclusive pixel bounds, inside the image */
    /* Motion blur: over the shutter the disc's centre moves from (sx, sy) by
     * (mx, my) px, so the disc becomes a streak; inv_motion2 = 1 / |m|^2.
     * A still disc has streak 0 and mx = my = inv_motion2 = 0. */
    float mx, my;
    float inv_motion2;
    df_i32 streak;
} df_splat_particle;

/* Blackbody-like ramp keys at t = 0, 1/4, 1/2, 3/4, 1: deep red, red-orange,
 * orange, yellow-orange, pale yellow (dense cores add up to white). Red is 1 throughout, so the ramp changes hue
 * only and all brightness change with temperature comes from darkening. */
DF_CONSTANT float df_splat_ramp_keys[15] = {
    1.0f, 0.04f, 0.0f,
    1.0f, 0.12f, 0.005f,
    1.0f, 0.24f, 0.02f,
    1.0f, 0.40f, 0.05f,
    1.0f, 0.60f, 0.16f,
};

/* 1 / x for x in [1e-30, 1e30]: a bit-trick guess and three Newton steps
 * (relative error ~1e-7, identical everywhere, unlike OpenCL's divide). */
DF_INLINE float df_splat_rcp(float x)
{
    float r = DF_AS_FLOAT(0x7ef311c3u - DF_AS_UINT(x));
    r = r * (2.0f - x * r);
    r = r * (2.0f - x * r);
    r = r * (2.0f - x * r);
    return r;
}

/* 1 / sqrt(x) for x in [1e-30, 1e30]: a bit-trick guess and three Newton steps. */
DF_INLINE float df_splat_rsqrt(float x)
{
    float y = DF_AS_FLOAT(0x5f3759dfu - (DF_AS_UINT(x) >> 1));
    float h = 0.5f * x;
    y = y * (1.5f - h * y * y);
    y = y * (1.5f - h * y * y);
    y = y * (1.5f - h * y * y);
    return y;
}

/* floor(v) as an integer for |v| < 2^31: truncate, then step down where
 * truncation went up (negative non-integers). Plain x86-64 builds turn floorf
 * into a library call; this stays inline and vectorizable. */
DF_INLINE df_i32 df_splat_floor_i(float v)
{
    df_i32 i = (df_i32)v;
    return (float)i > v ? i - 1 : i;
}

/* exp(-x) for x in [0, 87] (Cephes expf: Cody-Waite reduction by ln 2, then a
 * degree-6 polynomial; the power of two is built from its bits). */
DF_INLINE float df_splat_exp_neg(float x)
{
    float v = -x;
    df_i32 ki = df_splat_floor_i(v * 1.44269504088896341f + 0.5f);
    float k = (float)ki;
    float r = v - k * 0.693359375f;
    r = r - k * -2.12194440e-4f;
    float z = r * r;
    float p = ((((( 1.9875691500e-4f * r + 1.3981999507e-3f) * r + 8.3334519073e-3f) * r
              + 4.1665795894e-2f) * r + 1.6666665459e-1f) * r + 5.0000001201e-1f) * z;
    p = (p + r) + 1.0f;
    df_u32 bits = ((df_u32)(ki + 127)) << 23;
    return p * DF_AS_FLOAT(bits);
}

/* The soft tone curve 1 - exp(-x): linear near 0, approaches 1 without
 * clipping. NaN and negative inputs give 0. Alpha's coverage curve, and the
 * PNG's display transform of each colour channel. */
DF_INLINE float df_splat_tone(float x)
{
    return 1.0f - df_splat_exp_neg(df_clampf(x, 0.0f, 87.0f));
}

/* Colour of temperature fraction t in [0, 1] (linear light). */
DF_INLINE void df_splat_ramp(float t, float* r, float* g, float* b)
{
    float s = t * 4.0f;
    df_i32 i = df_clampi((df_i32)s, 0, 3);
    float f = s - (float)i;
    DF_CONSTANT float* k = df_splat_ramp_keys + i * 3;
    *r = k[0] + (k[3] - k[0]) * f;
    *g = k[1] + (k[4] - k[1]) * f;
    *b = k[2] + (k[5] - k[2]) * f;
}

/* Blackbody colour of temperature fraction t in [0, 1]: the table's
 * chromaticity interpolated linearly, its intensity exponentially. Each
 * component lies in [0, 1]. */
DF_INLINE void df_splat_blackbody(float t, const df_render_params* p, float* r, float* g, float* b)
{
    float s = t * (float)(DF_BLACKBODY_SIZE - 1);
    df_i32 i = df_clampi((df_i32)s, 0, DF_BLACKBODY_SIZE - 2);
    float f = s - (float)i;
    const float* k = p->blackbody + i * 4;
    float e = df_splat_exp_neg(k[3] + (k[7] - k[3]) * f);
    *r = (k[0] + (k[4] - k[0]) * f) * e;
    *g = (k[1] + (k[5] - k[1]) * f) * e;
    *b = (k[2] + (k[6] - k[2]) * f) * e;
}

/* The emitted colour of a particle at this temperature: the ramp's or the
 * blackbody table's, each component in [0, 1], and the darkening factor in
 * [0, 1] it is scaled by (returned; 1 for blackbody, whose table holds its
 * own Planck darkening). The PLY's red green blue are colour * darkening. */
DF_INLINE float df_splat_color(float temperature, const df_render_params* p, float* r, float* g, float* b)
{
    float t = df_clampf((temperature - p->ambient_temperature) * p->inv_temperature_range + p->temperature_bias,
                        0.0f, 1.0f);
    if (p->color_mode == DF_COLOR_BLACKBODY) {
        df_splat_blackbody(t, p, r, g, b);
        return 1.0f;
    }
    df_splat_ramp(t, r, g, b);
    return p->darkening ? t : 1.0f;
}

/* Shades a particle whose disc is centred at (sx, sy) px, inv_z = 1 / its
 * depth, and moves by (mx, my) px over the shutter (0, 0: still). Returns 0
 * (and leaves *s undefined) when it contributes nothing: off-screen, or so
 * transparent that every increment rounds to 0.
 *
 * A moving disc is drawn as the streak its centre sweeps: the disc's falloff
 * of the distance to the segment (a capsule), its peak lowered so that it
 * keeps the disc's energy. The disc's falloff integrates to pi r^2 / 3, the
 * capsule's to pi r^2 / 3 + |m| 16 r / 15. */
DF_INLINE df_i32 df_splat_shade(float sx, float sy, float inv_z, float mx, float my, float temperature, float age,
                                const df_render_params* p, df_splat_particle* s)
{
    const df_camera* c = &p->camera;
    float width = (float)c->width;
    float height = (float)c->height;
    float true_radius = p->radius_scale_px * inv_z;
    float r = df_clampf(true_radius, p->min_radius_px, p->max_radius_px);
    float lo_x = df_minf(sx, sx + mx), hi_x = df_maxf(sx, sx + mx);
    float lo_y = df_minf(sy, sy + my), hi_y = df_maxf(sy, sy + my);
    if (!(hi_x + r > 0.0f) || !(lo_x - r < width) || !(hi_y + r > 0.0f) || !(lo_y - r < height)) return 0;

    /* Below a hundredth of a pixel a streak is a disc. */
    float motion2 = mx * mx + my * my;
    df_i32 streak = motion2 > 1.0e-4f;
    /* 16 / (5 pi): the capsule's extra energy per pixel of motion over the disc's per pixel of radius. */
    float keep = streak ? df_splat_rcp(1.0f + 1.01859164f * (motion2 * df_splat_rsqrt(motion2)) * df_splat_rcp(r))
                        : 1.0f;

    /* A disc widened to the minimum radius keeps the energy of its true size,
     * so distant particles fade instead of growing; a disc capped at the
     * maximum radius keeps full brightness. */
    float k = true_radius * p->inv_min_radius_px;
    float amplitude = df_minf(k * k, 1.0f);

    float cr, cg, cb;
    float dark = df_splat_color(temperature, p, &cr, &cg, &cb);
    float alpha = p->alpha_by_age ? df_clampf(1.0f - age * p->inv_max_age, 0.0f, 1.0f) : 1.0f;
    float coverage = df_clampf(alpha * amplitude, 0.0f, 1.0f);
    float a = coverage * DF_SPLAT_SCALE * keep;
    /* Colour never exceeds alpha here, so alpha < 0.5 counts means every
     * increment of every pixel rounds to 0: skipping changes nothing. */
    if (!(a >= 0.5f)) return 0;
    float e = a * dark;
    s->peak[0] = df_clampf(cr * e, 0.0f, DF_SPLAT_SCALE);
    s->peak[1] = df_clampf(cg * e, 0.0f, DF_SPLAT_SCALE);
    s->peak[2] = df_clampf(cb * e, 0.0f, DF_SPLAT_SCALE);
    s->peak[3] = a;

    s->sx = sx;
    s->sy = sy;
    s->radius = r;
    s->inv_radius2 = df_splat_rcp(r * r);
    s->streak = streak;
    s->mx = streak ? mx : 0.0f;
    s->my = streak ? my : 0.0f;
    s->inv_motion2 = streak ? df_splat_rcp(motion2) : 0.0f;
    /* Pixel i can be covered only if |i + 0.5 - sx| < r. A streak's far end
     * may lie anywhere: the bounds are taken to +-1e6 px first (beyond any
     * image, so the clamped pixel bounds stay as they are), which keeps the
     * conversions to integers in range. */
    s->x0 = df_clampi(df_splat_floor_i(df_clampf(lo_x - r - 0.5f, -1.0e6f, 1.0e6f)) + 1, 0, c->width - 1);
    s->x1 = df_clampi(df_splat_floor_i(df_clampf(hi_x + r - 0.5f, -1.0e6f, 1.0e6f)), 0, c->width - 1);
    s->y0 = df_clampi(df_splat_floor_i(df_clampf(lo_y - r - 0.5f, -1.0e6f, 1.0e6f)) + 1, 0, c->height - 1);
    s->y1 = df_clampi(df_splat_floor_i(df_clampf(hi_y + r - 0.5f, -1.0e6f, 1.0e6f)), 0, c->height - 1);
    return s->x0 <= s->x1 && s->y0 <= s->y1;
}

/* Screen position (px) and depth along the view axis of a world point.
 * Returns 0 for a non-finite point or one outside [near plane,
 * DF_SPLAT_FAR]. */
DF_INLINE df_i32 df_splat_project(float x, float y, float z, const df_render_params* p, float* sx, float* sy,
                                  float* depth)
{
    const df_camera* c = &p->camera;
    float vx = x - c->position[0];
    float vy = y - c->position[1];
    float vz = z - c->position[2];
    float xc = vx * c->right[0] + vy * c->right[1] + vz * c->right[2];
    float yc = vx * c->up[0] + vy * c->up[1] + vz * c->up[2];
    float zc = vx * c->forward[0] + vy * c->forward[1] + vz * c->forward[2];
    float sum = xc + yc + zc;
    if (!((sum - sum) == 0.0f)) return 0; /* NaN or Inf somewhere */
    if (!(zc >= p->near_plane) || zc > DF_SPLAT_FAR) return 0;
    float inv_z = df_splat_rcp(zc);
    *sx = (float)c->width * 0.5f + (c->focal_px * xc) * inv_z;
    *sy = (float)c->height * 0.5f - (c->focal_px * yc) * inv_z;
    *depth = zc;
    return 1;
}

/* Projects and shades one still particle (df_splat_shade). Returns 0 when it
 * contributes nothing: non-finite position, nearer than the near plane,
 * off-screen, or too transparent. */
DF_INLINE df_i32 df_splat_prepare(float x, float y, float z, float temperature, float age,
                                  const df_render_params* p, df_splat_particle* s)
{
    const df_camera* c = &p->camera;
    if (c->width <= 0 || c->height <= 0) return 0;
    float sx, sy, zc;
    if (!df_splat_project(x, y, z, p, &sx, &sy, &zc)) return 0;
    return df_splat_shade(sx, sy, df_splat_rcp(zc), 0.0f, 0.0f, temperature, age, p, s);
}

/* The same for a particle moving at v (m/s): with the shutter open
 * (p->shutter_close > p->shutter_open), its disc at the shutter's opening,
 * streaked to where v takes it by the closing, sized at its depth at the
 * frame's instant. Where either end leaves the view volume it is drawn still. */
DF_INLINE df_i32 df_splat_prepare_moving(float x, float y, float z, float temperature, float age, float vx, float vy,
                                         float vz, const df_render_params* p, df_splat_particle* s)
{
    if (!(p->shutter_close > p->shutter_open)) return df_splat_prepare(x, y, z, temperature, age, p, s);
    const df_camera* c = &p->camera;
    if (c->width <= 0 || c->height <= 0) return 0;
    float t0 = p->shutter_open, t1 = p->shutter_close;
    float sx = 0.0f, sy = 0.0f, zc = 0.0f, ax = 0.0f, ay = 0.0f, az = 0.0f, bx = 0.0f, by = 0.0f, bz = 0.0f;
    if (!df_splat_project(x, y, z, p, &sx, &sy, &zc)) return 0;
    if (!df_splat_project(x + vx * t0, y + vy * t0, z + vz * t0, p, &ax, &ay, &az) ||
        !df_splat_project(x + vx * t1, y + vy * t1, z + vz * t1, p, &bx, &by, &bz))
        return df_splat_shade(sx, sy, df_splat_rcp(zc), 0.0f, 0.0f, temperature, age, p, s);
    return df_splat_shade(ax, ay, df_splat_rcp(zc), bx - ax, by - ay, temperature, age, p, s);
}

/* Falloff at pixel (px, py): (1 - d^2/r^2)^2 inside the disc, 0 outside. Its
 * integral over the disc is pi r^2 / 3. */
DF_INLINE float df_splat_falloff(df_i32 px, df_i32 py, const df_splat_particle* s)
{
    float dx = ((float)px + 0.5f) - s->sx;
    float dy = ((float)py + 0.5f) - s->sy;
    float u = df_maxf(1.0f - (dx * dx + dy * dy) * s->inv_radius2, 0.0f);
    return u * u;
}

/* The same for a streak: the falloff of the distance to the segment its
 * centre sweeps. */
DF_INLINE float df_splat_streak_falloff(df_i32 px, df_i32 py, const df_splat_particle* s)
{
    float dx = ((float)px + 0.5f) - s->sx;
    float dy = ((float)py + 0.5f) - s->sy;
    float t = df_clampf((dx * s->mx + dy * s->my) * s->inv_motion2, 0.0f, 1.0f);
    dx = dx - t * s->mx;
    dy = dy - t * s->my;
    float u = df_maxf(1.0f - (dx * dx + dy * dy) * s->inv_radius2, 0.0f);
    return u * u;
}

/* Either falloff, as the particle is still or streaked. */
DF_INLINE float df_splat_any_falloff(df_i32 px, df_i32 py, const df_splat_particle* s)
{
    return s->streak ? df_splat_streak_falloff(px, py, s) : df_splat_falloff(px, py, s);
}

/* The fixed-point RGBA increments of a falloff w in [0, 1] of a prepared
 * particle, each at most DF_SPLAT_SCALE. Returns 1 where w > 0. */
DF_INLINE df_i32 df_splat_increments(float w, const df_splat_particle* s, df_u32* increment)
{
    /* Values lie in [0.5, DF_SPLAT_SCALE + 0.5]: the signed conversion is exact
     * and, unlike float -> unsigned, a single vectorizable instruction. */
    increment[0] = (df_u32)(df_i32)(w * s->peak[0] + 0.5f);
    increment[1] = (df_u32)(df_i32)(w * s->peak[1] + 0.5f);
    increment[2] = (df_u32)(df_i32)(w * s->peak[2] + 0.5f);
    increment[3] = (df_u32)(df_i32)(w * s->peak[3] + 0.5f);
    return w > 0.0f;
}

/* The increments of a still particle at pixel (px, py); 1 inside its disc. */
DF_INLINE df_i32 df_splat_weight(df_i32 px, df_i32 py, const df_splat_particle* s, df_u32* increment)
{
    return df_splat_increments(df_splat_falloff(px, py, s), s, increment);
}

/* The increments of a still or streaked particle at pixel (px, py). */
DF_INLINE df_i32 df_splat_weight_any(df_i32 px, df_i32 py, const df_splat_particle* s, df_u32* increment)
{
    return df_splat_increments(df_splat_any_falloff(px, py, s), s, increment);
}

/* Passes (render.passes, docs/rendering.md "Passes"): per pixel
 * DF_PASS_CHANNELS 64-bit sums, each the pixel's alpha increment times the
 * particle's quantized value. The pass sum over the alpha sum is then exactly
 * the coverage-weighted mean of the quantized values, whatever the order of
 * additions; signed values add as two's complement. Only splats that ask for
 * passes pay for them. */
#define DF_PASS_CHANNELS 4               /* depth, temperature, motion x, motion y */
#define DF_PASS_DEPTH_SCALE 1024.0f      /* counts per metre */
#define DF_PASS_TEMPERATURE_SCALE 64.0f  /* counts per kelvin */
#define DF_PASS_MOTION_SCALE 256.0f      /* counts per pixel */
/* |quantized value| <= 2^30, so an increment (<= 2^12 * 2^30) times 2^21
 * contributions to one pixel stays inside a signed 64-bit sum. */
#define DF_PASS_LIMIT 1073741824.0f

#ifdef DF_OPENCL
typedef ulong df_splat_u64;
typedef long df_splat_i64;
#else
typedef uint64_t df_splat_u64;
typedef int64_t df_splat_i64;
#endif

/* A particle's quantized pass values, in DF_PASS_CHANNELS order. */
typedef struct {
    df_i32 q[DF_PASS_CHANNELS];
} df_splat_pass;

/* round(v * scale), clamped to +-DF_PASS_LIMIT (NaN gives -DF_PASS_LIMIT). */
DF_INLINE df_i32 df_splat_quantize(float v, float scale)
{
    return df_splat_floor_i(df_clampf(v * scale, -DF_PASS_LIMIT, DF_PASS_LIMIT) + 0.5f);
}

/* The pass values of a particle df_splat_prepare accepted: its depth, its
 * temperature (K) and its screen motion over frame_time seconds at velocity
 * v (m/s), in pixels with +x right and +y up; 0 where the moved point leaves
 * the view volume or v is not finite. */
DF_INLINE void df_splat_prepare_pass(float x, float y, float z, float temperature, float vx, float vy, float vz,
                                     float frame_time, const df_render_params* p, df_splat_pass* out)
{
    float sx0 = 0.0f, sy0 = 0.0f, z0 = 0.0f, sx1 = 0.0f, sy1 = 0.0f, z1 = 0.0f;
    df_splat_project(x, y, z, p, &sx0, &sy0, &z0);
    df_i32 moved =
        df_splat_project(x + vx * frame_time, y + vy * frame_time, z + vz * frame_time, p, &sx1, &sy1, &z1);
    out->q[0] = df_splat_quantize(z0, DF_PASS_DEPTH_SCALE);
    out->q[1] = df_splat_quantize(temperature, DF_PASS_TEMPERATURE_SCALE);
    out->q[2] = moved ? df_splat_quantize(sx1 - sx0, DF_PASS_MOTION_SCALE) : 0;
    out->q[3] = moved ? df_splat_quantize(sy0 - sy1, DF_PASS_MOTION_SCALE) : 0;
}

/* The pass sums' increments at a pixel whose alpha increment is alpha. */
DF_INLINE void df_splat_pass_increments(df_u32 alpha, const df_splat_pass* pass, df_splat_u64* increment)
{
    df_splat_i64 a = (df_splat_i64)alpha;
    increment[0] = (df_splat_u64)(a * (df_splat_i64)pass->q[0]);
    increment[1] = (df_splat_u64)(a * (df_splat_i64)pass->q[1]);
    increment[2] = (df_splat_u64)(a * (df_splat_i64)pass->q[2]);
    increment[3] = (df_splat_u64)(a * (df_splat_i64)pass->q[3]);
}

/* One pixel's accumulated counts -> scene-linear, premultiplied float RGBA:
 * colour exposure * sum (linear light, may exceed 1), alpha 1 - exp(-sum)
 * (coverage adds like optical depth, in [0, 1]). Zero sums give exactly 0.
 * The display transform (df_splat_tone per colour channel) is the PNG's
 * alone (core/render/display.h), so a PNG keeps the bits of the old
 * tone-mapped image: it tones exactly this product. */
DF_INLINE void df_splat_finish(df_u32 r, df_u32 g, df_u32 b, df_u32 a, const df_render_params* p, float* rgba)
{
    float gain = p->exposure * DF_SPLAT_INV_SCALE;
    rgba[0] = (float)r * gain;
    rgba[1] = (float)g * gain;
    rgba[2] = (float)b * gain;
    rgba[3] = df_splat_tone((float)a * DF_SPLAT_INV_SCALE);
}

#endif
