// The OpenMP backend's fire-particle loops, in their own file so that they
// alone are compiled for the widest vectors (CMakeLists.txt says why).
#pragma once

#include "core/sim/backend.h"
#include "kernels/df_types.h"

#include <cstddef>
#include <cstdint>

namespace dragonfire::core {

// Candidates per chunk of work handed to a thread.
inline constexpr std::uint32_t kFireChunk = 4096;

// A run of at most kFireChunk candidates of one spline and where its accepted
// particles go. Two passes over the chunks: the first places every candidate
// (a hash, the age map, the profile: cheap) and keeps only its accept flag, a
// prefix sum of the chunks' counts gives each chunk its offset, and the second
// places the accepted ones again and writes them, mapped, straight into the
// output. Output order is therefore the serial one, whichever thread ran which
// chunk, with no staging copy and no mapping of rejected candidates.
struct FireChunk {
    std::uint32_t spline;
    std::uint32_t first;  // candidate index within the spline
    std::uint32_t count;
    std::size_t flags;    // first of its accept flags (flat candidate index)
    std::size_t accepted;
    std::size_t offset;   // first particle in the output
};

// A whole chunk, block by block: its candidates placed into their accept
// flags (write false; returns the accepted count) or its accepted particles
// written from out[ch.offset] on (write true). tables holds table_floats.
std::size_t fire_chunk(const float* tables, std::size_t table_floats, const float* profiles,
                       const df_fire_spline& spline, const FireChunk& ch, std::uint8_t* flags, bool write,
                       FireParticles& out);

}  // namespace dragonfire::core
