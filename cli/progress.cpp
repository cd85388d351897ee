#include "cli/progress.h"

#include <cstdio>
#include <iostream>
#include <string>

#include <unistd.h>

namespace dragonfire::cli {

namespace {

std::string seconds_text(double seconds)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.1f s", seconds);
    return text;
}

}  // namespace

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

ProgressLine::ProgressLine(bool enabled, int total_frames)
    : enabled_(enabled), total_(total_frames), start_(std::chrono::steady_clock::now())
{
}

ProgressLine::~ProgressLine() { clear(); }

double ProgressLine::elapsed_seconds() const
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressLine::update(int frames_done, std::size_t particles)
{
    if (!enabled_) return;
    const double elapsed = elapsed_seconds();
    const double eta = frames_done > 0 ? elapsed / frames_done * (total_ - frames_done) : 0.0;
    // "\033[K" erases what a longer previous line left to the right.
    std::cerr << "\rframe " << frames_done << '/' << total_ << "  elapsed " << seconds_text(elapsed)
              << "  ETA " << seconds_text(eta) << "  " << particles << " particles\033[K" << std::flush;
    shown_ = true;
}

void ProgressLine::clear()
{
    if (!shown_) return;
    std::cerr << "\r\033[K" << std::flush;
    shown_ = false;
}

void ProgressLine::print_above(std::string_view line)
{
    clear();
    std::cerr << line << '\n' << std::flush;
}

}  // namespace dragonfire::cli
