// Ctrl-C handling for long runs: the first SIGINT or SIGTERM asks simulate to
// stop after the current frame (so only complete files are left); a second
// one terminates at once, as the default action would.
#pragma once

namespace dragonfire::cli {

// Installs the handlers for its lifetime and restores the previous ones after.
class InterruptWatch {
public:
    InterruptWatch();
    ~InterruptWatch();
    InterruptWatch(const InterruptWatch&) = delete;
    InterruptWatch& operator=(const InterruptWatch&) = delete;

    // The signal received (SIGINT or SIGTERM), or 0 while none was.
    static int received();
};

}  // namespace dragonfire::cli
