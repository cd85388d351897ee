// Reads and validates a scene for a command, with the command-line overrides
// applied to the parsed scene and checked by the same rules as the file.
#pragma once

#include "core/model/scene.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>

namespace dragonfire::cli {
using namespace dragonfire::core;

struct SceneOverrides {
    std::optional<int> frames;           // --frames
    std::optional<std::uint32_t> seed;   // --seed
};

// How problem lines look: `validate` prints the documented
// `json.path: what is wrong (expected ...)`; other commands start every
// error line with "dragonfire: error: ".
enum class ProblemLines { plain, prefixed };

// Problem lines printed at most; a last line counts the rest.
inline constexpr std::size_t kMaxPrintedProblems = 100;

// The valid scene, or nullopt after printing its problems to stderr, one line
// each (at most kMaxPrintedProblems, then "... and N more problems"), then a
// "dragonfire: error: FILE: scene rejected (N problems)" line.
std::optional<Scene> load_scene(const std::filesystem::path& file, const SceneOverrides& overrides = {},
                                ProblemLines lines = ProblemLines::prefixed);

}  // namespace dragonfire::cli
