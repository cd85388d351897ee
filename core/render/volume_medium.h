// The medium the volume renderer marches (render.mode "volume",
// kernels/df_march.h): a frame's volume grid shaded per voxel into the light
// it emits and the light it absorbs, its smoke puffs drawn at their size on a
// coarser soot lattice, and what each brick of their box holds.
#pragma once

#include "core/model/smoke_particles.h"
#include "core/render/image.h"
#include "core/render/volume_grid.h"
#include "kernels/df_march.h"
#include "kernels/df_render.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dragonfire::core {

struct Scene;

struct VolumeMedium {
    df_march_params params{};
    int window[3] = {0, 0, 0};          // grid voxel of params.fire's first voxel (may lie outside the grid)
    int spread = 0;                     // voxels each side a particle's light and coverage spread over
    int blur = 0;                       // voxels each side the window keeps for the fire's motion (blur_fire)
    float shutter_open = 0.0f;          // s from the frame's instant (render.motion_blur); equal: no blur
    float shutter_close = 0.0f;
    std::vector<float> fire;            // DF_MARCH_CHANNELS floats per voxel of params.fire
    std::vector<float> soot;            // sigma, 1/m, per voxel of params.soot
    std::vector<unsigned char> bricks;  // per brick of params.bricks: DF_BRICK_SMOKE | DF_BRICK_FIRE bits

    std::size_t fire_voxels() const { return fire.size() / DF_MARCH_CHANNELS; }
};

// Sizes medium for grid and the frame's puffs and sets its march parameters
// from the scene at `time` (voxel contents unspecified). The fire lattice is
// the grid's window of voxels with fire (the grid spans the smoke too, which
// is drawn from the puffs themselves); the soot lattice,
// DF_MARCH_SOOT_SCALE grid voxels a side, covers the grid and every puff;
// throws VolumeTooLarge, naming volume.voxel_size, where it needs more than
// max_voxels voxels.
void begin_medium(const Scene& scene, double time, const VolumeGrid& grid, const SmokeParticles& smoke,
                  VolumeMedium& medium, std::int64_t max_voxels = kMaxVolumeVoxels);

// Shades voxels [first, last) of medium.fire (begun for grid) from the grid, as the
// splatter shades particles; independent per voxel, so any split over
// threads gives the same bits:
//  - coverage: density x the splat's disc area pi s^2 / 12 (its falloff's
//    integral) per voxel volume, so a particle covers as much as its disc;
//  - light: the particle colour of the grid's temperature (df_splat_color)
//    times that coverage, by the flame sum instead of the density where the
//    ramp darkens (the sum of the particles' darkening);
//  - absorption: density_absorption x coverage;
//  - with passes, the voxel's screen motion over a frame (its centre moved by
//    the grid's vel, projected as the splatter's motion pass) times coverage.
void shade_medium(const Scene& scene, double time, const VolumeGrid& grid, const df_render_params& render,
                  VolumeMedium& medium, std::size_t first, std::size_t last);

// Motion blur (render.motion_blur): lays each shaded voxel's values along
// the path its velocity (the grid's vel) takes it over the shutter, in
// evenly spaced samples at most a voxel apart, each shared trilinearly among
// the voxels around it, so nothing is gained or lost. A voxel moves at most
// medium.blur - 1 voxels from the frame's position (a faster one is slowed
// to that). Serial, in voxel order: the same bits on every backend. Run
// before spread_fire; nothing happens with the shutter shut.
void blur_fire(const VolumeGrid& grid, VolumeMedium& medium);

// Spreads the shaded fire over the particles' size, along one axis (0, 1, 2)
// for lines [first, last) of fire_lines(medium, axis): each voxel's values
// become a weighted sum of its `spread` neighbours each side with the splat
// disc's profile (1 - (k / (spread + 1/2))^2)^2, normalized so nothing is
// gained or lost. Run for axis 0, 1 then 2, each over all its lines; lines
// are independent, so any split gives the same bits. A grid counts each
// particle in the voxels next to it; spread, it covers what its disc covers.
std::size_t fire_lines(const VolumeMedium& medium, int axis);
void spread_fire(VolumeMedium& medium, int axis, std::size_t first, std::size_t last);

// Fills medium.soot from the smoke puffs, in order: each a ball of its
// diameter (at least a soot voxel, with the same total) whose soot falls off
// as (1 - r^2 / R^2)^2, with an optical depth through its centre of
// soot_absorption x its density (the splatter's puff, in depth). With motion
// blur each puff is laid along its path over the shutter, in balls at most
// half its radius apart that share its soot.
void add_soot(const Scene& scene, double time, const SmokeParticles& smoke, VolumeMedium& medium);

// Sizes and marks the bricks of a filled medium by what a sample inside may
// read: fire, soot alone, or nothing (see kernels/df_march.h).
void mark_bricks(VolumeMedium& medium);

// Sizes image for the camera of render and, where march.passes, its passes
// (depth, temperature, emission, smoke, motion).
void begin_march_image(const df_render_params& render, const df_march_params& march, Image& image);

// Stores one marched pixel (index y * width + x) into image.
void store_march_pixel(const df_march_pixel& pixel, const df_march_params& march, std::size_t index, Image& image);

}  // namespace dragonfire::core
