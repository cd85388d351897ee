// Image files through OpenImageIO, written atomically (temporary name, rename).
#pragma once

#include "core/image.h"

#include <filesystem>

namespace dragonfire {

// 8-bit sRGB PNG with straight (unpremultiplied) alpha.
void write_png(const Image& image, const std::filesystem::path& file);
// Linear half-float RGBA OpenEXR, premultiplied alpha as compositors expect.
void write_exr(const Image& image, const std::filesystem::path& file);

}  // namespace dragonfire
