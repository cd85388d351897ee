#include "backends/openmp/fire_chunks.h"

#include "kernels/df_fire.h"

#include <algorithm>

namespace dragonfire::core {
namespace {

// Elements per `omp simd` block: small enough that a block's arrays stay in L1.
constexpr int kBlock = 256;
static_assert(kFireChunk % kBlock == 0);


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
#pragma omp simd reduction(+ : count)
    for (int i = 0; i < n; ++i) {
        float cx, u, cz, gas_age;
        const df_i32 ok = df_fire_place(tables, profiles, &sp, c0 + static_cast<df_u32>(i), &cx, &u, &cz, &gas_age);
        accepted[i] = static_cast<std::uint8_t>(ok);
        count += ok;
    }
    return static_cast<std::size_t>(count);
}

// The accepted candidates of [c0, c0 + n), n <= kBlock, written from particle
// o of `out` on: their indices compacted branchlessly from the flags, then
// each placed again and mapped (with its velocity) in one `omp simd` loop that
// works on accepted candidates only and stores contiguously. Returns the
// particles written.
template <df_u32 kFlags>
__attribute__((flatten)) std::size_t fire_write_block(const float* tables, const float* profiles,
                                                      const df_fire_spline& spline, df_u32 c0, int n,
                                                      const std::uint8_t* accepted, FireParticles& out, std::size_t o)
{
    alignas(64) df_u32 index[kBlock];
    int m = 0;
    for (int i = 0; i < n; ++i) {
        index[m] = static_cast<df_u32>(i);
        m += accepted[i];
    }
    df_fire_spline sp = spline;
    sp.flags = kFlags;
    float* __restrict x = out.x.data() + o;
    float* __restrict y = out.y.data() + o;
    float* __restrict z = out.z.data() + o;
    float* __restrict t = out.temperature.data() + o;
    float* __restrict a = out.age.data() + o;
    float* __restrict vx = out.vx.data() + o;
    float* __restrict vy = out.vy.data() + o;
    float* __restrict vz = out.vz.data() + o;
    std::uint64_t* __restrict id = out.id.data() + o;
    // The id's low half: the particle index (coherent) or the candidate's.
    const std::uint64_t high = fire_particle_id(sp.spline_id, 0);
    const df_u32 low0 = ((kFlags & DF_FIRE_COHERENT) != 0 ? sp.first : 0u) + c0;
#pragma omp simd
    for (int j = 0; j < m; ++j) {
        const df_u32 c = c0 + index[j];
        float cx, u, cz, gas_age;
        df_fire_place(tables, profiles, &sp, c, &cx, &u, &cz, &gas_age);
        df_fire_finish(tables, &sp, cx, u, cz, gas_age, &x[j], &y[j], &z[j], &t[j], &a[j], &vx[j], &vy[j], &vz[j]);
        id[j] = high | static_cast<df_u32>(low0 + index[j]);
    }
    return static_cast<std::size_t>(m);
}

// A whole chunk, block by block, for the spline's form: placed into its flags
// (write false) or written from out[ch.offset] (write true). Returns the
// accepted count.
template <df_u32 kFlags>
std::size_t fire_chunk_as(const float* tables, const float* profiles, const df_fire_spline& spline,
                          const FireChunk& ch, std::uint8_t* flags, bool write, FireParticles& out)
{
    std::size_t m = 0;
    for (std::uint32_t done = 0; done < ch.count; done += kBlock) {
        const int n = static_cast<int>(std::min<std::uint32_t>(kBlock, ch.count - done));
        const df_u32 c0 = ch.first + done;
        std::uint8_t* f = flags + ch.flags + done;
        m += write ? fire_write_block<kFlags>(tables, profiles, spline, c0, n, f, out, ch.offset + m)
                   : fire_place_block<kFlags>(tables, profiles, spline, c0, n, f);
    }
    return m;
}

}  // namespace

std::size_t fire_chunk(const float* tables, const float* profiles, const df_fire_spline& spline, const FireChunk& ch,
                       std::uint8_t* flags, bool write, FireParticles& out)
{
    constexpr df_u32 kTurbulent = DF_FIRE_COHERENT | DF_FIRE_VELOCITY | DF_FIRE_TURBULENCE;
    switch (spline.flags & kTurbulent) {
    case kTurbulent: return fire_chunk_as<kTurbulent>(tables, profiles, spline, ch, flags, write, out);
    case DF_FIRE_COHERENT | DF_FIRE_VELOCITY:
        return fire_chunk_as<DF_FIRE_COHERENT | DF_FIRE_VELOCITY>(tables, profiles, spline, ch, flags, write, out);
    case DF_FIRE_COHERENT | DF_FIRE_TURBULENCE:
        return fire_chunk_as<DF_FIRE_COHERENT | DF_FIRE_TURBULENCE>(tables, profiles, spline, ch, flags, write, out);
    case DF_FIRE_COHERENT: return fire_chunk_as<DF_FIRE_COHERENT>(tables, profiles, spline, ch, flags, write, out);
    case DF_FIRE_VELOCITY: return fire_chunk_as<DF_FIRE_VELOCITY>(tables, profiles, spline, ch, flags, write, out);
    default: return fire_chunk_as<0u>(tables, profiles, spline, ch, flags, write, out);
    }
}

}  // namespace dragonfire::core
