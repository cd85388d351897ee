// The subcommands, each returning the process exit status
// (cli/exit_status.h). Argument parsing lives in main.cpp.
#pragma once

#include "cli/frame_range.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace dragonfire::cli {

struct SimulateOptions {
    std::filesystem::path scene;
    std::filesystem::path output;
    std::optional<int> frames;           // overrides scene.frames
    std::optional<FrameRange> frame_range;  // frames written; the scene runs to its last
    std::optional<std::uint32_t> seed;   // overrides scene.seed
    std::optional<int> checkpoint_every;  // write OUT/checkpoints/state.NNNN.dfstate every K frames
    bool resume = false;                 // continue the run in OUT after its last complete frame
    bool skeleton_only = false;          // write OUT/skeleton/skeleton.NNNN.dfstate, no fire particles or images
    std::filesystem::path skeleton;      // render: the skeleton cache (the OUT of --skeleton-only)
    std::string backend = "auto";
    std::string device;                  // OpenCL device: index or name substring
    int threads = 0;                     // 0: all hardware threads
    bool particles = false;
    bool volumes = false;                // write OUT/volumes/fire.NNNN.vdb
    bool no_render = false;
    bool quiet = false;
    bool verbose = false;
    bool relaxed_math = false;
};

int run_simulate(const SimulateOptions& options);
// Frames from the skeleton cache options.skeleton, each as a full run makes it.
int run_render(const SimulateOptions& options);
int run_validate(const std::filesystem::path& scene);
int run_devices();
// Hands over to `python3 -m dragonfire.farm` (docs/farm.md) with these arguments;
// returns only when Python cannot be started.
int run_farm(const std::vector<std::string>& arguments);

}  // namespace dragonfire::cli
