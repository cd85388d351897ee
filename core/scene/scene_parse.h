// Reading and validating scene files. Every problem is reported, not just the
// first, each as `json.path: what is wrong (expected ...)`, before any output
// is written.
#pragma once

#include "core/model/scene.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dragonfire::core {

// Limits on what a scene file may be (docs/scene-format.md "Limits").
inline constexpr std::uintmax_t kMaxSceneFileBytes = 64ull << 20;  // 64 MiB
inline constexpr std::size_t kMaxNestingDepth = 64;                // objects and arrays, the root included
// Problems listed in full; the rest of a pathological file's problems are only counted.
inline constexpr std::size_t kMaxListedProblems = 1000;

struct SceneProblem {
    std::string path;     // JSON path, e.g. "emitters[0].radius"; "" for the whole file
    std::string message;  // what is wrong, ending with "(expected ...)"
    std::string line() const { return path.empty() ? message : path + ": " + message; }
};

struct SceneParseResult {
    std::optional<Scene> scene;          // set only when there is no problem
    std::vector<SceneProblem> problems;  // the first kMaxListedProblems problems
    std::size_t unlisted = 0;            // problems found beyond those listed
    std::size_t problem_count() const { return problems.size() + unlisted; }
};

SceneParseResult parse_scene_text(std::string_view json_text);
// Refuses anything but a regular file of at most kMaxSceneFileBytes.
SceneParseResult parse_scene_file(const std::filesystem::path& file);

// Values that replace top-level keys of a parsed scene (the command line's
// --frames and --seed).
struct TopLevelOverrides {
    std::optional<std::int64_t> frames = std::nullopt;
    std::optional<std::int64_t> seed = std::nullopt;
};

// Sets the overridden keys of a scene parse_scene_text accepted. Each value is
// held to its key's rule in the file, then the rules over the whole scene
// (cross-field rules, memory budget) run again. Problems are reported under
// "frames" and "seed"; when there is any, `scene` is left as it was.
std::vector<SceneProblem> apply_overrides(Scene& scene, const TopLevelOverrides& overrides);

// Every problem of a scene built in code, by the same rules and with the same
// messages and paths ("emitters[0].radius") as the same values in a file:
// every key's type, range and vec3 rule, counts, keyframes, the cross-field
// rules and the memory budget. `unlisted`, when given, receives the count of
// problems beyond the kMaxListedProblems returned.
std::vector<SceneProblem> validate_scene(const Scene& scene, std::size_t* unlisted = nullptr);

// Upper bound of the memory one frame needs (spline points, arc tables, fire
// particles, image), used to refuse scenes that would not fit before trying.
std::uint64_t estimate_frame_bytes(const Scene& scene);

// Input text (a key, a file name) made safe to echo in a one-line message:
// invalid UTF-8 becomes U+FFFD, control characters and quotes are escaped as
// in JSON, and text over `max_bytes` is cut on a character boundary, ending in "…".
std::string echo_text(std::string_view text, std::size_t max_bytes = 64);

}  // namespace dragonfire::core
