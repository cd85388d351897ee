// Image measures of how fire reads (issue 8, "It boils and looks grainy"), on
// the displayed luminance of rendered frames.
#pragma once

#include "core/render/display.h"
#include "core/render/image.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace dragonfire::test {

// Rec. 709 luminance of every pixel, row-major, of the image as the PNG
// shows it (the display transform of the scene-linear render), which is what
// the grain and coarse-change figures of docs/model.md were measured on.
inline std::vector<double> luminance(const core::Image& image)
{
    std::vector<double> out(static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height));
    for (std::size_t i = 0; i < out.size(); ++i) {
        const float* p = image.rgba.data() + i * 4;
        out[i] = 0.2126 * core::display_tone(p[0]) + 0.7152 * core::display_tone(p[1]) +
                 0.0722 * core::display_tone(p[2]);
    }
    return out;
}

// Grain: mean |I - 3x3 box blur of I| / I over lit pixels (I above
// lit_fraction of the brightest pixel; the image border is left out). Pixel
// noise of a point-sampled fire shows as a large value; smooth fire is near 0.
inline double grain(const core::Image& image, double lit_fraction = 0.1)
{
    const std::vector<double> I = luminance(image);
    const int w = image.width, h = image.height;
    double peak = 0.0;
    for (double v : I) peak = std::max(peak, v);
    const double lit = lit_fraction * peak;
    double sum = 0.0;
    std::size_t count = 0;
    for (int y = 1; y + 1 < h; ++y) {
        for (int x = 1; x + 1 < w; ++x) {
            const double c = I[static_cast<std::size_t>(y) * w + x];
            if (!(c > lit) || c <= 0.0) continue;
            double blur = 0.0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) blur += I[static_cast<std::size_t>(y + dy) * w + (x + dx)];
            sum += std::abs(c - blur / 9.0) / c;
            ++count;
        }
    }
    return count ? sum / double(count) : 0.0;
}

// Means of 8 x 8 pixel blocks (whole blocks only), row-major.
inline std::vector<double> block_means(const core::Image& image, int block = 8)
{
    const std::vector<double> I = luminance(image);
    const int bw = image.width / block, bh = image.height / block;
    std::vector<double> out(static_cast<std::size_t>(bw) * static_cast<std::size_t>(bh), 0.0);
    for (int by = 0; by < bh; ++by)
        for (int bx = 0; bx < bw; ++bx) {
            double s = 0.0;
            for (int y = by * block; y < (by + 1) * block; ++y)
                for (int x = bx * block; x < (bx + 1) * block; ++x) s += I[static_cast<std::size_t>(y) * image.width + x];
            out[static_cast<std::size_t>(by) * bw + bx] = s / double(block * block);
        }
    return out;
}

// Mean |change| of the block means between frames `lag` apart, over every
// pair in the sequence.
inline double mean_block_change(const std::vector<std::vector<double>>& blocks, std::size_t lag)
{
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t t = 0; t + lag < blocks.size(); ++t)
        for (std::size_t b = 0; b < blocks[t].size(); ++b) {
            sum += std::abs(blocks[t + lag][b] - blocks[t][b]);
            ++count;
        }
    return count ? sum / double(count) : 0.0;
}

// Coarse-change ratio: block change at lag 1 over lag 4. Fire that moves
// coherently changes little from one frame to the next compared with four
// frames (small ratio); fire that boils changes as much (ratio near 1).
inline double coarse_change_ratio(const std::vector<core::Image>& frames)
{
    std::vector<std::vector<double>> blocks;
    for (const core::Image& f : frames) blocks.push_back(block_means(f));
    const double lag4 = mean_block_change(blocks, 4);
    return lag4 > 0.0 ? mean_block_change(blocks, 1) / lag4 : 0.0;
}

}  // namespace dragonfire::test
