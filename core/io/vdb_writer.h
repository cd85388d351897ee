// OpenVDB export of one frame's volume grids (docs/volumes.md): float grids
// density, temperature, flame and soot and a Vec3f grid vel, in one .vdb
// staged through an AtomicFile, so the file is written whole or not at all.
#pragma once

#include "core/io/atomic_file.h"
#include "core/render/volume_grid.h"

#include <string>

namespace dragonfire::core {

struct VdbFrameInfo {
    int frame = 1;           // 1-based, as in the file name
    double fps = 24.0;
    std::string scene_hash;  // 16 hex digits (core/io/exr_metadata.h); empty: not written
    bool half = false;       // volume.half: float grids stored as 16-bit halves
    float ambient_temperature = 300.0f;  // K: temperature's background (empty voxels)
};

// Writes grid as a VDB file into file (its temporary; the caller commits).
// Voxel (i, j, k) is index coordinate grid.lattice + (i, j, k); the linear
// transform scales by the voxel size and shifts by half a voxel, so index
// points are voxel centres in metres. Only voxels with fire (density > 0) are
// active in density, temperature, flame and vel, only those with soot in
// soot. Throws std::runtime_error naming the file on failure.
void write_vdb(const VolumeGrid& grid, const VdbFrameInfo& info, AtomicFile& file);

}  // namespace dragonfire::core
