// The rules over a whole scene, beyond each key's own: cross-field relations,
// the camera, and the memory budget of one frame. Internal to core/scene.
#pragma once

#include "core/model/scene.h"
#include "core/scene/param_reader.h"

#include <cstddef>
#include <cstdint>

namespace dragonfire::core::scene_detail {

// The cross-field rules and, for an otherwise valid scene (only there the
// estimate means something), the memory budget. A rule whose values already
// had a problem while reading is skipped: the defaults would mislead.
void check_whole_scene(Checker& c, const Scene& scene);

// What the memory estimate counts per element, as the simulation lays it out.
// core/scene may not include core/sim or kernels (tests/include_rule.cmake), so
// these mirror them, and tests/test_scene_schema.cpp static_asserts they agree:
// PointArrays (core/sim/backend.h) holds 8 float and 2 uint32 arrays,
// an arc table is DF_TABLE_SIZE x DF_TABLE_STRIDE floats (kernels/df_types.h).
inline constexpr std::size_t kPointFloatArrays = 8;
inline constexpr std::size_t kPointIdArrays = 2;
inline constexpr std::size_t kArcTableSamples = 256;
inline constexpr std::size_t kArcTableStride = 12;
// Nodes of one spline's level-2 turbulence lattice, at most (append_fire_frame).
inline constexpr std::size_t kMaxTurbulenceLatticeNodes = std::size_t(1) << 16;

}  // namespace dragonfire::core::scene_detail
