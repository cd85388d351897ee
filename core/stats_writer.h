// One line of stats.jsonl: a frame's FrameStats plus what only the caller
// knows (the backend's name, the phases it timed itself, such as writing).
#pragma once

#include "core/simulation.h"

#include <string>
#include <utility>
#include <vector>

namespace dragonfire {

struct StatsLineExtras {
    std::string backend;
    // Appended to stats.timings_ms in this order; a phase already present in
    // stats.timings_ms is replaced rather than listed twice.
    std::vector<std::pair<std::string, double>> timings_ms;
};

// A single-line JSON object, without the trailing newline. "frame" is
// stats.frame + 1, so it matches the 1-based file numbers. Keys keep a fixed
// order; floats print in their shortest round-trip form; every field except
// timings_ms is a pure function of the simulation, so two runs of the same
// scene, seed and backend give the same line once timings_ms is dropped.
std::string format_stats_line(const FrameStats& stats, const StatsLineExtras& extras);

}  // namespace dragonfire
