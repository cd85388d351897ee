#include "core/io/ply_writer.h"

#include "core/io/atomic_file.h"
#include "core/render/camera.h"
#include "core/render/shading.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace dragonfire::core {

namespace {

// Particles converted per chunk: 4096 * 61 bytes = 244 KiB, a size at which
// write(2) runs at full speed without a large buffer.
constexpr std::size_t chunk_particles = 4096;

std::uint32_t little_endian_word(std::uint32_t bits)
{
    if constexpr (std::endian::native == std::endian::big) {
        bits = (bits >> 24) | ((bits >> 8) & 0x0000ff00u) | ((bits << 8) & 0x00ff0000u) | (bits << 24);
    }
    return bits;
}

// One vertex, in the header's order, as little-endian bytes.
struct Vertex {
    float values[13];  // x y z temperature age vx vy vz density pscale red green blue
    std::uint64_t id;
    unsigned char kind;
};

unsigned char* put_word(unsigned char* out, std::uint32_t word)
{
    const std::uint32_t le = little_endian_word(word);
    std::memcpy(out, &le, sizeof le);
    return out + sizeof le;
}

unsigned char* put_vertex(unsigned char* out, const Vertex& v)
{
    for (float value : v.values) out = put_word(out, std::bit_cast<std::uint32_t>(value));
    out = put_word(out, static_cast<std::uint32_t>(v.id >> 32));
    out = put_word(out, static_cast<std::uint32_t>(v.id));
    *out++ = v.kind;
    return out;
}

// Writes `count` vertices made by vertex(i) in fixed-size chunks.
template <class MakeVertex>
void write_vertices(AtomicFile& file, std::size_t count, MakeVertex vertex)
{
    std::vector<unsigned char> chunk(chunk_particles * ply_vertex_bytes);
    for (std::size_t begin = 0; begin < count; begin += chunk_particles) {
        const std::size_t n = std::min(chunk_particles, count - begin);
        unsigned char* out = chunk.data();
        for (std::size_t i = begin; i < begin + n; ++i) out = put_vertex(out, vertex(i));
        file.write(chunk.data(), n * ply_vertex_bytes);
    }
}

[[noreturn]] void uneven(const AtomicFile& file, const char* what)
{
    throw std::runtime_error("cannot write " + file.target().string() + ": " + what +
                             " particle columns have different lengths");
}

// Velocities and ids are all there or absent (particles made elsewhere than
// a simulation): absent ones are written as zero velocity and the index.
struct FireColumns {
    bool moving = false;
    bool identified = false;
};

FireColumns check_fire(const FireParticles& particles, const AtomicFile& file)
{
    const std::size_t count = particles.size();
    for (const auto* column : {&particles.y, &particles.z, &particles.temperature, &particles.age}) {
        if (column->size() != count) uneven(file, "fire");
    }
    FireColumns c;
    c.moving = particles.vx.size() == count && particles.vy.size() == count && particles.vz.size() == count;
    c.identified = particles.id.size() == count;
    const auto absent = [](const auto& v) { return v.empty(); };
    if ((!c.moving && !(absent(particles.vx) && absent(particles.vy) && absent(particles.vz))) ||
        (!c.identified && !absent(particles.id))) {
        uneven(file, "fire");
    }
    return c;
}

void check_smoke(const SmokeParticles& smoke, const AtomicFile& file)
{
    const std::size_t count = smoke.count();
    for (const auto* column : {&smoke.y, &smoke.z, &smoke.temperature, &smoke.age, &smoke.vx, &smoke.vy, &smoke.vz,
                               &smoke.density, &smoke.size}) {
        if (column->size() != count) uneven(file, "smoke");
    }
    if (smoke.id.size() != count) uneven(file, "smoke");
}

}  // namespace

std::string ply_header(std::size_t vertex_count, int frame)
{
    std::string header;
    header += "ply\n";
    header += "format binary_little_endian 1.0\n";
    header += "comment dragonfire " DRAGONFIRE_VERSION " frame " + std::to_string(frame) + "\n";
    header += "element vertex " + std::to_string(vertex_count) + "\n";
    // pscale: render radius (m); red green blue: the splatter's linear colour.
    for (const char* property : {"x", "y", "z", "temperature", "age", "vx", "vy", "vz", "density", "pscale", "red",
                                 "green", "blue"}) {
        header += "property float ";
        header += property;
        header += "\n";
    }
    // The 64-bit particle id as two uint32 (PLY has no 64-bit integers): the
    // spline's id and the particle's index within it for fire; the pair is
    // unique in a frame and a coherent particle or a puff keeps it across frames.
    header += "property uint spline\n";
    header += "property uint id\n";
    header += "property uchar kind\n";  // 0 fire, 1 smoke
    header += "end_header\n";
    return header;
}

PlyLook ply_look(const Scene& scene, double time)
{
    PlyLook look;
    look.render = make_render_params(scene, time);
    look.smoke_color = scene.smoke.color;
    return look;
}

const PlyLook& default_ply_look()
{
    static const PlyLook look = ply_look(Scene{}, 0.0);
    return look;
}

void write_ply(const FireParticles& fire, const SmokeParticles& smoke, int frame, AtomicFile& file,
               const PlyLook& look)
{
    const FireColumns c = check_fire(fire, file);
    check_smoke(smoke, file);
    const std::size_t fires = fire.size(), smokes = smoke.count();
    // Every fire particle is a billboard of particle_size across; a puff's
    // diameter is its own size.
    const float fire_pscale = 0.5f * look.render.particle_size;
    const glm::vec3 soot = look.smoke_color;
    file.write(ply_header(fires + smokes, frame));
    write_vertices(file, fires, [&](std::size_t i) {
        const glm::vec3 cd = particle_color(look.render, fire.temperature[i]);
        return Vertex{{fire.x[i], fire.y[i], fire.z[i], fire.temperature[i], fire.age[i], c.moving ? fire.vx[i] : 0.0f,
                       c.moving ? fire.vy[i] : 0.0f, c.moving ? fire.vz[i] : 0.0f, 0.0f, fire_pscale, cd.x, cd.y,
                       cd.z},
                      c.identified ? fire.id[i] : std::uint64_t(i),
                      ply_kind_fire};
    });
    write_vertices(file, smokes, [&](std::size_t i) {
        return Vertex{{smoke.x[i], smoke.y[i], smoke.z[i], smoke.temperature[i], smoke.age[i], smoke.vx[i],
                       smoke.vy[i], smoke.vz[i], smoke.density[i], 0.5f * smoke.size[i], soot.x, soot.y, soot.z},
                      smoke.id[i],
                      ply_kind_smoke};
    });
}

void write_ply(const FireParticles& particles, int frame, AtomicFile& file, const PlyLook& look)
{
    write_ply(particles, SmokeParticles{}, frame, file, look);
}

void write_ply(const FireParticles& fire, const SmokeParticles& smoke, int frame, const std::filesystem::path& file,
               const PlyLook& look)
{
    write_atomically(file, [&](AtomicFile& out) { write_ply(fire, smoke, frame, out, look); });
}

void write_ply(const FireParticles& particles, int frame, const std::filesystem::path& file, const PlyLook& look)
{
    write_ply(particles, SmokeParticles{}, frame, file, look);
}

}  // namespace dragonfire::core
