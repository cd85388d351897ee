// Host-side accumulation of one prepared particle (kernels/df_splat.h) into a
// fixed-point RGBA buffer: the pixel loop the serial reference and the OpenMP
// backend share (OpenCL kernels have their own, over tiles or with atomics).
#pragma once

#include "kernels/df_splat.h"

#include <cstddef>

namespace dragonfire::core {

// Adds the particle's increments to `sums`, an RGBA buffer of `width` pixels
// per row.
__attribute__((always_inline)) inline void splat_accumulate(const df_splat_particle& particle, df_u32* sums,
                                                            df_i32 width)
{
    const df_splat_particle s = particle;  // a local copy: its fields become loop invariants
    for (df_i32 py = s.y0; py <= s.y1; ++py) {
        df_u32* row = sums + static_cast<std::size_t>(py) * static_cast<std::size_t>(width) * 4;
        for (df_i32 px = s.x0; px <= s.x1; ++px) {
            df_u32 inc[4];
            df_splat_weight(px, py, &s, inc);
            df_u32* pixel = row + static_cast<std::size_t>(px) * 4;
            pixel[0] += inc[0];
            pixel[1] += inc[1];
            pixel[2] += inc[2];
            pixel[3] += inc[3];
        }
    }
}

}  // namespace dragonfire::core
