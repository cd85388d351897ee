#include "cli/commands.h"

#include "backends/registry.h"
#include "cli/diagnostics.h"
#include "cli/exit_status.h"
#include "cli/interrupt.h"
#include "cli/progress.h"
#include "cli/scene_loading.h"
#include "core/io/frame_writer.h"
#include "core/render/image.h"
#include "core/sim/simulation.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace dragonfire::cli {
using namespace dragonfire::core;

namespace {

using Clock = std::chrono::steady_clock;

double milliseconds_since(Clock::time_point start)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// "out/shot holds 5 complete frames"
std::string holds(const OutputLayout& layout, int frames)
{
    return layout.root().string() + " holds " + std::to_string(frames) +
           (frames == 1 ? " complete frame" : " complete frames");
}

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

const char* signal_name(int signal_number) { return signal_number == SIGTERM ? "SIGTERM" : "SIGINT"; }

}  // namespace

int run_simulate(const SimulateOptions& options)
{
    // 1. Everything that can be refused is checked before OUT is touched.
    // (main.cpp has checked the backend name and that OUT is not a file.)
    const std::optional<Scene> scene = load_scene(options.scene, SceneOverrides{options.frames, options.seed});
    if (!scene) return exit_invalid_input;

    BackendOptions backend_options;
    backend_options.threads = options.threads;
    backend_options.device = options.device;
    backend_options.relaxed_math = options.relaxed_math;
    std::unique_ptr<Backend> backend;
    try {
        backend = make_backend(options.backend, backend_options);
    } catch (const BackendError& error) {
        print_error(std::string("--backend ") + options.backend + ": " + error.what());
        return exit_runtime_failure;
    }
    const std::string backend_name = backend->name();
    warn_about_ignored_options(options, backend_name);
    if (options.verbose) print_note("backend " + backend_name + ": " + backend->description());

    Simulation simulation(*scene, *backend);

    // 2. Only now create the output folders, lock OUT against a second run,
    // clear what killed runs left, and start stats.jsonl afresh.
    const int total = scene->frames;
    FrameFileKinds kinds;
    kinds.png = !options.no_render && scene->render.png;
    kinds.exr = !options.no_render && scene->render.exr;
    kinds.particles = options.particles;
    // A file size limit (ulimit -f) must end in an error line, not a kill.
    std::signal(SIGXFSZ, SIG_IGN);
    const InterruptWatch interrupt_watch;
    FrameWriter writer(options.output, kinds, scene->render.background);
    const OutputLayout& layout = writer.layout();
    if (options.verbose && writer.stale_temporaries_removed() > 0) {
        print_note("removed " + std::to_string(writer.stale_temporaries_removed()) + " stale temporary files");
    }

    // 3. The frame loop.
    // A frame range runs the scene from frame 1 and writes only its frames.
    const FrameRange range = options.frame_range.value_or(FrameRange{1, total, 1});
    ProgressLine progress(!options.quiet && stderr_is_terminal(), total);
    Image image;
    int written = 0;
    for (int frame = 1; frame <= total && InterruptWatch::received() == 0; ++frame) {
        try {
            StatsLineExtras extras;
            extras.backend = backend_name;
            simulation.step();
            if (!range.contains(frame)) {
                progress.update(frame, simulation.stats().fire_particles);
                continue;
            }
            const FrameStats& stats = writer.write(simulation, image, frame, extras);
            ++written;
            if (options.verbose) progress.print_above(verbose_frame_line(frame, total, backend_name, stats, extras));
            progress.update(frame, stats.fire_particles);
        } catch (const std::bad_alloc&) {
            progress.clear();
            print_error("frame " + std::to_string(frame) +
                        ": out of memory (try fewer fire.particles_per_segment or a smaller render); " +
                        holds(layout, written));
            return exit_runtime_failure;
        } catch (const std::exception& error) {
            progress.clear();
            print_error("frame " + std::to_string(frame) + ": " + error.what() + "; " + holds(layout, written));
            return exit_runtime_failure;
        }
    }
    const double elapsed = progress.elapsed_seconds();
    progress.clear();

    // A signal during the last frame still counts: the run was stopped.
    if (const int signal_number = InterruptWatch::received(); signal_number != 0) {
        print_note(std::string("stopped by ") + signal_name(signal_number) + " after frame " +
                   std::to_string(simulation.frames_done()) + " of " + std::to_string(total) + "; " +
                   holds(layout, written));
        return exit_signal_base + signal_number;
    }
    if (!options.quiet) {
        char timing[96];
        std::snprintf(timing, sizeof timing, " in %.2f s (%.3f s/frame)", elapsed,
                      written > 0 ? elapsed / written : 0.0);
        std::cout << written << (written == 1 ? " frame" : " frames") << " written to " << layout.root().string()
                  << timing << '\n';
    }
    return exit_success;
}

}  // namespace dragonfire::cli
