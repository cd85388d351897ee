/* Counter-based random numbers: every draw is a pure function of its key
 * (seed, step, stream, spline, element, draw index), so the serial loop, any
 * number of OpenMP threads and any OpenCL device draw identical numbers. */
#ifndef DF_RNG_H
#define DF_RNG_H
#include "df_common.h"

/* Streams keep the purposes of random numbers apart. */
#define DF_STREAM_DIFFUSION 0x0d1ff0u
#define DF_STREAM_FIRE 0x0f1e0u
#define DF_STREAM_SEPARATION 0x5e9a0u
#define DF_STREAM_SMOKE 0x5e0c0u /* soot puffs: df_key(seed, stream, frame, spline id) (host) */
#define DF_STREAM_JITTER 0x1177e0u /* spacing-scaled jitter, one draw per frame (host) */

/* Chris Wellons' lowbias32: a full-avalanche 32-bit integer hash. */
DF_INLINE df_u32 df_hash(df_u32 x)
{
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

/* Key of one (seed, stream, a, b) combination; chain further values with df_mix. */
DF_INLINE df_u32 df_key(df_u32 seed, df_u32 stream, df_u32 a, df_u32 b)
{
    df_u32 h = df_hash(seed + 0x9e3779b9u);
    h = df_hash(h ^ stream);
    h = df_hash(h ^ a);
    return df_hash(h ^ b);
}

DF_INLINE df_u32 df_mix(df_u32 key, df_u32 value) { return df_hash(key ^ (value * 0x9e3779b9u + 0x632be5abu)); }

/* Uniform in [0, 1) from the top 24 bits. */
DF_INLINE float df_uniform(df_u32 h) { return (float)(h >> 8) * 5.9604644775390625e-8f; }

/* Uniform in (0, 1]: safe to take the logarithm of. */
DF_INLINE float df_uniform_pos(df_u32 h) { return (float)((h >> 8) + 1u) * 5.9604644775390625e-8f; }

#endif
