#include "core/image_io.h"

#include "core/atomic_file.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace dragonfire {
namespace {

void check_image(const Image& image, const std::filesystem::path& file)
{
    const std::size_t expected = static_cast<std::size_t>(std::max(image.width, 0)) *
                                 static_cast<std::size_t>(std::max(image.height, 0)) * 4;
    if (image.width <= 0 || image.height <= 0 || image.rgba.size() != expected) {
        throw std::invalid_argument("cannot write " + file.string() + ": image is " + std::to_string(image.width) +
                                    "x" + std::to_string(image.height) + " with " +
                                    std::to_string(image.rgba.size()) +
                                    " floats (expected a positive size and width*height*4 floats)");
    }
}

// Linear [0, 1] -> sRGB-encoded [0, 1] (IEC 61966-2-1).
float srgb_encode(float linear)
{
    return linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

std::uint8_t to_byte(float unit) { return static_cast<std::uint8_t>(std::lround(std::clamp(unit, 0.0f, 1.0f) * 255.0f)); }

constexpr float kHalfMax = 65504.0f;  // largest finite half

// NaN/Inf never reach a file; negative light does not exist here.
float sanitize(float v) { return std::isfinite(v) ? std::max(v, 0.0f) : 0.0f; }

// Writes pixels (already in the file's channel type) through OIIO into tmp;
// any OIIO failure throws with OIIO's message and the target path.
void write_with_oiio(const std::filesystem::path& tmp, const std::filesystem::path& target, const char* format,
                     const OIIO::ImageSpec& spec, OIIO::TypeDesc pixel_type, const void* pixels)
{
    auto fail = [&](const std::string& what, const std::string& message) {
        throw std::runtime_error("cannot write " + std::string(format) + " " + target.string() + ": " + what +
                                 (message.empty() ? std::string() : ": " + message));
    };
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(tmp.string());
    if (!out) fail("no OpenImageIO writer", OIIO::geterror());
    if (!out->open(tmp.string(), spec)) fail("open failed", out->geterror());
    if (!out->write_image(pixel_type, pixels)) {
        const std::string message = out->geterror();
        out->close();
        fail("write failed", message);
    }
    if (!out->close()) fail("close failed", out->geterror());
}

}  // namespace

void write_png(const Image& image, const std::filesystem::path& file, const std::optional<glm::vec3>& background)
{
    check_image(image, file);
    // The image is premultiplied emission, where colour may exceed alpha (a
    // glow adds light without covering the background). Straight alpha cannot
    // hold that, so the PNG's alpha is max(a, r, g, b): colour / alpha' then
    // stays within [0, 1], and the PNG composited "over" black gives back the
    // linear image exactly (up to 8-bit rounding).
    const std::size_t pixels = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
    std::vector<std::uint8_t> bytes(pixels * 4);
    std::uint8_t empty[4] = {0, 0, 0, 0};
    if (background) {
        empty[0] = to_byte(srgb_encode(std::min(sanitize(background->x), 1.0f)));
        empty[1] = to_byte(srgb_encode(std::min(sanitize(background->y), 1.0f)));
        empty[2] = to_byte(srgb_encode(std::min(sanitize(background->z), 1.0f)));
        empty[3] = 255;
    }
    for (std::size_t i = 0; i < pixels; ++i) {
        const float* px = image.rgba.data() + i * 4;
        const float r = std::min(sanitize(px[0]), 1.0f);
        const float g = std::min(sanitize(px[1]), 1.0f);
        const float b = std::min(sanitize(px[2]), 1.0f);
        const float a = std::max({std::min(sanitize(px[3]), 1.0f), r, g, b});
        std::uint8_t* out = bytes.data() + i * 4;
        if (background && px[3] <= 0.0f && r <= 0.0f && g <= 0.0f && b <= 0.0f) {
            std::copy(empty, empty + 4, out);  // most of a frame: no fire
        } else if (background) {
            // Premultiplied "over": the background shows through 1 - coverage.
            const float cover = std::min(sanitize(px[3]), 1.0f);
            out[0] = to_byte(srgb_encode(std::min(r + background->x * (1.0f - cover), 1.0f)));
            out[1] = to_byte(srgb_encode(std::min(g + background->y * (1.0f - cover), 1.0f)));
            out[2] = to_byte(srgb_encode(std::min(b + background->z * (1.0f - cover), 1.0f)));
            out[3] = 255;
        } else if (a > 0.0f) {
            out[0] = to_byte(srgb_encode(r / a));
            out[1] = to_byte(srgb_encode(g / a));
            out[2] = to_byte(srgb_encode(b / a));
            out[3] = to_byte(a);
        } else {
            out[0] = out[1] = out[2] = out[3] = 0;
        }
    }
    OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    // zlib level 1: frames of a flame on black compress almost as well as at
    // the default 6, several times faster (the write dominated each frame).
    spec.attribute("png:compressionLevel", 1);
    // The bytes are already straight alpha: OIIO must not unpremultiply again.
    spec.attribute("oiio:UnassociatedAlpha", 1);
    write_atomically(file, [&](const std::filesystem::path& tmp) {
        write_with_oiio(tmp, file, "PNG", spec, OIIO::TypeDesc::UINT8, bytes.data());
    });
}

void write_exr(const Image& image, const std::filesystem::path& file)
{
    check_image(image, file);
    // Linear, premultiplied as compositors expect; clamped to half's range so
    // nothing becomes Inf in the file.
    std::vector<float> data(image.rgba.size());
    std::transform(image.rgba.begin(), image.rgba.end(), data.begin(),
                   [](float v) { return std::min(sanitize(v), kHalfMax); });
    OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::HALF);
    spec.attribute("oiio:ColorSpace", "Linear");
    spec.attribute("compression", "zip");
    write_atomically(file, [&](const std::filesystem::path& tmp) {
        write_with_oiio(tmp, file, "EXR", spec, OIIO::TypeDesc::FLOAT, data.data());
    });
}

}  // namespace dragonfire
