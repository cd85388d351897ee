#include "cli/output_layout.h"

#include <algorithm>
#include <utility>

namespace dragonfire::cli {

OutputLayout::OutputLayout(std::filesystem::path root, int frame_count)
    : root_(std::move(root)), digits_(std::max<int>(4, static_cast<int>(std::to_string(frame_count).size())))
{
}

std::string OutputLayout::padded(int frame) const
{
    std::string number = std::to_string(frame);
    if (static_cast<int>(number.size()) < digits_) number.insert(0, digits_ - number.size(), '0');
    return number;
}

std::filesystem::path OutputLayout::frame_image(int frame, const std::string& extension) const
{
    return frames_dir() / ("frame." + padded(frame) + extension);
}

std::filesystem::path OutputLayout::particle_file(int frame) const
{
    return particles_dir() / ("particles." + padded(frame) + ".ply");
}

}  // namespace dragonfire::cli
