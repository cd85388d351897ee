// POSIX file handling shared by the readers of user files (scenes, profile
// images): a descriptor that closes itself, and what a non-regular file is,
// in the words messages use.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <string>

namespace dragonfire::core {

class FileDescriptor {
public:
    explicit FileDescriptor(int fd) : fd_(fd) {}
    ~FileDescriptor()
    {
        if (fd_ >= 0) ::close(fd_);
    }
    FileDescriptor(const FileDescriptor&) = delete;
    FileDescriptor& operator=(const FileDescriptor&) = delete;
    int get() const { return fd_; }

private:
    int fd_;
};

// "is a directory", "is a FIFO (named pipe)", ...: why a file is not a regular one.
inline std::string file_kind(mode_t mode)
{
    if (S_ISDIR(mode)) return "is a directory";
    if (S_ISFIFO(mode)) return "is a FIFO (named pipe)";
    if (S_ISCHR(mode)) return "is a character device";
    if (S_ISBLK(mode)) return "is a block device";
    if (S_ISSOCK(mode)) return "is a socket";
    return "is not a regular file";
}

}  // namespace dragonfire::core
