// What `simulate` and `render` share around their frame loops: starting the
// backend, the lines they print, the end-of-run report.
#pragma once

#include "cli/commands.h"
#include "core/io/output_layout.h"
#include "core/io/stats_writer.h"
#include "core/sim/backend.h"
#include "core/sim/simulation.h"

#include <memory>
#include <string>

namespace dragonfire::cli {

// The backend the options name, or nullptr after printing why it did not
// start (exit 1); with --verbose a note describes it.
std::unique_ptr<core::Backend> start_backend(const SimulateOptions& options);

// "out/shot holds 5 complete frames"
std::string holds(const core::OutputLayout& layout, int frames);

// One --verbose line: the frame, backend, every phase's time, bytes moved.
std::string verbose_frame_line(int frame, int total, const std::string& backend, const core::FrameStats& stats,
                               const core::StatsLineExtras& extras);

// The end of a run: after a signal, the note and 128 + its number; otherwise
// the summary line (unless --quiet) and 0.
int finish_run(const SimulateOptions& options, const core::OutputLayout& layout, int signal_number,
               int frames_done, int total, int complete_frames, int written, double elapsed_seconds);

}  // namespace dragonfire::cli
