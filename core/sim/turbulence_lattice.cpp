#include "core/sim/turbulence_lattice.h"

#include "core/sim/backend.h"
#include "kernels/df_rng.h"

#include <algorithm>
#include <cmath>

namespace dragonfire::core {

namespace {
// The most nodes of one lattice; the memory budget counts this many per
// spline and frame kept.
constexpr long kMaxLatticeNodes = DF_TURB_MAX_NODES;
}  // namespace

// Rows [first, last) of a lattice (angles + 1 nodes a row): the nodes
// df_turbulence_node gives, to the bit (TurbulenceLattice test), summed
// octave by octave in df_turbulence's order and arithmetic, so that the loop
// over a row's nodes has no loop inside and vectorizes.
__attribute__((flatten)) void fill_turbulence_rows(const df_turbulence_params& p, df_u32 key, float radius,
                                                   float spacing, df_i32 angles, float t, std::size_t first,
                                                   std::size_t last, float* lattice)
{
    const df_i32 row = angles + 1;
    float* begin = lattice + 3 * first * std::size_t(row);
    std::fill(begin, lattice + 3 * last * std::size_t(row), 0.0f);
    const float turn = DF_TWO_PI / float(angles);
    float scale = p.scale_max, rate = p.speed / p.scale_max, weight = 1.0f, energy = 0.0f;
    for (df_i32 octave = 0, octaves = df_turbulence_octaves(&p); octave < octaves; ++octave) {
        const df_u32 octave_key = df_mix(key, df_u32(octave));
        for (std::size_t i = first; i < last; ++i) {
            float* node = lattice + 3 * i * std::size_t(row);
            const float s = float(df_i32(i)) * spacing;
            for (df_i32 j = 0; j < row; ++j) {
                float n[3];
                df_turbulence_octave(octave_key, scale, rate, radius, s, float(j == angles ? 0 : j) * turn, t, n);
                for (int c = 0; c < 3; ++c) node[3 * j + c] = node[3 * j + c] + weight * n[c];
            }
        }
        df_turbulence_next_octave(&scale, &rate, &weight, &energy);
    }
    const float gain = p.amplitude / (DF_GRAD3_NOISE_RMS * DF_SQRT(energy));
    for (float* v = begin; v != lattice + 3 * last * std::size_t(row); ++v) *v = gain * *v;
}

// Its spacing is l_min / 2, widened where a long or wide flame would need more
// than kMaxLatticeNodes nodes (the smallest eddies then blur a little).
void append_turbulence_lattice(const Scene& scene, double now, std::uint32_t family, df_fire_spline& fs,
                               std::vector<float>& data, Backend* host)
{
    const TurbulenceSettings& ts = scene.noise.turbulence;
    const df_turbulence_params p{ts.amplitude.at(now), ts.scale_max.at(now), ts.scale_min.at(now), ts.speed.at(now)};
    if (!(p.amplitude > 0.0f) || !std::isfinite(fs.length)) return;
    // Start where the rows alone fit, so the int row count cannot overflow.
    float spacing = std::max(df_turbulence_spacing(&p), fs.length / float(kMaxLatticeNodes));
    df_i32 heights = 0, angles = 0;
    for (;;) {
        heights = df_turbulence_heights(fs.length, spacing);
        angles = df_turbulence_angles(fs.radius, spacing);
        if (long(heights) * long(angles + 1) <= kMaxLatticeNodes) break;
        spacing *= 1.25f;
    }
    fs.flags |= DF_FIRE_TURBULENCE;
    fs.turb_offset = static_cast<df_u32>(data.size());
    fs.turb_heights = heights;
    fs.turb_angles = angles;
    fs.turb_spacing = spacing;
    fs.prev_turb_offset = fs.turb_offset;
    fs.prev_turb_heights = heights;
    fs.prev_turb_angles = angles;
    fs.prev_turb_spacing = spacing;
    const df_u32 key = df_key(scene.seed, DF_STREAM_TURBULENCE, family, 0u);
    data.resize(data.size() + df_turbulence_lattice_floats(heights, angles));
    float* lattice = data.data() + fs.turb_offset;
    const std::size_t row = std::size_t(angles) + 1, nodes = std::size_t(heights) * row;
    // The backend splits the nodes as it splits other items; each block
    // builds the rows that start in it, so every row is built once. Rows are
    // independent, so any split gives the same bits.
    const auto fill = [&](std::size_t first, std::size_t last) {
        fill_turbulence_rows(p, key, fs.radius, spacing, angles, float(now), (first + row - 1) / row,
                             (last + row - 1) / row, lattice);
    };
    if (host) host->for_each_block(nodes, fill);
    else fill(0, nodes);
}

}  // namespace dragonfire::core
