// Files are written whole or not at all: content goes to a temporary name in
// the destination folder and is renamed over the target only when complete.
#pragma once

#include <filesystem>
#include <functional>
#include <string_view>

namespace dragonfire {

// Calls write(temporary_path), then renames it to target. On any exception the
// temporary file is removed and the exception propagates; target is untouched.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path&)>& write);

// Convenience: the whole of bytes as target's content.
void write_file_atomically(const std::filesystem::path& target, std::string_view bytes);

}  // namespace dragonfire
