// The table kernels/df_compact_flags.h reads: for each mask of 8 accept
// flags, the positions of its set bits in order, then zeros. Built on the
// host once and uploaded, so the kernel source needs no 2 KB literal.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace dragonfire::core {

inline std::array<std::uint8_t, 256 * 8> compact_table()
{
    std::array<std::uint8_t, 256 * 8> table{};
    for (std::size_t mask = 0; mask < 256; ++mask) {
        std::size_t k = 0;
        for (std::uint8_t bit = 0; bit < 8; ++bit)
            if (mask & (std::size_t(1) << bit)) table[mask * 8 + k++] = bit;
    }
    return table;
}

}  // namespace dragonfire::core
