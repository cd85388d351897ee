#include "cli/interrupt.h"

#include <csignal>

#include <unistd.h>

namespace dragonfire::cli {

namespace {

volatile std::sig_atomic_t received_signal = 0;
struct sigaction previous_int {};
struct sigaction previous_term {};

void on_signal(int signal_number)
{
    received_signal = signal_number;
    // Only async-signal-safe calls here: write(2), no iostreams.
    static const char message[] =
        "\ndragonfire: stopping after the current frame (send the signal again to abort now)\n";
    const ssize_t ignored = ::write(STDERR_FILENO, message, sizeof message - 1);
    (void)ignored;
}

}  // namespace

InterruptWatch::InterruptWatch()
{
    received_signal = 0;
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
