// Where simulate writes in OUT: frames/frame.NNNN.{png,exr},
// particles/particles.NNNN.ply and stats.jsonl. Numbers start at 1 and are
// zero-padded to 4 digits, or to as many as the last frame number needs.
#pragma once

#include <filesystem>
#include <string>

namespace dragonfire::cli {

class OutputLayout {
public:
    OutputLayout(std::filesystem::path root, int frame_count);

    const std::filesystem::path& root() const { return root_; }
    std::filesystem::path frames_dir() const { return root_ / "frames"; }
    std::filesystem::path particles_dir() const { return root_ / "particles"; }
    std::filesystem::path stats_file() const { return root_ / "stats.jsonl"; }

    // frame is 1-based; extension includes the dot (".png").
    std::filesystem::path frame_image(int frame, const std::string& extension) const;
    std::filesystem::path particle_file(int frame) const;

    // The zero-padded number as it appears in file names.
    std::string padded(int frame) const;

private:
    std::filesystem::path root_;
    int digits_;
};

}  // namespace dragonfire::cli
