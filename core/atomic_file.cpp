#include "core/atomic_file.h"

#include <atomic>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include <unistd.h>

namespace dragonfire {

void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path&)>& write)
{
    static std::atomic<unsigned> counter{0};
    // Same folder, so the rename cannot cross file systems; keep the extension
    // so writers that pick a format by extension still see it.
    std::string name = ".";
    name += target.stem().string();
    name += ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    name += target.extension().string();
    std::filesystem::path tmp = target;
    tmp.replace_filename(name);
    try {
        write(tmp);
        std::filesystem::rename(tmp, target);
    } catch (...) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw;
    }
}

void write_file_atomically(const std::filesystem::path& target, std::string_view bytes)
{
    write_atomically(target, [&](const std::filesystem::path& tmp) {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error("cannot open " + tmp.string() + " for writing");
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.flush();
        if (!out) throw std::runtime_error("write failed for " + target.string() + " (disk full?)");
    });
}

}  // namespace dragonfire
