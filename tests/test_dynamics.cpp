// Equation 4.1 for one point (kernels/df_integrate.h), with the buoyancy sign
// fixed (hot points rise), cooling 4.2 and aging 4.3.
#include "core/model/wind.h"
#include "kernels/df_integrate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace dragonfire::core {
namespace {

df_integrate_params quiet_params()
{
    df_integrate_params p{};
    p.dt = 0.01f;
    p.substeps = 1;
    p.wind_weight = p.diffusion_weight = p.source_weight = p.buoyancy_weight = 0.0f;
    p.thermal_expansion = 3.4e-3f;
    p.gravity = 9.81f;
    p.ambient_temperature = 300.0f;
    p.diffusion = 0.0f;
    p.cooling = 0.0f;
    p.aging = 0.0f;
    p.seed = 1;
    return p;
}

struct Point {
    float x = 0, y = 0, z = 0, T = 1500, age = 0.5f, vx = 0, vy = 0, vz = 0;
};

void run(Point& q, const df_integrate_params& p, const std::vector<df_wind>& winds = {}, df_u32 id = 0)
{
    df_integrate_point(&q.x, &q.y, &q.z, &q.T, &q.age, q.vx, q.vy, q.vz, 0, id, &p, winds.data());
}

TEST(Dynamics, HotPointsRiseAndAmbientOnesDoNot)
{
    df_integrate_params p = quiet_params();
    p.buoyancy_weight = 1.0f;
    Point hot, ambient;
    ambient.T = 300.0f;
    run(hot, p);
    run(ambient, p);
    EXPECT_GT(hot.y, 0.0f);
    EXPECT_EQ(ambient.y, 0.0f);
    EXPECT_EQ(hot.x, 0.0f);
    EXPECT_EQ(hot.z, 0.0f);
}

TEST(Dynamics, BuoyancyMatchesEquation32)
{
    // delta * beta_t * |g| * (T - T0) * t^2 * dt, upwards.
    df_integrate_params p = quiet_params();
    p.buoyancy_weight = 0.5f;
    Point q;
    run(q, p);
    EXPECT_NEAR(q.y, 0.5f * 3.4e-3f * 9.81f * 1200.0f * 0.25f * 0.01f, 1e-7f);
}

TEST(Dynamics, SourceMotionMatchesGammaTimesVelocity)
{
    df_integrate_params p = quiet_params();
    p.source_weight = 2.0f;
    Point q;
    q.vx = -1.0f;
    q.vz = 0.5f;
    run(q, p);
    EXPECT_NEAR(q.x, -0.02f, 1e-8f);
    EXPECT_NEAR(q.z, 0.01f, 1e-8f);
}

TEST(Dynamics, WindFieldsAreSummedAndWeighted)
{
    df_integrate_params p = quiet_params();
    p.wind_weight = 0.5f;
    WindSettings a, b;
    a.direction = glm::vec3(1, 0, 0);
    a.strength = 2.0f;
    b.direction = glm::vec3(0, 0, 1);
    b.strength = 4.0f;
    const std::vector<df_wind> winds{make_wind(a, 0.0), make_wind(b, 0.0)};
    p.wind_count = 2;
    Point q;
    run(q, p, winds);
    EXPECT_NEAR(q.x, 0.5f * 2.0f * 0.01f, 1e-8f);
    EXPECT_NEAR(q.z, 0.5f * 4.0f * 0.01f, 1e-8f);
}

TEST(Dynamics, CoolingAndAgingFollowEquations42And43)
{
    df_integrate_params p = quiet_params();
    p.cooling = 1000.0f;
    p.aging = 1.5f;
    p.substeps = 3;
    Point q;
    run(q, p);
    EXPECT_NEAR(q.T, 1500.0f - 1000.0f * 0.03f, 1e-3f);
    EXPECT_NEAR(q.age, 0.5f + 1.5f * 0.03f, 1e-6f);
}

TEST(Dynamics, TemperatureNeverBelowAmbient)
{
    df_integrate_params p = quiet_params();
    p.cooling = 1e6f;
    p.substeps = 5;
    Point q;
    run(q, p);
    EXPECT_EQ(q.T, 300.0f);
    run(q, p);
    EXPECT_EQ(q.T, 300.0f);
}

TEST(Dynamics, DeterministicDriftDoesNotDependOnSubsteps)
{
    // Velocities integrated once per substep: the same frame with 1 or 8
    // substeps moves a point the same distance (no double dt scaling).
    WindSettings a;
    a.direction = glm::vec3(1, 0, 0);
    a.strength = 1.0f;
    const std::vector<df_wind> winds{make_wind(a, 0.0)};
    Point one, eight;
    one.vx = eight.vx = 0.3f;
    df_integrate_params p = quiet_params();
    p.wind_weight = p.source_weight = 1.0f;
    p.wind_count = 1;
    p.dt = 0.04f;
    run(one, p, winds);
    p.dt = 0.005f;
    p.substeps = 8;
    run(eight, p, winds);
    EXPECT_NEAR(one.x, eight.x, 1e-6f);
    EXPECT_NEAR(one.x, 1.3f * 0.04f, 1e-6f);
}

TEST(Dynamics, DiffusionIsUnbiasedWithVarianceIndependentOfSubsteps)
{
    // beta * D * T * sqrt(dt) * N(0, 1) per substep: over a frame the variance
    // per axis is (beta D T)^2 * frame time, whatever the substep count.
    for (int substeps : {1, 4}) {
        df_integrate_params p = quiet_params();
        p.diffusion_weight = 1.0f;
        p.diffusion = 1e-4f;
        p.substeps = substeps;
        p.dt = 0.04f / float(substeps);
        double sum = 0, sum2 = 0;
        const int n = 20000;
        for (int i = 0; i < n; ++i) {
            Point q;
            q.age = 0.0f;
            run(q, p, {}, static_cast<df_u32>(i));
            sum += q.x;
            sum2 += double(q.x) * q.x;
        }
        const double mean = sum / n, var = sum2 / n - mean * mean;
        const double expected = std::pow(1e-4 * 1500.0, 2) * 0.04;
        EXPECT_NEAR(mean, 0.0, 4.0 * std::sqrt(expected / n)) << substeps << " substeps";
        EXPECT_NEAR(var, expected, 0.05 * expected) << substeps << " substeps";
    }
}

TEST(Dynamics, ZeroWeightsFreezePosition)
{
    df_integrate_params p = quiet_params();
    p.diffusion = 1.0f;
    Point q;
    q.vx = 5.0f;
    run(q, p);
    EXPECT_EQ(q.x, 0.0f);
    EXPECT_EQ(q.y, 0.0f);
    EXPECT_EQ(q.z, 0.0f);
}

}  // namespace
}  // namespace dragonfire::core
