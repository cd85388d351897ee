// Wind fields (thesis 4.5, eqs. 4.8-4.10, Algorithm 5.3).
#include "core/model/wind.h"
#include "kernels/df_integrate.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>
#include <random>

namespace dragonfire::core {
namespace {

df_wind circular(WindType type, float strength, glm::vec3 origin, glm::vec3 axis, float core = 0.05f)
{
    WindSettings w;
    w.type = type;
    w.strength = strength;
    w.origin = origin;
    w.axis = glm::normalize(axis);
    w.core_radius = core;
    return make_wind(w, 0.0);
}

glm::vec3 displace(const df_wind& w, const glm::vec3& p, float dt)
{
    glm::vec3 d;
    df_wind_displacement(&w, p.x, p.y, p.z, dt, &d.x, &d.y, &d.z);
    return d;
}

// Cylindrical coordinates of p about the field's axis: (r, axial).
std::pair<float, float> cylindrical(const df_wind& w, const glm::vec3& p)
{
    const glm::vec3 o(w.origin[0], w.origin[1], w.origin[2]), a(w.axis[0], w.axis[1], w.axis[2]);
    const glm::vec3 d = p - o;
    const float axial = glm::dot(d, a);
    return {glm::length(d - axial * a), axial};
}

TEST(Wind, BasisIsOrthonormalForAnyAxis)
{
    for (glm::vec3 axis : {glm::vec3(0, 1, 0), glm::vec3(1, 0, 0), glm::vec3(0, 0, -1), glm::vec3(0.3f, -0.8f, 0.52f)}) {
        const df_wind w = circular(WindType::vortex, 1.0f, {0, 0, 0}, axis);
        const glm::vec3 u(w.u[0], w.u[1], w.u[2]), v(w.v[0], w.v[1], w.v[2]), a(w.axis[0], w.axis[1], w.axis[2]);
        EXPECT_NEAR(glm::length(u), 1.0f, 1e-6f);
        EXPECT_NEAR(glm::length(v), 1.0f, 1e-6f);
        EXPECT_NEAR(glm::dot(u, a), 0.0f, 1e-6f);
        EXPECT_NEAR(glm::dot(v, a), 0.0f, 1e-6f);
        EXPECT_NEAR(glm::dot(u, v), 0.0f, 1e-6f);
    }
}

TEST(Wind, UniformMovesAlongDirectionTimesStrength)
{
    WindSettings w;
    w.type = WindType::uniform;
    w.strength = 2.0f;
    w.direction = glm::vec3(0.0f, 0.0f, 3.0f);  // normalized by make_wind
    const glm::vec3 d = displace(make_wind(w, 0.0), {5, 6, 7}, 0.5f);
    EXPECT_NEAR(d.x, 0.0f, 1e-7f);
    EXPECT_NEAR(d.z, 1.0f, 1e-6f);
}

TEST(Wind, VortexPreservesDistanceToAxisAndAxialCoordinate)
{
    const df_wind w = circular(WindType::vortex, 3.0f, {0.2f, -0.1f, 0.4f}, {0.3f, 1.0f, -0.2f});
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int k = 0; k < 200; ++k) {
        glm::vec3 p(u(rng), u(rng), u(rng));
        if (k < 20) p *= 0.03f;  // some inside the core
        const auto [r0, a0] = cylindrical(w, p);
        for (int s = 0; s < 50; ++s) p += displace(w, p, 1.0f / 48.0f);
        const auto [r1, a1] = cylindrical(w, p);
        EXPECT_NEAR(r1, r0, 1e-5f + 1e-4f * r0);
        EXPECT_NEAR(a1, a0, 1e-5f);
    }
}

TEST(Wind, VortexAngleMatchesEquation49)
{
    // Tangential speed s / (2 pi r): over dt the angle turns by s dt / (2 pi r^2).
    const float s = 2.0f, dt = 0.01f, r = 0.5f;
    const df_wind w = circular(WindType::vortex, s, {0, 0, 0}, {0, 1, 0});
    const glm::vec3 p(r, 0.0f, 0.0f);
    const glm::vec3 q = p + displace(w, p, dt);
    const float expected = s * dt / (2.0f * std::numbers::pi_v<float> * r * r);
    const float angle = std::acos(glm::dot(glm::normalize(q), glm::normalize(p)));
    EXPECT_NEAR(angle, expected, 1e-5f);
}

TEST(Wind, SourceAndSinkMoveOnlyRadially)
{
    for (WindType type : {WindType::source, WindType::sink}) {
        const df_wind w = circular(type, 1.5f, {0.1f, 0.2f, 0.3f}, {1.0f, 1.0f, 0.0f});
        std::mt19937 rng(3);
        std::uniform_real_distribution<float> u(-1.0f, 1.0f);
        for (int k = 0; k < 200; ++k) {
            const glm::vec3 p(u(rng), u(rng), u(rng));
            const auto [r0, a0] = cylindrical(w, p);
            const glm::vec3 q = p + displace(w, p, 0.01f);
            const auto [r1, a1] = cylindrical(w, q);
            EXPECT_NEAR(a1, a0, 1e-5f);
            // Direction unchanged: q - axis foot is parallel to p - axis foot.
            const glm::vec3 o(w.origin[0], w.origin[1], w.origin[2]), a(w.axis[0], w.axis[1], w.axis[2]);
            const glm::vec3 rp = (p - o) - glm::dot(p - o, a) * a, rq = (q - o) - glm::dot(q - o, a) * a;
            if (r0 > 1e-3f && r1 > 1e-3f) {
                EXPECT_NEAR(glm::dot(glm::normalize(rp), glm::normalize(rq)), 1.0f, 1e-5f);
            }
            if (type == WindType::source) {
                EXPECT_GT(r1, r0);
            } else {
                EXPECT_LT(r1, r0 + 1e-7f);
            }
            EXPECT_GE(r1, 0.0f);
        }
    }
}

TEST(Wind, SourceRadialStepMatchesEquation48)
{
    const float s = 3.0f, dt = 0.02f, r = 0.4f;
    const df_wind w = circular(WindType::source, s, {0, 0, 0}, {0, 0, 1});
    const glm::vec3 d = displace(w, {r, 0.0f, 0.0f}, dt);
    EXPECT_NEAR(d.x, s / (2.0f * std::numbers::pi_v<float> * r) * dt, 1e-6f);
    EXPECT_NEAR(d.y, 0.0f, 1e-7f);
}

TEST(Wind, SingularityAtAxisIsBounded)
{
    const float s = 50.0f, core = 0.05f, dt = 0.02f;
    const float bound = s / (2.0f * std::numbers::pi_v<float> * core) * dt * 1.0001f;
    for (WindType type : {WindType::source, WindType::sink, WindType::vortex}) {
        const df_wind w = circular(type, s, {0, 0, 0}, {0, 1, 0}, core);
        for (float r : {0.0f, 1e-30f, 1e-8f, 1e-3f, 0.049f, 0.05f, 0.2f}) {
            const glm::vec3 d = displace(w, {r, 0.3f, 0.0f}, dt);
            ASSERT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z));
            EXPECT_LE(glm::length(d), bound + 1e-6f) << "r = " << r;
        }
        // Exactly on the axis nothing moves.
        EXPECT_EQ(glm::length(displace(w, {0, 1, 0}, dt)), 0.0f);
    }
}

TEST(Wind, SinkNeverPullsThroughTheAxis)
{
    const df_wind w = circular(WindType::sink, 1000.0f, {0, 0, 0}, {0, 1, 0}, 0.05f);
    glm::vec3 p(0.3f, 0.0f, 0.0f);
    for (int s = 0; s < 100; ++s) {
        p += displace(w, p, 0.1f);
        EXPECT_GE(p.x, 0.0f);
    }
    EXPECT_LT(glm::length(p), 1e-6f);
}

}  // namespace
}  // namespace dragonfire::core
