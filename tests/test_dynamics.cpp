// Equation 4.1 for one point (kernels/df_integrate.h), with the buoyancy sign
// fixed (hot points rise), cooling 4.2 and aging 4.3.
#include "backends/serial/serial_backend.h"
#include "core/model/calibration.h"
#include "core/model/wind.h"
#include "core/sim/simulation.h"
#include "kernels/df_integrate.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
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

// McCaffrey form (deviation 2): the rise is the closed form integrated exactly,
// so any substep count lands on df_mccaffrey_rise, and the speed saturates.
df_integrate_params mccaffrey_params(float q_kw)
{
    df_integrate_params p = quiet_params();
    p.buoyancy_form = DF_BUOYANCY_MCCAFFREY;
    p.buoyancy_weight = 1.0f;
    p.aging = 1.0f;
    p.start_age = 0.1f;
    const PlumeRise rise = mccaffrey_plume(q_kw);
    p.plume_acceleration = rise.acceleration;
    p.plume_speed = rise.speed;
    p.plume_height = rise.plume_height;
    return p;
}

TEST(Dynamics, McCaffreyRiseIsExactForAnySubstepCount)
{
    for (int substeps : {1, 3, 16}) {
        df_integrate_params p = mccaffrey_params(30.0f);
        p.substeps = substeps;
        p.dt = 0.5f / float(substeps);
        Point q;
        q.age = 0.1f;
        run(q, p);
        const float expected = df_mccaffrey_rise(0.5f, p.plume_acceleration, p.plume_speed, p.plume_height);
        EXPECT_NEAR(q.y, expected, 2e-5f * expected) << substeps << " substeps";
        EXPECT_NEAR(q.age, 0.6f, 1e-6f);
    }
}

TEST(Dynamics, McCaffreySpeedAcceleratesThenSaturatesThenFalls)
{
    // The gas speed over short steps: sqrt(2 a z) low down, u_i in the
    // intermittent region, u_i (z2/z)^(1/3) in the plume; never above u_i.
    const df_integrate_params p = mccaffrey_params(30.0f);
    const double q = 30.0, q25 = std::pow(q, 0.4);
    const PlumeRise rise = mccaffrey_plume(q);
    for (double zq : {0.02, 0.05, 0.1, 0.15, 0.3, 0.6}) {
        const double z = zq * q25;
        const double tau = plume_rise_time(rise, z);
        const double h = 1e-3;
        const double speed = (plume_rise(rise, tau + h) - plume_rise(rise, tau - h)) / (2 * h);
        EXPECT_NEAR(speed, mccaffrey_centreline_speed(z, q), 0.03 * mccaffrey_centreline_speed(z, q)) << zq;
        EXPECT_LE(speed, p.plume_speed * 1.001);
    }
    // The thesis form keeps accelerating as t^2 (its deviation): at a late
    // age it is far above the saturated speed.
    df_integrate_params thesis = quiet_params();
    thesis.buoyancy_weight = 1.0f;
    Point late;
    late.age = 1.0f;
    run(late, thesis);
    EXPECT_GT(late.y / thesis.dt, 5.0f * p.plume_speed);
}

TEST(Dynamics, McCaffreyFormIgnoresTemperatureAndKeepsWeights)
{
    df_integrate_params p = mccaffrey_params(1.0f);
    Point hot, cold, half;
    cold.T = 300.0f;
    run(hot, p);
    run(cold, p);
    EXPECT_EQ(hot.y, cold.y);
    EXPECT_GT(hot.y, 0.0f);
    p.buoyancy_weight = 0.5f;
    run(half, p);
    EXPECT_NEAR(half.y, 0.5f * hot.y, 1e-7f);
}

// Runge-Kutta: on a smooth field (a source, whose exact radial motion is
// r^2 = r0^2 + s t / pi, plus a uniform wind) the error over a fixed time
// falls by 2^order per halving of dt.
double source_error(df_i32 integrator, int substeps)
{
    WindSettings src;
    src.type = WindType::source;
    src.strength = 0.5f;
    src.core_radius = 0.01f;
    const std::vector<df_wind> winds{make_wind(src, 0.0)};
    df_integrate_params p = quiet_params();
    p.integrator = integrator;
    p.wind_weight = 1.0f;
    p.wind_count = 1;
    p.substeps = substeps;
    const double time = 0.4;
    p.dt = float(time / substeps);
    Point q;
    q.x = 0.1f;
    run(q, p, winds);
    const double exact = std::sqrt(0.1 * 0.1 + 0.5 * time / M_PI);
    return std::abs(double(q.x) - exact);
}

TEST(Dynamics, RungeKuttaErrorFallsWithItsOrder)
{
    const struct {
        df_i32 integrator;
        int coarse;
        double order;
    } cases[] = {{DF_INTEGRATOR_EULER, 4, 1.0}, {DF_INTEGRATOR_RK2, 4, 2.0}, {DF_INTEGRATOR_RK4, 4, 4.0}};
    for (const auto& c : cases) {
        const double e1 = source_error(c.integrator, c.coarse), e2 = source_error(c.integrator, 2 * c.coarse);
        const double ratio = e1 / e2;
        EXPECT_GT(ratio, std::pow(2.0, c.order) * 0.75) << "integrator " << c.integrator << " errors " << e1 << " " << e2;
        EXPECT_LT(ratio, std::pow(2.0, c.order) * 1.35) << "integrator " << c.integrator;
    }
    // At the same step the higher order is more accurate.
    EXPECT_LT(source_error(DF_INTEGRATOR_RK4, 4), source_error(DF_INTEGRATOR_RK2, 4));
    EXPECT_LT(source_error(DF_INTEGRATOR_RK2, 4), source_error(DF_INTEGRATOR_EULER, 4));
}

TEST(Dynamics, RungeKuttaKeepsAVortexOnItsCircleAndIntegratesTheThesisLift)
{
    WindSettings vortex;
    vortex.type = WindType::vortex;
    vortex.strength = 0.3f;
    const std::vector<df_wind> winds{make_wind(vortex, 0.0)};
    df_integrate_params p = quiet_params();
    p.integrator = DF_INTEGRATOR_RK4;
    p.wind_weight = 1.0f;
    p.wind_count = 1;
    p.substeps = 20;
    p.dt = 0.01f;
    Point q;
    q.x = 0.2f;
    run(q, p, winds);
    const double angle = 0.3 / (2 * M_PI * 0.04) * 0.2;  // omega t
    EXPECT_NEAR(q.x, 0.2 * std::cos(angle), 1e-5);
    EXPECT_NEAR(q.z, -0.2 * std::sin(angle), 1e-5);  // the vortex turns X towards -Z about +Y
    // Thesis lift with aging: integral of k (t0 + s)^2 over [0, dt], exact for RK4.
    df_integrate_params lift = quiet_params();
    lift.integrator = DF_INTEGRATOR_RK4;
    lift.buoyancy_weight = 1.0f;
    lift.aging = 1.0f;
    lift.dt = 0.1f;
    Point up;
    run(up, lift);
    const double k = 3.4e-3 * 9.81 * 1200.0;
    EXPECT_NEAR(up.y, k * (std::pow(0.6, 3) - std::pow(0.5, 3)) / 3.0, 1e-6);
}

// The moving source (deviation 4 of issue 8): a torch moving at constant V in
// still air, no wind, no diffusion, no buoyancy. In the emitter's frame the gas
// is left where it was released, so a point of age a trails V a behind the
// emitter; the thesis frame trails 2 V a.
double trail_per_age(SourceFrame frame)
{
    Scene scene;
    EmitterSettings torch;
    torch.velocity = AnimatedVec3(glm::vec3(1.5f, 0.0f, 0.0f));
    torch.position = AnimatedVec3({{0.0, glm::vec3(0.0f)}, {10.0, glm::vec3(15.0f, 0.0f, 0.0f)}});
    scene.emitters.push_back(torch);
    scene.dynamics.source_frame = frame;
    scene.dynamics.buoyancy_weight = 0.0f;
    scene.dynamics.diffusion = 0.0f;
    scene.dynamics.max_age = 2.0f;
    scene.separation.enabled = false;
    scene.fire.particles_per_segment = 0;
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 20; ++f) sim.step();
    const float emitter_x = scene.emitters[0].position.at(sim.time() - 1.0 / scene.fps).x;
    double sum = 0.0;
    int n = 0;
    for (const SplinePoint& point : sim.splines()[0].points) {
        const double age = (point.age - scene.dynamics.start_age.at(0.0)) / scene.dynamics.aging.at(0.0);
        if (age < 0.1) continue;
        sum += (emitter_x - point.position.x) / age;
        ++n;
    }
    EXPECT_GT(n, 5);
    return sum / n;
}

TEST(Dynamics, MovingTorchTrailsAtVAgeInTheEmitterFrame)
{
    EXPECT_NEAR(trail_per_age(SourceFrame::emitter), 1.5, 0.15);
    EXPECT_NEAR(trail_per_age(SourceFrame::thesis), 3.0, 0.3);
}

// LF02's level-1 flow noise (docs/model.md "Noise levels") ---------------------

df_integrate_params flow_params(float amplitude)
{
    df_integrate_params p = quiet_params();
    p.flow_amplitude = amplitude;
    p.flow_scale = 0.15f;
    p.flow_speed = 2.0f;
    p.time = 3.25f;
    return p;
}

// Amplitude 0 skips the noise entirely: a scale of 0, whose noise would be
// NaN, gives the same bits as any other, for every integrator.
TEST(Dynamics, FlowNoiseOffLeavesEveryBit)
{
    for (df_i32 integrator : {DF_INTEGRATOR_EULER, DF_INTEGRATOR_RK2, DF_INTEGRATOR_RK4}) {
        df_integrate_params off = quiet_params();
        off.wind_weight = off.buoyancy_weight = off.source_weight = off.diffusion_weight = 1.0f;
        off.diffusion = 1e-5f;
        off.cooling = 500.0f;
        off.aging = 1.0f;
        off.substeps = 3;
        off.integrator = integrator;
        df_integrate_params odd = off;
        odd.flow_scale = 0.0f;
        odd.flow_speed = 7.0f;
        odd.time = 11.0f;
        const std::vector<df_wind> winds = {make_wind(WindSettings{}, 0.0)};
        Point a, b;
        a.vx = b.vx = 0.2f;
        run(a, off, winds, 5);
        run(b, odd, winds, 5);
        EXPECT_EQ(a.x, b.x);
        EXPECT_EQ(a.y, b.y);
        EXPECT_EQ(a.z, b.z);
        EXPECT_GT(a.x, 0.0f);
    }
}

// With every other term off, an Euler substep moves a point by exactly the
// field's velocity at its position and the substep's time, times dt.
TEST(Dynamics, FlowNoiseIsOneMoreVelocityTerm)
{
    df_integrate_params p = flow_params(0.3f);
    p.substeps = 2;
    Point q;
    q.x = 0.05f;
    q.y = 0.4f;
    q.z = -0.02f;
    const df_flow_noise_params fp{p.flow_amplitude, p.flow_scale, p.flow_speed, 0.0f};
    const df_u32 key = df_key(p.seed, DF_STREAM_FLOW_NOISE, 0u, 0u);
    float x = q.x, y = q.y, z = q.z;
    for (int s = 0; s < p.substeps; ++s) {
        float v[3];
        df_flow_noise(&fp, key, x, y, z, p.time + float(s) * p.dt, v);
        x += v[0] * p.dt;
        y += v[1] * p.dt;
        z += v[2] * p.dt;
    }
    run(q, p);
    EXPECT_EQ(q.x, x);
    EXPECT_EQ(q.y, y);
    EXPECT_EQ(q.z, z);
    EXPECT_GT(std::abs(q.x - 0.05f) + std::abs(q.y - 0.4f) + std::abs(q.z + 0.02f), 1e-4f);
}

// Coherent in space: points 1 cm apart (L / 15) move nearly alike, points
// 1 m apart independently; and the RMS speed is the amplitude.
TEST(Dynamics, FlowNoiseMovesNeighboursAlike)
{
    const df_integrate_params p = flow_params(0.3f);
    double near_sq = 0.0, far_sq = 0.0, speed_sq = 0.0;
    const int n = 2000;
    for (int i = 0; i < n; ++i) {
        Point a, b, c;
        a.x = b.x = c.x = 0.37f * float(i);
        a.y = b.y = c.y = 0.11f * float(i % 17);
        b.z = 0.01f;
        c.z = 1.0f;
        run(a, p);
        run(b, p);
        run(c, p);
        const glm::vec3 da(a.x - 0.37f * float(i), a.y - 0.11f * float(i % 17), a.z);
        const glm::vec3 db(b.x - 0.37f * float(i), b.y - 0.11f * float(i % 17), b.z - 0.01f);
        const glm::vec3 dc(c.x - 0.37f * float(i), c.y - 0.11f * float(i % 17), c.z - 1.0f);
        near_sq += glm::dot(db - da, db - da);
        far_sq += glm::dot(dc - da, dc - da);
        speed_sq += glm::dot(da, da) / (p.dt * p.dt);
    }
    EXPECT_LT(near_sq, 0.05 * far_sq);
    EXPECT_NEAR(std::sqrt(speed_sq / (3.0 * n)), 0.3, 0.05);
}

// Runge-Kutta samples the same field at its stages: for a small step RK4 and
// Euler agree to second order, and RK4 is bit-reproducible.
TEST(Dynamics, RungeKuttaSamplesTheFlowNoise)
{
    df_integrate_params euler = flow_params(0.3f);
    euler.dt = 1e-3f;
    euler.substeps = 10;
    df_integrate_params rk4 = euler;
    rk4.integrator = DF_INTEGRATOR_RK4;
    Point a, b, c;
    run(a, euler);
    run(b, rk4);
    run(c, rk4);
    const float moved = std::hypot(b.x, b.y, b.z);
    EXPECT_GT(moved, 1e-3f);
    EXPECT_LT(std::hypot(a.x - b.x, a.y - b.y, a.z - b.z), 0.05f * moved);
    EXPECT_EQ(b.x, c.x);
    EXPECT_EQ(b.y, c.y);
    EXPECT_EQ(b.z, c.z);
}

}  // namespace
}  // namespace dragonfire::core
