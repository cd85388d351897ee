// A particle's look as the splatter gives it, for outputs other than the
// image (the PLY's pscale and colour): host wrappers of kernels/df_splat.h.
#pragma once

#include "kernels/df_render.h"

#include <glm/vec3.hpp>

namespace dragonfire::core {

// The linear colour the splatter emits for a fire particle at this
// temperature before alpha and footprint: ramp x darkening, or the blackbody
// table's colour and Planck intensity. Each component in [0, 1].
glm::vec3 particle_color(const df_render_params& params, float temperature);

}  // namespace dragonfire::core
