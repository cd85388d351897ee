// Smoke as an absorbing medium over the rendered fire (docs/rendering.md
// "Smoke"): each puff is the fire splat's billboard (kernels/df_splat.h), its
// optical depth summed per pixel, and the sum composited "over" the fire image
// in premultiplied RGBA. Host code in a fixed order: the same bits whatever
// backend rendered the fire.
#pragma once

#include "core/model/smoke_particles.h"
#include "core/render/image.h"
#include "kernels/df_render.h"

#include <glm/vec3.hpp>

#include <vector>

namespace dragonfire::core {

// Footprint radius cap for puffs (px): larger than the fire's, as puffs grow
// to tens of centimetres; it bounds the cost of a puff near the lens.
inline constexpr float kSmokeMaxRadiusPx = 96.0f;

// Sums each puff's optical depth into depth (width * height, resized and
// zeroed here): tau = density x the fire splat's falloff and sub-pixel factor.
void accumulate_smoke_depth(const SmokeParticles& smoke, const df_render_params& params, std::vector<float>& depth);

// image = smoke over image, per pixel with a = 1 - exp(-tau):
// C = color a + C (1 - a), A = a + A (1 - a). With coverage, a per pixel is
// stored there too (the EXR's smoke.A; resized here).
void composite_smoke(const std::vector<float>& depth, const glm::vec3& color, Image& image,
                     std::vector<float>* coverage = nullptr);

// The image's colour as the emission pass (Image::emission, three planes):
// the fire's linear light before smoke is composited over it.
void store_emission(Image& image);

}  // namespace dragonfire::core
