// Dense voxel grids of one frame (docs/volumes.md): the particles rasterized
// by a backend (Backend::rasterize, kernels/df_volume.h) into density,
// temperature, flame, velocity and soot, over a box that follows the fire.
#pragma once

#include "core/model/fire_particles.h"
#include "core/model/smoke_particles.h"
#include "kernels/df_volume.h"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace dragonfire::core {

struct Scene;

// The most voxels a frame's grid may have (about 1.5 GiB of sums and floats):
// beyond it volume_params throws VolumeTooLarge naming `volume.voxel_size`.
inline constexpr std::int64_t kMaxVolumeVoxels = std::int64_t(1) << 24;

struct VolumeTooLarge : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Struct of arrays over nx * ny * nz voxels, x fastest. Voxel (i, j, k) is
// the cube [origin + (i, j, k) h, origin + (i + 1, j + 1, k + 1) h] for
// h = voxel_size; lattice[] is voxel (0, 0, 0)'s index on the world lattice
// (origin = lattice * h), so grids of different frames line up.
struct VolumeGrid {
    float origin[3] = {0.0f, 0.0f, 0.0f};
    float voxel_size = 0.0f;
    float ambient_temperature = 0.0f;  // K: T0, the temperature of voxels without fire
    std::int64_t lattice[3] = {0, 0, 0};
    int nx = 0, ny = 0, nz = 0;
    std::vector<float> density;      // fire particles per voxel (trilinear shares)
    std::vector<float> temperature;  // K: density-weighted mean; T0 where there is no fire
    std::vector<float> flame;        // emission: sum of the particles' normalised temperature (T - T0) / (Ti - T0)
    std::vector<float> vel_x, vel_y, vel_z;  // m/s: density-weighted mean velocity; 0 where there is no fire
    std::vector<float> soot;         // sum of the smoke puffs' densities

    std::size_t voxels() const { return std::size_t(nx) * std::size_t(ny) * std::size_t(nz); }
    bool has_velocity() const { return vel_x.size() == voxels() && vel_y.size() == voxels() && vel_z.size() == voxels(); }
    std::size_t index(int i, int j, int k) const
    {
        return std::size_t(i) + std::size_t(nx) * (std::size_t(j) + std::size_t(ny) * std::size_t(k));
    }
    // Takes the lattice of params and sizes every channel (contents unspecified).
    void reshape(const df_volume_params& params);
};

// The frame's lattice: the bounding box of the finite fire and smoke
// positions, widened by one voxel (the kernel's reach) and snapped to the
// world lattice of edge voxel_size, so a still fire keeps its lattice; plus
// the temperatures flame needs, at scene time `time`. No particles: an empty
// grid. Throws VolumeTooLarge when the box needs over max_voxels voxels.
df_volume_params volume_params(const Scene& scene, double time, const FireParticles& fire,
                               const SmokeParticles& smoke, std::int64_t max_voxels = kMaxVolumeVoxels);

// The same for an explicit voxel size and temperatures (tests, benchmarks).
df_volume_params volume_params(float voxel_size, float ambient_temperature, float start_temperature,
                               const FireParticles& fire, const SmokeParticles& smoke,
                               std::int64_t max_voxels = kMaxVolumeVoxels);

// Voxel (0, 0, 0)'s index on the world lattice of params (origin / voxel_size).
void volume_lattice_of(const df_volume_params& params, std::int64_t lattice[3]);

// Fills voxels [first, last) of grid (already reshaped to params) from their
// sums, DF_VOLUME_SUMS per voxel as the backends accumulate them; a backend
// may split the voxels over its threads.
void finish_volume(const df_i64* sums, const df_volume_params& params, VolumeGrid& grid, std::size_t first,
                   std::size_t last);

}  // namespace dragonfire::core
