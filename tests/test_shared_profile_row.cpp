// df_shared_profile_row, which lets the fire loops read one profile row
// for a whole block: whenever it names a row, every fraction between the
// block's ends reads that row (checked float by float near row boundaries,
// where the blend's rounding matters), and it does name one for the usual
// block, whose fractions sit well inside a row.
#include "kernels/df_fire.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace dragonfire::core {
namespace {

df_i32 row_of(df_u32 n, float u0, float u1, float f)
{
    float weight;
    return df_profile_row(n, df_arc_between(u0, u1, f), &weight);
}

// Every float f in [f_first, f_last] when there are at most `limit` of them,
// else `limit` evenly spread ones and both ends.
void expect_every_fraction_reads(df_i32 row, df_u32 n, float u0, float u1, float f_first, float f_last, int limit)
{
    int steps = 0;
    for (float f = f_first; f <= f_last && steps < limit; f = std::nextafter(f, 2.0f), ++steps)
        ASSERT_EQ(row_of(n, u0, u1, f), row) << "u0 " << u0 << " u1 " << u1 << " f " << f << " n " << n;
    for (int k = 0; k <= limit; ++k) {
        const float f = f_first + (f_last - f_first) * (static_cast<float>(k) / static_cast<float>(limit));
        if (f > f_last) continue;
        ASSERT_EQ(row_of(n, u0, u1, f), row) << "u0 " << u0 << " u1 " << u1 << " f " << f << " n " << n;
    }
    ASSERT_EQ(row_of(n, u0, u1, f_last), row);
}

TEST(SharedProfileRow, NamedRowIsReadByEveryFractionNearRowBoundaries)
{
    std::mt19937 rng(5);
    std::uniform_int_distribution<df_u32> size(2, 6000);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    int named = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        const df_u32 n = size(rng);
        // A boundary k / (n - 1), approached from either side within a few ulps.
        const float boundary = static_cast<float>(std::uniform_int_distribution<df_u32>(0, n - 1)(rng)) / static_cast<float>(n - 1);
        float u0 = boundary, u1 = boundary;
        const int ulps0 = std::uniform_int_distribution<int>(-40, 40)(rng), ulps1 = std::uniform_int_distribution<int>(-40, 40)(rng);
        for (int k = 0; k < std::abs(ulps0); ++k) u0 = std::nextafter(u0, ulps0 < 0 ? -1.0f : 2.0f);
        for (int k = 0; k < std::abs(ulps1); ++k) u1 = std::nextafter(u1, ulps1 < 0 ? -1.0f : 2.0f);
        float f_first = unit(rng), f_last = unit(rng);
        if (f_first > f_last) std::swap(f_first, f_last);
        if (trial % 2 == 0) f_last = std::min(1.0f, f_first + 1e-4f);  // few enough floats to try each one
        const df_i32 row = df_shared_profile_row(u0, u1, f_first, f_last, n);
        if (row < 0) continue;
        ++named;
        expect_every_fraction_reads(row, n, u0, u1, f_first, f_last, 4000);
    }
    EXPECT_GT(named, 300) << "too few blocks named a row for the check to mean much";
}

TEST(SharedProfileRow, NamedRowIsReadByEveryFractionOfRandomBlocks)
{
    std::mt19937 rng(9);
    std::uniform_int_distribution<df_u32> size(2, 512);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), wide(-0.5f, 1.5f);
    for (int trial = 0; trial < 3000; ++trial) {
        const df_u32 n = size(rng);
        const float u0 = trial % 3 == 0 ? wide(rng) : unit(rng);
        const float u1 = u0 + (unit(rng) - 0.5f) * 0.01f;
        float f_first = unit(rng), f_last = unit(rng);
        if (f_first > f_last) std::swap(f_first, f_last);
        const df_i32 row = df_shared_profile_row(u0, u1, f_first, f_last, n);
        if (row >= 0) expect_every_fraction_reads(row, n, u0, u1, f_first, f_last, 500);
    }
}

TEST(SharedProfileRow, UsualBlockInsideOneRowNamesIt)
{
    // 64 samples: row 18 covers fractions [18/63, 19/63) = [0.2857, 0.3016).
    EXPECT_EQ(df_shared_profile_row(0.29f, 0.2905f, 0.1f, 0.9f, 64), 18);
    EXPECT_EQ(df_shared_profile_row(0.2905f, 0.29f, 0.0f, 1.0f, 64), 18);
    // Past the top the row is clamped to the last one.
    EXPECT_EQ(df_shared_profile_row(1.2f, 1.3f, 0.0f, 1.0f, 64), 62);
}

TEST(SharedProfileRow, BlockThatMayReadTwoRowsOrBadInputNamesNone)
{
    EXPECT_EQ(df_shared_profile_row(0.28f, 0.31f, 0.0f, 1.0f, 64), -1);                // spans 18/63
    EXPECT_EQ(df_shared_profile_row(18.0f / 63.0f, 18.0f / 63.0f, 0.0f, 1.0f, 64), -1);  // on a boundary
    EXPECT_EQ(df_shared_profile_row(0.5f, 0.5f, 0.0f, 1.0f, 1), -1);
    EXPECT_EQ(df_shared_profile_row(std::numeric_limits<float>::quiet_NaN(), 0.5f, 0.0f, 1.0f, 64), -1);
    EXPECT_EQ(df_shared_profile_row(0.5f, std::numeric_limits<float>::infinity(), 0.0f, 1.0f, 64), -1);
    EXPECT_EQ(df_shared_profile_row(3e6f, 3e6f, 0.0f, 1.0f, 64), -1);
}

}  // namespace
}  // namespace dragonfire::core
