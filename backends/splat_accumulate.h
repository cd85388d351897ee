// Host-side accumulation of one prepared particle (kernels/df_splat.h) into a
// fixed-point RGBA buffer: the pixel loop the serial reference and the OpenMP
// backend share (OpenCL kernels have their own, over tiles or with atomics);
// with passes, also the pass sums, and the passes' finish every backend uses.
#pragma once

#include "core/sim/backend.h"
#include "kernels/df_splat.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dragonfire::core {

// The pixel loop of one particle with one falloff: kStreak picks the
// streak's (motion blur) or the still disc's, so the disc's loop stays as
// tight as it was.
template <bool kStreak>
__attribute__((always_inline)) inline void splat_pixels(const df_splat_particle& s, df_u32* sums, df_i32 width)
{
    for (df_i32 py = s.y0; py <= s.y1; ++py) {
        df_u32* row = sums + static_cast<std::size_t>(py) * static_cast<std::size_t>(width) * 4;
        for (df_i32 px = s.x0; px <= s.x1; ++px) {
            df_u32 inc[4];
            df_splat_increments(kStreak ? df_splat_streak_falloff(px, py, &s) : df_splat_falloff(px, py, &s), &s,
                                inc);
            df_u32* pixel = row + static_cast<std::size_t>(px) * 4;
            pixel[0] += inc[0];
            pixel[1] += inc[1];
            pixel[2] += inc[2];
            pixel[3] += inc[3];
        }
    }
}

template <bool kStreak>
__attribute__((always_inline)) inline void splat_pixels_passes(const df_splat_particle& s, const df_splat_pass& q,
                                                               df_u32* sums, df_splat_u64* pass_sums, df_i32 width)
{
    for (df_i32 py = s.y0; py <= s.y1; ++py) {
        const std::size_t row = static_cast<std::size_t>(py) * static_cast<std::size_t>(width);
        for (df_i32 px = s.x0; px <= s.x1; ++px) {
            df_u32 inc[4];
            df_splat_increments(kStreak ? df_splat_streak_falloff(px, py, &s) : df_splat_falloff(px, py, &s), &s,
                                inc);
            const std::size_t i = row + static_cast<std::size_t>(px);
            df_u32* pixel = sums + i * 4;
            pixel[0] += inc[0];
            pixel[1] += inc[1];
            pixel[2] += inc[2];
            pixel[3] += inc[3];
            df_splat_u64 pinc[DF_PASS_CHANNELS];
            df_splat_pass_increments(inc[3], &q, pinc);
            df_splat_u64* pass_pixel = pass_sums + i * DF_PASS_CHANNELS;
            for (int k = 0; k < DF_PASS_CHANNELS; ++k) pass_pixel[k] += pinc[k];
        }
    }
}

// Adds the particle's increments to `sums`, an RGBA buffer of `width` pixels
// per row.
__attribute__((always_inline)) inline void splat_accumulate(const df_splat_particle& particle, df_u32* sums,
                                                            df_i32 width)
{
    const df_splat_particle s = particle;  // a local copy: its fields become loop invariants
    if (s.streak)
        splat_pixels<true>(s, sums, width);
    else
        splat_pixels<false>(s, sums, width);
}

// The same, and the particle's pass values times each alpha increment into
// `pass_sums` (DF_PASS_CHANNELS per pixel).
__attribute__((always_inline)) inline void splat_accumulate_passes(const df_splat_particle& particle,
                                                                   const df_splat_pass& pass, df_u32* sums,
                                                                   df_splat_u64* pass_sums, df_i32 width)
{
    const df_splat_particle s = particle;
    const df_splat_pass q = pass;
    if (s.streak)
        splat_pixels_passes<true>(s, q, sums, pass_sums, width);
    else
        splat_pixels_passes<false>(s, q, sums, pass_sums, width);
}

// A particle's velocity column, or null when the particles carry none (then
// it does not move on screen).
inline const float* velocity_column(const std::vector<float>& v, std::size_t n)
{
    return v.size() >= n && n > 0 ? v.data() : nullptr;
}

// Sizes the image's splat pass planes (depth, temperature, motion x and y).
inline void allocate_splat_passes(Image& image)
{
    const std::size_t pixels = image.pixels();
    image.depth.resize(pixels);
    image.temperature.resize(pixels);
    image.motion.resize(pixels * 2);
}

// Pass means of pixels [first, last) from the merged alpha counts (RGBA sums)
// and pass sums: sum / (alpha counts x scale), the coverage-weighted mean of
// the particles' quantized values; where no coverage, Image::kEmptyDepth and 0.
// Host code in doubles: every backend finishes its sums here, so the floats
// are the same wherever the sums were added.
inline void splat_finish_passes(const df_u32* counts, const df_splat_u64* pass_sums, std::size_t first,
                                std::size_t last, Image& image)
{
    const std::size_t pixels = image.pixels();
    for (std::size_t i = first; i < last; ++i) {
        const df_u32 alpha = counts[i * 4 + 3];
        const df_splat_u64* sum = pass_sums + i * DF_PASS_CHANNELS;
        if (alpha == 0u) {
            image.depth[i] = Image::kEmptyDepth;
            image.temperature[i] = 0.0f;
            image.motion[i] = image.motion[pixels + i] = 0.0f;
            continue;
        }
        const double w = static_cast<double>(alpha);
        const auto mean = [&](int k, double scale) {
            return static_cast<float>(static_cast<double>(static_cast<std::int64_t>(sum[k])) / (w * scale));
        };
        image.depth[i] = mean(0, DF_PASS_DEPTH_SCALE);
        image.temperature[i] = mean(1, DF_PASS_TEMPERATURE_SCALE);
        image.motion[i] = mean(2, DF_PASS_MOTION_SCALE);
        image.motion[pixels + i] = mean(3, DF_PASS_MOTION_SCALE);
    }
}

}  // namespace dragonfire::core
