#include "cli/commands.h"

#include "cli/exit_status.h"
#include "cli/scene_loading.h"
#include "core/scene/scene_parse.h"

#include <cstdio>
#include <iostream>
#include <string>

namespace dragonfire::cli {
using namespace dragonfire::core;

namespace {

std::string count_of(std::size_t n, const char* singular, const char* plural)
{
    return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

std::string bytes_text(std::uint64_t bytes)
{
    char text[32];
    if (bytes < 1024 * 1024) {
        std::snprintf(text, sizeof text, "%.1f KiB", static_cast<double>(bytes) / 1024.0);
    } else if (bytes < 1024ull * 1024 * 1024) {
        std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
    } else {
        std::snprintf(text, sizeof text, "%.2f GiB", static_cast<double>(bytes) / (1024.0 * 1024.0 * 1024.0));
    }
    return text;
}

}  // namespace

int run_validate(const std::filesystem::path& scene_file)
{
    const std::optional<Scene> scene = load_scene(scene_file, {}, ProblemLines::plain);
    if (!scene) return exit_invalid_input;
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.2f s", scene->frames / scene->fps);
    std::cout << echo_text(scene_file.string(), 4096) << ": ok (" << count_of(scene->frames, "frame", "frames") << ", "
              << seconds << " at " << scene->fps << " fps; " << count_of(scene->emitters.size(), "emitter", "emitters") << "; "
              << count_of(scene->wind.size(), "wind field", "wind fields") << "; about "
              << bytes_text(estimate_frame_bytes(*scene)) << " of memory per frame)\n";
    return exit_success;
}

}  // namespace dragonfire::cli
