// The reference splat: particles in order, integer accumulation, then the
// tone curve per pixel. Other backends must reproduce it bit for bit.
#include "backends/serial/serial_backend.h"

#include "backends/splat_accumulate.h"
#include "kernels/df_splat.h"

#include <algorithm>
#include <cstddef>
#include <vector>

namespace dragonfire::core {

void splat_serial(const FireParticles& particles, const df_render_params& params, Image& image)
{
    const int width = std::max(params.camera.width, 0);
    const int height = std::max(params.camera.height, 0);
    image.resize(width, height);
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);

    // Fixed-point RGBA sums; kept per thread across frames so steady state
    // does not allocate.
    thread_local std::vector<df_u32> sums;
    sums.assign(pixels * 4, 0u);

    const std::size_t n = std::min({particles.x.size(), particles.y.size(), particles.z.size(),
                                    particles.temperature.size(), particles.age.size()});
    for (std::size_t i = 0; i < n; ++i) {
        df_splat_particle s;
        if (!df_splat_prepare(particles.x[i], particles.y[i], particles.z[i], particles.temperature[i],
                              particles.age[i], &params, &s))
            continue;
        splat_accumulate(s, sums.data(), width);
    }

    for (std::size_t i = 0; i < pixels; ++i) {
        const df_u32* sum = sums.data() + i * 4;
        // Untouched pixels finish to exactly 0, which resize() already wrote.
        if ((sum[0] | sum[1] | sum[2] | sum[3]) == 0u) continue;
        df_splat_finish(sum[0], sum[1], sum[2], sum[3], &params, image.rgba.data() + i * 4);
    }
}

}  // namespace dragonfire::core
