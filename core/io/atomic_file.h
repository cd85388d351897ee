// Files are written whole or not at all, safely even in a folder others can
// write to. Content goes to a new temporary file beside the target, created
// with O_CREAT|O_EXCL|O_NOFOLLOW under an unpredictable name (so a planted
// file or symlink is never opened), written through that descriptor and
// fsynced; it is then renamed over the target (which replaces a symlink
// there rather than following it) and the folder is fsynced, as databases
// do, so the new name survives a power loss.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string_view>

namespace dragonfire::core {

// A file descriptor that closes itself.
class UniqueFd {
public:
    UniqueFd() = default;
    explicit UniqueFd(int fd) : fd_(fd) {}
    ~UniqueFd() { reset(); }
    UniqueFd(UniqueFd&& other) noexcept : fd_(other.release()) {}
    UniqueFd& operator=(UniqueFd&& other) noexcept;
    UniqueFd(const UniqueFd&) = delete;
    UniqueFd& operator=(const UniqueFd&) = delete;

    int get() const { return fd_; }
    explicit operator bool() const { return fd_ >= 0; }
    int release();
    void reset(int fd = -1);

private:
    int fd_ = -1;
};

// One file being written: a temporary until commit(). Destroying it
// uncommitted removes the temporary and leaves the target untouched.
// Every failure throws std::runtime_error naming the target and the system's
// reason ("No space left on device", "File too large").
class AtomicFile {
public:
    explicit AtomicFile(std::filesystem::path target);
    ~AtomicFile();
    AtomicFile(AtomicFile&& other) noexcept;
    AtomicFile& operator=(AtomicFile&&) = delete;
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::filesystem::path& target() const { return target_; }
    const std::filesystem::path& temporary() const { return temporary_; }

    // Appends all of data (retrying short writes).
    void write(const void* data, std::size_t size);
    void write(std::string_view bytes) { write(bytes.data(), bytes.size()); }

    // fsyncs the content. A frame syncs all its files before renaming any,
    // so a full disk (often reported only here) fails before anything moves.
    void sync();
    // Leaves the content's fsync to a later sync_file_system()
    // (Durability::at_end): rename_into_place() then renames at once.
    void defer_sync() { synced_ = true; }
    // sync() if not done, then renames the temporary over the target. The
    // new name is durable only once the folder is synced.
    void rename_into_place();
    // fsyncs the target's folder (one call covers every rename in it).
    void sync_folder();
    // rename_into_place(), then sync_folder().
    void commit();
    // After commit(): the descriptor of the file now at target (stats.jsonl
    // keeps appending to it, immune to the name being swapped meanwhile).
    UniqueFd release_descriptor();

private:
    void remove_temporary() noexcept;

    std::filesystem::path target_;
    std::filesystem::path temporary_;
    UniqueFd folder_;
    UniqueFd file_;
    bool synced_ = false;
    bool committed_ = false;
};

// When a file's bytes are made durable: before its rename (every frame's
// outputs), or once at the end of the run by sync_file_system (the skeleton
// pass, whose small files would otherwise cost three fsyncs a frame). Either
// way a kill leaves each file whole or absent; only a power loss before the
// final sync can lose or cut a deferred one (its checksum then refuses it).
enum class Durability { each_file, at_end };

// Calls write(file) on a new AtomicFile for target, then commits it. On any
// exception the temporary is removed and the exception propagates.
void write_atomically(const std::filesystem::path& target, const std::function<void(AtomicFile&)>& write,
                      Durability durability = Durability::each_file);

// syncfs(2): writes out everything of the file system holding `folder`, the
// files written with Durability::at_end included. Throws std::runtime_error
// naming the folder and the system's reason (a full disk, an I/O error).
void sync_file_system(const std::filesystem::path& folder);

// Convenience: the whole of bytes as target's content.
void write_file_atomically(const std::filesystem::path& target, std::string_view bytes);

// fsyncs a folder, so renames and removals in it are durable.
void sync_folder(const std::filesystem::path& folder);

// True for the names AtomicFile gives its temporaries,
// ".<stem>.tmp-<12 letters or digits><extension>", and for those of earlier
// versions, ".<stem>.tmp<pid>_<n><extension>".
bool is_temporary_name(std::string_view filename);

// Removes the regular files directly in folder whose names are temporaries
// (left by a run that was killed); symlinks, folders and every other name are
// left alone. Returns how many were removed; a missing folder has none.
std::size_t remove_stale_temporaries(const std::filesystem::path& folder);

}  // namespace dragonfire::core
