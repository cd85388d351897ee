// Reading and validating scene files. Every problem is reported, not just the
// first, each as `json.path: what is wrong (expected ...)`, before any output
// is written.
#pragma once

#include "core/scene.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dragonfire {

struct SceneProblem {
    std::string path;     // JSON path, e.g. "emitters[0].radius"; "" for the whole file
    std::string message;  // what is wrong, ending with "(expected ...)"
    std::string line() const { return path.empty() ? message : path + ": " + message; }
};

struct SceneParseResult {
    std::optional<Scene> scene;          // set only when problems is empty
    std::vector<SceneProblem> problems;
};

SceneParseResult parse_scene_text(std::string_view json_text);
SceneParseResult parse_scene_file(const std::filesystem::path& file);

// Upper bound of the memory one frame needs (spline points, arc tables, fire
// particles, image), used to refuse scenes that would not fit before trying.
std::uint64_t estimate_frame_bytes(const Scene& scene);

}  // namespace dragonfire
