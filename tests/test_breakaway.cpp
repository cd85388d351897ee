// Breakaway rate (issue 8 item 1, docs/model.md deviation 10): flames break
// away about once per period of f = 0.5 sqrt(g / 2r) whatever the burner, and
// the thesis' rule stays selectable.
#include "backends/serial/serial_backend.h"
#include "core/model/separation.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

// Breakaways per attached spline per second over `seconds` of simulated
// time, the figure stats.jsonl gives as sum(separations) / (attached_splines
// * time). Fire particles are not needed for it and are switched off.
double breakaway_rate(Scene scene, double seconds)
{
    scene.fire.particles_per_segment = 0;
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    const int frames = static_cast<int>(seconds * scene.fps);
    long breakaways = 0;
    for (int f = 0; f < frames; ++f) {
        sim.step();
        breakaways += sim.stats().separations;
    }
    return breakaways / (sim.stats().attached_splines * sim.time());
}

// The expected rate: f of each spline's emitter at t = 0, averaged over splines.
double expected_frequency(const Scene& scene)
{
    double sum = 0.0;
    int splines = 0;
    for (const EmitterSettings& e : scene.emitters) {
        const double f = scene.separation.frequency
                             ? double(scene.separation.frequency->at(0))
                             : breakaway_frequency(scene.dynamics.gravity.at(0), e.radius.at(0));
        sum += f * e.splines;
        splines += e.splines;
    }
    return sum / splines;
}

// The default scene (default heights and dynamics) on one burner of radius r.
Scene burner(float radius, int splines)
{
    Scene s;
    EmitterSettings e;
    e.radius = radius;
    e.splines = splines;
    s.emitters.push_back(e);
    return s;
}

class BreakawayRate : public ::testing::TestWithParam<float> {};

TEST_P(BreakawayRate, WithinTenPercentOfTheBreakawayFrequency)
{
    const Scene scene = burner(GetParam(), 3);
    const double f = expected_frequency(scene);
    const double rate = breakaway_rate(scene, 30.0);
    std::printf("r = %g m: %.3f /s per spline, f = %.3f Hz, ratio %.3f\n", GetParam(), rate, f, rate / f);
    EXPECT_NEAR(rate / f, 1.0, 0.1) << "r = " << GetParam() << " m: " << rate << " /s against f = " << f << " Hz";
}

INSTANTIATE_TEST_SUITE_P(BurnerRadii, BreakawayRate, ::testing::Values(0.01f, 0.1f, 1.0f));

TEST(Breakaway, ShippedScenesBreakAwayAtTheirFrequency)
{
    const std::filesystem::path dir = std::filesystem::path(DRAGONFIRE_SOURCE_DIR) / "scenes";
    int tested = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".json") continue;
        const SceneParseResult parsed = parse_scene_file(entry.path().string());
        ASSERT_TRUE(parsed.scene.has_value()) << entry.path();
        const Scene& scene = *parsed.scene;
        if (!scene.separation.enabled) continue;
        const double f = expected_frequency(scene);
        const double rate = breakaway_rate(scene, 20.0);
        std::printf("%s: %.3f /s per spline, f = %.3f Hz, ratio %.3f\n", entry.path().filename().c_str(), rate, f,
                    rate / f);
        EXPECT_NEAR(rate / f, 1.0, 0.1) << entry.path().filename() << ": " << rate << " /s against f = " << f << " Hz";
        ++tested;
    }
    EXPECT_GE(tested, 3) << "the shipped scenes with separation on";
}

// Runs 10 s of a flame tested every 2 s that outgrows H_max = 0.6 m long
// before each test; checks that breakaways happen at tests only, one each,
// and returns the tallest flame seen.
double run_with_rare_tests(SeparationRule rule)
{
    Scene scene = burner(0.1f, 1);
    scene.separation.rule = rule;
    scene.separation.frequency = AnimatedFloat(0.5f);
    scene.separation.max_height = 0.6f;
    scene.fire.particles_per_segment = 1;  // flame_length comes from the arc tables
    auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    int breakaways = 0;
    double tallest = 0.0;
    for (int f = 0; f < 24 * 10; ++f) {
        sim.step();
        const FrameStats& st = sim.stats();
        breakaways += st.separations;
        tallest = std::max(tallest, st.flame_length);
        const bool test_frame = (f + 1) % 48 == 0;  // the clock reaches 1/f = 2 s
        if (!test_frame) {
            EXPECT_EQ(st.separations, 0) << "frame " << f << ": a breakaway between tests";
        } else {
            EXPECT_EQ(st.separations, 1) << "frame " << f << ": a flame over H_max survived a test";
            EXPECT_LE(st.flame_length, 0.6 * 1.02) << "frame " << f << ": more than H_max left standing";
        }
    }
    EXPECT_EQ(breakaways, 5);
    return tallest;
}

TEST(Breakaway, PuffingHoldsTheFlameAtMaxHeightBetweenTests)
{
    const double tallest = run_with_rare_tests(SeparationRule::puffing);
    EXPECT_LE(tallest, 0.6 * 1.02);
    EXPECT_GE(tallest, 0.6 * 0.98) << "the flame should grow up to H_max";
}

TEST(Breakaway, ThesisRuleAppliesMaxHeightOnlyAtTests)
{
    EXPECT_GT(run_with_rare_tests(SeparationRule::thesis), 0.8) << "between tests the flame is not cut at H_max";
}

TEST(Breakaway, ThesisRuleIsSelectableAndMissesAtLargeBurners)
{
    // H_max out of reach: only D(h) decides. The puffing rule still breaks
    // away at f; eq. 3.3 centred on |Vc|/f (~1.7 m, beyond the flame's reach
    // at r = 1 m) almost never fires, as issue 8 measured.
    Scene scene = burner(1.0f, 2);
    scene.separation.max_height = 50.0f;
    const double f = expected_frequency(scene);
    const double puffing = breakaway_rate(scene, 20.0);
    scene.separation.rule = SeparationRule::thesis;
    const double thesis = breakaway_rate(scene, 20.0);
    std::printf("r = 1 m, H_max 50 m: puffing %.3f, thesis %.3f of f\n", puffing / f, thesis / f);
    EXPECT_NEAR(puffing / f, 1.0, 0.1);
    EXPECT_LT(thesis / f, 0.5) << thesis << " /s";
}

TEST(Breakaway, ThesisRuleBreaksAwayAtSmallBurners)
{
    // At r = 1 cm |Vc|/f is below H_i, so eq. 3.3 is near 1 at its tests.
    Scene scene = burner(0.01f, 2);
    scene.separation.max_height = 50.0f;
    scene.separation.rule = SeparationRule::thesis;
    const double f = expected_frequency(scene);
    const double rate = breakaway_rate(scene, 10.0);
    std::printf("r = 1 cm, H_max 50 m: thesis %.3f of f\n", rate / f);
    EXPECT_NEAR(rate / f, 1.0, 0.15);
}

}  // namespace
}  // namespace dragonfire::core
