// The three subcommands, each returning the process exit status
// (cli/exit_status.h). Argument parsing lives in main.cpp.
#pragma once

#include "cli/frame_range.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace dragonfire::cli {

struct SimulateOptions {
    std::filesystem::path scene;
    std::filesystem::path output;
    std::optional<int> frames;           // overrides scene.frames
    std::optional<FrameRange> frame_range;  // frames written; the scene runs to its last
    std::optional<std::uint32_t> seed;   // overrides scene.seed
    std::string backend = "auto";
    std::string device;                  // OpenCL device: index or name substring
    int threads = 0;                     // 0: all hardware threads
    bool particles = false;
    bool no_render = false;
    bool quiet = false;
    bool verbose = false;
    bool relaxed_math = false;
};

int run_simulate(const SimulateOptions& options);
int run_validate(const std::filesystem::path& scene);
int run_devices();

}  // namespace dragonfire::cli
