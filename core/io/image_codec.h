// Image bytes in and out: the only calls into OpenImageIO, behind plain types.
// The library links them in (image_codec_linked.cpp). The dragonfire command
// instead loads them as a module on the first image it reads or writes
// (cli/image_codec_loader.cpp): OpenImageIO brings some 250 shared libraries
// that take 0.2 s to load, which commands writing no image (validate, schema,
// simulate --skeleton-only) would otherwise pay on every run.
#pragma once

#include <cstddef>
#include <string>
#include <variant>
#include <vector>

namespace dragonfire::core {

enum class PixelType { uint8, half, float32 };

// One header attribute of the file: text, an int, floats (e.g. the 8
// chromaticities), a 4x4 float matrix or a rational (numerator, denominator).
struct ImageAttribute {
    enum class Kind { text, integer, floats, matrix, rational };
    std::string name;
    Kind kind = Kind::text;
    std::string text;
    std::vector<float> floats;  // floats: any count; matrix: 16
    int integers[2] = {0, 0};   // integer: [0]; rational: both
};

// An image to encode in memory. `format` is OpenImageIO's name of the format
// ("png", "openexr") and `extension` the target's (without the dot), which
// must name that format. Pixels are interleaved, of `pixel_type`; each channel
// is stored as channel_types[c], or all as `storage` when that is empty.
struct EncodeRequest {
    std::string target;  // labels messages only: nothing is opened
    std::string extension;
    std::string format;
    int width = 0, height = 0;
    std::vector<std::string> channel_names;
    PixelType storage = PixelType::uint8;
    std::vector<PixelType> channel_types;
    int alpha_channel = -1, z_channel = -1;
    std::vector<ImageAttribute> attributes;
    PixelType pixel_type = PixelType::uint8;
    const void* pixels = nullptr;
};

// A decoded image's Rec. 709 luminance (times alpha where there is one, so
// transparent is dark), rows top first, or why not.
struct DecodedImage {
    int width = 0, height = 0;
    std::vector<float> luminance;
};
struct DecodeLimits {
    int max_side = 0;
    unsigned long long max_pixels = 0;
    std::string readable;  // the "(expected ...)" of a file that does not decode
};
struct DecodeRefusal {
    std::string message;   // what is wrong
    std::string expected;  // what was expected instead
};
using DecodeResult = std::variant<DecodedImage, DecodeRefusal>;

struct ImageCodec {
    // The encoded file; throws std::runtime_error with OpenImageIO's message
    // on one line ("what failed: why").
    std::vector<unsigned char> (*encode)(const EncodeRequest& request);
    // Decodes a file of OpenImageIO format `format` held in memory; `path`
    // labels OpenImageIO's messages and `name` ours. Sizes beyond the limits
    // are refused before any pixel is decoded.
    DecodeResult (*decode_luminance)(const std::string& format, const unsigned char* data, std::size_t size,
                                     const std::string& path, const std::string& name, const DecodeLimits& limits);
};

// The codec: linked in, or the command's loaded module. Throws
// std::runtime_error when the module cannot be loaded.
const ImageCodec& image_codec();

// OpenImageIO's implementation (image_codec_oiio.cpp).
const ImageCodec& oiio_image_codec();

}  // namespace dragonfire::core
