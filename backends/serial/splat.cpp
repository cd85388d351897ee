// The reference splat: particles in order, integer accumulation, then the
// scene-linear finish per pixel. Other backends must reproduce it bit for bit.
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
    const bool passes = image.request.passes;

    // Fixed-point RGBA (and pass) sums; kept per thread across frames so
    // steady state does not allocate.
    thread_local std::vector<df_u32> sums;
    thread_local std::vector<df_splat_u64> pass_sums;
    sums.assign(pixels * 4, 0u);
    if (passes) pass_sums.assign(pixels * DF_PASS_CHANNELS, 0u);

    const std::size_t n = std::min({particles.x.size(), particles.y.size(), particles.z.size(),
                                    particles.temperature.size(), particles.age.size()});
    const float* vx = velocity_column(particles.vx, n);
    const float* vy = velocity_column(particles.vy, n);
    const float* vz = velocity_column(particles.vz, n);
    const bool moving = vx && vy && vz;
    for (std::size_t i = 0; i < n; ++i) {
        df_splat_particle s;
        if (!df_splat_prepare_moving(particles.x[i], particles.y[i], particles.z[i], particles.temperature[i],
                                     particles.age[i], moving ? vx[i] : 0.0f, moving ? vy[i] : 0.0f,
                                     moving ? vz[i] : 0.0f, &params, &s))
            continue;
        if (!passes) {
            splat_accumulate(s, sums.data(), width);
            continue;
        }
        df_splat_pass q;
        df_splat_prepare_pass(particles.x[i], particles.y[i], particles.z[i], particles.temperature[i],
                              moving ? vx[i] : 0.0f, moving ? vy[i] : 0.0f, moving ? vz[i] : 0.0f,
                              image.request.frame_time, &params, &q);
        splat_accumulate_passes(s, q, sums.data(), pass_sums.data(), width);
    }

    for (std::size_t i = 0; i < pixels; ++i) {
        const df_u32* sum = sums.data() + i * 4;
        // Untouched pixels finish to exactly 0, which resize() already wrote.
        if ((sum[0] | sum[1] | sum[2] | sum[3]) == 0u) continue;
        df_splat_finish(sum[0], sum[1], sum[2], sum[3], &params, image.rgba.data() + i * 4);
    }
    if (passes) {
        allocate_splat_passes(image);
        splat_finish_passes(sums.data(), pass_sums.data(), 0, pixels, image);
    }
}

}  // namespace dragonfire::core
