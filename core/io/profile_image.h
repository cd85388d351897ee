// Flame profiles read from silhouette images (thesis 3.7: "the profile can be
// hand-drawn or derived from photograph"), and the loader step that turns each
// emitter's `profile_image` into its `profile`. The scene layer opens no file,
// so every place that loads a scene runs resolve_profile_images after reading.
#pragma once

#include "core/model/scene.h"
#include "core/scene/scene_parse.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dragonfire::core {

// Bounds on a profile image, checked before any pixel is decoded.
inline constexpr std::uintmax_t kMaxProfileImageBytes = 64ull << 20;  // 64 MiB file
inline constexpr int kMaxProfileImageSide = 8192;                      // pixels, each side
inline constexpr std::uint64_t kMaxProfileImagePixels = 4096ull * 4096ull;

// The profile of a PNG, JPEG, TIFF, OpenEXR or BMP silhouette (bright flame on
// dark; colour is reduced to Rec. 709 luminance, times alpha when there is
// one) by profile_from_rows, kImageProfileSamples samples. On failure the
// profile is empty and `problem` says why, as "what is wrong (expected ...)".
struct ProfileImage {
    std::vector<float> profile;
    std::string problem;
};
ProfileImage read_profile_image(const std::filesystem::path& file);

// Reads every emitter's `profile_image` into its `profile` and clears the
// path. A relative path is taken from `folder` (the scene file's folder; the
// working directory for a scene given as text). Problems are reported at
// "emitters[i].profile_image"; `scene` is then not to be used.
std::vector<SceneProblem> resolve_profile_images(Scene& scene, const std::filesystem::path& folder);

}  // namespace dragonfire::core
