#include "core/io/image_codec.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

// OpenImageIO's messages may span lines; ours are one line each.
std::string one_line(std::string message)
{
    std::replace(message.begin(), message.end(), '\n', ' ');
    std::replace(message.begin(), message.end(), '\r', ' ');
    while (!message.empty() && message.back() == ' ') message.pop_back();
    return message.empty() ? "unknown error" : message;
}

[[noreturn]] void fail(const std::string& what, const std::string& message = {})
{
    throw std::runtime_error(what + (message.empty() ? std::string() : ": " + one_line(message)));
}

OIIO::TypeDesc type_of(PixelType t)
{
    switch (t) {
    case PixelType::uint8: return OIIO::TypeDesc::UINT8;
    case PixelType::half: return OIIO::TypeDesc::HALF;
    case PixelType::float32: return OIIO::TypeDesc::FLOAT;
    }
    return OIIO::TypeDesc::UNKNOWN;
}

void add_attribute(OIIO::ImageSpec& spec, const ImageAttribute& a)
{
    using Kind = ImageAttribute::Kind;
    switch (a.kind) {
    case Kind::text: spec.attribute(a.name, a.text); break;
    case Kind::integer: spec.attribute(a.name, a.integers[0]); break;
    case Kind::floats:
        spec.attribute(a.name, OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, int(a.floats.size())), a.floats.data());
        break;
    case Kind::matrix:
        if (a.floats.size() != 16) fail("attribute " + a.name + " is not a 4x4 matrix");
        spec.attribute(a.name, OIIO::TypeMatrix, a.floats.data());
        break;
    case Kind::rational: spec.attribute(a.name, OIIO::TypeRational, a.integers); break;
    }
}

// The writer for the target's extension, which must be the expected format.
std::unique_ptr<OIIO::ImageOutput> writer_for(const EncodeRequest& r)
{
    std::unique_ptr<OIIO::ImageOutput> out = r.extension.empty() ? nullptr : OIIO::ImageOutput::create(r.extension);
    if (!out) fail("no OpenImageIO writer for the name's extension", OIIO::geterror());
    if (std::string(out->format_name()) != r.format) fail("the name's extension is not that of a " + r.format + " file");
    // Encoding into memory keeps OpenImageIO from opening any path itself.
    if (!out->supports("ioproxy")) fail("the OpenImageIO writer cannot encode into memory");
    return out;
}

std::vector<unsigned char> encode(const EncodeRequest& r)
{
    std::unique_ptr<OIIO::ImageOutput> out = writer_for(r);
    OIIO::ImageSpec spec(r.width, r.height, static_cast<int>(r.channel_names.size()), type_of(r.storage));
    spec.channelnames = r.channel_names;
    for (const PixelType t : r.channel_types) spec.channelformats.push_back(type_of(t));
    spec.alpha_channel = r.alpha_channel;
    spec.z_channel = r.z_channel;
    for (const ImageAttribute& a : r.attributes) add_attribute(spec, a);
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput memory(bytes);
    OIIO::Filesystem::IOProxy* proxy = &memory;
    spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    // The name only labels OIIO's messages: with an IOProxy nothing is opened.
    if (!out->open(r.target, spec)) fail("open failed", out->geterror());
    if (!out->write_image(type_of(r.pixel_type), r.pixels)) {
        const std::string message = out->geterror();
        out->close();
        fail("write failed", message);
    }
    if (!out->close()) fail("close failed", out->geterror());
    return bytes;
}

// RGB (Rec. 709), RGBA; alpha scales it, so transparent is dark.
float luminance(const float* p, int channels)
{
    switch (channels) {
    case 1: return p[0];
    case 2: return p[0] * p[1];
    case 3: return 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
    default: return (0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]) * p[3];
    }
}

DecodeRefusal refused_size(const OIIO::ImageSpec& spec, const std::string& name, const DecodeLimits& bounds)
{
    const std::string bound = "an image of at most " + std::to_string(bounds.max_side) + " pixels a side and " +
                              std::to_string(bounds.max_pixels) + " pixels";
    if (spec.depth != 1) return {name + " is a volume of depth " + std::to_string(spec.depth), "a 2D image"};
    if (spec.nchannels < 1) return {name + " has no channel", "a grayscale image"};
    if (spec.width < 1 || spec.height < 1 || spec.width > bounds.max_side || spec.height > bounds.max_side ||
        std::uint64_t(spec.width) * std::uint64_t(spec.height) > bounds.max_pixels)
        return {name + " is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + " pixels", bound};
    return {};
}

// The luminance read a band of rows at a time (a row of tiles for tiled
// files: OpenImageIO reads those only as tiles).
DecodeResult read_luminance(OIIO::ImageInput& in, const std::string& name)
{
    const OIIO::ImageSpec& spec = in.spec();
    const int channels = std::min(spec.nchannels, 4);
    const std::size_t width = static_cast<std::size_t>(spec.width);
    const int band = spec.tile_width > 0 ? std::max(spec.tile_height, 1)
                                         : std::max(1, static_cast<int>((1u << 20) / width));
    DecodedImage image;
    image.width = spec.width;
    image.height = spec.height;
    image.luminance.resize(width * static_cast<std::size_t>(spec.height));
    std::vector<float> pixels;
    for (int row = 0; row < spec.height; row += band) {
        const int rows = std::min(band, spec.height - row);
        pixels.resize(width * static_cast<std::size_t>(rows) * static_cast<std::size_t>(channels));
        const int y = spec.y + row;
        const bool ok = spec.tile_width > 0
                            ? in.read_tiles(0, 0, spec.x, spec.x + spec.width, y, y + rows, spec.z, spec.z + 1, 0,
                                            channels, OIIO::TypeDesc::FLOAT, pixels.data())
                            : in.read_scanlines(0, 0, y, y + rows, spec.z, 0, channels, OIIO::TypeDesc::FLOAT,
                                                pixels.data());
        if (!ok) return DecodeRefusal{"cannot decode " + name + ": " + one_line(in.geterror()), "a readable image"};
        float* out = image.luminance.data() + static_cast<std::size_t>(row) * width;
        for (std::size_t i = 0; i < width * static_cast<std::size_t>(rows); ++i)
            out[i] = luminance(pixels.data() + i * static_cast<std::size_t>(channels), channels);
    }
    return image;
}

DecodeResult decode_luminance(const std::string& format, const unsigned char* data, std::size_t size,
                              const std::string& path, const std::string& name, const DecodeLimits& limits)
{
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::create(format);
    if (!in || !in->supports("ioproxy"))
        return DecodeRefusal{"cannot decode " + name + ": no OpenImageIO reader for it", "a grayscale image file"};
    // Decoding from memory: OpenImageIO opens no path itself.
    OIIO::Filesystem::IOMemReader memory(data, size);
    OIIO::Filesystem::IOProxy* proxy = &memory;
    OIIO::ImageSpec config, spec;
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    if (!in->open(path, spec, config))
        return DecodeRefusal{"cannot decode " + name + ": " + one_line(in->geterror()), limits.readable};
    DecodeRefusal refusal = refused_size(in->spec(), name, limits);
    if (!refusal.message.empty()) return refusal;
    DecodeResult result = read_luminance(*in, name);
    in->close();
    return result;
}

}  // namespace

const ImageCodec& oiio_image_codec()
{
    static const ImageCodec codec{&encode, &decode_luminance};
    return codec;
}

}  // namespace dragonfire::core
