// compact_flags, the OpenMP fire loops' compaction: the accepted indices come
// out in order, for every block length and every pattern of 8 flags, and the
// flags are read no further than the block. In builds with AVX2 this checks
// the mask table, in others the plain loop.
#include "backends/openmp/compact_flags.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace dragonfire::core {
namespace {

std::vector<std::uint32_t> accepted_indices(const std::vector<std::uint8_t>& flags)
{
    std::vector<std::uint32_t> want;
    for (std::size_t i = 0; i < flags.size(); ++i)
        if (flags[i]) want.push_back(static_cast<std::uint32_t>(i));
    return want;
}

// Flags in an allocation of exactly their size, so the sanitizer build
// reports any read past the block.
void check_compact(const std::vector<std::uint8_t>& flags)
{
    const int n = static_cast<int>(flags.size());
    auto exact = std::make_unique<std::uint8_t[]>(flags.size());
    std::copy(flags.begin(), flags.end(), exact.get());
    std::vector<std::uint32_t> index(flags.size() + kCompactSlack, 0xdeadbeefu);
    const int m = compact_flags(exact.get(), n, index.data());
    const std::vector<std::uint32_t> want = accepted_indices(flags);
    ASSERT_EQ(m, static_cast<int>(want.size())) << "block of " << n;
    for (int j = 0; j < m; ++j) ASSERT_EQ(index[static_cast<std::size_t>(j)], want[static_cast<std::size_t>(j)]) << "block of " << n << ", index " << j;
}

TEST(CompactFlags, EveryPatternOfEightFlagsAtEveryOffset)
{
    for (unsigned pattern = 0; pattern < 256; ++pattern)
        for (int before = 0; before <= 9; ++before) {
            std::vector<std::uint8_t> flags(static_cast<std::size_t>(before), 1);
            for (int bit = 0; bit < 8; ++bit) flags.push_back(static_cast<std::uint8_t>((pattern >> bit) & 1u));
            check_compact(flags);
        }
}

TEST(CompactFlags, RandomBlocksOfEveryLength)
{
    std::mt19937 rng(11);
    for (int n = 0; n <= 256; ++n)
        for (double p : {0.0, 0.1, 0.5, 0.9, 1.0}) {
            std::bernoulli_distribution accept(p);
            std::vector<std::uint8_t> flags(static_cast<std::size_t>(n));
            for (std::uint8_t& f : flags) f = accept(rng) ? 1 : 0;
            check_compact(flags);
        }
}

}  // namespace
}  // namespace dragonfire::core
