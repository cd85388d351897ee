// Fire particles as a binary little-endian PLY file (x y z temperature age
// vx vy vz float32, then spline id uint32 and particle id uint32), the cache
// format DCCs and point-cloud tools read directly.
#pragma once

#include "core/model/fire_particles.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace dragonfire::core {

class AtomicFile;

// Bytes of one vertex in the payload: eight float32 and two uint32 properties.
inline constexpr std::size_t ply_vertex_bytes = 8 * sizeof(float) + 2 * sizeof(std::uint32_t);

// The complete header, ending with "end_header\n"; frame is the 1-based
// number of the file, recorded in a comment.
std::string ply_header(std::size_t vertex_count, int frame);

// Writes the whole file atomically (core/io/atomic_file.h). The payload is
// converted to little-endian in fixed-size chunks, so memory use does not grow
// with the particle count. Throws std::runtime_error naming the file on failure.
void write_ply(const FireParticles& particles, int frame, const std::filesystem::path& file);
// The same into a file not yet committed (a frame stages all its files first).
void write_ply(const FireParticles& particles, int frame, AtomicFile& file);

}  // namespace dragonfire::core
