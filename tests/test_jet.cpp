// A jet widens downstream (fire.spread_rate): the fire's half-width grows by
// the spread rate per metre along a straight horizontal jet, and a rate of 0
// keeps the profile's width.
#include "backends/serial/serial_backend.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace {

using namespace dragonfire::core;

// A straight jet along +X: a still emitter with an explicit velocity (new
// points leave at -V), no buoyancy, wind, diffusion or separation.
Scene straight_jet(float spread_rate)
{
    Scene s;
    s.seed = 5;
    s.dynamics.buoyancy_weight = 0.0f;
    s.dynamics.diffusion = 0.0f;
    s.dynamics.max_age = 0.6f;
    s.separation.enabled = false;
    s.fire.particles_per_segment = 4000;
    s.fire.profile = {1.0f, 1.0f};
    s.fire.spread_rate = spread_rate;
    EmitterSettings e;
    e.radius = 0.1f;
    e.velocity = AnimatedVec3(glm::vec3(-8.0f, 0.0f, 0.0f));
    s.emitters.push_back(e);
    return s;
}

// Half-width of the fire (the 98th percentile of the distance from the X
// axis) in 0.5 m slices along the jet, from x0 to x1.
std::vector<double> half_widths(const FireParticles& fire, double x0, double x1)
{
    std::vector<double> widths;
    for (double x = x0; x + 0.5 <= x1; x += 0.5) {
        std::vector<double> r;
        for (std::size_t i = 0; i < fire.size(); ++i) {
            if (fire.x[i] >= x && fire.x[i] < x + 0.5) r.push_back(std::hypot(fire.y[i], fire.z[i]));
        }
        if (r.size() < 100) break;
        std::sort(r.begin(), r.end());
        widths.push_back(r[r.size() * 98 / 100]);
    }
    return widths;
}

// Least-squares slope of widths against their slice centres.
double slope(const std::vector<double>& widths)
{
    const double n = double(widths.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < widths.size(); ++i) {
        const double x = 0.5 * double(i);
        sx += x;
        sy += widths[i];
        sxx += x * x;
        sxy += x * widths[i];
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

double measured_spread(float spread_rate)
{
    const Scene scene = straight_jet(spread_rate);
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 30; ++f) sim.step();  // past max_age: the full jet
    const std::vector<double> widths = half_widths(sim.fire(), 0.25, 4.25);
    EXPECT_GE(widths.size(), 6u) << "the jet reaches 3 m";
    return slope(widths);
}

TEST(Jet, WidensAtItsSpreadRate)
{
    const double spread = measured_spread(0.1f);
    std::printf("spread_rate 0.1: measured half-width growth %.3f m per m\n", spread);
    EXPECT_NEAR(spread, 0.1, 0.02);
}

TEST(Jet, NoSpreadKeepsTheProfilesWidth)
{
    const double spread = measured_spread(0.0f);
    std::printf("spread_rate 0: measured half-width growth %.4f m per m\n", spread);
    EXPECT_NEAR(spread, 0.0, 0.01);
}

}  // namespace
