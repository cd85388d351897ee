// The command's image codec (core/io/image_codec.h): OpenImageIO's code as the
// module dragonfire_image_codec.so, loaded on the first image read or written.
// It lies beside the command in the build tree and in
// DRAGONFIRE_CODEC_DIR (lib/dragonfire) relative to it once installed.
#include "core/io/image_codec.h"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace dragonfire::core {
namespace {

constexpr const char* kModule = "dragonfire_image_codec.so";
constexpr const char* kEntry = "dragonfire_image_codec_v1";

std::vector<std::filesystem::path> candidates()
{
    std::error_code error;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
    if (error) return {};
    const std::filesystem::path dir = self.parent_path();
    return {dir / kModule, (dir / DRAGONFIRE_CODEC_DIR / kModule).lexically_normal()};
}

const ImageCodec* load(std::string& failure)
{
    const std::vector<std::filesystem::path> paths = candidates();
    std::string tried;
    for (const std::filesystem::path& path : paths) {
        tried += (tried.empty() ? "" : ", ") + path.string();
        std::error_code error;
        if (!std::filesystem::is_regular_file(path, error)) continue;
        void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (handle == nullptr) {
            const char* why = ::dlerror();
            failure = "cannot load " + path.string() + ": " + (why ? why : "unknown error");
            return nullptr;
        }
        using Entry = const ImageCodec* (*)(const char*);
        const auto entry = reinterpret_cast<Entry>(::dlsym(handle, kEntry));
        const ImageCodec* codec = entry ? entry(DRAGONFIRE_VERSION) : nullptr;
        if (codec == nullptr) {
            failure = path.string() + " is not the image codec of dragonfire " DRAGONFIRE_VERSION +
                      std::string(" (reinstall dragonfire)");
            return nullptr;
        }
        return codec;  // the handle stays open for the process's life
    }
    failure = "the image codec module " + std::string(kModule) + " is missing (looked for " +
              (tried.empty() ? std::string("it beside the command") : tried) + "; reinstall dragonfire)";
    return nullptr;
}

}  // namespace

const ImageCodec& image_codec()
{
    static std::once_flag once;
    static const ImageCodec* codec = nullptr;
    static std::string failure;
    std::call_once(once, [] { codec = load(failure); });
    if (codec == nullptr) throw std::runtime_error(failure);
    return *codec;
}

}  // namespace dragonfire::core
