/* Particle splatting (thesis 4.8) with the shared bodies of df_splat.h:
 * integer (fixed-point) accumulation, so any order of additions gives the
 * same image as the serial reference, bit for bit.
 *
 * Two ways to accumulate:
 *  - df_splat_particles: one work-item per particle, global atomic adds. Right
 *    for GPUs; on CPU devices every atomic is a locked instruction, ~5x the
 *    cost of the whole serial splat.
 *  - tiles (CPU devices): the image is cut into DF_SPLAT_TILE^2-pixel tiles;
 *    each particle is binned into the tiles its disc touches (ordered, per
 *    block of DF_SPLAT_BLOCK particles, no atomics), then one work-item per
 *    tile adds its particles with plain additions, as the serial loop does. */
#include "df_splat.h"

#ifndef DF_SPLAT_TILE
#define DF_SPLAT_TILE 32
#endif
#ifndef DF_SPLAT_BLOCK
#define DF_SPLAT_BLOCK 4096
#endif
/* Tile range of a particle that covers nothing. */
#define DF_SPLAT_NO_TILES 0xffffffffu

/* One work-item per particle: adds its disc's (or streak's, with motion
 * blur) increments to the per-pixel RGBA counters (width * height * 4 uints,
 * cleared by the host). Every kernel takes the velocity columns; without
 * motion blur (params.shutter_close <= params.shutter_open) they are not used. */
__kernel void df_splat_particles(__global const float* x, __global const float* y, __global const float* z,
                                 __global const float* temperature, __global const float* age,
                                 __global const float* vx, __global const float* vy, __global const float* vz,
                                 const uint count, const df_render_params params, __global uint* sums)
{
    const uint i = get_global_id(0);
    if (i >= count) return;
    df_splat_particle s;
    if (!df_splat_prepare_moving(x[i], y[i], z[i], temperature[i], age[i], vx[i], vy[i], vz[i], &params, &s)) return;
    const uint width = (uint)params.camera.width;
    for (df_i32 py = s.y0; py <= s.y1; ++py) {
        for (df_i32 px = s.x0; px <= s.x1; ++px) {
            df_u32 inc[4];
            if (!df_splat_weight_any(px, py, &s, inc)) continue;
            __global uint* sum = sums + ((uint)py * width + (uint)px) * 4u;
            if (inc[0]) atomic_add(sum + 0, inc[0]);
            if (inc[1]) atomic_add(sum + 1, inc[1]);
            if (inc[2]) atomic_add(sum + 2, inc[2]);
            if (inc[3]) atomic_add(sum + 3, inc[3]);
        }
    }
}

/* Tiles, pass 1 (one work-item per particle): the tile rectangle its disc
 * touches, packed as (tx0 | tx1 << 16, ty0 | ty1 << 16). */
__kernel void df_splat_tile_ranges(__global const float* x, __global const float* y, __global const float* z,
                                   __global const float* temperature, __global const float* age,
                                   __global const float* vx, __global const float* vy, __global const float* vz,
                                   const uint count, const df_render_params params, __global uint2* range)
{
    const uint i = get_global_id(0);
    if (i >= count) return;
    df_splat_particle s;
    const df_i32 visible = df_splat_prepare_moving(x[i], y[i], z[i], temperature[i], age[i], vx[i], vy[i], vz[i], &params, &s);
    uint2 r = (uint2)(DF_SPLAT_NO_TILES, DF_SPLAT_NO_TILES);
    if (visible) {
        r.x = (uint)(s.x0 / DF_SPLAT_TILE) | ((uint)(s.x1 / DF_SPLAT_TILE) << 16);
        r.y = (uint)(s.y0 / DF_SPLAT_TILE) | ((uint)(s.y1 / DF_SPLAT_TILE) << 16);
    }
    range[i] = r;
}

/* Tiles, pass 2 (one work-item per block of particles): how many of the
 * block's particles touch each tile, stored tile-major at count[tile * blocks
 * + block], so that the exclusive scan of count orders every tile's list by
 * block, and within a block by particle. */
__kernel void df_splat_tile_count(__global const uint2* range, const uint count, const uint blocks,
                                  const uint tiles_x, __global uint* tile_count)
{
    const uint block = get_global_id(0);
    if (block >= blocks) return;
    const uint end = min((block + 1u) * DF_SPLAT_BLOCK, count);
    for (uint i = block * DF_SPLAT_BLOCK; i < end; ++i) {
        const uint2 r = range[i];
        if (r.x == DF_SPLAT_NO_TILES) continue;
        for (uint ty = r.y & 0xffffu; ty <= (r.y >> 16); ++ty)
            for (uint tx = r.x & 0xffffu; tx <= (r.x >> 16); ++tx) tile_count[(ty * tiles_x + tx) * blocks + block] += 1u;
    }
}

/* Tiles, pass 3 (one work-item per block): writes each particle's index into
 * the lists of its tiles; cursor starts as the scanned counts. */
__kernel void df_splat_tile_fill(__global const uint2* range, const uint count, const uint blocks,
                                 const uint tiles_x, __global uint* cursor, __global uint* list)
{
    const uint block = get_global_id(0);
    if (block >= blocks) return;
    const uint end = min((block + 1u) * DF_SPLAT_BLOCK, count);
    for (uint i = block * DF_SPLAT_BLOCK; i < end; ++i) {
        const uint2 r = range[i];
        if (r.x == DF_SPLAT_NO_TILES) continue;
        for (uint ty = r.y & 0xffffu; ty <= (r.y >> 16); ++ty)
            for (uint tx = r.x & 0xffffu; tx <= (r.x >> 16); ++tx) {
                __global uint* c = cursor + (ty * tiles_x + tx) * blocks + block;
                list[*c] = i;
                *c += 1u;
            }
    }
}

/* Tiles, pass 4 (one work-item per tile): adds the tile's particles, in
 * order, to the counters of the tile's pixels. Only this work-item touches
 * them, so plain additions suffice. first[t] = offset of tile t's list (the
 * scan of pass 2 at index t * blocks); the list ends where tile t + 1's starts. */
__kernel void df_splat_tiles(__global const float* x, __global const float* y, __global const float* z,
                             __global const float* temperature, __global const float* age,
                             __global const float* vx, __global const float* vy, __global const float* vz,
                             const df_render_params params, __global const uint* offset, const uint blocks,
                             const uint tiles_x, const uint tiles, __global const uint* list, __global uint* sums)
{
    const uint tile = get_global_id(0);
    if (tile >= tiles) return;
    const df_i32 tx0 = (df_i32)((tile % tiles_x) * DF_SPLAT_TILE);
    const df_i32 ty0 = (df_i32)((tile / tiles_x) * DF_SPLAT_TILE);
    const uint width = (uint)params.camera.width;
    const uint begin = offset[tile * blocks];
    const uint end = offset[(tile + 1u) * blocks];
    for (uint k = begin; k < end; ++k) {
        /* Preparing again is cheaper on PoCL than loading a stored 48-byte
         * particle (measured: 190 vs 320 ms for the benchmark's 1.5 M). */
        const uint i = list[k];
        df_splat_particle s;
        if (!df_splat_prepare_moving(x[i], y[i], z[i], temperature[i], age[i], vx[i], vy[i], vz[i], &params, &s)) continue;
        const df_i32 x0 = max(s.x0, tx0), x1 = min(s.x1, tx0 + DF_SPLAT_TILE - 1);
        const df_i32 y0 = max(s.y0, ty0), y1 = min(s.y1, ty0 + DF_SPLAT_TILE - 1);
        for (df_i32 py = y0; py <= y1; ++py) {
            __global uint* row = sums + (uint)py * width * 4u;
            for (df_i32 px = x0; px <= x1; ++px) {
                df_u32 inc[4];
                df_splat_weight_any(px, py, &s, inc);
                __global uint* sum = row + (uint)px * 4u;
                sum[0] += inc[0];
                sum[1] += inc[1];
                sum[2] += inc[2];
                sum[3] += inc[3];
            }
        }
    }
}

/* Adds a 64-bit pass increment to a sum stored as two uints (low word
 * first, as a little-endian ulong) with 32-bit atomics only: the carry out
 * of the low word goes into the high word, so the final sum is exact in any
 * order (no cl_khr_int64_base_atomics needed). */
DF_INLINE void df_splat_atomic_add64(__global uint* sum, df_splat_u64 increment)
{
    const uint lo = (uint)increment;
    const uint hi = (uint)(increment >> 32);
    const uint old = atomic_add(sum, lo);
    const uint carry = (uint)(old + lo < old);
    if (hi + carry) atomic_add(sum + 1, hi + carry);
}

/* With passes (render.passes): as df_splat_particles, plus the pass sums,
 * DF_PASS_CHANNELS 64-bit sums per pixel, as pairs of uints. */
__kernel void df_splat_particles_passes(__global const float* x, __global const float* y, __global const float* z,
                                        __global const float* temperature, __global const float* age,
                                        __global const float* vx, __global const float* vy,
                                        __global const float* vz, const uint count, const df_render_params params,
                                        const float frame_time, __global uint* sums, __global uint* pass_sums)
{
    const uint i = get_global_id(0);
    if (i >= count) return;
    df_splat_particle s;
    if (!df_splat_prepare_moving(x[i], y[i], z[i], temperature[i], age[i], vx[i], vy[i], vz[i], &params, &s)) return;
    df_splat_pass q;
    df_splat_prepare_pass(x[i], y[i], z[i], temperature[i], vx[i], vy[i], vz[i], frame_time, &params, &q);
    const uint width = (uint)params.camera.width;
    for (df_i32 py = s.y0; py <= s.y1; ++py) {
        for (df_i32 px = s.x0; px <= s.x1; ++px) {
            df_u32 inc[4];
            if (!df_splat_weight_any(px, py, &s, inc)) continue;
            const uint pixel = (uint)py * width + (uint)px;
            __global uint* sum = sums + pixel * 4u;
            if (inc[0]) atomic_add(sum + 0, inc[0]);
            if (inc[1]) atomic_add(sum + 1, inc[1]);
            if (inc[2]) atomic_add(sum + 2, inc[2]);
            if (!inc[3]) continue;
            atomic_add(sum + 3, inc[3]);
            df_splat_u64 pinc[DF_PASS_CHANNELS];
            df_splat_pass_increments(inc[3], &q, pinc);
            __global uint* pass = pass_sums + pixel * (2u * DF_PASS_CHANNELS);
            for (int k = 0; k < DF_PASS_CHANNELS; ++k) df_splat_atomic_add64(pass + 2 * k, pinc[k]);
        }
    }
}

/* Tiles, pass 4 with passes: as df_splat_tiles, plus the pass sums. */
__kernel void df_splat_tiles_passes(__global const float* x, __global const float* y, __global const float* z,
                                    __global const float* temperature, __global const float* age,
                                    __global const float* vx, __global const float* vy, __global const float* vz,
                                    const df_render_params params, const float frame_time,
                                    __global const uint* offset, const uint blocks, const uint tiles_x,
                                    const uint tiles, __global const uint* list, __global uint* sums,
                                    __global ulong* pass_sums)
{
    const uint tile = get_global_id(0);
    if (tile >= tiles) return;
    const df_i32 tx0 = (df_i32)((tile % tiles_x) * DF_SPLAT_TILE);
    const df_i32 ty0 = (df_i32)((tile / tiles_x) * DF_SPLAT_TILE);
    const uint width = (uint)params.camera.width;
    const uint begin = offset[tile * blocks];
    const uint end = offset[(tile + 1u) * blocks];
    for (uint k = begin; k < end; ++k) {
        const uint i = list[k];
        df_splat_particle s;
        if (!df_splat_prepare_moving(x[i], y[i], z[i], temperature[i], age[i], vx[i], vy[i], vz[i], &params, &s)) continue;
        df_splat_pass q;
        df_splat_prepare_pass(x[i], y[i], z[i], temperature[i], vx[i], vy[i], vz[i], frame_time, &params, &q);
        const df_i32 x0 = max(s.x0, tx0), x1 = min(s.x1, tx0 + DF_SPLAT_TILE - 1);
        const df_i32 y0 = max(s.y0, ty0), y1 = min(s.y1, ty0 + DF_SPLAT_TILE - 1);
        for (df_i32 py = y0; py <= y1; ++py) {
            for (df_i32 px = x0; px <= x1; ++px) {
                df_u32 inc[4];
                df_splat_weight_any(px, py, &s, inc);
                const uint pixel = (uint)py * width + (uint)px;
                __global uint* sum = sums + pixel * 4u;
                sum[0] += inc[0];
                sum[1] += inc[1];
                sum[2] += inc[2];
                sum[3] += inc[3];
                df_splat_u64 pinc[DF_PASS_CHANNELS];
                df_splat_pass_increments(inc[3], &q, pinc);
                __global ulong* pass = pass_sums + pixel * DF_PASS_CHANNELS;
                for (int c = 0; c < DF_PASS_CHANNELS; ++c) pass[c] += pinc[c];
            }
        }
    }
}

/* One work-item per pixel: counters to scene-linear premultiplied RGBA. */
__kernel void df_splat_finish_pixels(__global const uint* sums, const uint pixels, const df_render_params params,
                                     __global float* rgba)
{
    const uint i = get_global_id(0);
    if (i < pixels) {
        float out[4];
        df_splat_finish(sums[i * 4u], sums[i * 4u + 1u], sums[i * 4u + 2u], sums[i * 4u + 3u], &params, out);
        rgba[i * 4u] = out[0];
        rgba[i * 4u + 1u] = out[1];
        rgba[i * 4u + 2u] = out[2];
        rgba[i * 4u + 3u] = out[3];
    }
}
