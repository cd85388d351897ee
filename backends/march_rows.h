// The ray march of a block of image rows (Backend::march): one pixel after
// another through df_march_ray. The serial reference runs every row, OpenMP
// blocks of rows on its threads; each pixel is independent, so the bits are
// the same for every split.
#pragma once

#include "core/sim/backend.h"
#include "kernels/df_march.h"

#include <cstddef>

namespace dragonfire::core {

// Rows [first, last) of image, already begun (begin_march_image).
inline void march_rows(const VolumeMedium& medium, const df_render_params& params, Image& image, int first, int last)
{
    for (int y = first; y < last; ++y) {
        for (int x = 0; x < image.width; ++x) {
            df_march_pixel pixel;
            df_march_ray(medium.fire.data(), medium.soot.data(), medium.bricks.data(), &medium.params, &params, x, y,
                         &pixel);
            store_march_pixel(pixel, medium.params, std::size_t(y) * std::size_t(image.width) + std::size_t(x), image);
        }
    }
}

}  // namespace dragonfire::core
