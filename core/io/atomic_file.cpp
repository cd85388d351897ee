#include "core/io/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <random>
#include <regex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include <fcntl.h>
#include <unistd.h>

namespace dragonfire::core {

namespace {

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& file, int error)
{
    throw std::runtime_error("cannot " + what + " " + file.string() + ": " + std::strerror(error));
}

std::filesystem::path folder_of(const std::filesystem::path& file)
{
    return file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
}

UniqueFd open_folder(const std::filesystem::path& folder, const std::filesystem::path& target)
{
    UniqueFd fd(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (!fd) fail("write", target, errno);
    return fd;
}

// 12 of 62 symbols: about 71 bits from the system's entropy source, so the
// name cannot be guessed and planted in advance. (mkstemps would force mode
// 0600 and cannot create relative to an open folder.)
std::string random_suffix()
{
    static constexpr char symbols[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
    std::random_device entropy;
    std::uniform_int_distribution<int> pick(0, sizeof symbols - 2);
    std::string suffix(12, ' ');
    for (char& c : suffix) c = symbols[pick(entropy)];
    return suffix;
}

std::string temporary_name(const std::filesystem::path& target)
{
    // The extension stays last so a temporary is recognisable by kind.
    std::string name = ".";
    name += target.stem().string();
    name += ".tmp-";
    name += random_suffix();
    name += target.extension().string();
    return name;
}

}  // namespace

UniqueFd& UniqueFd::operator=(UniqueFd&& other) noexcept
{
    if (this != &other) reset(other.release());
    return *this;
}

int UniqueFd::release() { return std::exchange(fd_, -1); }

void UniqueFd::reset(int fd)
{
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
}

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target))
{
    folder_ = open_folder(folder_of(target_), target_);
    // O_EXCL|O_NOFOLLOW: fail rather than open anything already at the name.
    for (int attempt = 0; attempt < 100 && !file_; ++attempt) {
        const std::string name = temporary_name(target_);
        file_.reset(::openat(folder_.get(), name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666));
        if (file_) {
            temporary_ = folder_of(target_) / name;
        } else if (errno != EEXIST) {
            fail("write", target_, errno);
        }
    }
    if (!file_) fail("write", target_, EEXIST);
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : target_(std::move(other.target_)),
      temporary_(std::move(other.temporary_)),
      folder_(std::move(other.folder_)),
      file_(std::move(other.file_)),
      synced_(other.synced_),
      committed_(std::exchange(other.committed_, true))
{
}

AtomicFile::~AtomicFile()
{
    if (!committed_) remove_temporary();
}

void AtomicFile::remove_temporary() noexcept
{
    if (!folder_ || temporary_.empty()) return;
    file_.reset();
    ::unlinkat(folder_.get(), temporary_.filename().c_str(), 0);
}

void AtomicFile::write(const void* data, std::size_t size)
{
    const char* bytes = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t written = ::write(file_.get(), bytes, size);
        if (written < 0 && errno == EINTR) continue;
        if (written < 0) fail("write", target_, errno);
        if (written == 0) fail("write", target_, ENOSPC);
        bytes += written;
        size -= static_cast<std::size_t>(written);
    }
    synced_ = false;
}

void AtomicFile::sync()
{
    if (::fsync(file_.get()) != 0) fail("write", target_, errno);
    synced_ = true;
}

void AtomicFile::rename_into_place()
{
    if (committed_) return;
    if (!synced_) sync();
    const std::string name = target_.filename().string();
    if (::renameat(folder_.get(), temporary_.filename().c_str(), folder_.get(), name.c_str()) != 0) {
        fail("write", target_, errno);
    }
    committed_ = true;
}

void AtomicFile::sync_folder()
{
    if (::fsync(folder_.get()) != 0) fail("sync the folder of", target_, errno);
}

void AtomicFile::commit()
{
    rename_into_place();
    sync_folder();
}

UniqueFd AtomicFile::release_descriptor()
{
    if (!committed_) throw std::logic_error("AtomicFile::release_descriptor before commit");
    return std::move(file_);
}

void write_atomically(const std::filesystem::path& target, const std::function<void(AtomicFile&)>& write,
                      Durability durability)
{
    AtomicFile file(target);
    write(file);
    if (durability == Durability::at_end) {
        file.defer_sync();
        file.rename_into_place();
    } else {
        file.commit();
    }
}

void sync_file_system(const std::filesystem::path& folder)
{
    const UniqueFd fd(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (!fd || ::syncfs(fd.get()) != 0) fail("write", folder, errno);
}

void write_file_atomically(const std::filesystem::path& target, std::string_view bytes)
{
    write_atomically(target, [&](AtomicFile& file) { file.write(bytes); });
}

void sync_folder(const std::filesystem::path& folder)
{
    const UniqueFd fd = open_folder(folder, folder);
    if (::fsync(fd.get()) != 0) fail("sync the folder", folder, errno);
}

bool is_temporary_name(std::string_view filename)
{
    static const std::regex current(R"(\..+\.tmp-[A-Za-z0-9]{12}(\.[A-Za-z0-9]+)?)");
    static const std::regex legacy(R"(\..+\.tmp[0-9]+_[0-9]+(\.[A-Za-z0-9]+)?)");
    const std::string name(filename);
    return std::regex_match(name, current) || std::regex_match(name, legacy);
}

std::size_t remove_stale_temporaries(const std::filesystem::path& folder)
{
    std::error_code error;
    std::size_t removed = 0;
    for (std::filesystem::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
        // symlink_status: a symlink is never ours, whatever its name.
        std::error_code ignored;
        if (!std::filesystem::is_regular_file(it->symlink_status(ignored))) continue;
        if (!is_temporary_name(it->path().filename().string())) continue;
        if (std::filesystem::remove(it->path(), ignored)) ++removed;
    }
    if (removed > 0) sync_folder(folder);
    return removed;
}

}  // namespace dragonfire::core
