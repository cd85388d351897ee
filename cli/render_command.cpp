#include "cli/commands.h"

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

#include <csignal>
#include <filesystem>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <system_error>

namespace dragonfire::cli {
using namespace dragonfire::core;

namespace {

// The cache is the OUT of `simulate --skeleton-only`; its skeleton/ folder
// itself is taken too.
OutputLayout cache_layout(const std::filesystem::path& dir)
{
    std::error_code error;
    if (!std::filesystem::is_directory(dir / "skeleton", error) && dir.filename() == "skeleton")
        return OutputLayout(dir.parent_path());
    return OutputLayout(dir);
}

// Every skeleton file the range needs (each frame reads its own and the one
// before), or InvalidInput naming the first missing one.
void check_cache_covers(const OutputLayout& cache, const FrameRange& range)
{
    for (int frame = range.first; frame <= range.last; frame += range.step) {
        for (const int needed : {frame - 1, frame}) {
            if (needed < 1) continue;
            std::error_code error;
            if (!std::filesystem::is_regular_file(cache.skeleton_file(needed), error))
                throw InvalidInput("--skeleton " + echo_argument(cache.root().string()) + ": no skeleton of frame " +
                                   std::to_string(needed) + " (" + cache.skeleton_file(needed).string() +
                                   "; expected the OUT of `dragonfire simulate SCENE --skeleton-only` run to frame " +
                                   std::to_string(range.last) + " or later)");
        }
    }
}

}  // namespace

int run_render(const SimulateOptions& options)
{
    // 1. Everything that can be refused is checked before OUT is touched: the
    // scene, the backend, that the cache has every frame, and that its first
    // frame belongs to this scene and seed.
    const std::optional<Scene> scene = load_scene(options.scene, SceneOverrides{options.frames, options.seed});
    if (!scene) return exit_invalid_input;
    const FrameRange range = options.frame_range.value_or(FrameRange{1, scene->frames, 1});
    const OutputLayout cache = cache_layout(options.skeleton);
    try {
        check_cache_covers(cache, range);
    } catch (const InvalidInput& error) {
        print_error(error.what());
        return exit_invalid_input;
    }
    const std::unique_ptr<Backend> backend = start_backend(options);
    if (!backend) return exit_runtime_failure;
    Simulation simulation(*scene, *backend);
    try {
        restore_skeleton_frame(cache, range.first, simulation);
    } catch (const CheckpointError& error) {
        print_error(error.what());
        return exit_invalid_input;
    }

    // 2. OUT as simulate makes it: locked, stale temporaries gone, stats.jsonl afresh.
    FrameFileKinds kinds;
    kinds.png = !options.no_render && scene->render.png;
    kinds.exr = !options.no_render && scene->render.exr;
    kinds.particles = options.particles;
    kinds.volumes = options.volumes;
    std::signal(SIGXFSZ, SIG_IGN);
    const InterruptWatch interrupt_watch;
    FrameWriter writer(options.output, kinds, scene->render.background);
    const OutputLayout& layout = writer.layout();

    // 3. Every frame independently: its two skeletons in, its files out.
    ProgressLine progress(!options.quiet && stderr_is_terminal(), range.count());
    Image image;
    int written = 0;
    int last = 0;
    for (int frame = range.first; frame <= range.last && InterruptWatch::received() == 0; frame += range.step) {
        try {
            if (frame != range.first) restore_skeleton_frame(cache, frame, simulation);
            StatsLineExtras extras;
            extras.backend = backend->name();
            const FrameStats& stats = writer.write(simulation, image, frame, extras);
            ++written;
            last = frame;
            if (options.verbose)
                progress.print_above(verbose_frame_line(frame, range.last, backend->name(), stats, extras));
            progress.update(written, stats.fire_particles);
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
    return finish_run(options, layout, InterruptWatch::received(), last, range.last, written, written, elapsed);
}

}  // namespace dragonfire::cli
