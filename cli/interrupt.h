// Ctrl-C handling for long runs: the first SIGINT or SIGTERM asks simulate to
// stop after the current frame (so only complete files are left) and exit
// 128 + the signal, even when that frame was the last; a second one
// terminates at once, as the default action would. The one message it prints
// is a single line starting "dragonfire: ".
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
