#include "core/io/frame_writer.h"

#include "core/io/exr_metadata.h"
#include "core/io/image_io.h"
#include "core/io/ply_writer.h"
#include "core/io/vdb_writer.h"
#include "core/render/camera.h"

#include <algorithm>
#include <chrono>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>

namespace dragonfire::core {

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

bool has_phase(const FrameStats& stats, const std::string& phase)
{
    return std::any_of(stats.timings_ms.begin(), stats.timings_ms.end(),
                       [&](const auto& entry) { return entry.first == phase; });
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

}  // namespace

FrameWriter::FrameWriter(std::filesystem::path out, FrameFileKinds kinds, std::optional<glm::vec3> background,
                         bool resume)
    : layout_(std::move(out)), kinds_(kinds), background_(background)
{
    create_folder(layout_.root());
    lock_.emplace(layout_.root());
    if (kinds_.images()) create_folder(layout_.frames_dir());
    if (kinds_.particles) create_folder(layout_.particles_dir());
    if (kinds_.volumes) create_folder(layout_.volumes_dir());
    stale_removed_ = layout_.remove_stale_temporaries();
    if (resume) {
        stats_.emplace(layout_.stats_file(), StatsLog::KeepCompleteLines{});
    } else {
        stats_.emplace(layout_.stats_file());
    }
}

const FrameStats& FrameWriter::write(Simulation& simulation, Image& image, int frame, StatsLineExtras& extras)
{
    FrameFiles files;
    try {
        if (kinds_.images()) {
            const Clock::time_point render_start = Clock::now();
            simulation.render(image);
            const double render_ms = milliseconds_since(render_start);
            // The simulation times its own render phase; add ours only if it did not.
            if (!has_phase(simulation.stats(), "render")) extras.timings_ms.emplace_back("render", render_ms);

            const Clock::time_point write_start = Clock::now();
            if (kinds_.png) write_png(image, files.stage(layout_.frame_image(frame, ".png")), background_);
            if (kinds_.exr) {
                const Scene& scene = simulation.scene();
                const ExrMetadata metadata =
                    exr_metadata(scene, make_camera(scene.render, simulation.time()), frame);
                write_exr(image, files.stage(layout_.frame_image(frame, ".exr")), &metadata);
            }
            extras.timings_ms.emplace_back("write_images", milliseconds_since(write_start));
        }
        if (kinds_.particles) {
            const Clock::time_point write_start = Clock::now();
            write_ply(simulation.fire(), simulation.smoke(), frame, files.stage(layout_.particle_file(frame)),
                      ply_look(simulation.scene(), simulation.time()));
            extras.timings_ms.emplace_back("write_particles", milliseconds_since(write_start));
        }
        if (kinds_.volumes) {
            const Scene& scene = simulation.scene();
            const VolumeGrid& grid = simulation.volume();  // the simulation times its rasterization
            const Clock::time_point write_start = Clock::now();
            VdbFrameInfo info;
            info.frame = frame;
            info.fps = scene.fps;
            info.scene_hash = scene_hash(scene);
            info.half = scene.volume.half;
            info.ambient_temperature = grid.ambient_temperature;
            write_vdb(grid, info, files.stage(layout_.volume_file(frame)));
            extras.timings_ms.emplace_back("write_volumes", milliseconds_since(write_start));
        }
        files.commit();
        stats_->append(format_stats_line(simulation.stats(), extras));
    } catch (...) {
        files.roll_back();
        throw;
    }
    return simulation.stats();
}

}  // namespace dragonfire::core
