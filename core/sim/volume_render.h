// render.mode "volume": a frame's volume grid and smoke puffs shaded into the
// medium (core/render/volume_medium.h) and ray-marched by a backend
// (Backend::march, kernels/df_march.h).
#pragma once

#include "core/model/smoke_particles.h"
#include "core/render/image.h"
#include "core/render/volume_grid.h"
#include "core/render/volume_medium.h"
#include "core/sim/backend.h"

namespace dragonfire::core {

struct Scene;

// Renders into image at scene time `time`: the grid shaded on the backend's
// threads, the puffs and bricks on the host, then the backend's march.
// medium is scratch kept between frames.
void render_volume(const Scene& scene, double time, const VolumeGrid& grid, const SmokeParticles& smoke,
                   Backend& backend, VolumeMedium& medium, Image& image);

}  // namespace dragonfire::core
