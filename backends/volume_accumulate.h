// Host-side deposit of one prepared particle (kernels/df_volume.h) into the
// 64-bit per-voxel sums: the corner loop the serial reference and the OpenMP
// backend share (OpenCL has its own, with atomics). Corners outside layers
// [layer_lo, layer_hi] along `axis` (1: j, 2: k) are left to whoever owns
// those layers, so threads that own disjoint slabs never write one voxel.
#pragma once

#include "kernels/df_volume.h"

#include <cstddef>

namespace dragonfire::core {

// For the functions the deposit is inlined into: with AVX2 and wider, GCC's
// SLP vectorizer packs the deposit's scalar 64-bit products into vectors one
// lane at a time, which made the campfire-sized rasterization 17 % slower
// than scalar code (bench volume/serial/1.5M, -march=native: 62.5 against
// 53.4 ms); the loop vectorizer stays on.
#define DF_SCALAR_DEPOSIT __attribute__((optimize("no-tree-slp-vectorize")))

// first..last: the sums the particle feeds (DF_VS_WEIGHT..DF_VS_VZ for fire,
// DF_VS_SOOT alone for smoke).
template <int first, int last, int axis>
__attribute__((always_inline)) inline void volume_deposit(const df_volume_particle& s, const df_volume_params& p,
                                                          df_i64* sums, df_i32 layer_lo, df_i32 layer_hi)
{
    constexpr int kCount = last - first + 1;
    // Locals, so the values and weights live in registers across the 8 corners.
    df_u64 value[kCount];
    for (int c = 0; c < kCount; ++c) value[c] = df_u64(df_i64(s.value[first + c]));
    const df_i32 wx[2] = {s.wx[0], s.wx[1]}, wy[2] = {s.wy[0], s.wy[1]}, wz[2] = {s.wz[0], s.wz[1]};
    const std::size_t step_y = std::size_t(p.nx) * DF_VOLUME_SUMS;
    const std::size_t step_z = step_y * std::size_t(p.ny);
    // Unsigned adds: a sum that wraps stays defined (and order-free).
    const auto add = [&](df_i64* voxel, df_i32 w) {
        for (int c = 0; c < kCount; ++c) voxel[c] = df_i64(df_u64(voxel[c]) + df_u64(df_i64(w)) * value[c]);
    };
    // The j and k ranges this call may write.
    const df_i32 j_lo = axis == 1 && layer_lo > 0 ? layer_lo : 0;
    const df_i32 j_hi = axis == 1 && layer_hi < p.ny - 1 ? layer_hi : p.ny - 1;
    const df_i32 k_lo = axis == 2 && layer_lo > 0 ? layer_lo : 0;
    const df_i32 k_hi = axis == 2 && layer_hi < p.nz - 1 ? layer_hi : p.nz - 1;
    if (s.i0 >= 0 && s.i0 + 1 < p.nx && s.j0 >= j_lo && s.j0 + 1 <= j_hi && s.k0 >= k_lo && s.k0 + 1 <= k_hi) {
        // All eight corners are ours (nearly every particle): no per-corner tests.
        df_i64* base = sums + std::size_t(s.i0) * DF_VOLUME_SUMS + std::size_t(s.j0) * step_y +
                       std::size_t(s.k0) * step_z + first;
        for (int dz = 0; dz < 2; ++dz)
            for (int dy = 0; dy < 2; ++dy) {
                const df_i32 wyz = wy[dy] * wz[dz];
                df_i64* row = base + std::size_t(dy) * step_y + std::size_t(dz) * step_z;
                add(row, wx[0] * wyz);
                add(row + DF_VOLUME_SUMS, wx[1] * wyz);
            }
        return;
    }
    for (int dz = 0; dz < 2; ++dz) {
        const df_i32 k = s.k0 + dz;
        if (k < k_lo || k > k_hi) continue;  // outside the grid, or another thread's layer
        for (int dy = 0; dy < 2; ++dy) {
            const df_i32 j = s.j0 + dy;
            if (j < j_lo || j > j_hi) continue;
            const df_i32 wyz = wy[dy] * wz[dz];
            df_i64* row = sums + std::size_t(j) * step_y + std::size_t(k) * step_z + first;
            for (int dx = 0; dx < 2; ++dx) {
                const df_i32 i = s.i0 + dx;
                if (i >= 0 && i < p.nx) add(row + std::size_t(i) * DF_VOLUME_SUMS, wx[dx] * wyz);
            }
        }
    }
}

template <int axis = 2>
inline void volume_deposit_fire(const df_volume_particle& s, const df_volume_params& p, df_i64* sums, df_i32 layer_lo,
                                df_i32 layer_hi)
{
    volume_deposit<DF_VS_WEIGHT, DF_VS_VZ, axis>(s, p, sums, layer_lo, layer_hi);
}

template <int axis = 2>
inline void volume_deposit_soot(const df_volume_particle& s, const df_volume_params& p, df_i64* sums, df_i32 layer_lo,
                                df_i32 layer_hi)
{
    volume_deposit<DF_VS_SOOT, DF_VS_SOOT, axis>(s, p, sums, layer_lo, layer_hi);
}

}  // namespace dragonfire::core
