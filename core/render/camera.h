// The pinhole camera and the shading parameters of one frame, evaluated from
// the scene's (possibly animated) render settings at time t.
#pragma once

#include "core/model/scene.h"
#include "kernels/df_render.h"

namespace dragonfire::core {

df_camera make_camera(const RenderSettings& render, double time);
df_render_params make_render_params(const Scene& scene, double time);

// The shutter of render.motion_blur in seconds from the frame's instant:
// {open, close}, or {0, 0} (shut: no blur) when off or of no length.
struct Shutter {
    float open = 0.0f;
    float close = 0.0f;
    bool is_open() const { return close > open; }
};
Shutter shutter_of(const Scene& scene);

}  // namespace dragonfire::core
