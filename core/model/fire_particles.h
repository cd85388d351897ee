// Fire particles of one frame, struct of arrays. Owned by the simulation and
// reused every frame: resize() keeps capacity, so steady state allocates nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dragonfire::core {

struct FireParticles {
    std::vector<float> x, y, z, temperature, age;
    // Velocity, m/s: the motion of the gas the particle sits in over the coming
    // frame (docs/model.md "Coherent fire particles").
    std::vector<float> vx, vy, vz;
    // Spline id << 32 | particle index: unique within a frame; a coherent
    // particle keeps its id from frame to frame.
    std::vector<std::uint64_t> id;

    std::size_t size() const { return x.size(); }
    void resize(std::size_t n)
    {
        for (auto* v : {&x, &y, &z, &temperature, &age, &vx, &vy, &vz}) v->resize(n);
        id.resize(n);
    }
};

// The id of particle index `low` of spline `spline`.
inline std::uint64_t fire_particle_id(std::uint32_t spline, std::uint32_t low)
{
    return (std::uint64_t(spline) << 32) | low;
}

}  // namespace dragonfire::core
