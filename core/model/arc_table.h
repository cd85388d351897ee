// The arc-length table of a spline (kernels/df_types.h layout): DF_TABLE_SIZE
// samples evenly spaced in arc length from base to tip, each with position, a
// rotation-minimizing frame, temperature and age. Fire particles are mapped
// through it (Algorithm 5.6), so it is built once per spline per frame.
#pragma once

#include "core/model/catmull_rom.h"
#include "core/model/spline.h"
#include "kernels/df_types.h"

namespace dragonfire::core {

// Writes DF_TABLE_SIZE * DF_TABLE_STRIDE floats to out and returns the
// spline's arc length. The frame is propagated by double reflection (Wang et
// al. 2008), so it neither flips nor twists where Algorithm 5.6's cross
// product with a fixed helper axis would; the first normal is the world axis
// least aligned with the base tangent, projected. Degenerate (zero-length or
// single-point) splines give a valid table collapsed onto the base point.
float build_arc_table(const Spline& spline, float tension, int samples, ResampleScratch& scratch, float* out);

}  // namespace dragonfire::core
