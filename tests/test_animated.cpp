// Animated<T>: constant values, linear interpolation between keys, and holding
// the first and last key outside them.
#include "core/model/animated.h"

#include <glm/vec3.hpp>
#include <gtest/gtest.h>

namespace dragonfire::core {
namespace {

TEST(Animated, ConstantIsTheSameAtEveryTime)
{
    const AnimatedFloat constant(2.5f);
    EXPECT_FALSE(constant.is_animated());
    EXPECT_EQ(constant.at(-10.0), 2.5f);
    EXPECT_EQ(constant.at(0.0), 2.5f);
    EXPECT_EQ(constant.at(1e6), 2.5f);
}

TEST(Animated, DefaultIsZero)
{
    EXPECT_EQ(AnimatedFloat().at(3.0), 0.0f);
    EXPECT_EQ(AnimatedVec3().at(3.0), glm::vec3(0.0f));
}

TEST(Animated, HoldsFirstKeyBeforeIt)
{
    const AnimatedFloat v({{1.0, 10.0f}, {3.0, 30.0f}});
    EXPECT_TRUE(v.is_animated());
    EXPECT_EQ(v.at(0.0), 10.0f);
    EXPECT_EQ(v.at(-5.0), 10.0f);
    EXPECT_EQ(v.at(1.0), 10.0f);
}

TEST(Animated, InterpolatesLinearlyBetweenKeys)
{
    const AnimatedFloat v({{1.0, 10.0f}, {3.0, 30.0f}, {4.0, 0.0f}});
    EXPECT_FLOAT_EQ(v.at(1.5), 15.0f);
    EXPECT_FLOAT_EQ(v.at(2.0), 20.0f);
    EXPECT_FLOAT_EQ(v.at(3.0), 30.0f);
    EXPECT_FLOAT_EQ(v.at(3.25), 22.5f);
    EXPECT_FLOAT_EQ(v.at(3.75), 7.5f);
}

TEST(Animated, HoldsLastKeyAfterIt)
{
    const AnimatedFloat v({{1.0, 10.0f}, {3.0, 30.0f}});
    EXPECT_EQ(v.at(3.0), 30.0f);
    EXPECT_EQ(v.at(100.0), 30.0f);
}

TEST(Animated, SingleKeyAwayFromZeroIsConstant)
{
    const AnimatedFloat v({{2.0, 7.0f}});
    EXPECT_FALSE(v.is_animated());
    EXPECT_EQ(v.at(0.0), 7.0f);
    EXPECT_EQ(v.at(5.0), 7.0f);
}

TEST(Animated, Vec3InterpolatesEachComponent)
{
    const AnimatedVec3 v({{0.0, glm::vec3(0.0f, 1.0f, -2.0f)}, {2.0, glm::vec3(4.0f, 1.0f, 2.0f)}});
    const glm::vec3 mid = v.at(0.5);
    EXPECT_FLOAT_EQ(mid.x, 1.0f);
    EXPECT_FLOAT_EQ(mid.y, 1.0f);
    EXPECT_FLOAT_EQ(mid.z, -1.0f);
    EXPECT_EQ(v.at(-1.0), glm::vec3(0.0f, 1.0f, -2.0f));
    EXPECT_EQ(v.at(9.0), glm::vec3(4.0f, 1.0f, 2.0f));
}

TEST(Animated, KeysAreKeptAsGiven)
{
    const AnimatedFloat v({{0.5, 1.0f}, {1.5, 2.0f}});
    ASSERT_EQ(v.keys().size(), 2u);
    EXPECT_EQ(v.keys()[0].first, 0.5);
    EXPECT_EQ(v.keys()[1].second, 2.0f);
}

}  // namespace
}  // namespace dragonfire::core
