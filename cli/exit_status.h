// Exit statuses of the dragonfire command and the error kinds that map onto
// them (docs/cli.md "Exit codes"; the --help footer says the same).
#pragma once

#include <stdexcept>

namespace dragonfire::cli {

enum ExitStatus : int {
    exit_success = 0,
    exit_runtime_failure = 1,  // backend unavailable, I/O error
    exit_invalid_input = 2,    // scene problems, bad command-line arguments
    // A stop on SIGINT / SIGTERM exits with 128 + the signal number (130 / 143).
    exit_signal_base = 128,
};

inline constexpr const char* exit_status_footer =
    "Exit status:\n"
    "  0        success\n"
    "  1        runtime failure (backend unavailable, I/O error)\n"
    "  2        invalid input (scene problems, bad command-line arguments)\n"
    "  130/143  stopped by SIGINT/SIGTERM after completing the current frame";

// Input the user must fix (a bad argument or scene): exit 2. Everything else
// that is thrown is a runtime failure: exit 1.
struct InvalidInput : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace dragonfire::cli
