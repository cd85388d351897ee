#include "core/io/image_io.h"

#include "core/io/atomic_file.h"
#include "core/io/exr_metadata.h"
#include "core/io/image_codec.h"
#include "core/render/display.h"


#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dragonfire::core {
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

[[noreturn]] void fail(const char* format, const std::filesystem::path& target, const std::string& what)
{
    throw std::runtime_error("cannot write " + std::string(format) + " " + target.string() + ": " + what);
}

// The request's file, encoded in memory by the image codec; any failure
// throws naming the format and the target.
std::vector<unsigned char> encode(const char* format, EncodeRequest& request, const std::filesystem::path& target)
{
    request.target = target.string();
    const std::string extension = target.extension().string();
    request.extension = extension.size() > 1 ? extension.substr(1) : std::string();
    try {
        return image_codec().encode(request);
    } catch (const std::exception& error) {
        fail(format, target, error.what());
    }
}

ImageAttribute text_attribute(const char* name, std::string value)
{
    ImageAttribute a;
    a.name = name;
    a.text = std::move(value);
    return a;
}

ImageAttribute int_attribute(const char* name, int value)
{
    ImageAttribute a;
    a.name = name;
    a.kind = ImageAttribute::Kind::integer;
    a.integers[0] = value;
    return a;
}

std::uint32_t read_u32(const std::vector<unsigned char>& b, std::size_t at)
{
    return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 |
           std::uint32_t(b[at + 3]) << 24;
}

std::uint64_t read_u64(const std::vector<unsigned char>& b, std::size_t at)
{
    return std::uint64_t(read_u32(b, at)) | std::uint64_t(read_u32(b, at + 4)) << 32;
}

void write_u64(std::vector<unsigned char>& b, std::size_t at, std::uint64_t value)
{
    for (int i = 0; i < 8; ++i) b[at + i] = static_cast<unsigned char>(value >> (8 * i));
}

// Where a NUL-terminated string starting at `at` ends (its NUL), or throws.
std::size_t string_end(const std::vector<unsigned char>& b, std::size_t at)
{
    const auto nul = std::find(b.begin() + static_cast<std::ptrdiff_t>(std::min(at, b.size())), b.end(), 0);
    if (nul == b.end()) throw std::runtime_error("OpenEXR header ends inside a name");
    return static_cast<std::size_t>(nul - b.begin());
}

// OpenImageIO stamps every EXR with the wall-clock time (DateTime, stored as
// capDate) and has no switch to leave it out, so identical runs would differ
// by it. It is cut out of the encoded header here; the offsets in the table
// that follows move back by the bytes removed. Returns whether it was there.
bool remove_exr_attribute(std::vector<unsigned char>& exr, std::string_view name)
{
    // OpenEXR file layout: magic, version (flags in its upper bits), then
    // attributes "name\0type\0<int32 size><value>" up to an empty name, then
    // (single-part scanline files) a table of absolute uint64 chunk offsets.
    constexpr std::uint32_t tiled = 0x200, deep = 0x800, multipart = 0x1000;
    if (exr.size() < 8 || read_u32(exr, 0) != 20000630u) throw std::runtime_error("not an OpenEXR file");
    if ((read_u32(exr, 4) & (tiled | deep | multipart)) != 0) {
        throw std::runtime_error("only single-part scanline OpenEXR headers can be edited");
    }
    std::size_t at = 8, remove_begin = 0, remove_end = 0;
    while (true) {
        const std::size_t name_end = string_end(exr, at);
        if (name_end == at) break;  // the empty name ends the header
        const std::size_t type_end = string_end(exr, name_end + 1);
        if (type_end + 5 > exr.size()) throw std::runtime_error("OpenEXR attribute size missing");
        const std::size_t value_end = type_end + 5 + read_u32(exr, type_end + 1);
        if (value_end > exr.size()) throw std::runtime_error("OpenEXR attribute runs past the file");
        if (std::string_view(reinterpret_cast<const char*>(exr.data()) + at, name_end - at) == name) {
            remove_begin = at;
            remove_end = value_end;
        }
        at = value_end;
    }
    if (remove_end == 0) return false;

    // The first chunk starts right after the table, which gives its length.
    const std::size_t table = at + 1;
    if (table + 8 > exr.size()) throw std::runtime_error("OpenEXR offset table missing");
    const std::uint64_t first = read_u64(exr, table);
    if (first <= table || first > exr.size() || (first - table) % 8 != 0) {
        throw std::runtime_error("OpenEXR offset table not understood");
    }
    const std::uint64_t removed = remove_end - remove_begin;
    for (std::size_t entry = table; entry < first; entry += 8) {
        const std::uint64_t offset = read_u64(exr, entry);
        if (offset < first || offset >= exr.size()) throw std::runtime_error("OpenEXR chunk offset out of range");
        write_u64(exr, entry, offset - removed);
    }
    exr.erase(exr.begin() + static_cast<std::ptrdiff_t>(remove_begin),
              exr.begin() + static_cast<std::ptrdiff_t>(remove_end));
    return true;
}

// The image is premultiplied scene-linear emission; the display transform
// (display_tone per colour channel) brings it into [0, 1] first. Colour may
// exceed alpha (a glow adds light without covering the background). Straight alpha cannot hold
// that, so the PNG's alpha is max(a, r, g, b): colour / alpha' then stays
// within [0, 1], and the PNG composited "over" black gives back the linear
// image exactly (up to 8-bit rounding).
std::vector<std::uint8_t> png_pixels(const Image& image, const std::optional<glm::vec3>& background)
{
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
        // The display transform: scene-linear light toned into [0, 1].
        const float r = display_tone(sanitize(px[0]));
        const float g = display_tone(sanitize(px[1]));
        const float b = display_tone(sanitize(px[2]));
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
    return bytes;
}

}  // namespace

void write_png(const Image& image, AtomicFile& file, const std::optional<glm::vec3>& background)
{
    check_image(image, file.target());
    const std::vector<std::uint8_t> pixels = png_pixels(image, background);
    EncodeRequest request;
    request.format = "png";
    request.width = image.width;
    request.height = image.height;
    request.channel_names = {"R", "G", "B", "A"};
    request.alpha_channel = 3;
    request.storage = request.pixel_type = PixelType::uint8;
    request.attributes.push_back(text_attribute("oiio:ColorSpace", "sRGB"));
    // zlib level 1: frames of a flame on black compress almost as well as at
    // the default 6, several times faster (the write dominated each frame).
    request.attributes.push_back(int_attribute("png:compressionLevel", 1));
    // The bytes are already straight alpha: OIIO must not unpremultiply again.
    request.attributes.push_back(int_attribute("oiio:UnassociatedAlpha", 1));
    request.pixels = pixels.data();
    const std::vector<unsigned char> png = encode("PNG", request, file.target());
    file.write(png.data(), png.size());
}

// OpenImageIO's names for OpenEXR's standard attributes (worldToCamera,
// worldToScreen, framesPerSecond), RenderMan's worldToNDC, then dragonfire's
// own.
void add_exr_metadata(std::vector<ImageAttribute>& attributes, const ExrMetadata& m)
{
    for (const auto& [name, matrix] : {std::pair{"worldtocamera", &m.world_to_camera},
                                       std::pair{"worldtoscreen", &m.world_to_screen},
                                       std::pair{"worldToNDC", &m.world_to_ndc}}) {
        ImageAttribute a;
        a.name = name;
        a.kind = ImageAttribute::Kind::matrix;
        a.floats.assign(matrix->begin(), matrix->end());
        attributes.push_back(std::move(a));
    }
    // OpenEXR's own spelling: OpenImageIO 2.4 would store "FramesPerSecond"
    // as it is, a name Nuke and Blender do not know.
    ImageAttribute fps;
    fps.name = "framesPerSecond";
    fps.kind = ImageAttribute::Kind::rational;
    fps.integers[0] = m.fps_numerator;
    fps.integers[1] = m.fps_denominator;
    attributes.push_back(std::move(fps));
    attributes.push_back(int_attribute("dragonfire:frame", m.frame));
    attributes.push_back(text_attribute("dragonfire:version", DRAGONFIRE_VERSION));
    attributes.push_back(text_attribute("dragonfire:scene_hash", m.scene_hash));
}

// One EXR channel beyond R G B A: its name (Nuke's layer.channel), its plane
// in the image and whether it is stored as half (light) or float (data).
struct ExrPass {
    const char* name;
    const float* plane;
    bool half;
    bool signed_values;  // motion may be negative; light and data are not
};

// The passes the image holds (docs/rendering.md "Passes"), in file order.
std::vector<ExrPass> exr_passes(const Image& image)
{
    const std::size_t n = image.pixels();
    std::vector<ExrPass> passes;
    if (image.depth.size() == n) passes.push_back({"Z", image.depth.data(), false, false});
    if (image.emission.size() == 3 * n) {
        passes.push_back({"emission.R", image.emission.data(), true, false});
        passes.push_back({"emission.G", image.emission.data() + n, true, false});
        passes.push_back({"emission.B", image.emission.data() + 2 * n, true, false});
    }
    if (image.motion.size() == 2 * n) {
        passes.push_back({"motion.X", image.motion.data(), false, true});
        passes.push_back({"motion.Y", image.motion.data() + n, false, true});
    }
    if (image.smoke.size() == n) passes.push_back({"smoke.A", image.smoke.data(), true, false});
    if (image.temperature.size() == n) passes.push_back({"temperature.Y", image.temperature.data(), false, false});
    return passes;
}

float exr_value(float v, bool half, bool signed_values)
{
    if (!std::isfinite(v)) return 0.0f;
    if (!signed_values) v = std::max(v, 0.0f);
    // Clamped to half's range so nothing becomes Inf in the file.
    return half ? std::clamp(v, -kHalfMax, kHalfMax) : v;
}

void write_exr(const Image& image, AtomicFile& file, const ExrMetadata* metadata)
{
    check_image(image, file.target());
    // The scene-linear image as is, premultiplied as compositors expect,
    // then the passes, interleaved per pixel.
    const std::vector<ExrPass> passes = exr_passes(image);
    const std::size_t pixels = image.pixels(), channels = 4 + passes.size();
    std::vector<float> data(pixels * channels);
    for (std::size_t i = 0; i < pixels; ++i) {
        float* out = data.data() + i * channels;
        for (std::size_t c = 0; c < 4; ++c) out[c] = exr_value(image.rgba[i * 4 + c], true, false);
        for (std::size_t k = 0; k < passes.size(); ++k)
            out[4 + k] = exr_value(passes[k].plane[i], passes[k].half, passes[k].signed_values);
    }
    EncodeRequest request;
    request.format = "openexr";
    request.width = image.width;
    request.height = image.height;
    request.channel_names = {"R", "G", "B", "A"};
    request.storage = PixelType::half;
    request.channel_types.assign(4, PixelType::half);
    for (const ExrPass& pass : passes) {
        if (std::string_view(pass.name) == "Z") request.z_channel = static_cast<int>(request.channel_names.size());
        request.channel_names.emplace_back(pass.name);
        request.channel_types.push_back(pass.half ? PixelType::half : PixelType::float32);
    }
    request.alpha_channel = 3;
    // All half: OpenImageIO wants no per-channel formats then.
    if (std::all_of(request.channel_types.begin(), request.channel_types.end(),
                    [](PixelType t) { return t == PixelType::half; }))
        request.channel_types.clear();
    request.attributes.push_back(text_attribute("oiio:ColorSpace", "Linear"));
    request.attributes.push_back(text_attribute("compression", "zip"));
    // Rec. 709 primaries and D65 white: the linear RGB the splatter adds up.
    ImageAttribute chromaticities;
    chromaticities.name = "chromaticities";
    chromaticities.kind = ImageAttribute::Kind::floats;
    chromaticities.floats = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
    request.attributes.push_back(std::move(chromaticities));
    if (metadata) add_exr_metadata(request.attributes, *metadata);
    request.pixel_type = PixelType::float32;
    request.pixels = data.data();
    std::vector<unsigned char> exr = encode("EXR", request, file.target());
    try {
        remove_exr_attribute(exr, "capDate");
    } catch (const std::runtime_error& error) {
        fail("EXR", file.target(), std::string("cannot remove OpenImageIO's time stamp: ") + error.what());
    }
    file.write(exr.data(), exr.size());
}

void write_png(const Image& image, const std::filesystem::path& file, const std::optional<glm::vec3>& background)
{
    check_image(image, file);
    write_atomically(file, [&](AtomicFile& out) { write_png(image, out, background); });
}

void write_exr(const Image& image, const std::filesystem::path& file, const ExrMetadata* metadata)
{
    check_image(image, file);
    write_atomically(file, [&](AtomicFile& out) { write_exr(image, out, metadata); });
}

}  // namespace dragonfire::core
