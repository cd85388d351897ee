// A jet widens downstream (fire.spread_rate): the fire's half-width grows by
// the spread rate per metre along a straight horizontal jet, and a rate of 0
// keeps the profile's width.
#include "backends/serial/serial_backend.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"

#include <glm/geometric.hpp>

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

namespace {

// Mean turning angle (rad) between consecutive pieces of the attached
// splines' control polygons over frames 24-71 of the dragon's breath.
double dragon_spine_turning(void (*edit)(Scene&))
{
    const SceneParseResult parsed =
        parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/dragon_breath.json");
    EXPECT_TRUE(parsed.scene.has_value());
    Scene scene = parsed.scene.value_or(Scene{});
    scene.fire.particles_per_segment = 0;  // the skeleton alone
    edit(scene);
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    double sum = 0.0;
    int n = 0;
    for (int f = 0; f < 72; ++f) {
        sim.step();
        if (f < 24) continue;
        for (const Spline& s : sim.splines()) {
            if (s.separated) continue;
            for (std::size_t i = 1; i + 1 < s.points.size(); ++i) {
                const glm::vec3 a = s.points[i].position - s.points[i - 1].position;
                const glm::vec3 b = s.points[i + 1].position - s.points[i].position;
                const float la = glm::length(a), lb = glm::length(b);
                if (la < 1e-6f || lb < 1e-6f) continue;
                sum += std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0f, 1.0f));
                ++n;
            }
        }
    }
    EXPECT_GT(n, 1000);
    return n ? sum / n : 0.0;
}

// Item 9 of issue 8: the thesis' jitter kinks the dragon's spine (7.5 cm
// spacing) into bands; spacing-scaled jitter keeps it within a few degrees.
TEST(Jet, SpacingScaledJitterKeepsTheSpineSmooth)
{
    const double spacing = dragon_spine_turning([](Scene&) {});
    const double thesis = dragon_spine_turning([](Scene& s) { s.dynamics.jitter = JitterForm::thesis; });
    const double still = dragon_spine_turning([](Scene& s) { s.dynamics.diffusion = 0.0f; });
    std::printf("dragon spine: mean turning angle %.3f rad (thesis jitter %.3f, no diffusion %.4f)\n", spacing,
                thesis, still);
    EXPECT_LT(spacing, 0.4 * thesis);
    EXPECT_LT(spacing, 0.15);
}

}  // namespace
