// Reads and validates a scene for a command, with the command-line overrides
// applied before validation so they are checked by the same rules as the file.
#pragma once

#include "core/scene.h"

#include <cstdint>
#include <filesystem>
#include <optional>

namespace dragonfire::cli {

struct SceneOverrides {
    std::optional<int> frames;           // --frames
    std::optional<std::uint32_t> seed;   // --seed
};

// The valid scene, or nullopt after printing every problem to stderr, one
// `json.path: what is wrong (expected ...)` line each, then a summary line.
std::optional<Scene> load_scene(const std::filesystem::path& file, const SceneOverrides& overrides = {});

}  // namespace dragonfire::cli
