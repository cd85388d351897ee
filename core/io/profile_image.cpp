#include "core/io/profile_image.h"

#include "core/io/image_codec.h"

#include "core/model/profile.h"
#include "core/util/posix_file.h"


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
    DecodeLimits limits;
    limits.max_side = kMaxProfileImageSide;
    limits.max_pixels = kMaxProfileImagePixels;
    limits.readable = "a readable " + std::string(kFormats);
    DecodeResult decoded;
    try {
        decoded = image_codec().decode_luminance(*format, data.data(), data.size(), file.string(), name, limits);
    } catch (const std::exception& error) {  // the command's codec module did not load
        return refuse("cannot decode " + name + ": " + error.what(), "a grayscale image file");
    }
    if (const auto* refusal = std::get_if<DecodeRefusal>(&decoded)) return refuse(refusal->message, refusal->expected);
    const DecodedImage& gray = std::get<DecodedImage>(decoded);
    std::vector<float> profile = profile_from_rows(gray.luminance, static_cast<std::size_t>(gray.width));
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
