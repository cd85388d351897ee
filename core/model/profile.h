// Flame profiles (thesis 3.7): the 2D normalized profile each emitter's flames
// are sampled in, the layout of all emitters' profiles back to back that the
// backends read, and the profile of a flame silhouette image.
#pragma once

#include "core/model/scene.h"

#include <cstddef>
#include <span>
#include <vector>

namespace dragonfire::core {

// Samples of a profile read from an image: heights base to tip.
inline constexpr std::size_t kImageProfileSamples = 64;

// The profile an emitter's flames use: its own, else the scene's fire.profile.
const std::vector<float>& emitter_profile(const Scene& scene, std::size_t emitter);

// All profiles back to back: fire.profile first (shared by every emitter
// without its own), then each own profile in emitter order.
std::vector<float> concatenated_profiles(const Scene& scene);
// Where emitter's profile starts in concatenated_profiles(scene).
std::size_t emitter_profile_offset(const Scene& scene, std::size_t emitter);

// The profile of an upright flame silhouette: `luminance` holds `width`
// values per row, rows top first (as images are stored). A pixel is lit when
// it is brighter than half the brightest pixel (non-finite values count as
// dark). Each row's radius is half the span from its leftmost to its
// rightmost lit pixel; the rows above the topmost and below the lowest lit row
// are margins and dropped. The radii, bottom (base) to top (tip), are
// resampled linearly to `samples` evenly spaced heights and divided by the
// widest, so the widest row is 1. Empty when no pixel is lit (a black image)
// or the input is not width × rows values; samples must be at least 2.
std::vector<float> profile_from_rows(std::span<const float> luminance, std::size_t width,
                                     std::size_t samples = kImageProfileSamples);

}  // namespace dragonfire::core
