#include "core/io/ply_writer.h"

#include "core/io/atomic_file.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace dragonfire::core {

namespace {

// Particles converted per chunk: 4096 * 40 bytes = 160 KiB, a size at which
// write(2) runs at full speed without a large buffer.
constexpr std::size_t chunk_particles = 4096;

std::uint32_t little_endian_word(std::uint32_t bits)
{
    if constexpr (std::endian::native == std::endian::big) {
        bits = (bits >> 24) | ((bits >> 8) & 0x0000ff00u) | ((bits << 8) & 0x00ff0000u) | (bits << 24);
    }
    return bits;
}

std::uint32_t little_endian_bits(float value) { return little_endian_word(std::bit_cast<std::uint32_t>(value)); }

}  // namespace

std::string ply_header(std::size_t vertex_count, int frame)
{
    std::string header;
    header += "ply\n";
    header += "format binary_little_endian 1.0\n";
    header += "comment dragonfire " DRAGONFIRE_VERSION " frame " + std::to_string(frame) + "\n";
    header += "element vertex " + std::to_string(vertex_count) + "\n";
    for (const char* property : {"x", "y", "z", "temperature", "age", "vx", "vy", "vz"}) {
        header += "property float ";
        header += property;
        header += "\n";
    }
    // The 64-bit particle id as two uint32 (PLY has no 64-bit integers): the
    // spline's id and the particle's index within it; the pair is unique in a
    // frame and a coherent particle keeps it across frames.
    header += "property uint spline\n";
    header += "property uint id\n";
    header += "end_header\n";
    return header;
}

void write_ply(const FireParticles& particles, int frame, AtomicFile& file)
{
    const std::size_t count = particles.size();
    for (const auto* column : {&particles.y, &particles.z, &particles.temperature, &particles.age}) {
        if (column->size() != count) {
            throw std::runtime_error("cannot write " + file.target().string() +
                                     ": fire particle columns have different lengths");
        }
    }
    // Velocities and ids are all there or absent (particles made elsewhere than
    // a simulation): absent ones are written as zero velocity and the index.
    const bool moving = particles.vx.size() == count && particles.vy.size() == count && particles.vz.size() == count;
    const bool identified = particles.id.size() == count;
    const auto absent = [](const auto& v) { return v.empty(); };
    if ((!moving && !(absent(particles.vx) && absent(particles.vy) && absent(particles.vz))) ||
        (!identified && !absent(particles.id))) {
        throw std::runtime_error("cannot write " + file.target().string() +
                                 ": fire particle columns have different lengths");
    }
    file.write(ply_header(count, frame));

    const float* columns[5] = {particles.x.data(), particles.y.data(), particles.z.data(),
                               particles.temperature.data(), particles.age.data()};
    const float* velocity[3] = {particles.vx.data(), particles.vy.data(), particles.vz.data()};
    std::array<std::uint32_t, chunk_particles * 10> chunk;
    for (std::size_t begin = 0; begin < count; begin += chunk_particles) {
        const std::size_t n = std::min(chunk_particles, count - begin);
        std::uint32_t* word = chunk.data();
        for (std::size_t i = begin; i < begin + n; ++i) {
            for (const float* column : columns) *word++ = little_endian_bits(column[i]);
            for (const float* column : velocity) *word++ = little_endian_bits(moving ? column[i] : 0.0f);
            const std::uint64_t id = identified ? particles.id[i] : std::uint64_t(i);
            *word++ = little_endian_word(static_cast<std::uint32_t>(id >> 32));
            *word++ = little_endian_word(static_cast<std::uint32_t>(id));
        }
        file.write(chunk.data(), n * ply_vertex_bytes);
    }
}

void write_ply(const FireParticles& particles, int frame, const std::filesystem::path& file)
{
    write_atomically(file, [&](AtomicFile& out) { write_ply(particles, frame, out); });
}

}  // namespace dragonfire::core
