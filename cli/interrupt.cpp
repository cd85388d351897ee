#include "cli/interrupt.h"

#include <csignal>

#include <unistd.h>

namespace dragonfire::cli {

namespace {

volatile std::sig_atomic_t received_signal = 0;
volatile std::sig_atomic_t on_terminal = 0;
struct sigaction previous_int {};
struct sigaction previous_term {};

void on_signal(int signal_number)
{
    received_signal = signal_number;
    // Only async-signal-safe calls here: write(2), no iostreams. On a
    // terminal, "\r" and "\033[K" replace the progress line (and the echoed
    // ^C) with the message instead of printing an empty line first.
    static const char erase[] = "\r\033[K";
    static const char message[] = "dragonfire: stopping after the current frame (send the signal again to abort now)\n";
    ssize_t ignored = on_terminal ? ::write(STDERR_FILENO, erase, sizeof erase - 1) : 0;
    ignored = ::write(STDERR_FILENO, message, sizeof message - 1);
    (void)ignored;
}

}  // namespace

InterruptWatch::InterruptWatch()
{
    received_signal = 0;
    on_terminal = ::isatty(STDERR_FILENO) == 1;
    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    // One-shot: the handler resets to the default, so a second signal kills.
    action.sa_flags = SA_RESETHAND;
    ::sigaction(SIGINT, &action, &previous_int);
    ::sigaction(SIGTERM, &action, &previous_term);
}

InterruptWatch::~InterruptWatch()
{
    ::sigaction(SIGINT, &previous_int, nullptr);
    ::sigaction(SIGTERM, &previous_term, nullptr);
}

int InterruptWatch::received() { return received_signal; }

}  // namespace dragonfire::cli
