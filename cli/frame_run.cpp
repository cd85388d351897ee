#include "cli/frame_run.h"

#include "backends/registry.h"
#include "cli/diagnostics.h"
#include "cli/exit_status.h"

#include <csignal>
#include <cstdio>
#include <iostream>

namespace dragonfire::cli {
using namespace dragonfire::core;

namespace {

void warn_about_ignored_options(const SimulateOptions& options, const std::string& backend)
{
    if (options.quiet) return;
    if (!options.device.empty() && backend != "opencl") {
        print_warning("--device applies only to the opencl backend; the " + backend + " backend ignores it");
    }
    if (options.relaxed_math && backend != "opencl") {
        print_warning("--relaxed-math applies only to the opencl backend; the " + backend + " backend ignores it");
    }
    if (options.threads > 0 && backend == "serial") {
        print_warning("--threads has no effect on the serial backend");
    }
}

const char* signal_name(int signal_number) { return signal_number == SIGTERM ? "SIGTERM" : "SIGINT"; }

}  // namespace

std::unique_ptr<Backend> start_backend(const SimulateOptions& options)
{
    BackendOptions backend_options;
    backend_options.threads = options.threads;
    backend_options.device = options.device;
    backend_options.relaxed_math = options.relaxed_math;
    std::unique_ptr<Backend> backend;
    try {
        // The skeleton pass makes no fire particles, the work a GPU would
        // speed up, and probing OpenCL would be a fifth of its time.
        const bool automatic = options.backend.empty() || options.backend == "auto";
        backend = options.skeleton_only && automatic && options.device.empty()
                      ? make_cpu_backend(backend_options)
                      : make_backend(options.backend, backend_options);
    } catch (const BackendError& error) {
        print_error(std::string("--backend ") + options.backend + ": " + error.what());
        return nullptr;
    }
    warn_about_ignored_options(options, backend->name());
    if (options.verbose) print_note("backend " + backend->name() + ": " + backend->description());
    return backend;
}

std::string holds(const OutputLayout& layout, int frames)
{
    return layout.root().string() + " holds " + std::to_string(frames) +
           (frames == 1 ? " complete frame" : " complete frames");
}

std::string verbose_frame_line(int frame, int total, const std::string& backend, const FrameStats& stats,
                               const StatsLineExtras& extras)
{
    std::string line = "frame " + std::to_string(frame) + "/" + std::to_string(total) + "  backend " + backend + " ";
    char entry[96];
    auto add_timing = [&](const std::string& phase, double ms) {
        std::snprintf(entry, sizeof entry, " %s %.2f ms", phase.c_str(), ms);
        line += entry;
    };
    for (const auto& [phase, ms] : stats.timings_ms) add_timing(phase, ms);
    for (const auto& [phase, ms] : extras.timings_ms) add_timing(phase, ms);
    line += "  transfer " + std::to_string(stats.transfer_bytes) + " B  " + std::to_string(stats.fire_particles) +
            " particles";
    return line;
}

int finish_run(const SimulateOptions& options, const OutputLayout& layout, int signal_number, int frames_done,
               int total, int complete_frames, int written, double elapsed_seconds)
{
    // A signal during the last frame still counts: the run was stopped.
    if (signal_number != 0) {
        print_note(std::string("stopped by ") + signal_name(signal_number) + " after frame " +
                   std::to_string(frames_done) + " of " + std::to_string(total) + "; " +
                   holds(layout, complete_frames));
        return exit_signal_base + signal_number;
    }
    if (!options.quiet) {
        char timing[96];
        std::snprintf(timing, sizeof timing, " in %.2f s (%.3f s/frame)", elapsed_seconds,
                      written > 0 ? elapsed_seconds / written : 0.0);
        std::cout << written << (written == 1 ? " frame" : " frames") << " written to " << layout.root().string()
                  << timing << '\n';
    }
    return exit_success;
}

}  // namespace dragonfire::cli
