// The pinhole camera and the shading parameters of one frame, evaluated from
// the scene's (possibly animated) render settings at time t.
#pragma once

#include "core/model/scene.h"
#include "kernels/df_render.h"

namespace dragonfire::core {

df_camera make_camera(const RenderSettings& render, double time);
df_render_params make_render_params(const Scene& scene, double time);

}  // namespace dragonfire::core
