// Image files through OpenImageIO. Each is encoded into memory (an OIIO
// IOProxy, so OpenImageIO never opens a path itself) and written through an
// AtomicFile: whole or not at all, never through a planted symlink. The bytes
// depend only on the image: no time stamp or host name is stored.
#pragma once

#include "core/render/image.h"

#include <glm/vec3.hpp>

#include <filesystem>
#include <optional>

namespace dragonfire::core {

class AtomicFile;
struct ExrMetadata;

// 8-bit sRGB PNG of the display transform (core/render/display.h) of the
// scene-linear image. Without a background: straight (unpremultiplied) alpha,
// transparent where there is no fire. With one: opaque, the toned fire
// composited over that linear colour.
void write_png(const Image& image, const std::filesystem::path& file,
               const std::optional<glm::vec3>& background = std::nullopt);
// OpenEXR of the scene-linear image (values above 1 allowed, no display
// transform), premultiplied alpha as compositors expect, Rec. 709 primaries:
// half-float R G B A plus the image's passes that are present
// (docs/rendering.md "Passes"). With metadata the header also holds the
// camera, the frame rate and the frame (core/io/exr_metadata.h).
void write_exr(const Image& image, const std::filesystem::path& file, const ExrMetadata* metadata = nullptr);

// The same into a file not yet committed, so a frame can stage all its files
// before renaming any. The target's extension must be the format's.
void write_png(const Image& image, AtomicFile& file, const std::optional<glm::vec3>& background = std::nullopt);
void write_exr(const Image& image, AtomicFile& file, const ExrMetadata* metadata = nullptr);

}  // namespace dragonfire::core
