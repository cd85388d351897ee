// Portable transcendental functions shared with the OpenCL kernels.
#include "kernels/df_math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

TEST(PortableMath, SinCosMatchLibmWithinTwoUlpOfOne)
{
    for (int i = -200000; i <= 200000; ++i) {
        const float x = float(i) * 5e-4f;  // [-100, 100]
        float s, c;
        df_sincos(x, &s, &c);
        ASSERT_NEAR(s, std::sin(double(x)), 3e-7) << "x = " << x;
        ASSERT_NEAR(c, std::cos(double(x)), 3e-7) << "x = " << x;
    }
}

TEST(PortableMath, LogMatchesLibmRelatively)
{
    for (int i = 1; i <= 1 << 24; i += 97) {
        const float x = float(i) * 5.9604644775390625e-8f;  // (0, 1]
        const double expected = std::log(double(x));
        ASSERT_NEAR(df_log(x), expected, 2.5e-7 * std::max(1.0, std::abs(expected))) << "x = " << x;
    }
    for (float x : {1.0f, 2.0f, 10.0f, 1e-30f, 1e30f}) EXPECT_NEAR(df_log(x), std::log(double(x)), 1e-6 * std::abs(std::log(double(x))) + 1e-7);
    EXPECT_EQ(df_log(1.0f), 0.0f);
}

}  // namespace
