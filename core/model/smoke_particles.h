// Soot particles alive in the current frame, struct of arrays (docs/model.md
// "Smoke"). Owned by the smoke system of a simulation; the renderer and the
// PLY writer read them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dragonfire::core {

struct SmokeParticles {
    std::vector<float> x, y, z;     // m, puff centre
    std::vector<float> vx, vy, vz;  // m/s, the puff's motion over the frame just simulated
    std::vector<float> temperature; // K: the ambient temperature when it was born (soot has cooled)
    std::vector<float> age;         // s since it left the flame
    std::vector<float> size;        // m, current diameter
    std::vector<float> density;     // current optical depth through the puff's centre (fades in and out)
    // Kept for the dynamics: life, birth size and density, lateral spread direction.
    std::vector<float> lifetime, size0, density0, spread_x, spread_z;
    // kSmokeIdBit | serial number of birth: unique, and never equal to a fire
    // particle's id (spline id << 32 | index; spline ids stay far below 2^31).
    std::vector<std::uint64_t> id;

    std::size_t count() const { return x.size(); }
    void resize(std::size_t n)
    {
        for (auto* v : columns()) v->resize(n);
        id.resize(n);
    }
    // Every float column, for resizing and compaction.
    std::array<std::vector<float>*, 15> columns()
    {
        return {&x, &y, &z, &vx, &vy, &vz, &temperature, &age, &size, &density, &lifetime, &size0, &density0,
                &spread_x, &spread_z};
    }
};

inline constexpr std::uint64_t kSmokeIdBit = std::uint64_t(1) << 63;

}  // namespace dragonfire::core
