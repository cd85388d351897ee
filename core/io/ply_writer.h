// Fire and smoke particles as a binary little-endian PLY file, the cache
// format DCCs and point-cloud tools read directly: per vertex x y z
// temperature age vx vy vz density pscale red green blue (float32), spline
// and id (uint32, the particle's 64-bit id in two halves), kind (uchar: 0
// fire, 1 smoke). Fire comes first; a fire particle's density is 0 (it
// carries no soot), a smoke particle's its current optical depth through the
// centre (docs/rendering.md). pscale is the render radius in metres and red
// green blue the linear colour in [0, 1] the splatter gives the particle
// (Houdini's pscale and Cd).
#pragma once

#include "core/model/fire_particles.h"
#include "core/model/scene.h"
#include "core/model/smoke_particles.h"
#include "core/render/camera.h"  // df_render_params

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace dragonfire::core {

class AtomicFile;

// Bytes of one vertex in the payload: thirteen float32, two uint32 and one uchar.
inline constexpr std::size_t ply_vertex_bytes = 13 * sizeof(float) + 2 * sizeof(std::uint32_t) + 1;

// How the frame renders, for each vertex's pscale and colour: the
// splatter's parameters (particle_size, colour mode, temperatures) and the
// smoke's colour.
struct PlyLook {
    df_render_params render{};
    glm::vec3 smoke_color{0.05f, 0.05f, 0.05f};
};

// The look of `scene` at `time` (make_render_params).
PlyLook ply_look(const Scene& scene, double time);
// The look of a default scene at time 0 (for particles made without one).
const PlyLook& default_ply_look();

// The vertex's `kind` values.
inline constexpr unsigned char ply_kind_fire = 0;
inline constexpr unsigned char ply_kind_smoke = 1;

// The complete header, ending with "end_header\n"; frame is the 1-based
// number of the file, recorded in a comment.
std::string ply_header(std::size_t vertex_count, int frame);

// Writes the whole file atomically (core/io/atomic_file.h). The payload is
// converted to little-endian in fixed-size chunks, so memory use does not grow
// with the particle count. Throws std::runtime_error naming the file on failure.
void write_ply(const FireParticles& particles, int frame, const std::filesystem::path& file,
               const PlyLook& look = default_ply_look());
// The same into a file not yet committed (a frame stages all its files first).
void write_ply(const FireParticles& particles, int frame, AtomicFile& file, const PlyLook& look = default_ply_look());
// Fire, then smoke.
void write_ply(const FireParticles& fire, const SmokeParticles& smoke, int frame, const std::filesystem::path& file,
               const PlyLook& look = default_ply_look());
void write_ply(const FireParticles& fire, const SmokeParticles& smoke, int frame, AtomicFile& file,
               const PlyLook& look = default_ply_look());

}  // namespace dragonfire::core
