#include "cli/commands.h"

#include "backends/registry.h"
#include "cli/diagnostics.h"
#include "cli/exit_status.h"
#include "cli/frame_run.h"
#include "cli/interrupt.h"
#include "cli/progress.h"
#include "cli/scene_loading.h"
#include "core/io/checkpoint.h"
#include "core/io/frame_writer.h"
#include "core/render/image.h"
#include "core/sim/simulation.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace dragonfire::cli {
using namespace dragonfire::core;

namespace {

// The first frame this run writes: the range's first, or when resuming the
// range's first frame after the last complete one (past range.last when the
// run was complete).
int first_frame_to_write(const FrameRange& range, std::optional<int> last_complete)
{
    if (!last_complete || *last_complete < range.first) return range.first;
    return range.first + ((*last_complete - range.first) / range.step + 1) * range.step;
}

// Restores OUT's newest checkpoint at or before frame `limit`; 0 when there is
// none (the run then simulates from frame 1). Throws CheckpointError.
int restore_nearest_checkpoint(const OutputLayout& layout, Simulation& simulation, int limit, bool verbose)
{
    const std::optional<int> frame = newest_checkpoint_at_or_before(layout, limit);
    if (!frame) return 0;
    restore_checkpoint(layout.checkpoint_file(*frame), simulation);
    if (verbose) print_note("restored " + layout.checkpoint_file(*frame).string());
    return *frame;
}

// A full fresh run starts OUT's history afresh, as it does stats.jsonl: the
// checkpoints of earlier runs go, so OUT's checkpoints describe one run.
void remove_earlier_checkpoints(const OutputLayout& layout)
{
    for (const int frame : checkpoint_frames(layout)) {
        std::error_code ignored;
        std::filesystem::remove(layout.checkpoint_file(frame), ignored);
    }
}

void create_checkpoint_folder(const std::filesystem::path& folder)
{
    std::error_code error;
    std::filesystem::create_directories(folder, error);
    if (error || !std::filesystem::is_directory(folder))
        throw std::runtime_error("cannot create output folder " + folder.string() + ": " +
                                 (error ? error.message() : "a file is in the way"));
}

}  // namespace

int run_simulate(const SimulateOptions& options)
{
    // 1. Everything that can be refused is checked before OUT is touched.
    // (main.cpp has checked the backend name and that OUT is not a file.)
    const std::optional<Scene> scene = load_scene(options.scene, SceneOverrides{options.frames, options.seed});
    if (!scene) return exit_invalid_input;

    const std::unique_ptr<Backend> backend = start_backend(options);
    if (!backend) return exit_runtime_failure;
    const std::string backend_name = backend->name();

    Simulation simulation(*scene, *backend);
    const int total = scene->frames;
    const FrameRange range = options.frame_range.value_or(FrameRange{1, total, 1});
    const OutputLayout out_layout(options.output);
    // A run that is not resumed knows where it starts before OUT is touched:
    // the newest checkpoint before the range's first frame, or frame 1.
    int restored = 0;
    if (!options.resume) {
        try {
            restored = restore_nearest_checkpoint(out_layout, simulation, range.first - 1, options.verbose);
        } catch (const CheckpointError& error) {
            print_error(error.what());
            return exit_invalid_input;
        }
    }

    // 2. Only now create the output folders, lock OUT against a second run,
    // clear what killed runs left, and start stats.jsonl afresh (or, resuming,
    // keep its complete lines).
    FrameFileKinds kinds;
    kinds.png = !options.no_render && !options.skeleton_only && scene->render.png;
    kinds.exr = !options.no_render && !options.skeleton_only && scene->render.exr;
    kinds.particles = options.particles && !options.skeleton_only;
    // The skeleton pass: everything but the fire particles, the most of a frame's cost.
    if (options.skeleton_only) simulation.set_fire_particles(false);
    kinds.volumes = options.volumes && !options.skeleton_only;
    // A file size limit (ulimit -f) must end in an error line, not a kill.
    std::signal(SIGXFSZ, SIG_IGN);
    const InterruptWatch interrupt_watch;
    FrameWriter writer(options.output, kinds, scene->render.background, options.resume);
    const OutputLayout& layout = writer.layout();
    if (options.verbose && writer.stale_temporaries_removed() > 0) {
        print_note("removed " + std::to_string(writer.stale_temporaries_removed()) + " stale temporary files");
    }
    // Resuming continues after the last frame stats.jsonl lists (none: the run
    // starts afresh), from the newest checkpoint before the next frame.
    int first_written = range.first;
    const int kept = static_cast<int>(writer.kept_stats_lines().size());
    if (options.resume) {
        try {
            const std::optional<int> last = last_stats_frame(writer.kept_stats_lines(), layout.stats_file());
            first_written = first_frame_to_write(range, last);
            restored = restore_nearest_checkpoint(layout, simulation, std::min(first_written, total + 1) - 1,
                                                  options.verbose);
            if (!options.quiet && last)
                print_note("resuming after frame " + std::to_string(*last) +
                           (restored > 0 ? " from " + layout.checkpoint_file(restored).string()
                                         : std::string(" (no checkpoint: simulating from frame 1)")));
        } catch (const std::exception& error) {
            print_error(error.what());
            return exit_invalid_input;
        }
    } else if (!options.frame_range) {
        remove_earlier_checkpoints(layout);
    }
    const int every = options.checkpoint_every.value_or(0);
    if (every > 0) create_checkpoint_folder(layout.checkpoints_dir());
    if (options.skeleton_only) {
        create_checkpoint_folder(layout.skeleton_dir());
        // Its files are small and many: one file-system sync at the end
        // instead of three fsyncs a frame (a kill still leaves them whole).
        writer.defer_stats_sync();
    }

    // 3. The frame loop. Frames before the first one written (since frame 1
    // or the checkpoint) are simulated, not written.
    ProgressLine progress(!options.quiet && stderr_is_terminal(), total);
    Image image;
    int written = 0;
    for (int frame = restored + 1; frame <= total && InterruptWatch::received() == 0; ++frame) {
        try {
            StatsLineExtras extras;
            extras.backend = backend_name;
            simulation.step();
            if (frame >= first_written && range.contains(frame)) {
                // The skeleton before the stats line: stats.jsonl lists the frames whose files are complete.
                if (options.skeleton_only)
                    write_checkpoint(layout.skeleton_file(frame), simulation, Durability::at_end);
                const FrameStats& stats = writer.write(simulation, image, frame, extras);
                ++written;
                if (options.verbose)
                    progress.print_above(verbose_frame_line(frame, total, backend_name, stats, extras));
            }
            // After the frame's files and stats line: a checkpoint never runs
            // ahead of the frames stats.jsonl lists.
            if (every > 0 && frame % every == 0) write_checkpoint(layout.checkpoint_file(frame), simulation);
            progress.update(frame, simulation.stats().fire_particles);
        } catch (const std::bad_alloc&) {
            progress.clear();
            print_error("frame " + std::to_string(frame) +
                        ": out of memory (try fewer fire.particles_per_segment or a smaller render); " +
                        holds(layout, kept + written));
            return exit_runtime_failure;
        } catch (const std::exception& error) {
            progress.clear();
            print_error("frame " + std::to_string(frame) + ": " + error.what() + "; " + holds(layout, kept + written));
            return exit_runtime_failure;
        }
    }
    if (options.skeleton_only) {
        try {
            sync_file_system(layout.root());
        } catch (const std::exception& error) {
            progress.clear();
            print_error(std::string(error.what()) + "; the skeleton cache in " + layout.root().string() +
                        " may be incomplete after a power loss: run the pass again");
            return exit_runtime_failure;
        }
    }
    const double elapsed = progress.elapsed_seconds();
    progress.clear();

    return finish_run(options, layout, InterruptWatch::received(), simulation.frames_done(), total, kept + written,
                      written, elapsed);
}

}  // namespace dragonfire::cli
