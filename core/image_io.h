// Image files through OpenImageIO, written atomically (temporary name, rename).
#pragma once

#include "core/image.h"

#include <glm/vec3.hpp>

#include <filesystem>
#include <optional>

namespace dragonfire {

// 8-bit sRGB PNG. Without a background: straight (unpremultiplied) alpha,
// transparent where there is no fire. With one: opaque, the fire composited
// over that linear colour.
void write_png(const Image& image, const std::filesystem::path& file,
               const std::optional<glm::vec3>& background = std::nullopt);
// Linear half-float RGBA OpenEXR, premultiplied alpha as compositors expect.
void write_exr(const Image& image, const std::filesystem::path& file);

}  // namespace dragonfire
