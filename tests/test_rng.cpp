// The counter-based generator: a pure function of its key, uniform, and with
// the range guarantees the callers rely on.
#include "kernels/df_rng.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>

namespace {

TEST(CounterRng, SameKeySameNumberDifferentKeysDiffer)
{
    EXPECT_EQ(df_key(1, DF_STREAM_FIRE, 2, 3), df_key(1, DF_STREAM_FIRE, 2, 3));
    std::set<df_u32> seen;
    for (df_u32 a = 0; a < 50; ++a)
        for (df_u32 b = 0; b < 50; ++b) seen.insert(df_key(7, DF_STREAM_FIRE, a, b));
    EXPECT_EQ(seen.size(), 2500u);
    EXPECT_NE(df_key(1, DF_STREAM_FIRE, 0, 0), df_key(2, DF_STREAM_FIRE, 0, 0));
    EXPECT_NE(df_key(1, DF_STREAM_FIRE, 0, 0), df_key(1, DF_STREAM_DIFFUSION, 0, 0));
}

TEST(CounterRng, UniformRangesHold)
{
    for (df_u32 h : {0u, 1u, 255u, 256u, 0xffffffffu, 0x80000000u}) {
        EXPECT_GE(df_uniform(h), 0.0f);
        EXPECT_LT(df_uniform(h), 1.0f);
        EXPECT_GT(df_uniform_pos(h), 0.0f);
        EXPECT_LE(df_uniform_pos(h), 1.0f);
    }
    EXPECT_EQ(df_uniform_pos(0xffffffffu), 1.0f);
}

TEST(CounterRng, IsUniformByChiSquare)
{
    constexpr int bins = 32, n = 320000;
    std::array<int, bins> count{};
    const df_u32 key = df_key(42, DF_STREAM_FIRE, 0, 0);
    for (df_u32 i = 0; i < n; ++i) ++count[static_cast<int>(df_uniform(df_mix(key, i)) * bins)];
    double chi2 = 0.0;
    const double expected = double(n) / bins;
    for (int c : count) chi2 += (c - expected) * (c - expected) / expected;
    EXPECT_LT(chi2, 70.0);  // 31 degrees of freedom: p < 1e-4 above ~70
}

TEST(CounterRng, ConsecutiveDrawsAreUncorrelated)
{
    const df_u32 key = df_key(5, DF_STREAM_DIFFUSION, 1, 1);
    double sxy = 0, sx = 0, sy = 0, sxx = 0;
    const int n = 100000;
    for (df_u32 i = 0; i < df_u32(n); ++i) {
        const double x = df_uniform(df_mix(key, i)), y = df_uniform(df_mix(key, i + 1));
        sxy += x * y;
        sx += x;
        sy += y;
        sxx += x * x;
    }
    const double cov = sxy / n - (sx / n) * (sy / n), var = sxx / n - (sx / n) * (sx / n);
    EXPECT_LT(std::abs(cov / var), 0.02);
}

}  // namespace
