#include "core/render/shading.h"

#include "kernels/df_splat.h"

namespace dragonfire::core {

glm::vec3 particle_color(const df_render_params& params, float temperature)
{
    float r = 0.0f, g = 0.0f, b = 0.0f;
    const float dark = df_splat_color(temperature, &params, &r, &g, &b);
    return {r * dark, g * dark, b * dark};
}

}  // namespace dragonfire::core
