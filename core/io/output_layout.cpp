#include "core/io/output_layout.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <fcntl.h>
#include <sys/file.h>

namespace dragonfire::core {

OutputLayout::OutputLayout(std::filesystem::path root) : root_(std::move(root)) {}

std::string OutputLayout::padded(int frame)
{
    std::string number = std::to_string(frame);
    if (number.size() < 4) number.insert(0, 4 - number.size(), '0');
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

std::filesystem::path OutputLayout::volume_file(int frame) const
{
    return volumes_dir() / ("fire." + padded(frame) + ".vdb");
}

std::filesystem::path OutputLayout::checkpoint_file(int frame) const
{
    return checkpoints_dir() / ("state." + padded(frame) + ".dfstate");
}

std::filesystem::path OutputLayout::skeleton_file(int frame) const
{
    return skeleton_dir() / ("skeleton." + padded(frame) + ".dfstate");
}

std::size_t OutputLayout::remove_stale_temporaries() const
{
    std::size_t removed = 0;
    for (const std::filesystem::path& folder : {root_, frames_dir(), particles_dir(), checkpoints_dir(), volumes_dir()}) {
        removed += dragonfire::core::remove_stale_temporaries(folder);
    }
    return removed;
}

OutputFolderLock::OutputFolderLock(const std::filesystem::path& folder)
    : folder_(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC))
{
    if (!folder_) {
        throw std::runtime_error("cannot open output folder " + folder.string() + ": " + std::strerror(errno));
    }
    // flock on the folder itself: no lock file appears in OUT, and the lock
    // goes away with the process however it ends. Only a lock held by
    // another process stops the run; a file system without locks (some
    // network mounts: ENOLCK) runs unlocked, as before locking existed.
    if (::flock(folder_.get(), LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
        throw std::runtime_error("-o " + folder.string() +
                                 ": another dragonfire run is writing into this folder (wait for it or pick another "
                                 "folder)");
    }
}

}  // namespace dragonfire::core
