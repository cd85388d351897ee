// Runs a program (the CLI, or a shell that wraps it) as a user would: stdin
// from /dev/null, stdout and stderr captured, killed after a time limit. One
// copy for every test that starts the binary.
#pragma once

#include "tests/text_files.h"

#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace dragonfire::testing {

struct ProgramRun {
    int status = -1;  // exit status, or 128 + signal when killed
    bool timed_out = false;
    std::string out, err;
};

// Starts `program` with `args`, stdout and stderr going to capture/out and
// capture/err. Returns its pid, or -1 when it could not start.
inline pid_t spawn_program(const std::string& program, const std::vector<std::string>& args,
                           const std::filesystem::path& capture)
{
    std::vector<std::string> text{program};
    text.insert(text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : text) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, (capture / "out").c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, (capture / "err").c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    pid_t pid = -1;
    const int error = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    return error == 0 ? pid : -1;
}

// Waits for `pid`, killing it after `limit`, and reads what it printed.
inline ProgramRun finish_program(pid_t pid, const std::filesystem::path& capture,
                                 std::chrono::seconds limit = std::chrono::seconds(120))
{
    ProgramRun run;
    if (pid <= 0) return run;
    const auto start = std::chrono::steady_clock::now();
    int wait_status = 0;
    while (::waitpid(pid, &wait_status, WNOHANG) == 0) {
        if (std::chrono::steady_clock::now() - start > limit) {
            run.timed_out = true;
            ::kill(pid, SIGKILL);
            ::waitpid(pid, &wait_status, 0);
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    run.status = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
    run.out = read_text(capture / "out");
    run.err = read_text(capture / "err");
    return run;
}

// spawn_program and finish_program in a capture folder of its own (a test's
// TempDir is named after the test, and an OUT folder must not see it).
inline ProgramRun run_program(const std::string& program, const std::vector<std::string>& args,
                              std::chrono::seconds limit = std::chrono::seconds(120))
{
    static int runs = 0;
    const std::filesystem::path capture =
        std::filesystem::temp_directory_path() /
        ("dragonfire_capture_" + std::to_string(::getpid()) + "_" + std::to_string(runs++));
    std::filesystem::create_directories(capture);
    ProgramRun run = finish_program(spawn_program(program, args, capture), capture, limit);
    std::filesystem::remove_all(capture);
    return run;
}

#ifdef DRAGONFIRE_CLI
inline ProgramRun run_cli(const std::vector<std::string>& args, std::chrono::seconds limit = std::chrono::seconds(120))
{
    return run_program(DRAGONFIRE_CLI, args, limit);
}
#endif

}  // namespace dragonfire::testing
