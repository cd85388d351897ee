#include "cli/scene_loading.h"

#include "cli/diagnostics.h"
#include "core/scene_parse.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

namespace dragonfire::cli {

namespace {

std::optional<std::string> read_text(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in) return std::nullopt;
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Re-validates the file's JSON with the overrides written into it, so an
// override is held to exactly the file's rules. Keeps `parsed` when the text
// cannot be re-read (the file changed underneath us) with the overrides set
// directly: the command line has already range-checked them.
SceneParseResult apply_overrides(const std::filesystem::path& file, SceneParseResult parsed,
                                 const SceneOverrides& overrides)
{
    const std::optional<std::string> text = read_text(file);
    nlohmann::json json;
    if (text) json = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false, /*ignore_comments=*/true);
    if (!text || !json.is_object()) {
        if (overrides.frames) parsed.scene->frames = *overrides.frames;
        if (overrides.seed) parsed.scene->seed = *overrides.seed;
        return parsed;
    }
    if (overrides.frames) json["frames"] = *overrides.frames;
    if (overrides.seed) json["seed"] = *overrides.seed;
    SceneParseResult result = parse_scene_text(json.dump());
    // Problems in an overridden value name the option the user typed.
    for (SceneProblem& problem : result.problems) {
        if (overrides.frames && problem.path == "frames") problem.path = "--frames";
        if (overrides.seed && problem.path == "seed") problem.path = "--seed";
    }
    return result;
}

}  // namespace

std::optional<Scene> load_scene(const std::filesystem::path& file, const SceneOverrides& overrides)
{
    SceneParseResult result = parse_scene_file(file);
    if (result.problems.empty() && (overrides.frames || overrides.seed)) {
        result = apply_overrides(file, std::move(result), overrides);
    }
    if (!result.problems.empty() || !result.scene) {
        for (const SceneProblem& problem : result.problems) std::cerr << problem.line() << '\n';
        const std::size_t n = result.problems.size();
        print_error(file.string() + ": scene rejected (" + std::to_string(n) +
                    (n == 1 ? " problem" : " problems") + ")");
        return std::nullopt;
    }
    return std::move(result.scene);
}

}  // namespace dragonfire::cli
