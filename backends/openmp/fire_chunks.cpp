#include "backends/openmp/fire_chunks.h"

#include "backends/openmp/compact_flags.h"
#include "backends/openmp/gather_rows.h"
#include "kernels/df_fire.h"

#include <algorithm>
#include <type_traits>

namespace dragonfire::core {
namespace {

// Elements per `omp simd` block: small enough that a block's arrays stay in L1.
constexpr int kBlock = 256;
static_assert(kFireChunk % kBlock == 0);


// The output's columns from particle o on. `omp simd` already promises the
// loops that write them no aliasing between iterations.
struct FireColumns {
    float *x, *y, *z, *temperature, *age, *vx, *vy, *vz;
    std::uint64_t* id;
};
FireColumns columns_from(FireParticles& out, std::size_t o)
{
    return {out.x.data() + o,  out.y.data() + o,  out.z.data() + o,  out.temperature.data() + o, out.age.data() + o,
            out.vx.data() + o, out.vy.data() + o, out.vz.data() + o, out.id.data() + o};
}

// Coherent particles in stages, on CPUs with AVX2 (AVX-512 ones too). One `omp simd`
// loop computes where each table lookup reads, gather_rows fetches those rows
// (row loads and transposes, not gathers; runs of 2 floats are still
// gathered, which is faster for them), and the next loop works on them.
// The arithmetic is the shared kernels' (df_fire_turbulence_cell and _move,
// df_turbulence_blend, df_fire_frame_blend, df_fire_heat_blend), in the order
// df_fire_finish and df_fire_velocity apply it, so the bits are the same;
// BackendEquivalence checks them against serial. A coherent particle reads
// about 100 table floats, and Zen 3 gathers about one float a cycle; on a
// Zen 5 with AVX-512 the stages ran the thesis case with noise 4.4x faster
// than 16-lane gathers. Builds without AVX2 keep the one-loop form.
#if defined(__AVX2__)
constexpr bool kStagedFire = true;
#else
constexpr bool kStagedFire = false;
#endif

// Places candidates [c0, c0 + n) of one spline, n <= kBlock, into their accept
// flags; returns how many are accepted. The spline's flags are fixed to
// kFlags, so each form compiles to a loop with only its arithmetic (as
// add_wind does with types). Flattened, so the shared bodies are always inlined.
template <df_u32 kFlags>
__attribute__((flatten)) std::size_t fire_place_block(const float* tables, const float* profiles,
                                                      const df_fire_spline& spline, df_u32 c0, int n,
                                                      std::uint8_t* __restrict accepted)
{
    df_fire_spline sp = spline;  // a local copy: its fields become loop invariants
    sp.flags = kFlags;
    df_i32 count = 0;
    if constexpr (kStagedFire && (kFlags & DF_FIRE_COHERENT) != 0) {
        // Rows the whole block shares are read once (df_fire_block_rows).
        float u0 = 0.0f, u1 = 0.0f, r0 = 0.0f, r1 = 0.0f;
        const df_i32 rows = df_fire_block_rows(tables, profiles, &sp, c0, static_cast<df_u32>(n), &u0, &u1, &r0, &r1);
        auto place = [&](auto shared) {
#pragma omp simd reduction(+ : count)
            for (int i = 0; i < n; ++i) {
                const df_i32 ok = df_fire_place_in_block(profiles, &sp, c0 + static_cast<df_u32>(i),
                                                         decltype(shared)::value, u0, u1, r0, r1);
                accepted[i] = static_cast<std::uint8_t>(ok);
                count += ok;
            }
        };
        if (rows == 2) {
            place(std::integral_constant<df_i32, 2>{});
            return static_cast<std::size_t>(count);
        }
        if (rows == 1) {
            place(std::integral_constant<df_i32, 1>{});
            return static_cast<std::size_t>(count);
        }
    }
#pragma omp simd reduction(+ : count)
    for (int i = 0; i < n; ++i) {
        float cx, u, cz, gas_age;
        const df_i32 ok = df_fire_place(tables, profiles, &sp, c0 + static_cast<df_u32>(i), &cx, &u, &cz, &gas_age);
        accepted[i] = static_cast<std::uint8_t>(ok);
        count += ok;
    }
    return static_cast<std::size_t>(count);
}


// Particles a staged pass works on at once. Its columns take about 140
// floats a particle (36 KB); 64 ran a little faster than 32.
constexpr int kLanes = 64;
static_assert(kLanes % 8 == 0, "gather_rows fills columns 8 lanes at a time");

// A staged pass's columns, [map][lane] or [map][float][lane].
struct StagedColumns {
    static constexpr int kEdge = gathered_width(6);
    static constexpr int kRows = gathered_width(2 * DF_FRAME_STRIDE);
    alignas(32) float cx[kLanes], cz[kLanes];
    alignas(32) float u[3][kLanes];  // arc fraction before level 2
    alignas(32) df_i32 lo_at[3][kLanes], hi_at[3][kLanes];
    alignas(32) float a[3][kLanes], b[3][kLanes];
    alignas(32) float lo[3][kEdge][kLanes], hi[3][kEdge][kLanes];
    alignas(32) float mcx[3][kLanes], mu[3][kLanes], mcz[3][kLanes], f[3][kLanes];  // after level 2
    alignas(32) df_i32 rows_at[3][kLanes], heat_at[kLanes];
    alignas(32) float rows[3][kRows][kLanes];
};

// Lane j's level-2 move for map k (df_fire_turbulence's second half). Its
// arrays live here, not in the `omp simd` loop: GCC vectorizes a loop whose
// body declares arrays only once they come from an inlined call.
__attribute__((always_inline)) inline void staged_move(const StagedColumns& w, int k, int j, const df_fire_map_source& s,
                                                       float radius, float* cx, float* u, float* cz)
{
    float lo[6], hi[6], d[3];
#pragma GCC unroll 6
    for (int c = 0; c < 6; ++c) {
        lo[c] = w.lo[k][c][j];
        hi[c] = w.hi[k][c][j];
    }
    df_turbulence_blend(lo, hi, w.a[k][j], w.b[k][j], d);
    df_fire_turbulence_move(d, s.length, radius + s.growth * *u, cx, u, cz);
}

// Lane j's place from map k's fetched rows (df_fire_frame_blend).
__attribute__((always_inline)) inline void staged_place(const StagedColumns& w, int k, int j, const df_fire_map_source& s,
                                                        float radius, float* x, float* y, float* z)
{
    float rows[2 * DF_FRAME_STRIDE];
#pragma GCC unroll 18
    for (int c = 0; c < 2 * DF_FRAME_STRIDE; ++c) rows[c] = w.rows[k][c][j];
    df_fire_frame_blend(rows, w.f[k][j], radius, s.growth, w.mcx[k][j], w.mu[k][j], w.mcz[k][j], x, y, z);
}

static_assert(DF_T_AGE == DF_T_TEMPERATURE + 1, "staged_heat reads a row's temperature and age as a pair");

// Lane j's temperature and age (df_fire_heat_blend), read straight from the
// table: runs of 2 floats gather faster than gather_rows fetches them.
__attribute__((always_inline)) inline void staged_heat(const float* tables, const StagedColumns& w, int j,
                                                       float* temperature, float* age)
{
    const df_i32 at = w.heat_at[j];
    const float heat[4] = {tables[at], tables[at + 1], tables[at + DF_TABLE_STRIDE], tables[at + DF_TABLE_STRIDE + 1]};
    df_fire_heat_blend(heat, w.f[0][j], temperature, age);
}

// The accepted candidates c0 + index[j], j < m, of a coherent spline (flags
// fixed to kFlags), written from particle o of `out` on, kLanes at a time.
template <df_u32 kFlags>
__attribute__((flatten)) void fire_write_staged(const float* tables, std::size_t table_floats,
                                                const df_fire_spline& sp, df_u32 c0, const df_u32* index, int m,
                                                FireParticles& out, std::size_t o)
{
    static_assert((kFlags & DF_FIRE_COHERENT) != 0);
    constexpr bool kVelocity = (kFlags & DF_FIRE_VELOCITY) != 0;
    constexpr bool kTurbulence = (kFlags & DF_FIRE_TURBULENCE) != 0;
    constexpr int kMaps = kVelocity ? 3 : 1;
    df_fire_map_source maps[3];
    df_fire_age_source ages[3];
    df_fire_sources(&sp, maps, ages);
    float arc0[3], arc1[3];
    const float radius = sp.radius;
    const float inv_dt = 1.0f / sp.dt;
    const std::uint64_t high = fire_particle_id(sp.spline_id, 0);
    const df_u32 low0 = sp.first + c0;
    alignas(64) StagedColumns w;  // 36 KB of stack

    for (int g = 0; g < m; g += kLanes) {
        const int lanes = std::min(kLanes, m - g);
        const df_u32* at = index + g;
        // 1. The place, the velocity maps' arc fractions, level 2's cells.
        // When the group's particles share each map's age-map row, its two
        // entries are read once instead of gathered (df_fire_pass_rows).
        const bool same_rows = df_fire_pass_rows(tables, &sp, ages, kMaps, c0 + at[0], c0 + at[lanes - 1], arc0, arc1);
        auto place = [&](auto shared_rows) {
#pragma omp simd
            for (int j = 0; j < lanes; ++j) {
                float cx, cz, gas_age;
                df_fire_seat(&sp, c0 + at[j], &cx, &cz, &gas_age);
                w.cx[j] = cx;
                w.cz[j] = cz;
#pragma GCC unroll 3
                for (int k = 0; k < kMaps; ++k) {
                    const df_fire_age_source& s = ages[k];
                    const float age = df_fire_source_age(&s, &sp, gas_age);
                    float u;
                    if constexpr (decltype(shared_rows)::value) {
                        float f;
                        df_age_row(s.lo, s.scale, age, &f);
                        u = df_arc_between(arc0[k], arc1[k], f);
                    } else {
                        u = df_fire_arc_at_age(tables, s.map, s.lo, s.scale, age);
                    }
                    w.u[k][j] = u;
                    if constexpr (kTurbulence) {
                        const df_fire_map_source& m = maps[k];
                        float a, b;
                        const df_i32 lo = m.lattice + df_fire_turbulence_cell(m.heights, m.angles, m.spacing,
                                                                              m.length, cx, u, cz, &a, &b);
                        w.lo_at[k][j] = lo;
                        w.hi_at[k][j] = lo + df_turbulence_row_above(m.angles);
                        w.a[k][j] = a;
                        w.b[k][j] = b;
                    }
                }
            }
        };
        if (same_rows)
            place(std::true_type{});
        else
            place(std::false_type{});
        // 2. Level 2's moves, then where each map reads.
        if constexpr (kTurbulence) {
            for (int k = 0; k < kMaps; ++k) {
                gather_rows<6>(tables, table_floats, w.lo_at[k], lanes, &w.lo[k][0][0], kLanes);
                gather_rows<6>(tables, table_floats, w.hi_at[k], lanes, &w.hi[k][0][0], kLanes);
            }
        }
#pragma omp simd
        for (int j = 0; j < lanes; ++j) {
#pragma GCC unroll 3
            for (int k = 0; k < kMaps; ++k) {
                const df_fire_map_source& s = maps[k];
                float cx = w.cx[j], u = w.u[k][j], cz = w.cz[j];
                if constexpr (kTurbulence) staged_move(w, k, j, s, radius, &cx, &u, &cz);
                float f;
                const df_i32 row = df_table_row(u, &f);
                w.mcx[k][j] = cx;
                w.mu[k][j] = u;
                w.mcz[k][j] = cz;
                w.f[k][j] = f;
                w.rows_at[k][j] = s.frames + row * DF_FRAME_STRIDE;
                if (k == 0) w.heat_at[j] = s.table + row * DF_TABLE_STRIDE + DF_T_TEMPERATURE;
            }
        }
        for (int k = 0; k < kMaps; ++k)
            gather_rows<2 * DF_FRAME_STRIDE>(tables, table_floats, w.rows_at[k], lanes, &w.rows[k][0][0], kLanes);
        // 3. The maps, the velocity and the id.
        const FireColumns c = columns_from(out, o + static_cast<std::size_t>(g));
#pragma omp simd
        for (int j = 0; j < lanes; ++j) {
            float px, py, pz;
            staged_place(w, 0, j, maps[0], radius, &px, &py, &pz);
            staged_heat(tables, w, j, &c.temperature[j], &c.age[j]);
            c.x[j] = px;
            c.y[j] = py;
            c.z[j] = pz;
            if constexpr (kVelocity) {
                float ax, ay, az, bx, by, bz;
                staged_place(w, 1, j, maps[1], radius, &ax, &ay, &az);
                staged_place(w, 2, j, maps[2], radius, &bx, &by, &bz);
                c.vx[j] = (ax - bx) * inv_dt;
                c.vy[j] = (ay - by) * inv_dt;
                c.vz[j] = (az - bz) * inv_dt;
            } else {
                c.vx[j] = 0.0f;
                c.vy[j] = 0.0f;
                c.vz[j] = 0.0f;
            }
            c.id[j] = high | static_cast<df_u32>(low0 + at[j]);
        }
    }
}

// The accepted candidates of [c0, c0 + n), n <= kBlock, written from particle
// o of `out` on: their indices compacted from the flags (compact_flags), then
// each placed again and mapped (with its velocity) in one `omp simd` loop that
// works on accepted candidates only and stores contiguously. Returns the
// particles written.
template <df_u32 kFlags>
__attribute__((flatten)) std::size_t fire_write_block(const float* tables, std::size_t table_floats,
                                                      const float* profiles, const df_fire_spline& spline, df_u32 c0,
                                                      int n, const std::uint8_t* accepted, FireParticles& out,
                                                      std::size_t o)
{
    alignas(64) df_u32 index[kBlock + kCompactSlack];
    const int m = compact_flags(accepted, n, index);
    df_fire_spline sp = spline;
    sp.flags = kFlags;
    if constexpr (kStagedFire && (kFlags & DF_FIRE_COHERENT) != 0) {
        fire_write_staged<kFlags>(tables, table_floats, sp, c0, index, m, out, o);
        return static_cast<std::size_t>(m);
    }
    const FireColumns col = columns_from(out, o);
    // The id's low half: the particle index (coherent) or the candidate's.
    const std::uint64_t high = fire_particle_id(sp.spline_id, 0);
    const df_u32 low0 = ((kFlags & DF_FIRE_COHERENT) != 0 ? sp.first : 0u) + c0;
#pragma omp simd
    for (int j = 0; j < m; ++j) {
        const df_u32 c = c0 + index[j];
        float cx, u, cz, gas_age;
        df_fire_place(tables, profiles, &sp, c, &cx, &u, &cz, &gas_age);
        df_fire_finish(tables, &sp, cx, u, cz, gas_age, &col.x[j], &col.y[j], &col.z[j], &col.temperature[j],
                       &col.age[j], &col.vx[j], &col.vy[j], &col.vz[j]);
        col.id[j] = high | static_cast<df_u32>(low0 + index[j]);
    }
    return static_cast<std::size_t>(m);
}

// A whole chunk, block by block, for the spline's form: placed into its flags
// (write false) or written from out[ch.offset] (write true). Returns the
// accepted count.
template <df_u32 kFlags>
std::size_t fire_chunk_as(const float* tables, std::size_t table_floats, const float* profiles,
                          const df_fire_spline& spline, const FireChunk& ch, std::uint8_t* flags, bool write,
                          FireParticles& out)
{
    std::size_t m = 0;
    for (std::uint32_t done = 0; done < ch.count; done += kBlock) {
        const int n = static_cast<int>(std::min<std::uint32_t>(kBlock, ch.count - done));
        const df_u32 c0 = ch.first + done;
        std::uint8_t* f = flags + ch.flags + done;
        m += write ? fire_write_block<kFlags>(tables, table_floats, profiles, spline, c0, n, f, out, ch.offset + m)
                   : fire_place_block<kFlags>(tables, profiles, spline, c0, n, f);
    }
    return m;
}

}  // namespace

std::size_t fire_chunk(const float* tables, std::size_t table_floats, const float* profiles,
                       const df_fire_spline& spline, const FireChunk& ch, std::uint8_t* flags, bool write,
                       FireParticles& out)
{
    constexpr df_u32 kTurbulent = DF_FIRE_COHERENT | DF_FIRE_VELOCITY | DF_FIRE_TURBULENCE;
    constexpr df_u32 kVelocity = DF_FIRE_COHERENT | DF_FIRE_VELOCITY;
    constexpr df_u32 kDisplaced = DF_FIRE_COHERENT | DF_FIRE_TURBULENCE;
    const float* t = tables;
    const std::size_t n = table_floats;
    // Level 2 moves coherent particles only: redrawn ones ignore its flag.
    df_u32 form = spline.flags & kTurbulent;
    if ((form & DF_FIRE_COHERENT) == 0) form &= ~DF_FIRE_TURBULENCE;
    switch (form) {
    case kTurbulent: return fire_chunk_as<kTurbulent>(t, n, profiles, spline, ch, flags, write, out);
    case kVelocity: return fire_chunk_as<kVelocity>(t, n, profiles, spline, ch, flags, write, out);
    case kDisplaced: return fire_chunk_as<kDisplaced>(t, n, profiles, spline, ch, flags, write, out);
    case DF_FIRE_COHERENT: return fire_chunk_as<DF_FIRE_COHERENT>(t, n, profiles, spline, ch, flags, write, out);
    case DF_FIRE_VELOCITY: return fire_chunk_as<DF_FIRE_VELOCITY>(t, n, profiles, spline, ch, flags, write, out);
    default: return fire_chunk_as<0u>(t, n, profiles, spline, ch, flags, write, out);
    }
}

}  // namespace dragonfire::core
