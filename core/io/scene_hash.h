// The scene's identity in output headers (EXR, VDB) and checkpoints.
#pragma once

#include "core/model/scene.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace dragonfire::core {

// FNV-1a 64 of bytes.
std::uint64_t fnv1a64(std::span<const std::byte> bytes);

// FNV-1a 64 of the scene in dragonfire's own JSON form (every key, defaults
// included) less `frames`: --frames and --frame-range set it, and it changes
// no frame, so a frame's headers are the same in a full run, a range run and
// a render from the skeleton cache. Equal scenes give equal hashes.
std::uint64_t scene_hash_value(const Scene& scene);

// scene_hash_value as 16 hex digits.
std::string scene_hash(const Scene& scene);

}  // namespace dragonfire::core
