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
#include <new>
#include <optional>
#include <set>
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

void create_folder(const std::filesystem::path& folder)
{
    std::error_code error;
    std::filesystem::create_directories(folder, error);
    if (error || !std::filesystem::is_directory(folder)) {
        throw std::runtime_error("cannot create output folder " + folder.string() + ": " +
                                 (error ? error.message() : "a file is in the way"));
    }
}

// "out/shot holds 5 complete frames"
std::string holds(const OutputLayout& layout, int frames)
{
    return layout.root().string() + " holds " + std::to_string(frames) +
           (frames == 1 ? " complete frame" : " complete frames");
}

// One frame's files: each is written to a temporary and synced before any is
// renamed into place, so a full disk stops the frame with none of its files
// moved. After a failed rename or stats line, roll_back() removes those that
// were, so stats.jsonl and the files always agree.
class FrameFiles {
public:
    AtomicFile& stage(const std::filesystem::path& target) { return staged_.emplace_back(target); }

    void commit()
    {
        for (AtomicFile& file : staged_) file.sync();
        for (AtomicFile& file : staged_) {
            file.rename_into_place();
            committed_.push_back(file.target());
        }
        // One fsync per folder makes all its renames durable.
        std::set<std::filesystem::path> synced;
        for (AtomicFile& file : staged_) {
            if (synced.insert(file.target().parent_path()).second) file.sync_folder();
        }
    }

    void roll_back() noexcept
    {
        try {
            for (const std::filesystem::path& file : committed_) {
                std::error_code ignored;
                std::filesystem::remove(file, ignored);
                sync_folder(file.parent_path());
            }
        } catch (...) {
            // Best effort: the run is failing already and says so.
        }
        committed_.clear();
    }

private:
    std::vector<AtomicFile> staged_;
    std::vector<std::filesystem::path> committed_;
};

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

// What the frame loop needs besides the simulation.
struct FrameJob {
    const OutputLayout& layout;
    const Scene& scene;
    bool write_png = false;
    bool write_exr = false;
    bool write_particles = false;
};

// Simulates, renders and writes one frame; its stats line goes last, so
// stats.jsonl lists exactly the frames whose files are complete.
const FrameStats& write_frame(const FrameJob& job, int frame, Simulation& simulation, Image& image,
                              StatsLog& stats_log, FrameFiles& files, StatsLineExtras& extras)
{
    simulation.step();
    if (job.write_png || job.write_exr) {
        const Clock::time_point render_start = Clock::now();
        simulation.render(image);
        const double render_ms = milliseconds_since(render_start);
        // The simulation times its own render phase; add ours only if it did not.
        if (!has_phase(simulation.stats(), "render")) extras.timings_ms.emplace_back("render", render_ms);

        const Clock::time_point write_start = Clock::now();
        if (job.write_png) {
            write_png(image, files.stage(job.layout.frame_image(frame, ".png")), job.scene.render.background);
        }
        if (job.write_exr) write_exr(image, files.stage(job.layout.frame_image(frame, ".exr")));
        extras.timings_ms.emplace_back("write_images", milliseconds_since(write_start));
    }
    if (job.write_particles) {
        const Clock::time_point write_start = Clock::now();
        write_ply(simulation.fire(), frame, files.stage(job.layout.particle_file(frame)));
        extras.timings_ms.emplace_back("write_particles", milliseconds_since(write_start));
    }
    files.commit();
    const FrameStats& stats = simulation.stats();
    stats_log.append(format_stats_line(stats, extras));
    return stats;
}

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
    const OutputLayout layout(options.output);
    FrameJob job{layout, *scene};
    job.write_png = !options.no_render && scene->render.png;
    job.write_exr = !options.no_render && scene->render.exr;
    job.write_particles = options.particles;
    // A file size limit (ulimit -f) must end in an error line, not a kill.
    std::signal(SIGXFSZ, SIG_IGN);
    const InterruptWatch interrupt_watch;
    create_folder(layout.root());
    const OutputFolderLock lock(layout.root());
    if (job.write_png || job.write_exr) create_folder(layout.frames_dir());
    if (job.write_particles) create_folder(layout.particles_dir());
    const std::size_t stale = layout.remove_stale_temporaries();
    if (options.verbose && stale > 0) print_note("removed " + std::to_string(stale) + " stale temporary files");
    StatsLog stats_log(layout.stats_file());

    // 3. The frame loop.
    ProgressLine progress(!options.quiet && stderr_is_terminal(), total);
    Image image;
    int written = 0;
    for (int frame = 1; frame <= total && InterruptWatch::received() == 0; ++frame) {
        FrameFiles files;
        try {
            StatsLineExtras extras;
            extras.backend = backend_name;
            const FrameStats& stats = write_frame(job, frame, simulation, image, stats_log, files, extras);
            written = frame;
            if (options.verbose) progress.print_above(verbose_frame_line(frame, total, backend_name, stats, extras));
            progress.update(frame, stats.fire_particles);
        } catch (const std::bad_alloc&) {
            files.roll_back();
            progress.clear();
            print_error("frame " + std::to_string(frame) +
                        ": out of memory (try fewer fire.particles_per_segment or a smaller render); " +
                        holds(layout, written));
            return exit_runtime_failure;
        } catch (const std::exception& error) {
            files.roll_back();
            progress.clear();
            print_error("frame " + std::to_string(frame) + ": " + error.what() + "; " + holds(layout, written));
            return exit_runtime_failure;
        }
    }
    const double elapsed = progress.elapsed_seconds();
    progress.clear();

    // A signal during the last frame still counts: the run was stopped.
    if (const int signal_number = InterruptWatch::received(); signal_number != 0) {
        print_note(std::string("stopped by ") + signal_name(signal_number) + " after frame " + std::to_string(written) +
                   " of " + std::to_string(total) + "; " + holds(layout, written));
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
