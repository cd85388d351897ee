// Spacing-scaled jitter of control points (docs/model.md deviation 20, issue
// 8 item 9): the per-frame Brownian step is the thesis' amplitude capped at a
// fraction of the point's spacing, so it scales with the spacing; the thesis
// form keeps its spacing-blind amplitude.
#include "core/model/jitter.h"
#include "core/model/scene.h"
#include "core/sim/simulation.h"
#include "backends/serial/serial_backend.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

namespace dragonfire::core {
namespace {

TEST(Jitter, IsTheThesisAmplitudeCappedAtAFractionOfTheSpacing)
{
    EXPECT_FLOAT_EQ(spacing_jitter_rms(0.003f, 0.02f, 0.05f), 0.001f);   // capped
    EXPECT_FLOAT_EQ(spacing_jitter_rms(0.0005f, 0.02f, 0.05f), 0.0005f);  // below the cap: the thesis
    EXPECT_FLOAT_EQ(spacing_jitter_rms(-0.003f, 0.04f, 0.05f), 0.002f);   // a negative beta is a sign only
    EXPECT_EQ(spacing_jitter_rms(0.003f, 0.0f, 0.05f), 0.0f);             // coincident points: no kink
}

TEST(Jitter, SpacingIsTheMeanDistanceToTheNeighbours)
{
    std::vector<SplinePoint> points(3);
    points[1].position = glm::vec3(0.0f, 1.0f, 0.0f);
    points[2].position = glm::vec3(0.0f, 4.0f, 0.0f);
    EXPECT_FLOAT_EQ(point_spacing(points, 0), 1.0f);
    EXPECT_FLOAT_EQ(point_spacing(points, 1), 2.0f);
    EXPECT_FLOAT_EQ(point_spacing(points, 2), 3.0f);
    points.resize(1);
    EXPECT_TRUE(std::isinf(point_spacing(points, 0)));
}

TEST(Jitter, FrameJitterHasTheRequestedRmsAndNoMean)
{
    const int n = 20000;
    glm::dvec3 sum(0.0), square(0.0);
    for (int i = 0; i < n; ++i) {
        const glm::vec3 d = frame_jitter(7u, 3u, std::uint32_t(i), 11u, 0.002f);
        sum += glm::dvec3(d);
        square += glm::dvec3(d) * glm::dvec3(d);
    }
    for (int axis = 0; axis < 3; ++axis) {
        EXPECT_NEAR(std::sqrt(square[axis] / n), 0.002, 0.002 * 0.03) << "axis " << axis;
        EXPECT_NEAR(sum[axis] / n, 0.0, 0.002 * 0.03) << "axis " << axis;
    }
    EXPECT_NE(frame_jitter(7u, 3u, 5u, 11u, 1.0f), frame_jitter(7u, 3u, 5u, 12u, 1.0f));  // a new draw each frame
}

// A column of gas carried up at 1 m/s by a uniform wind, nothing else moving
// it, so an end point's step minus the wind's is its jitter (control points
// are respaced along the curve every frame; end points are not). Returns the
// RMS jitter per axis over the spacing, and the RMS jitter itself, in metres.
struct JitterFigures {
    double per_spacing = 0.0;
    double rms = 0.0;
};

JitterFigures measure_jitter(JitterForm form, int control_points)
{
    Scene scene;
    scene.emitters.emplace_back();
    WindSettings up;
    up.direction = AnimatedVec3(glm::vec3(0.0f, 1.0f, 0.0f));
    up.strength = AnimatedFloat(1.0f);
    scene.wind.push_back(up);
    scene.dynamics.jitter = form;
    scene.dynamics.buoyancy_weight = 0.0f;
    scene.dynamics.cooling = 0.0f;  // every point at start_temperature: one thesis amplitude
    scene.dynamics.max_age = 2.0f;
    scene.separation.enabled = false;
    scene.spline.control_points = control_points;
    scene.fire.particles_per_segment = 0;
    const auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 10; ++f) sim.step();
    const double lift = 1.0 / scene.fps;
    double ratio2 = 0.0, jitter2 = 0.0;
    int n = 0;
    for (int f = 0; f < 30; ++f) {
        const std::vector<SplinePoint> before = sim.splines()[0].points;
        std::map<std::uint32_t, std::size_t> index;
        for (std::size_t i = 0; i < before.size(); ++i) index[before[i].id] = i;
        sim.step();
        for (const SplinePoint& p : sim.splines()[0].points) {
            const auto it = index.find(p.id);
            if (it == index.end() || !p.end_point) continue;
            const SplinePoint& q = before[it->second];
            const glm::dvec3 d = glm::dvec3(p.position) - glm::dvec3(q.position) - glm::dvec3(0.0, lift, 0.0);
            const double spacing = point_spacing(before, it->second);
            const double jitter = glm::dot(d, d) / 3.0;
            jitter2 += jitter;
            ratio2 += jitter / (spacing * spacing);
            ++n;
        }
    }
    EXPECT_GT(n, 200);
    return {std::sqrt(ratio2 / n), std::sqrt(jitter2 / n)};
}

TEST(Jitter, ScalesWithTheSpacingOfThePoints)
{
    // Default amplitude 1e-5 m/(s^0.5 K) at 1500 K: 3.1 mm a frame, far above
    // 5 % of the 6-21 mm spacings here, so the cap holds throughout.
    const Scene defaults;
    const double fraction = defaults.dynamics.jitter_fraction.at(0.0);
    const JitterFigures sparse = measure_jitter(JitterForm::spacing, 1);
    const JitterFigures dense = measure_jitter(JitterForm::spacing, 5);
    std::printf("spacing jitter: %.4f and %.4f of the spacing (fraction %.3f), RMS %.3g and %.3g m\n",
                sparse.per_spacing, dense.per_spacing, fraction, sparse.rms, dense.rms);
    EXPECT_NEAR(sparse.per_spacing, fraction, 0.1 * fraction);
    EXPECT_NEAR(dense.per_spacing, fraction, 0.1 * fraction);
    EXPECT_GT(sparse.rms, 2.0 * dense.rms);  // three times the spacing, about three times the jitter
}

TEST(Jitter, ThesisFormIgnoresTheSpacing)
{
    const Scene defaults;
    const double amplitude = defaults.dynamics.diffusion.at(0.0) * defaults.dynamics.start_temperature.at(0.0) *
                             std::sqrt(1.0 / defaults.fps);
    const JitterFigures sparse = measure_jitter(JitterForm::thesis, 1);
    const JitterFigures dense = measure_jitter(JitterForm::thesis, 5);
    std::printf("thesis jitter: RMS %.3g and %.3g m, amplitude %.3g m\n", sparse.rms, dense.rms, amplitude);
    EXPECT_NEAR(sparse.rms, amplitude, 0.1 * amplitude);
    EXPECT_NEAR(dense.rms, amplitude, 0.1 * amplitude);
}

}  // namespace
}  // namespace dragonfire::core
