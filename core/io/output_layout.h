// Where simulate writes in OUT: frames/frame.NNNN.{png,exr},
// particles/particles.NNNN.ply, checkpoints/state.NNNN.dfstate and stats.jsonl. Numbers start at 1 and are
// zero-padded to 4 digits, with more only past 9999 (frame.10000.png), the
// same whatever the run's length, as every DCC's sequence reader expects.
#pragma once

#include "core/io/atomic_file.h"

#include <cstddef>
#include <filesystem>
#include <string>

namespace dragonfire::core {

class OutputLayout {
public:
    explicit OutputLayout(std::filesystem::path root);

    const std::filesystem::path& root() const { return root_; }
    std::filesystem::path frames_dir() const { return root_ / "frames"; }
    std::filesystem::path particles_dir() const { return root_ / "particles"; }
    std::filesystem::path volumes_dir() const { return root_ / "volumes"; }
    std::filesystem::path stats_file() const { return root_ / "stats.jsonl"; }
    // Simulation state after frame N (--checkpoint-every; docs/checkpoints.md).
    std::filesystem::path checkpoints_dir() const { return root_ / "checkpoints"; }
    // The skeleton cache of simulate --skeleton-only: the state after every frame.
    std::filesystem::path skeleton_dir() const { return root_ / "skeleton"; }

    // frame is 1-based; extension includes the dot (".png").
    std::filesystem::path frame_image(int frame, const std::string& extension) const;
    std::filesystem::path particle_file(int frame) const;
    std::filesystem::path volume_file(int frame) const;  // volumes/fire.NNNN.vdb
    std::filesystem::path checkpoint_file(int frame) const;
    std::filesystem::path skeleton_file(int frame) const;

    // The zero-padded number as it appears in file names.
    static std::string padded(int frame);

    // Removes the temporaries killed runs left in OUT and its folders
    // (core/io/atomic_file.h); returns how many.
    std::size_t remove_stale_temporaries() const;

private:
    std::filesystem::path root_;
};

// An exclusive lock on the OUT folder for as long as it lives, so two runs
// never write into (or clean up) one folder at once. Throws
// std::runtime_error naming the folder when another run holds it (or the
// folder cannot be opened).
class OutputFolderLock {
public:
    explicit OutputFolderLock(const std::filesystem::path& folder);

private:
    UniqueFd folder_;
};

}  // namespace dragonfire::core
