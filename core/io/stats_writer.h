// One line of stats.jsonl: a frame's FrameStats plus what only the caller
// knows (the backend's name, the phases it timed itself, such as writing).
#pragma once

#include "core/io/atomic_file.h"
#include "core/sim/simulation.h"

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dragonfire::core {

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

// stats.jsonl as an append-only log, one complete line per frame. Opening it
// replaces whatever was at the name with an empty file (atomically, never
// through a symlink); each append is one write(2) of the whole line and an
// fsync, so the log grows linearly and a kill can tear at most the last line.
class StatsLog {
public:
    explicit StatsLog(std::filesystem::path file);
    // Resuming (--resume): keeps the complete lines of the file there (none if
    // there is none), cuts a torn last line, and appends after them.
    struct KeepCompleteLines {};
    StatsLog(std::filesystem::path file, KeepCompleteLines);

    // Appends line and a newline. On failure (a full disk) the file is cut
    // back to its earlier complete lines and std::runtime_error is thrown.
    void append(std::string_view line);
    // Appends without their fsync, left to a sync_file_system() at the end
    // of the run (Durability::at_end: the skeleton pass).
    void defer_sync() { deferred_ = true; }

    const std::filesystem::path& file() const { return file_; }
    // The lines kept when resuming (empty for a fresh log).
    const std::vector<std::string>& kept_lines() const { return kept_; }

private:
    std::filesystem::path file_;
    UniqueFd fd_;
    std::size_t size_ = 0;
    std::vector<std::string> kept_;
    bool deferred_ = false;
};

// The complete lines of a stats.jsonl text, without their newlines. A last
// line without its newline was torn by a kill and counts as absent: every
// reader of stats.jsonl follows this rule.
std::vector<std::string> complete_stats_lines(std::string_view text);

// The "frame" of the last of these lines (nullopt for none). Throws
// std::runtime_error naming `file` when that line is not a stats line.
std::optional<int> last_stats_frame(const std::vector<std::string>& lines, const std::filesystem::path& file);

}  // namespace dragonfire::core
