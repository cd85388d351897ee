// The whole model on the serial reference: emission, growth, death, buoyancy,
// source motion and separation statistics (thesis 3.4-3.6, 4.4).
#include "backends/serial/serial_backend.h"
#include "core/model/separation.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <map>

namespace dragonfire::core {
namespace {

Scene one_emitter(int splines = 1, float radius = 0.1f)
{
    Scene s;
    EmitterSettings e;
    e.radius = radius;
    e.splines = splines;
    e.position = glm::vec3(0.5f, 0.0f, -0.25f);
    s.emitters.push_back(e);
    s.fire.particles_per_segment = 200;
    return s;
}

// A flame rising at a steady 0.5 m/s (uniform upward wind, no buoyancy, a
// little diffusion), living long enough to pass any height of interest.
Scene steady_flame()
{
    Scene s = one_emitter(1, 0.1f);
    s.dynamics.buoyancy_weight = 0.0f;
    s.dynamics.diffusion = 2e-6f;
    s.dynamics.max_age = 3.0f;
    s.dynamics.cooling = 100.0f;
    WindSettings up;
    up.type = WindType::uniform;
    up.direction = glm::vec3(0, 1, 0);
    up.strength = 0.5f;
    s.wind.push_back(up);
    s.separation.persistent_height = 0.1f;
    s.separation.intermittent_height = 0.2f;
    s.separation.max_height = 10.0f;
    s.fire.particles_per_segment = 20;
    return s;
}

TEST(Simulation, EmitsAPointThenSegmentsWithControlPoints)
{
    Scene scene = one_emitter();
    scene.separation.enabled = false;
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    sim.step();
    ASSERT_EQ(sim.splines().size(), 1u);
    ASSERT_EQ(sim.splines()[0].points.size(), 1u);
    EXPECT_EQ(sim.splines()[0].points[0].position, glm::vec3(0.5f, 0.0f, -0.25f));
    EXPECT_EQ(sim.stats().segments, 0);
    EXPECT_EQ(sim.stats().fire_particles, 0u);
    for (int k = 1; k <= 5; ++k) {
        sim.step();
        const Spline& s = sim.splines()[0];
        EXPECT_EQ(s.points.size(), std::size_t(1 + 4 * k));
        EXPECT_EQ(s.segment_count(), k);
        EXPECT_EQ(sim.stats().segments, k);
        EXPECT_EQ(sim.stats().control_points, 3 * k);
        // The newest point sits on the burning surface with the start values.
        EXPECT_EQ(s.points[0].position, glm::vec3(0.5f, 0.0f, -0.25f));
        EXPECT_EQ(s.points[0].temperature, 1500.0f);
        EXPECT_EQ(s.points[0].age, scene.dynamics.start_age.at(0));
        EXPECT_TRUE(s.points[0].end_point);
    }
    EXPECT_GT(sim.stats().fire_particles, 0u);
}

TEST(Simulation, GrowthSpacesSegmentsAndSeveralSplinesStartApart)
{
    Scene scene = one_emitter(4, 0.2f);
    scene.spline.growth = 3;
    scene.separation.enabled = false;
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 7; ++f) sim.step();  // emissions at frames 0, 3, 6
    ASSERT_EQ(sim.splines().size(), 4u);
    for (const Spline& s : sim.splines()) EXPECT_EQ(s.segment_count(), 2);
    for (std::size_t a = 0; a < 4; ++a)
        for (std::size_t b = a + 1; b < 4; ++b)
            EXPECT_GT(glm::length(sim.splines()[a].points[0].position - sim.splines()[b].points[0].position), 0.01f);
}

TEST(Simulation, DeadPointsAreRemovedAndTemperatureNeverBelowAmbient)
{
    Scene scene = one_emitter(2);
    scene.dynamics.max_age = 0.3f;
    scene.dynamics.cooling = 5000.0f;  // reaches T0 long before death
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 60; ++f) {
        sim.step();
        for (const Spline& s : sim.splines()) {
            for (const SplinePoint& p : s.points) {
                ASSERT_LE(p.age, 0.3f) << "frame " << f;
                ASSERT_GE(p.temperature, 300.0f) << "frame " << f;
            }
            if (!s.points.empty()) {
                EXPECT_TRUE(s.points.back().end_point);
            }
        }
        for (float t : sim.fire().temperature) ASSERT_GE(t, 300.0f);
    }
    // Steady state: (0.3 - 0.1) s of life at 24 fps is at most 5 segments.
    EXPECT_LE(sim.splines()[0].segment_count(), 5);
}

TEST(Simulation, HotFlamesRise)
{
    Scene scene = one_emitter(3);
    scene.separation.enabled = false;
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 30; ++f) sim.step();
    for (const Spline& s : sim.splines()) EXPECT_GT(s.points.back().position.y, s.points.front().position.y + 0.2f);
    EXPECT_GT(sim.stats().fire_centroid.y, 0.1f);
    // At ambient temperature buoyancy vanishes: the flame does not rise.
    scene.dynamics.start_temperature = 300.0f;
    Simulation cold(scene, *backend);
    for (int f = 0; f < 30; ++f) cold.step();
    for (const Spline& s : cold.splines()) EXPECT_LT(std::abs(s.points.back().position.y), 0.05f);
}

TEST(Simulation, NewPointsInheritMinusEmitterVelocity)
{
    // The thesis' frame: -V in the world (docs/model.md deviation 18).
    Scene scene = one_emitter();
    scene.dynamics.source_frame = SourceFrame::thesis;
    scene.emitters[0].velocity = AnimatedVec3(glm::vec3(2.0f, 0.0f, 0.0f));
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 3; ++f) sim.step();
    for (const SplinePoint& p : sim.splines()[0].points) EXPECT_EQ(p.velocity, glm::vec3(-2.0f, 0.0f, 0.0f));
    // Source motion (gamma) trails the flame behind the motion: -X.
    EXPECT_LT(sim.splines()[0].points.back().position.x, 0.5f - 0.05f);

    // Derived from a keyframed path: 1.2 m/s along +Z.
    Scene path = one_emitter();
    path.dynamics.source_frame = SourceFrame::thesis;
    path.emitters[0].position =
        AnimatedVec3({{0.0, glm::vec3(0.0f)}, {1.0, glm::vec3(0.0f, 0.0f, 1.2f)}, {2.0, glm::vec3(0.0f, 0.0f, 2.4f)}});
    Simulation moving(path, *backend);
    for (int f = 0; f < 3; ++f) moving.step();
    for (const SplinePoint& p : moving.splines()[0].points) {
        EXPECT_NEAR(p.velocity.z, -1.2f, 1e-4f);
        EXPECT_NEAR(p.velocity.x, 0.0f, 1e-6f);
    }
    EXPECT_NEAR(moving.splines()[0].points[0].position.z, 1.2f * 2.0f / 24.0f, 1e-5f);
}

TEST(Simulation, NoSeparationWhenSwitchedOff)
{
    Scene scene = steady_flame();
    scene.separation.enabled = false;
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 240; ++f) {
        sim.step();
        ASSERT_EQ(sim.stats().separations, 0);
        ASSERT_EQ(sim.stats().separated_splines, 0);
    }
    EXPECT_GT(sim.stats().flame_length, 1.0);
}

TEST(Simulation, BreakawayRateMatchesTheBreakawayFrequency)
{
    // A flame that passes the intermittent region: over 24 simulated seconds
    // the breakaways per second are within 20 % of f = 0.5 sqrt(g / 2r).
    const Scene scene = steady_flame();
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    const int frames = 24 * 24;
    int breakaways = 0;
    for (int f = 0; f < frames; ++f) {
        sim.step();
        breakaways += sim.stats().separations;
    }
    const double rate = breakaways / (frames / scene.fps);
    const double f = breakaway_frequency(9.81, 0.1);
    EXPECT_NEAR(rate, f, 0.2 * f) << breakaways << " breakaways";
}

TEST(Simulation, OverriddenFrequencySetsTheRate)
{
    Scene scene = steady_flame();
    scene.separation.frequency = AnimatedFloat(1.5f);
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    int breakaways = 0;
    for (int f = 0; f < 24 * 24; ++f) {
        sim.step();
        breakaways += sim.stats().separations;
    }
    EXPECT_NEAR(breakaways / 24.0, 1.5, 0.3);
}

TEST(Simulation, PlumesDoNotGrowAndDieWithinTheirLifetime)
{
    Scene scene = steady_flame();
    scene.separation.plume_lifetime = 0.5f;
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    std::map<std::uint32_t, std::pair<int, int>> plumes;  // id -> (first frame, segments)
    for (int f = 0; f < 24 * 10; ++f) {
        sim.step();
        for (const Spline& s : sim.splines()) {
            if (!s.separated) continue;
            auto [it, fresh] = plumes.try_emplace(s.id, f, s.segment_count());
            if (!fresh) {
                EXPECT_LE(s.segment_count(), it->second.second) << "plume " << s.id << " grew";
                it->second.second = s.segment_count();
                EXPECT_LE(f - it->second.first, int(0.5 * 24) + 1) << "plume " << s.id << " outlived A";
            }
        }
    }
    EXPECT_GT(plumes.size(), 10u);
}

// Puffing (docs/model.md deviation 10): H_max limits the flame between tests,
// and a flame breaks away only at a test.
TEST(Simulation, MaxHeightHoldsTheFlameBetweenTests)
{
    Scene scene = steady_flame();
    scene.separation.frequency = AnimatedFloat(0.01f);  // tests almost never due
    scene.separation.max_height = 0.6f;
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    int breakaways = 0;
    for (int f = 0; f < 24 * 10; ++f) {
        sim.step();
        breakaways += sim.stats().separations;
        ASSERT_LE(sim.stats().flame_length, 0.6 * 1.02) << "frame " << f;
    }
    EXPECT_EQ(breakaways, 0);  // no test falls due in 10 s
}

TEST(Simulation, HostileParametersNeverProduceNonFiniteValues)
{
    Scene scene = one_emitter(3);
    scene.spline.tension = 10.0f;
    scene.dynamics.diffusion = 1.0f;
    scene.dynamics.thermal_expansion = 1.0f;
    for (WindType type : {WindType::vortex, WindType::sink, WindType::source}) {
        WindSettings w;
        w.type = type;
        w.strength = 1e4f;
        w.origin = glm::vec3(0.5f, 0.1f, -0.25f);
        w.core_radius = 1e-3f;
        scene.wind.push_back(w);
    }
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 30; ++f) {
        sim.step();
        for (const Spline& s : sim.splines())
            for (const SplinePoint& p : s.points) {
                ASSERT_TRUE(std::isfinite(p.position.x) && std::isfinite(p.position.y) && std::isfinite(p.position.z));
            }
        const FireParticles& fire = sim.fire();
        for (std::size_t i = 0; i < fire.size(); ++i)
            ASSERT_TRUE(std::isfinite(fire.x[i]) && std::isfinite(fire.y[i]) && std::isfinite(fire.z[i]));
        ASSERT_TRUE(std::isfinite(sim.stats().flame_length));
    }
}

TEST(Simulation, StatsAgreeWithTheState)
{
    Scene scene = one_emitter(2);
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 20; ++f) sim.step();
    const FrameStats& st = sim.stats();
    EXPECT_EQ(st.frame, 19);
    EXPECT_DOUBLE_EQ(st.time, 20.0 / 24.0);
    EXPECT_EQ(st.fire_particles, sim.fire().size());
    int segments = 0;
    for (const Spline& s : sim.splines()) segments += s.segment_count();
    EXPECT_EQ(st.segments, segments);
    EXPECT_EQ(st.attached_splines, 2);
    const FireParticles& fire = sim.fire();
    for (std::size_t i = 0; i < fire.size(); ++i) {
        EXPECT_GE(fire.y[i], st.fire_bbox_min.y);
        EXPECT_LE(fire.y[i], st.fire_bbox_max.y);
    }
    EXPECT_FALSE(st.timings_ms.empty());
}

TEST(Determinism, SameSeedSameOutputDifferentSeedDifferent)
{
    Scene scene = one_emitter(3);
    auto backend = make_serial_backend();
    Simulation a(scene, *backend), b(scene, *backend);
    scene.seed = 2;
    Simulation c(scene, *backend);
    for (int f = 0; f < 40; ++f) {
        a.step();
        b.step();
        c.step();
        ASSERT_EQ(a.fire().x, b.fire().x) << "frame " << f;
        ASSERT_EQ(a.fire().temperature, b.fire().temperature) << "frame " << f;
        ASSERT_EQ(a.stats().separations, b.stats().separations);
    }
    EXPECT_NE(a.fire().x, c.fire().x);
}

}  // namespace
}  // namespace dragonfire::core
