// LF02's level 2 on the host: the per-spline, per-frame lattice that coherent
// fire particles read their turbulent displacement from (kernels/df_noise.h,
// docs/model.md "Noise levels").
#pragma once

#include "core/model/scene.h"
#include "kernels/df_noise.h"
#include "kernels/df_types.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dragonfire::core {

class Backend;

// Appends record fs's lattice at time `now` to data and points fs at it (with
// DF_FIRE_TURBULENCE), or leaves fs as it is when level 2 is off. host, if
// given, builds the rows on its threads; every split gives the same bits.
void append_turbulence_lattice(const Scene& scene, double now, std::uint32_t family, df_fire_spline& fs,
                               std::vector<float>& data, Backend* host);

// Rows [first, last) of a lattice of `angles` + 1 nodes a row, 3 floats a
// node: exactly df_turbulence_node's values, computed a row at a time.
void fill_turbulence_rows(const df_turbulence_params& p, df_u32 key, float radius, float spacing, df_i32 angles,
                          float t, std::size_t first, std::size_t last, float* lattice);

}  // namespace dragonfire::core
