// One frame's outputs in OUT as one unit: the images and the PLY are staged,
// synced and renamed together, then the frame's stats.jsonl line is appended,
// last, so stats.jsonl lists exactly the frames whose files are complete.
// Shared by the CLI and the public API (Simulation::write_frame).
#pragma once

#include "core/io/atomic_file.h"
#include "core/io/output_layout.h"
#include "core/io/stats_writer.h"
#include "core/render/image.h"
#include "core/render/volume_grid.h"
#include "core/sim/simulation.h"

#include <glm/vec3.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace dragonfire::core {

struct FrameFileKinds {
    bool png = false;
    bool exr = false;
    bool particles = false;
    bool volumes = false;  // volumes/fire.NNNN.vdb: the simulation's volume()
    bool images() const { return png || exr; }
    bool operator==(const FrameFileKinds&) const = default;
};

class FrameWriter {
public:
    // Creates OUT, locks it against a second writer for the writer's
    // lifetime, creates the folders the kinds need, removes the temporaries
    // killed runs left there, and starts stats.jsonl afresh. Throws
    // std::runtime_error naming the folder or file that cannot be made.
    // Resuming keeps stats.jsonl's complete lines instead (kept_stats_lines)
    // and appends after them.
    FrameWriter(std::filesystem::path out, FrameFileKinds kinds, std::optional<glm::vec3> background,
                bool resume = false);

    // Renders the simulation's current frame into image when images are
    // asked for, then writes frame number `frame` (1-based). Adds the phases
    // it timed to extras. On failure nothing of this frame is left and the
    // exception propagates.
    const FrameStats& write(Simulation& simulation, Image& image, int frame, StatsLineExtras& extras);

    // stats.jsonl lines without their fsync, left to a sync_file_system() at
    // the end of the run (the skeleton pass writes no other frame files).
    void defer_stats_sync() { stats_->defer_sync(); }

    const OutputLayout& layout() const { return layout_; }
    const FrameFileKinds& kinds() const { return kinds_; }
    std::size_t stale_temporaries_removed() const { return stale_removed_; }
    // stats.jsonl's lines from before this writer (resume only).
    const std::vector<std::string>& kept_stats_lines() const { return stats_->kept_lines(); }

private:
    OutputLayout layout_;
    FrameFileKinds kinds_;
    std::optional<glm::vec3> background_;
    std::optional<OutputFolderLock> lock_;
    std::size_t stale_removed_ = 0;
    std::optional<StatsLog> stats_;
};

}  // namespace dragonfire::core
