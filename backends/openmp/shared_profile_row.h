// Whether a block of fire candidates all read one row of the profile, so
// the OpenMP fire loop can read its two radii once instead of per candidate.
#pragma once

#include "kernels/df_fire.h"

#include <algorithm>
#include <cmath>

namespace dragonfire::core {

// The profile row every arc fraction df_arc_between(u0, u1, f) reads, for f
// between f_first and f_last, or -1 when they may read two rows. The exact
// blend is linear in f, and the computed one lies within 4 ulps of
// max(|u0|, |u1|) of it, so every computed fraction lies between the ends'
// blends widened by the margin (8 or more such ulps); df_profile_row's row
// is monotonic in the fraction, so when both widened ends read one row,
// every fraction reads it.
inline df_i32 shared_profile_row(float u0, float u1, float f_first, float f_last, df_u32 n)
{
    const float scale = std::max(std::fabs(u0), std::fabs(u1));
    if (n < 2 || !(scale < 1e6f)) return -1;  // NaN fails too
    const float margin = scale * 0x1p-20f + 0x1p-126f;
    const float a = df_arc_between(u0, u1, f_first), b = df_arc_between(u0, u1, f_last);
    const float lo = std::min(a, b) - margin, hi = std::max(a, b) + margin;
    if (!(std::fabs(lo) * float(n) < 1e9f && std::fabs(hi) * float(n) < 1e9f)) return -1;  // (df_i32) stays defined
    float f;
    const df_i32 row = df_profile_row(n, lo, &f);
    return row == df_profile_row(n, hi, &f) ? row : -1;
}

}  // namespace dragonfire::core
