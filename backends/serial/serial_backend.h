// The serial reference backend: plain loops over the shared loop bodies in
// kernels/df_*.h. Every other backend is tested against it.
#pragma once

#include "core/sim/backend.h"

#include <memory>

namespace dragonfire::core {

std::unique_ptr<Backend> make_serial_backend();

// The reference splat, also used by tests of other backends' splatting.
void splat_serial(const FireParticles& particles, const df_render_params& params, Image& image);

// The reference rasterization (Backend::rasterize), also used by tests of
// other backends' volumes.
void rasterize_serial(const FireParticles& fire, const SmokeParticles& smoke, const df_volume_params& params,
                      VolumeGrid& grid);

}  // namespace dragonfire::core
