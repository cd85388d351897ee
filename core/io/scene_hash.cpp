#include "core/io/scene_hash.h"

#include "core/scene/descriptors.h"

#include <cstdio>

namespace dragonfire::core {

std::uint64_t fnv1a64(std::span<const std::byte> bytes)
{
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (const std::byte b : bytes) {
        h ^= std::to_integer<std::uint64_t>(b);
        h *= 0x100000001b3ull;
    }
    return h;
}

std::uint64_t scene_hash_value(const Scene& scene)
{
    auto json = scene_detail::write_scene(scene);
    json.erase("frames");
    const std::string text = json.dump();
    return fnv1a64(std::as_bytes(std::span<const char>(text.data(), text.size())));
}

std::string scene_hash(const Scene& scene)
{
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(scene_hash_value(scene)));
    return hex;
}

}  // namespace dragonfire::core
