#include "core/io/profile_image.h"

#include "core/model/profile.h"
#include "core/util/posix_file.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <initializer_list>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dragonfire::core {
namespace {

constexpr std::string_view kFormats = "PNG, JPEG, TIFF, OpenEXR or BMP image";

// Reports carry the "(expected ...)" of every scene problem.
struct Refusal {
    std::string message;
};
Refusal refuse(const std::string& what, std::string_view expected)
{
    return {what + " (expected " + std::string(expected) + ")"};
}

std::string quoted(const std::filesystem::path& file) { return "\"" + echo_text(file.string(), 4096) + "\""; }


// The whole file, refusing what is not a regular file of at most kMaxProfileImageBytes.
std::variant<std::vector<unsigned char>, Refusal> read_bytes(const std::filesystem::path& file)
{
    const std::string name = quoted(file);
    const std::string readable = "a readable " + std::string(kFormats) + " file";
    const std::string mib = std::to_string(kMaxProfileImageBytes >> 20) + " MiB";
    struct stat info {};
    // Checked before opening: opening a FIFO for reading waits for a writer.
    if (::stat(file.c_str(), &info) != 0) return refuse("cannot read " + name + ": " + std::strerror(errno), readable);
    if (!S_ISREG(info.st_mode)) return refuse(name + " " + file_kind(info.st_mode), "a regular image file");
    const FileDescriptor fd(::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK));
    if (fd.get() < 0 || ::fstat(fd.get(), &info) != 0) {
        return refuse("cannot read " + name + ": " + std::strerror(errno), readable);
    }
    if (!S_ISREG(info.st_mode)) return refuse(name + " " + file_kind(info.st_mode), "a regular image file");
    const std::string small = "an image file of at most " + mib;
    if (static_cast<std::uintmax_t>(std::max<off_t>(info.st_size, 0)) > kMaxProfileImageBytes) {
        return refuse(name + " is " + std::to_string(info.st_size) + " bytes", small);
    }
    std::vector<unsigned char> bytes;
    std::array<unsigned char, 65536> buffer;
    for (;;) {
        const ssize_t n = ::read(fd.get(), buffer.data(), buffer.size());
        if (n == 0) break;
        if (n < 0) {
            if (errno == EINTR) continue;
            return refuse("cannot read " + name + ": " + std::strerror(errno), readable);
        }
        if (bytes.size() + static_cast<std::size_t>(n) > kMaxProfileImageBytes) {
            return refuse(name + " grew past " + mib + " while being read", small);
        }
        bytes.insert(bytes.end(), buffer.begin(), buffer.begin() + n);
    }
    return bytes;
}

// OpenImageIO's format name from the file's first bytes (the name's extension
// may lie, and a reader given memory cannot try the others).
std::optional<std::string> sniff_format(const std::vector<unsigned char>& b)
{
    auto starts = [&](std::initializer_list<unsigned char> magic) {
        return b.size() >= magic.size() && std::equal(magic.begin(), magic.end(), b.begin());
    };
    if (starts({0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'})) return "png";
    if (starts({0xff, 0xd8, 0xff})) return "jpeg";
    if (starts({'I', 'I', 42, 0}) || starts({'M', 'M', 0, 42})) return "tiff";
    if (starts({0x76, 0x2f, 0x31, 0x01})) return "openexr";
    if (starts({'B', 'M'})) return "bmp";
    return std::nullopt;
}

// True when a PNG's chunks all fit in the file and the last is IEND. libpng
// reports a truncated file by longjmp out of OpenImageIO's reader, which
// skips its destructors (a leak) and prints to stderr, so it is refused first.
bool png_complete(const std::vector<unsigned char>& b)
{
    std::size_t at = 8;  // past the signature
    while (b.size() - at >= 12) {
        const std::uint32_t length = (std::uint32_t(b[at]) << 24) | (std::uint32_t(b[at + 1]) << 16) |
                                     (std::uint32_t(b[at + 2]) << 8) | std::uint32_t(b[at + 3]);
        if (length > b.size() - at - 12) return false;
        const bool end = std::equal(b.begin() + std::ptrdiff_t(at + 4), b.begin() + std::ptrdiff_t(at + 8), "IEND");
        at += 12 + std::size_t(length);
        if (end) return true;
    }
    return false;
}

std::string one_line(std::string message)
{
    std::replace(message.begin(), message.end(), '\n', ' ');
    std::replace(message.begin(), message.end(), '\r', ' ');
    while (!message.empty() && message.back() == ' ') message.pop_back();
    return message.empty() ? "unknown error" : message;
}

// Luminance of one pixel of `channels` (1 to 4) floats: gray, gray + alpha,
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

std::optional<Refusal> check_size(const OIIO::ImageSpec& spec, const std::string& name)
{
    const std::string bound = "an image of at most " + std::to_string(kMaxProfileImageSide) + " pixels a side and " +
                              std::to_string(kMaxProfileImagePixels) + " pixels";
    if (spec.depth != 1) return refuse(name + " is a volume of depth " + std::to_string(spec.depth), "a 2D image");
    if (spec.nchannels < 1) return refuse(name + " has no channel", "a grayscale image");
    if (spec.width < 1 || spec.height < 1 || spec.width > kMaxProfileImageSide || spec.height > kMaxProfileImageSide ||
        std::uint64_t(spec.width) * std::uint64_t(spec.height) > kMaxProfileImagePixels) {
        return refuse(name + " is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + " pixels", bound);
    }
    return std::nullopt;
}

// The image's luminance, rows top first, read a band of rows at a time (a
// row of tiles for tiled files: OpenImageIO reads those only as tiles).
std::variant<std::vector<float>, Refusal> read_luminance(OIIO::ImageInput& in, const std::string& name)
{
    const OIIO::ImageSpec& spec = in.spec();
    const int channels = std::min(spec.nchannels, 4);
    const std::size_t width = static_cast<std::size_t>(spec.width);
    const int band = spec.tile_width > 0 ? std::max(spec.tile_height, 1)
                                         : std::max(1, static_cast<int>((1u << 20) / width));
    std::vector<float> gray(width * static_cast<std::size_t>(spec.height));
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
        if (!ok) return refuse("cannot decode " + name + ": " + one_line(in.geterror()), "a readable image");
        float* out = gray.data() + static_cast<std::size_t>(row) * width;
        for (std::size_t i = 0; i < width * static_cast<std::size_t>(rows); ++i) {
            out[i] = luminance(pixels.data() + i * static_cast<std::size_t>(channels), channels);
        }
    }
    return gray;
}

std::variant<std::vector<float>, Refusal> decode_profile(const std::filesystem::path& file)
{
    auto bytes = read_bytes(file);
    if (auto* refusal = std::get_if<Refusal>(&bytes)) return std::move(*refusal);
    const auto& data = std::get<std::vector<unsigned char>>(bytes);
    const std::string name = quoted(file);
    const std::optional<std::string> format = sniff_format(data);
    if (!format) return refuse(name + " is not a " + std::string(kFormats), "a grayscale image file");
    if (*format == "png" && !png_complete(data)) {
        return refuse("cannot decode " + name + ": the PNG is truncated (a chunk runs past the end, or no IEND chunk)",
                      "a complete PNG file");
    }
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::create(*format);
    if (!in || !in->supports("ioproxy")) {
        return refuse("cannot decode " + name + ": no OpenImageIO reader for it", "a grayscale image file");
    }
    // Decoding from memory: OpenImageIO opens no path itself.
    OIIO::Filesystem::IOMemReader memory(data.data(), data.size());
    OIIO::Filesystem::IOProxy* proxy = &memory;
    OIIO::ImageSpec config, spec;
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    if (!in->open(file.string(), spec, config)) {
        return refuse("cannot decode " + name + ": " + one_line(in->geterror()), "a readable " + std::string(kFormats));
    }
    if (auto refusal = check_size(in->spec(), name)) return std::move(*refusal);
    const std::size_t width = static_cast<std::size_t>(in->spec().width);
    auto gray = read_luminance(*in, name);
    in->close();
    if (auto* refusal = std::get_if<Refusal>(&gray)) return std::move(*refusal);
    std::vector<float> profile = profile_from_rows(std::get<std::vector<float>>(gray), width);
    if (profile.empty()) {
        return refuse(name + " has no lit pixel", "a bright flame silhouette on a dark background");
    }
    return profile;
}

}  // namespace

ProfileImage read_profile_image(const std::filesystem::path& file)
{
    auto result = decode_profile(file);
    if (auto* refusal = std::get_if<Refusal>(&result)) return {{}, std::move(refusal->message)};
    return {std::move(std::get<std::vector<float>>(result)), {}};
}

std::vector<SceneProblem> resolve_profile_images(Scene& scene, const std::filesystem::path& folder)
{
    std::vector<SceneProblem> problems;
    for (std::size_t i = 0; i < scene.emitters.size(); ++i) {
        EmitterSettings& emitter = scene.emitters[i];
        if (!emitter.profile_image) continue;
        const std::filesystem::path given(*emitter.profile_image);
        ProfileImage image = read_profile_image(given.is_absolute() ? given : folder / given);
        if (!image.problem.empty()) {
            problems.push_back({"emitters[" + std::to_string(i) + "].profile_image", std::move(image.problem)});
            continue;
        }
        emitter.profile = std::move(image.profile);
        emitter.profile_image.reset();
    }
    return problems;
}

}  // namespace dragonfire::core
