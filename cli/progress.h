// The updating progress line on a terminal:
//   frame 12/48  elapsed 3.2 s  ETA 9.6 s  12345 particles
// It redraws in place with '\r' and is erased when done (or destroyed), so
// other messages never end up glued to it.
#pragma once

#include <chrono>
#include <cstddef>
#include <string_view>

namespace dragonfire::cli {

class ProgressLine {
public:
    // enabled: stderr is a terminal and the user did not ask for --quiet.
    ProgressLine(bool enabled, int total_frames);
    ~ProgressLine();
    ProgressLine(const ProgressLine&) = delete;
    ProgressLine& operator=(const ProgressLine&) = delete;

    void update(int frames_done, std::size_t particles);
    // Erases the line if one is shown; the next update draws it again.
    void clear();
    // Prints a whole line on stderr above the progress line.
    void print_above(std::string_view line);

    double elapsed_seconds() const;

private:
    bool enabled_;
    bool shown_ = false;
    int total_;
    std::chrono::steady_clock::time_point start_;
};

// True when stderr is an interactive terminal.
bool stderr_is_terminal();

}  // namespace dragonfire::cli
