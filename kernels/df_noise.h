/* LF02's two levels of procedural noise (thesis 3.2 items 5-6), as pure
 * functions of (key, position or flame parameter, time) shared by every backend.
 *
 * Level 1, flow noise: a divergence-free velocity field, the curl of a vector
 * potential of 4D gradient noise (Bridson et al. 2007, "curl noise"), whose
 * pattern is carried up along +Y. Curl fields have no sources or sinks, so the
 * control points it moves neither bunch up nor spread apart.
 *
 * Level 2, turbulence: a displacement in the flame's parametric space (height
 * along the arc, angle around it) summed over octaves of gradient noise whose
 * amplitudes fall as k^(-1/3), which gives Kolmogorov's E(k) ~ k^(-5/3) energy
 * spectrum between the largest and smallest eddy; each octave evolves at its
 * own eddy-turnover rate ~ k^(2/3). Particles read it from a lattice built once
 * per spline and frame (df_turbulence_node / df_turbulence_lookup), which costs
 * a bilinear lookup per particle instead of a sum of octaves.
 *
 * Only +, -, *, /, sqrt, floor and integer hashing: every backend rounds alike. */
#ifndef DF_NOISE_H
#define DF_NOISE_H
#include "df_common.h"
#include "df_rng.h"

/* Streams of the noise keys: df_key(seed, DF_STREAM_FLOW_NOISE, emitter, 0) and
 * df_key(seed, DF_STREAM_TURBULENCE, particle family, 0) are the keys. */
#define DF_STREAM_FLOW_NOISE 0xf10a0u
#define DF_STREAM_TURBULENCE 0x7b0b0u

/* The most octaves level 2 sums (a range of 2^11 between largest and smallest eddy). */
#define DF_TURB_MAX_OCTAVES 12

/* Level 1 controls (keyframable). */
typedef struct {
    float amplitude; /* m/s: RMS of each velocity component */
    float scale;     /* m: size of the swirls (lattice cell of the potential) */
    float speed;     /* m/s: the pattern rises along +Y at this speed and changes over
                        the time it takes to rise one scale; 0 freezes it */
    float pad0;
} df_flow_noise_params;

/* Level 2 controls (keyframable). */
typedef struct {
    float amplitude; /* m: RMS of each displacement component */
    float scale_max; /* m: largest eddy (first octave's lattice cell) */
    float scale_min; /* m: smallest eddy; octaves halve the scale down to it */
    float speed;     /* m/s: speed of the largest eddies; an eddy of size l turns
                        over in (scale_max / speed) (l / scale_max)^(2/3) */
} df_turbulence_params;

/* Measured RMS of one component of the raw fields below (2^20 samples each),
 * so that amplitude is the RMS of the result. */
#define DF_CURL_NOISE_RMS 1.0569f
#define DF_GRAD3_NOISE_RMS 0.3306f

/* floor by truncation and one select: inline on every target (a baseline
 * x86-64 build makes floorf a library call, which blocks vectorizing). The
 * clamp only keeps the int conversion defined: noise coordinates lose their
 * fraction long before (keep position / scale and rate * t below ~1e5 cells,
 * where a float still resolves 1/128 of a cell). */
DF_INLINE float df_noise_floor(float x)
{
    x = df_clampf(x, -1.0e9f, 1.0e9f);
    float t = (float)(df_i32)x;
    return t > x ? t - 1.0f : t;
}

/* The fraction of a turn in [0, 1) that angle theta (radians) is. */
DF_INLINE float df_noise_turns(float theta)
{
    float turns = theta * (1.0f / DF_TWO_PI);
    float f = turns - df_noise_floor(turns);
    return f < 1.0f ? f : 0.0f; /* a tiny negative turn rounds up to 1 */
}

/* Quintic fade 6t^5 - 15t^4 + 10t^3 (C2, so the curl is C1) and its derivative. */
DF_INLINE float df_noise_fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }
DF_INLINE float df_noise_fade_d(float t) { return 30.0f * t * t * (t * (t - 2.0f) + 1.0f); }

/* Hash of one lattice corner; the odd multipliers separate the axes. */
DF_INLINE df_u32 df_noise_corner(df_u32 key, df_i32 i, df_i32 j, df_i32 k, df_i32 l)
{
    return df_hash(key + (df_u32)i * 0x8da6b343u + (df_u32)j * 0xd8163841u + (df_u32)k * 0xcb1ab31fu +
                   (df_u32)l * 0x165667b1u);
}

/* One of the 32 4D gradients (0, +-1, +-1, +-1) and permutations, from 5 bits.
 * Selects only: the zero goes to axis z, the three signs fill the others in order. */
DF_INLINE void df_noise_grad4(df_u32 h, float* g)
{
    df_u32 z = (h >> 3) & 3u;
    float s0 = (h & 1u) ? -1.0f : 1.0f;
    float s1 = (h & 2u) ? -1.0f : 1.0f;
    float s2 = (h & 4u) ? -1.0f : 1.0f;
    g[0] = z == 0u ? 0.0f : s0;
    g[1] = z == 1u ? 0.0f : (z == 0u ? s0 : s1);
    g[2] = z == 2u ? 0.0f : (z < 2u ? s1 : s2);
    g[3] = z == 3u ? 0.0f : s2;
}

/* Three 4D gradient noises (one per potential component) at q and their
 * spatial derivatives: d[3 * c + a] = d psi_c / d q_a for a = x, y, z. */
DF_INLINE void df_noise_potential4(df_u32 key, float qx, float qy, float qz, float qw, float* psi, float* d)
{
    float fl[4];
    fl[0] = df_noise_floor(qx);
    fl[1] = df_noise_floor(qy);
    fl[2] = df_noise_floor(qz);
    fl[3] = df_noise_floor(qw);
    float f[4], w[4], dw[4];
    f[0] = qx - fl[0];
    f[1] = qy - fl[1];
    f[2] = qz - fl[2];
    f[3] = qw - fl[3];
    for (int a = 0; a < 4; ++a) {
        w[a] = df_noise_fade(f[a]);
        dw[a] = df_noise_fade_d(f[a]);
    }
    df_i32 i0 = (df_i32)fl[0], j0 = (df_i32)fl[1], k0 = (df_i32)fl[2], l0 = (df_i32)fl[3];
    for (int c = 0; c < 3; ++c) psi[c] = 0.0f;
    for (int c = 0; c < 9; ++c) d[c] = 0.0f;
    DF_UNROLL
    for (int corner = 0; corner < 16; ++corner) {
        df_i32 b[4];
        b[0] = corner & 1;
        b[1] = (corner >> 1) & 1;
        b[2] = (corner >> 2) & 1;
        b[3] = (corner >> 3) & 1;
        df_u32 h = df_noise_corner(key, i0 + b[0], j0 + b[1], k0 + b[2], l0 + b[3]);
        /* Corner weight W = product of fades, and its spatial derivatives. */
        float wa[4], da[4], off[4];
        for (int a = 0; a < 4; ++a) {
            wa[a] = b[a] ? w[a] : 1.0f - w[a];
            da[a] = b[a] ? dw[a] : -dw[a];
            off[a] = f[a] - (float)b[a];
        }
        float W = wa[0] * wa[1] * wa[2] * wa[3];
        float dW[3];
        dW[0] = da[0] * wa[1] * wa[2] * wa[3];
        dW[1] = wa[0] * da[1] * wa[2] * wa[3];
        dW[2] = wa[0] * wa[1] * da[2] * wa[3];
        for (int c = 0; c < 3; ++c) {
            float g[4];
            df_noise_grad4(h >> (5 * c), g);
            float dot = g[0] * off[0] + g[1] * off[1] + g[2] * off[2] + g[3] * off[3];
            psi[c] = psi[c] + W * dot;
            for (int a = 0; a < 3; ++a) d[3 * c + a] = d[3 * c + a] + (dW[a] * dot + W * g[a]);
        }
    }
}

/* Level 1: flow-noise velocity (m/s) at world position (x, y, z) and time t.
 * Divergence-free in (x, y, z) for every t; zero mean; correlated over ~scale. */
DF_INLINE void df_flow_noise(const df_flow_noise_params* p, df_u32 key, float x, float y, float z, float t,
                             float* v)
{
    float inv = 1.0f / p->scale;
    float travel = p->speed * t;
    float psi[3], d[9];
    df_noise_potential4(key, x * inv, (y - travel) * inv, z * inv, travel * inv, psi, d);
    /* curl psi, in lattice units; a constant factor keeps it divergence-free. */
    float gain = p->amplitude * (1.0f / DF_CURL_NOISE_RMS);
    v[0] = gain * (d[3 * 2 + 1] - d[3 * 1 + 2]);
    v[1] = gain * (d[3 * 0 + 2] - d[3 * 2 + 0]);
    v[2] = gain * (d[3 * 1 + 0] - d[3 * 0 + 1]);
}

/* Dot product with one of the 8 gradients (+-1, +-1, +-1), picked by 3 hash
 * bits that flip the signs: bit operations only, no branches to mispredict. */
DF_INLINE float df_noise_grad3(df_u32 h, float x, float y, float z)
{
    float gx = DF_AS_FLOAT(DF_AS_UINT(x) ^ ((h & 1u) << 31));
    float gy = DF_AS_FLOAT(DF_AS_UINT(y) ^ ((h & 2u) << 30));
    float gz = DF_AS_FLOAT(DF_AS_UINT(z) ^ ((h & 4u) << 29));
    return gx + gy + gz;
}

/* One of three gradient noises at the cell's corners hashed h[0..7]: the
 * component the hash bits from `shift` pick, at offset (x, y, z) in the cell,
 * with fades (a, b, c). A function, not a loop over the components, so a loop
 * that calls it has no loop inside and vectorizes. */
DF_INLINE float df_noise_grad3_trilinear(const df_u32* h, df_u32 shift, float x, float y, float z, float a, float b,
                                         float c)
{
    float n0 = df_noise_grad3(h[0] >> shift, x, y, z), n1 = df_noise_grad3(h[1] >> shift, x - 1.0f, y, z);
    float n2 = df_noise_grad3(h[2] >> shift, x, y - 1.0f, z), n3 = df_noise_grad3(h[3] >> shift, x - 1.0f, y - 1.0f, z);
    float n4 = df_noise_grad3(h[4] >> shift, x, y, z - 1.0f), n5 = df_noise_grad3(h[5] >> shift, x - 1.0f, y, z - 1.0f);
    float n6 = df_noise_grad3(h[6] >> shift, x, y - 1.0f, z - 1.0f);
    float n7 = df_noise_grad3(h[7] >> shift, x - 1.0f, y - 1.0f, z - 1.0f);
    float e0 = n0 + a * (n1 - n0), e1 = n2 + a * (n3 - n2);
    float e2 = n4 + a * (n5 - n4), e3 = n6 + a * (n7 - n6);
    float f0 = e0 + b * (e1 - e0), f1 = e2 + b * (e3 - e2);
    return f0 + c * (f1 - f0);
}

/* Three 3D gradient noises at (u, v, w), periodic in v with period `period` cells. */
DF_INLINE void df_noise_grad3_periodic(df_u32 key, float u, float v, float w, df_i32 period, float* out)
{
    float fu = df_noise_floor(u), fv = df_noise_floor(v), fw = df_noise_floor(w);
    float x = u - fu, y = v - fv, z = w - fw;
    df_i32 i0 = (df_i32)fu, k0 = (df_i32)fw;
    df_i32 j0 = df_clampi((df_i32)fv, 0, period - 1);
    df_i32 j1 = j0 + 1 == period ? 0 : j0 + 1;
    float a = df_noise_fade(x), b = df_noise_fade(y), c = df_noise_fade(z);
    df_u32 h[8];
    h[0] = df_noise_corner(key, i0, j0, k0, 0);
    h[1] = df_noise_corner(key, i0 + 1, j0, k0, 0);
    h[2] = df_noise_corner(key, i0, j1, k0, 0);
    h[3] = df_noise_corner(key, i0 + 1, j1, k0, 0);
    h[4] = df_noise_corner(key, i0, j0, k0 + 1, 0);
    h[5] = df_noise_corner(key, i0 + 1, j0, k0 + 1, 0);
    h[6] = df_noise_corner(key, i0, j1, k0 + 1, 0);
    h[7] = df_noise_corner(key, i0 + 1, j1, k0 + 1, 0);
    out[0] = df_noise_grad3_trilinear(h, 0u, x, y, z, a, b, c);
    out[1] = df_noise_grad3_trilinear(h, 3u, x, y, z, a, b, c);
    out[2] = df_noise_grad3_trilinear(h, 6u, x, y, z, a, b, c);
}

/* Octaves level 2 sums: the scales scale_max / 2^i that are >= scale_min. */
DF_INLINE df_i32 df_turbulence_octaves(const df_turbulence_params* p)
{
    df_i32 n = 1;
    float l = 0.5f * p->scale_max;
    while (n < DF_TURB_MAX_OCTAVES && l >= p->scale_min) {
        n = n + 1;
        l = 0.5f * l;
    }
    return n;
}

/* One octave's raw noise (unit cell = scale) at height s (m), angle theta
 * (radians) and time t, around a flame of unit radius `radius` (m): the angle
 * is cut into round(2 pi radius / scale) cells (at least 1) so eddies are
 * about as wide as they are tall and the field closes around the flame. */
DF_INLINE void df_turbulence_octave(df_u32 key, float scale, float rate, float radius, float s, float theta, float t,
                                    float* out)
{
    df_i32 period = df_clampi((df_i32)(DF_TWO_PI * radius / scale + 0.5f), 1, 1 << 20);
    df_noise_grad3_periodic(key, s / scale, df_noise_turns(theta) * (float)period, rate * t, period, out);
}

/* From one octave to the next: the weight's energy is counted, the scale
 * halves, the turnover rate grows by 2^(2/3) and the weight falls by
 * 2^(-1/3). Every sum of octaves walks them with this. */
DF_INLINE void df_turbulence_next_octave(float* scale, float* rate, float* weight, float* energy)
{
    *energy = *energy + *weight * *weight;
    *scale = 0.5f * *scale;
    *rate = *rate * 1.587401052f;     /* 2^(2/3) */
    *weight = *weight * 0.793700526f; /* 2^(-1/3) */
}

/* Level 2: displacement (m) in parametric space at height s along the arc (m),
 * angle theta (radians) and time t (s): out = (along the arc, around it, radial).
 * Octave i has scale scale_max / 2^i, amplitude ~ 2^(-i/3) ~ k^(-1/3) and
 * turnover rate ~ 2^(2i/3) ~ k^(2/3) (Kolmogorov 1941). */
DF_INLINE void df_turbulence(const df_turbulence_params* p, df_u32 key, float radius, float s, float theta, float t,
                             float* out)
{
    df_i32 octaves = df_turbulence_octaves(p);
    float scale = p->scale_max;
    float rate = p->speed / p->scale_max;
    float weight = 1.0f, energy = 0.0f;
    out[0] = 0.0f;
    out[1] = 0.0f;
    out[2] = 0.0f;
    for (df_i32 i = 0; i < octaves; ++i) {
        float n[3];
        df_turbulence_octave(df_mix(key, (df_u32)i), scale, rate, radius, s, theta, t, n);
        out[0] = out[0] + weight * n[0];
        out[1] = out[1] + weight * n[1];
        out[2] = out[2] + weight * n[2];
        df_turbulence_next_octave(&scale, &rate, &weight, &energy);
    }
    float gain = p->amplitude / (DF_GRAD3_NOISE_RMS * DF_SQRT(energy));
    out[0] = gain * out[0];
    out[1] = gain * out[1];
    out[2] = gain * out[2];
}

/* The per-spline lattice particles read level 2 from: `heights` rows of
 * `angles` + 1 nodes, 3 floats each; node (i, j) is at height i * spacing and
 * angle j * 2 pi / angles, stored at 3 * (i * (angles + 1) + j). Column
 * `angles` repeats column 0, so a lookup reads two neighbouring nodes without
 * wrapping. Nodes are half the smallest eddy apart, so bilinear lookups keep
 * the spectrum up to about the smallest eddy. */
DF_INLINE float df_turbulence_spacing(const df_turbulence_params* p) { return 0.5f * p->scale_min; }
/* Most nodes of one lattice: a longer or wider flame gets a wider spacing. */
#define DF_TURB_MAX_NODES 65536
DF_INLINE df_i32 df_turbulence_heights(float length, float spacing) { return (df_i32)(length / spacing) + 2; }
DF_INLINE df_i32 df_turbulence_angles(float radius, float spacing)
{
    return df_clampi((df_i32)(DF_TWO_PI * radius / spacing) + 1, 4, 4096);
}
DF_INLINE df_u32 df_turbulence_lattice_floats(df_i32 heights, df_i32 angles)
{
    return 3u * (df_u32)heights * (df_u32)(angles + 1);
}

/* Node (i, j) of the lattice, j in [0, angles]: the field itself at that
 * height and angle (column `angles` is column 0 again, to the bit). */
DF_INLINE void df_turbulence_node(const df_turbulence_params* p, df_u32 key, float radius, float spacing,
                                  df_i32 angles, df_i32 i, df_i32 j, float t, float* out)
{
    df_i32 column = j == angles ? 0 : j;
    df_turbulence(p, key, radius, (float)i * spacing, (float)column * (DF_TWO_PI / (float)angles), t, out);
}

/* The lattice cell a lookup at height s (clamped to the lattice) and angle
 * theta (periodic) blends. Returns the offset, from the lattice's first float,
 * of node (i0, j0); node (i0, j0 + 1) follows it, so those six floats are the
 * cell's lower edge, and the six that start df_turbulence_row_above(angles)
 * floats later are its upper edge. a and b get the weights along and around.
 * u and v are >= 0, so truncation is their floor. */
DF_INLINE df_i32 df_turbulence_cell(df_i32 heights, df_i32 angles, float spacing, float s, float theta, float* a,
                                    float* b)
{
    float u = df_clampf(s * (1.0f / spacing), 0.0f, (float)(heights - 1));
    float v = df_noise_turns(theta) * (float)angles;
    df_i32 i0 = df_clampi((df_i32)u, 0, heights - 2);
    df_i32 j0 = df_clampi((df_i32)v, 0, angles - 1);
    *a = u - (float)i0;
    *b = v - (float)j0;
    return 3 * (i0 * (angles + 1) + j0);
}
DF_INLINE df_i32 df_turbulence_row_above(df_i32 angles) { return 3 * (angles + 1); }

/* The bilinear blend of a cell: lo and hi are the six floats of its lower and
 * upper edge (df_turbulence_cell). It reads nothing else, so a backend may
 * fetch the edges its own way. */
DF_INLINE void df_turbulence_blend(const float* lo, const float* hi, float a, float b, float* out)
{
    DF_UNROLL
    for (int c = 0; c < 3; ++c) {
        float l = lo[c] + b * (lo[3 + c] - lo[c]);
        float h = hi[c] + b * (hi[3 + c] - hi[c]);
        out[c] = l + a * (h - l);
    }
}

/* Bilinear lookup of a lattice at height s and angle theta. */
DF_INLINE void df_turbulence_lookup(DF_GLOBAL_CONST float* lattice, df_i32 heights, df_i32 angles, float spacing,
                                    float s, float theta, float* out)
{
    float a, b;
    df_i32 r0 = df_turbulence_cell(heights, angles, spacing, s, theta, &a, &b);
    df_i32 r1 = r0 + df_turbulence_row_above(angles);
    float lo[6], hi[6];
    DF_UNROLL
    for (int k = 0; k < 6; ++k) {
        lo[k] = lattice[r0 + k];
        hi[k] = lattice[r1 + k];
    }
    df_turbulence_blend(lo, hi, a, b, out);
}

#endif
