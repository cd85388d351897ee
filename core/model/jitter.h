// Spacing-scaled Brownian jitter of control points (docs/model.md deviation 20).
// The thesis jitters every point independently at d(T) per substep, so points
// that sit closer together than the jitter kink the spine into bands. The
// spacing form draws one Wiener increment per frame and caps its RMS at a
// fraction of the point's spacing to its neighbours.
#pragma once

#include "core/model/spline.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dragonfire::core {

// Mean distance from point i to its neighbours along the spline; +inf for a
// spline of one point (nothing to kink against).
float point_spacing(const std::vector<SplinePoint>& points, std::size_t i);

// RMS per axis of one frame's jitter: the thesis' |beta d T| sqrt(dt), capped
// at fraction x spacing.
float spacing_jitter_rms(float thesis_rms, float spacing, float fraction);

// One frame's jitter of a point: rms times three unit Gaussians keyed by
// (seed, spline, point, frame step), so every backend and thread count agree.
glm::vec3 frame_jitter(std::uint32_t seed, std::uint32_t spline, std::uint32_t point, std::uint32_t step, float rms);

}  // namespace dragonfire::core
