// Calibration from a heat-release rate (core/model/calibration.h): the
// correlations against their formulas, explicit keys overriding, and long
// simulated runs whose flame height, mid-flame gas speed and breakaway rate
// match Heskestad, McCaffrey and Cetegen & Ahmed.
#include "backends/serial/serial_backend.h"
#include "core/model/calibration.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace dragonfire::core {
namespace {

TEST(Calibration, CorrelationsFollowTheirFormulas)
{
    // Q = 30 kW: Q^(2/5) = 3.8981, Q^(1/5) = 1.9744.
    EXPECT_NEAR(heskestad_flame_height(30.0, 0.2), 0.235 * 3.89805 - 1.02 * 0.2, 1e-4);
    EXPECT_NEAR(mccaffrey_persistent_height(30.0), 0.08 * 3.89805, 1e-5);
    EXPECT_NEAR(mccaffrey_intermittent_height(30.0), 0.2 * 3.89805, 1e-5);
    EXPECT_NEAR(mccaffrey_centreline_speed(0.05 * 3.89805, 30.0), 6.84 * std::sqrt(0.05) * 1.97435, 1e-4);
    EXPECT_NEAR(mccaffrey_centreline_speed(0.15 * 3.89805, 30.0), 1.93 * 1.97435, 1e-4);
    EXPECT_NEAR(mccaffrey_centreline_speed(0.5 * 3.89805, 30.0), 1.12 * std::pow(0.5, -1.0 / 3.0) * 1.97435, 1e-4);
    EXPECT_NEAR(cetegen_ahmed_frequency(0.25), 3.0, 1e-12);
    // Cetegen & Ahmed agree with Drysdale's 0.5 sqrt(g / 2r) within 5 %.
    for (double d : {0.02, 0.2, 2.0}) EXPECT_NEAR(cetegen_ahmed_frequency(d) / (0.5 * std::sqrt(9.81 / d)), 1.0, 0.05);
    // McCaffrey's three laws nearly meet at his region boundaries.
    for (double q : {1.0, 2000.0}) {
        const double z1 = mccaffrey_persistent_height(q), z2 = mccaffrey_intermittent_height(q);
        EXPECT_NEAR(mccaffrey_centreline_speed(z1 * 0.999, q) / mccaffrey_centreline_speed(z1, q), 1.0, 0.01);
        EXPECT_NEAR(mccaffrey_centreline_speed(z2 * 1.001, q) / mccaffrey_centreline_speed(z2 * 0.999, q), 1.0, 0.01);
    }
}

TEST(Calibration, RiseFollowsMcCaffreysProfileAndInverts)
{
    const PlumeRise rise = mccaffrey_plume(30.0);
    for (double z : {0.05, 0.2, 0.5, 1.0, 3.0}) {
        const double tau = plume_rise_time(rise, z);
        EXPECT_NEAR(plume_rise(rise, tau), z, 1e-5 * z + 1e-6);
    }
    // Each region's end: z1 reached at u_i / a, at speed u_i.
    const double t1 = rise.speed / rise.acceleration;
    EXPECT_NEAR(plume_rise(rise, t1), 0.5 * rise.speed * t1, 1e-5);
    EXPECT_NEAR(0.5 * rise.speed * t1, mccaffrey_persistent_height(30.0), 0.01 * mccaffrey_persistent_height(30.0));
}

TEST(Calibration, ExplicitKeysOverrideAndNoRateChangesNothing)
{
    Scene scene;
    EmitterSettings e;
    e.radius = 0.1f;
    scene.emitters.push_back(e);
    Scene untouched = scene;
    apply_calibration(untouched, {});
    EXPECT_EQ(untouched.separation.persistent_height.at(0.0), scene.separation.persistent_height.at(0.0));
    EXPECT_FALSE(untouched.separation.frequency.has_value());
    EXPECT_EQ(effective_buoyancy(untouched), BuoyancyForm::thesis);

    scene.emitters[0].heat_release_rate = 30.0f;
    scene.dynamics.max_age = 7.0f;
    apply_calibration(scene, {"dynamics.max_age", "separation.max_height"});
    const FlameCalibration c = calibrate_flame(30.0, 0.2, 0.1, 1.0, 1.0 / 24.0);
    EXPECT_FLOAT_EQ(scene.separation.persistent_height.at(0.0), float(c.persistent_height));
    EXPECT_FLOAT_EQ(scene.separation.intermittent_height.at(0.0), float(c.intermittent_height));
    EXPECT_FLOAT_EQ(scene.separation.frequency->at(0.0), float(c.frequency));
    EXPECT_EQ(scene.dynamics.max_age.at(0.0), 7.0f);
    EXPECT_EQ(scene.separation.max_height.at(0.0), 0.9f);
    EXPECT_EQ(effective_buoyancy(scene), BuoyancyForm::mccaffrey);
    scene.dynamics.buoyancy = BuoyancyForm::thesis;
    EXPECT_EQ(effective_buoyancy(scene), BuoyancyForm::thesis);
}

// What a long run of one calibrated flame measures, at 24 fps with the
// default Brownian jitter. The flame height is the attached spline's highest
// point above the burner, averaged over frames. (The 2 cm flame measures
// about 13 % low: it puffs faster than it can regrow to L, and jitter makes
// the arc length the breakaway cuts longer than its height; docs/model.md.)
struct FlameMeasurement {
    double mean_height = 0.0;   // time-mean of the attached flame's top above the burner, m
    double mid_speed = 0.0;     // mean upward speed of end points within L/2 +- 10 % L, m/s
    double breakaway_rate = 0.0;  // breakaways per second
};

FlameMeasurement measure(double q_kw, double diameter, double seconds)
{
    Scene scene;
    scene.seed = 7;
    EmitterSettings e;
    e.radius = float(diameter / 2.0);
    e.heat_release_rate = float(q_kw);
    scene.emitters.push_back(e);
    scene.fire.particles_per_segment = 0;
    apply_calibration(scene, {});
    const double L = calibrate_flame(q_kw, diameter, 0.1, 1.0, 1.0 / scene.fps).flame_height;

    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    const double dt = 1.0 / scene.fps;
    const int warmup = int(std::ceil(1.0 / dt)), frames = warmup + int(std::ceil(seconds / dt));
    FlameMeasurement m;
    double speed_sum = 0.0;
    int speed_count = 0, separations = 0;
    std::map<std::uint32_t, float> previous_y;  // end points of the attached spline, by id
    for (int f = 0; f < frames; ++f) {
        sim.step();
        const Spline& flame = sim.splines()[0];
        std::map<std::uint32_t, float> now_y;
        float top = 0.0f;
        for (const SplinePoint& p : flame.points) {
            top = std::max(top, p.position.y);
            if (!p.end_point) continue;
            now_y[p.id] = p.position.y;
            const auto before = previous_y.find(p.id);
            const double mid = 0.5 * (p.position.y + (before != previous_y.end() ? before->second : p.position.y));
            if (f >= warmup && before != previous_y.end() && std::abs(mid - 0.5 * L) < 0.1 * L) {
                speed_sum += (p.position.y - before->second) / dt;
                ++speed_count;
            }
        }
        previous_y.swap(now_y);
        if (f < warmup) continue;
        m.mean_height += top;
        separations += sim.stats().separations;
    }
    m.mean_height /= frames - warmup;
    m.mid_speed = speed_count ? speed_sum / speed_count : 0.0;
    m.breakaway_rate = separations / ((frames - warmup) * dt);
    return m;
}

void expect_calibrated(double q_kw, double diameter)
{
    const double L = heskestad_flame_height(q_kw, diameter);
    const double u = mccaffrey_centreline_speed(0.5 * L, q_kw);
    const double f = cetegen_ahmed_frequency(diameter);
    const FlameMeasurement m = measure(q_kw, diameter, std::max(20.0, 60.0 / f));
    EXPECT_NEAR(m.mean_height / L, 1.0, 0.15) << "mean flame height " << m.mean_height << " m, Heskestad " << L;
    EXPECT_NEAR(m.mid_speed / u, 1.0, 0.20) << "mid-flame speed " << m.mid_speed << " m/s, McCaffrey " << u;
    EXPECT_NEAR(m.breakaway_rate / f, 1.0, 0.10) << "breakaway rate " << m.breakaway_rate << " /s, f " << f;
}

TEST(Calibration, SmallFlameMatchesTheCorrelations) { expect_calibrated(1.0, 0.02); }
TEST(Calibration, MediumFireMatchesTheCorrelations) { expect_calibrated(30.0, 0.2); }
TEST(Calibration, PoolFireMatchesTheCorrelations) { expect_calibrated(2000.0, 2.0); }

}  // namespace
}  // namespace dragonfire::core
