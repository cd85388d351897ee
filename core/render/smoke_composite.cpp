#include "core/render/smoke_composite.h"

#include "kernels/df_splat.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace dragonfire::core {

void accumulate_smoke_depth(const SmokeParticles& smoke, const df_render_params& params, std::vector<float>& depth)
{
    const int width = std::max(params.camera.width, 0), height = std::max(params.camera.height, 0);
    depth.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0.0f);
    // The fire's camera and footprint, with each puff's own diameter and
    // neither darkening nor fading by age: coverage is then exactly the
    // sub-pixel factor, which keeps a distant puff's total depth.
    df_render_params q = params;
    q.darkening = 0;
    q.alpha_by_age = 0;
    q.max_radius_px = std::max(kSmokeMaxRadiusPx, params.max_radius_px);
    const double half_focal = 0.5 * static_cast<double>(params.camera.focal_px);
    // With motion blur each puff streaks along its velocity, as the fire does.
    const std::size_t n = smoke.count();
    const bool moving = smoke.vx.size() >= n && smoke.vy.size() >= n && smoke.vz.size() >= n;
    for (std::size_t i = 0; i < n; ++i) {
        const float tau = smoke.density[i];
        if (!(tau > 0.0f)) continue;
        q.radius_scale_px = static_cast<float>(std::min(half_focal * smoke.size[i], 1.0e30));
        df_splat_particle s;
        if (!df_splat_prepare_moving(smoke.x[i], smoke.y[i], smoke.z[i], q.ambient_temperature, 0.0f,
                                     moving ? smoke.vx[i] : 0.0f, moving ? smoke.vy[i] : 0.0f,
                                     moving ? smoke.vz[i] : 0.0f, &q, &s))
            continue;
        const float peak = tau * (s.peak[3] * DF_SPLAT_INV_SCALE);
        for (df_i32 y = s.y0; y <= s.y1; ++y) {
            float* row = depth.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
            for (df_i32 x = s.x0; x <= s.x1; ++x) row[x] += peak * df_splat_any_falloff(x, y, &s);
        }
    }
}

void composite_smoke(const std::vector<float>& depth, const glm::vec3& color, Image& image,
                     std::vector<float>* coverage)
{
    const std::size_t pixels = std::min(depth.size(), image.rgba.size() / 4);
    if (coverage) coverage->assign(image.rgba.size() / 4, 0.0f);
    for (std::size_t i = 0; i < pixels; ++i) {
        if (!(depth[i] > 0.0f)) continue;
        const float a = 1.0f - std::exp(-depth[i]);
        if (coverage) (*coverage)[i] = a;
        float* px = image.rgba.data() + 4 * i;
        px[0] = color.x * a + px[0] * (1.0f - a);
        px[1] = color.y * a + px[1] * (1.0f - a);
        px[2] = color.z * a + px[2] * (1.0f - a);
        px[3] = a + px[3] * (1.0f - a);
    }
}

void store_emission(Image& image)
{
    const std::size_t pixels = image.rgba.size() / 4;
    image.emission.resize(pixels * 3);
    for (std::size_t i = 0; i < pixels; ++i)
        for (std::size_t c = 0; c < 3; ++c) image.emission[c * pixels + i] = image.rgba[i * 4 + c];
}

}  // namespace dragonfire::core
