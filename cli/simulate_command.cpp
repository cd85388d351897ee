#include "cli/commands.h"

#include "backends/registry.h"
#include "cli/diagnostics.h"
#include "cli/exit_status.h"
#include "cli/interrupt.h"
#include "cli/output_layout.h"
#include "cli/progress.h"
#include "cli/scene_loading.h"
#include "core/atomic_file.h"
#include "core/image.h"
#include "core/image_io.h"
#include "core/ply_writer.h"
#include "core/simulation.h"
#include "core/stats_writer.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace dragonfire::cli {

namespace {

using Clock = std::chrono::steady_clock;

double milliseconds_since(Clock::time_point start)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string joined(const std::vector<std::string>& names)
{
    std::string text;
    for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
    return text;
}

// Unknown names are a typo on the command line (exit 2); a known backend
// that is not compiled in or does not start is a runtime failure (exit 1).
void check_backend_name(const std::string& name)
{
    for (const char* known : {"auto", "serial", "openmp", "opencl"}) {
        if (name == known) return;
    }
    throw InvalidInput("--backend " + name + ": unknown backend (available: auto, " + joined(available_backends()) +
                       ")");
}

// OUT may exist as a folder (files in it are replaced); anything else there
// is refused before any work starts.
void check_output_path(const std::filesystem::path& output)
{
    std::error_code error;
    const auto status = std::filesystem::status(output, error);
    if (std::filesystem::exists(status) && !std::filesystem::is_directory(status)) {
        throw InvalidInput("-o " + output.string() + ": exists and is not a directory (expected a folder to write into)");
    }
}

void create_folder(const std::filesystem::path& folder)
{
    std::error_code error;
    std::filesystem::create_directories(folder, error);
    if (error || !std::filesystem::is_directory(folder)) {
        throw std::runtime_error("cannot create output folder " + folder.string() + ": " +
                                 (error ? error.message() : "a file is in the way"));
    }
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

bool has_phase(const FrameStats& stats, const std::string& phase)
{
    return std::any_of(stats.timings_ms.begin(), stats.timings_ms.end(),
                       [&](const auto& entry) { return entry.first == phase; });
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
    check_backend_name(options.backend);
    check_output_path(options.output);
    const std::optional<Scene> scene = load_scene(options.scene, SceneOverrides{options.frames, options.seed});
    if (!scene) {
        print_note("nothing was written");
        return exit_invalid_input;
    }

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

    // 2. Only now create the output folders.
    const int total = scene->frames;
    const OutputLayout layout(options.output, total);
    const bool write_png = !options.no_render && scene->render.png;
    const bool write_exr = !options.no_render && scene->render.exr;
    const bool render = write_png || write_exr;
    create_folder(layout.root());
    if (render) create_folder(layout.frames_dir());
    if (options.particles) create_folder(layout.particles_dir());

    // 3. The frame loop. stats.jsonl is rewritten whole after every frame, so
    // it always lists exactly the frames whose files are complete.
    const InterruptWatch interrupt_watch;
    ProgressLine progress(!options.quiet && stderr_is_terminal(), total);
    Image image;
    std::string stats_text;
    stats_text.reserve(static_cast<std::size_t>(std::min(total, 1000)) * 512);
    int written = 0;

    for (int frame = 1; frame <= total && InterruptWatch::received() == 0; ++frame) {
        try {
            simulation.step();

            StatsLineExtras extras;
            extras.backend = backend_name;
            if (render) {
                const Clock::time_point render_start = Clock::now();
                simulation.render(image);
                const double render_ms = milliseconds_since(render_start);
                // The simulation times its own render phase; add ours only if it did not.
                if (!has_phase(simulation.stats(), "render")) extras.timings_ms.emplace_back("render", render_ms);

                const Clock::time_point write_start = Clock::now();
                if (write_png) dragonfire::write_png(image, layout.frame_image(frame, ".png"), scene->render.background);
                if (write_exr) dragonfire::write_exr(image, layout.frame_image(frame, ".exr"));
                extras.timings_ms.emplace_back("write_images", milliseconds_since(write_start));
            }
            if (options.particles) {
                const Clock::time_point write_start = Clock::now();
                write_ply(simulation.fire(), frame, layout.particle_file(frame));
                extras.timings_ms.emplace_back("write_particles", milliseconds_since(write_start));
            }

            const FrameStats& stats = simulation.stats();
            stats_text += format_stats_line(stats, extras);
            stats_text += '\n';
            write_file_atomically(layout.stats_file(), stats_text);
            written = frame;

            if (options.verbose) progress.print_above(verbose_frame_line(frame, total, backend_name, stats, extras));
            progress.update(frame, stats.fire_particles);
        } catch (const std::exception& error) {
            progress.clear();
            print_error("frame " + std::to_string(frame) + ": " + error.what() + " (" + layout.root().string() +
                        " holds " + std::to_string(written) + " complete frames)");
            return exit_runtime_failure;
        }
    }
    const double elapsed = progress.elapsed_seconds();
    progress.clear();

    const int signal_number = InterruptWatch::received();
    if (signal_number != 0 && written < total) {
        print_note(std::string("stopped by ") + signal_name(signal_number) + " after frame " + std::to_string(written) +
                   " of " + std::to_string(total) + "; " + layout.root().string() + " holds " +
                   std::to_string(written) + " complete frames");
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
