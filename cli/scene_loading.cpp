#include "cli/scene_loading.h"

#include "cli/diagnostics.h"
#include "core/io/profile_image.h"
#include "core/scene/scene_parse.h"

#include <algorithm>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

namespace dragonfire::cli {
using namespace dragonfire::core;

namespace {

const char* plural(std::size_t n) { return n == 1 ? "problem" : "problems"; }

// Applies --frames and --seed to the parsed scene. A problem in an overridden
// value names the option the user typed.
void apply_command_line(SceneParseResult& result, const SceneOverrides& overrides)
{
    TopLevelOverrides values;
    if (overrides.frames) values.frames = *overrides.frames;
    if (overrides.seed) values.seed = *overrides.seed;
    std::vector<SceneProblem> problems = apply_overrides(*result.scene, values);
    if (problems.empty()) return;
    for (SceneProblem& problem : problems) {
        if (overrides.frames && problem.path == "frames") problem.path = "--frames";
        if (overrides.seed && problem.path == "seed") problem.path = "--seed";
    }
    result.scene.reset();
    result.problems = std::move(problems);
}

// Emitters' profile images, relative to the scene file's folder, become their
// profiles (the scene reader opens no file).
void resolve_images(SceneParseResult& result, const std::filesystem::path& file)
{
    std::vector<SceneProblem> problems = resolve_profile_images(*result.scene, file.parent_path());
    if (problems.empty()) return;
    result.scene.reset();
    result.problems = std::move(problems);
}

void print_problems(const std::filesystem::path& file, const SceneParseResult& result, ProblemLines lines)
{
    auto print = [&](const std::string& line) {
        if (lines == ProblemLines::prefixed) print_error(line);
        else std::cerr << line << '\n';
    };
    const std::size_t total = result.problem_count();
    const std::size_t shown = std::min(result.problems.size(), kMaxPrintedProblems);
    for (std::size_t i = 0; i < shown; ++i) print(result.problems[i].line());
    if (total > shown) print("... and " + std::to_string(total - shown) + " more " + plural(total - shown));
    print_error(echo_text(file.string(), 4096) + ": scene rejected (" + std::to_string(total) + " " + plural(total) + ")");
}

}  // namespace

std::optional<Scene> load_scene(const std::filesystem::path& file, const SceneOverrides& overrides, ProblemLines lines)
{
    SceneParseResult result = parse_scene_file(file);
    if (result.scene && (overrides.frames || overrides.seed)) apply_command_line(result, overrides);
    if (result.scene) resolve_images(result, file);
    if (!result.scene) {
        print_problems(file, result, lines);
        return std::nullopt;
    }
    return std::move(result.scene);
}

}  // namespace dragonfire::cli
