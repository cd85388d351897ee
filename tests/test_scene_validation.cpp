// Scene parsing and validation: defaults, every key, and one or more tests for
// each kind of problem, asserting the JSON path and the telling part of the message.
#include "core/scene/scene_parse.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <unistd.h>

namespace dragonfire::core {
namespace {

std::string all_lines(const SceneParseResult& result)
{
    std::string text;
    for (const SceneProblem& p : result.problems) text += "  " + p.line() + "\n";
    return text.empty() ? "  (no problems)\n" : text;
}

// True when some problem has exactly `path` and a message containing `part`.
::testing::AssertionResult has_problem(const SceneParseResult& result, const std::string& path,
                                       const std::string& part)
{
    for (const SceneProblem& p : result.problems) {
        if (p.path == path && p.message.find(part) != std::string::npos) {
            if (result.scene) return ::testing::AssertionFailure() << "a scene was returned despite problems";
            return ::testing::AssertionSuccess();
        }
    }
    return ::testing::AssertionFailure() << "no problem at \"" << path << "\" containing \"" << part
                                         << "\"; problems:\n"
                                         << all_lines(result);
}

// A scene with one emitter plus `extra` top-level members ("" for none).
std::string with(const std::string& extra)
{
    return "{\"emitters\": [{}]" + (extra.empty() ? std::string() : ", " + extra) + "}";
}

SceneParseResult parse(const std::string& text) { return parse_scene_text(text); }

Scene parse_ok(const std::string& text)
{
    const SceneParseResult result = parse(text);
    EXPECT_TRUE(result.problems.empty()) << all_lines(result);
    EXPECT_TRUE(result.scene.has_value());
    return result.scene.value_or(Scene{});
}

// Valid scenes -------------------------------------------------------------------

TEST(SceneValidation, MinimalSceneParsesWithDefaults)
{
    const Scene s = parse_ok(R"({"emitters": [{}]})");
    const Scene d;
    EXPECT_EQ(s.seed, d.seed);
    EXPECT_EQ(s.frames, d.frames);
    EXPECT_EQ(s.fps, d.fps);
    EXPECT_EQ(s.substeps, d.substeps);
    EXPECT_EQ(s.dynamics.cooling.at(0), d.dynamics.cooling.at(0));
    EXPECT_EQ(s.dynamics.max_age.at(0), d.dynamics.max_age.at(0));
    EXPECT_EQ(s.spline.control_points, d.spline.control_points);
    EXPECT_EQ(s.separation.enabled, d.separation.enabled);
    EXPECT_FALSE(s.separation.frequency.has_value());
    EXPECT_EQ(s.fire.profile, d.fire.profile);
    EXPECT_EQ(s.fire.particles_per_segment, d.fire.particles_per_segment);
    ASSERT_EQ(s.emitters.size(), 1u);
    EXPECT_EQ(s.emitters[0].name, "");
    EXPECT_EQ(s.emitters[0].splines, 1);
    EXPECT_EQ(s.emitters[0].radius.at(0), 0.05f);
    EXPECT_EQ(s.emitters[0].position.at(0), glm::vec3(0.0f));
    EXPECT_FALSE(s.emitters[0].velocity.has_value());
    EXPECT_TRUE(s.wind.empty());
    EXPECT_EQ(s.render.width, d.render.width);
    EXPECT_EQ(s.render.camera.fov.at(0), d.render.camera.fov.at(0));
    EXPECT_EQ(s.render.png, true);
    EXPECT_EQ(s.render.exr, false);
}

const char* const kFullScene = R"json({
  "comment": "every key, none at its default",
  "seed": 4294967295, "frames": 120, "fps": 30, "substeps": 4,
  "dynamics": {
    "comment": "eq. 4.1 weights",
    "wind_weight": 0.5, "diffusion_weight": 0.25, "source_weight": -1, "buoyancy_weight": 2,
    "thermal_expansion": 0.004, "ambient_temperature": 290, "gravity": 9.5, "diffusion": 0.0001,
    "start_temperature": 1600, "start_age": 0.05, "cooling": 700, "aging": 1.5, "max_age": 1.2
  },
  "spline": {"growth": 2, "control_points": 4, "tension": 0.7, "sampling": 50},
  "separation": {"enabled": false, "persistent_height": 0.2, "intermittent_height": 0.4,
                 "max_height": 0.8, "plume_lifetime": 0.5, "frequency": 3},
  "fire": {"particles_per_segment": 500, "profile": [1, 0.5, 0], "radius_scale": 1.5},
  "emitters": [{"comment": "the burner", "name": "burner", "position": [0.1, 0.2, 0.3],
                "velocity": [1, 0, 0], "splines": 3, "radius": 0.1}],
  "wind": [
    {"type": "uniform", "strength": 0.5, "direction": [0, 0, 2]},
    {"type": "vortex", "strength": -2, "origin": [1, 0, 0], "axis": [0, 3, 0], "core_radius": 0.2},
    {"type": "source", "strength": 1, "origin": [0, 0, 1], "axis": [1, 0, 0], "core_radius": 0.1},
    {"type": "sink", "strength": 1, "comment": "drain"}
  ],
  "render": {"width": 320, "height": 200,
             "camera": {"position": [0, 1, 3], "look_at": [0, 0.5, 0], "up": [0, 2, 0], "fov": 35},
             "particle_size": 0.02, "exposure": 2, "background": [0.1, 0.2, 0.3],
             "darkening": false, "alpha_by_age": false, "png": false, "exr": true}
})json";

TEST(SceneValidation, FullSceneParsesToTheRightValues)
{
    const Scene s = parse_ok(kFullScene);
    EXPECT_EQ(s.seed, 4294967295u);
    EXPECT_EQ(s.frames, 120);
    EXPECT_EQ(s.fps, 30.0);
    EXPECT_EQ(s.substeps, 4);
    const DynamicsSettings& d = s.dynamics;
    EXPECT_EQ(d.wind_weight.at(0), 0.5f);
    EXPECT_EQ(d.diffusion_weight.at(0), 0.25f);
    EXPECT_EQ(d.source_weight.at(0), -1.0f);
    EXPECT_EQ(d.buoyancy_weight.at(0), 2.0f);
    EXPECT_EQ(d.thermal_expansion.at(0), 0.004f);
    EXPECT_EQ(d.ambient_temperature.at(0), 290.0f);
    EXPECT_EQ(d.gravity.at(0), 9.5f);
    EXPECT_EQ(d.diffusion.at(0), 0.0001f);
    EXPECT_EQ(d.start_temperature.at(0), 1600.0f);
    EXPECT_EQ(d.start_age.at(0), 0.05f);
    EXPECT_EQ(d.cooling.at(0), 700.0f);
    EXPECT_EQ(d.aging.at(0), 1.5f);
    EXPECT_EQ(d.max_age.at(0), 1.2f);
    EXPECT_EQ(s.spline.growth, 2);
    EXPECT_EQ(s.spline.control_points, 4);
    EXPECT_EQ(s.spline.tension.at(0), 0.7f);
    EXPECT_EQ(s.spline.sampling, 50);
    EXPECT_FALSE(s.separation.enabled);
    EXPECT_EQ(s.separation.persistent_height.at(0), 0.2f);
    EXPECT_EQ(s.separation.intermittent_height.at(0), 0.4f);
    EXPECT_EQ(s.separation.max_height.at(0), 0.8f);
    EXPECT_EQ(s.separation.plume_lifetime.at(0), 0.5f);
    ASSERT_TRUE(s.separation.frequency.has_value());
    EXPECT_EQ(s.separation.frequency->at(0), 3.0f);
    EXPECT_EQ(s.fire.particles_per_segment, 500);
    EXPECT_EQ(s.fire.profile, (std::vector<float>{1.0f, 0.5f, 0.0f}));
    EXPECT_EQ(s.fire.radius_scale.at(0), 1.5f);
    ASSERT_EQ(s.emitters.size(), 1u);
    EXPECT_EQ(s.emitters[0].name, "burner");
    EXPECT_EQ(s.emitters[0].position.at(0), glm::vec3(0.1f, 0.2f, 0.3f));
    ASSERT_TRUE(s.emitters[0].velocity.has_value());
    EXPECT_EQ(s.emitters[0].velocity->at(0), glm::vec3(1.0f, 0.0f, 0.0f));
    EXPECT_EQ(s.emitters[0].splines, 3);
    EXPECT_EQ(s.emitters[0].radius.at(0), 0.1f);
    ASSERT_EQ(s.wind.size(), 4u);
    EXPECT_EQ(s.wind[0].type, WindType::uniform);
    EXPECT_EQ(s.wind[0].strength.at(0), 0.5f);
    EXPECT_EQ(s.wind[0].direction.at(0), glm::vec3(0.0f, 0.0f, 1.0f));  // normalized
    EXPECT_EQ(s.wind[1].type, WindType::vortex);
    EXPECT_EQ(s.wind[1].strength.at(0), -2.0f);
    EXPECT_EQ(s.wind[1].origin.at(0), glm::vec3(1.0f, 0.0f, 0.0f));
    EXPECT_EQ(s.wind[1].axis.at(0), glm::vec3(0.0f, 1.0f, 0.0f));  // normalized
    EXPECT_EQ(s.wind[1].core_radius.at(0), 0.2f);
    EXPECT_EQ(s.wind[2].type, WindType::source);
    EXPECT_EQ(s.wind[2].axis.at(0), glm::vec3(1.0f, 0.0f, 0.0f));
    EXPECT_EQ(s.wind[3].type, WindType::sink);
    const RenderSettings& r = s.render;
    EXPECT_EQ(r.width, 320);
    EXPECT_EQ(r.height, 200);
    EXPECT_EQ(r.camera.position.at(0), glm::vec3(0.0f, 1.0f, 3.0f));
    EXPECT_EQ(r.camera.look_at.at(0), glm::vec3(0.0f, 0.5f, 0.0f));
    EXPECT_EQ(r.camera.up.at(0), glm::vec3(0.0f, 2.0f, 0.0f));
    EXPECT_EQ(r.camera.fov.at(0), 35.0f);
    EXPECT_EQ(r.particle_size.at(0), 0.02f);
    EXPECT_EQ(r.exposure.at(0), 2.0f);
    EXPECT_EQ(r.background, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_FALSE(r.darkening);
    EXPECT_FALSE(r.alpha_by_age);
    EXPECT_FALSE(r.png);
    EXPECT_TRUE(r.exr);
}

TEST(SceneValidation, KeyframesParseAndInterpolate)
{
    const Scene s = parse_ok(R"({"dynamics": {"wind_weight": {"keyframes": [[0, 0], [2, 1]]}},
        "emitters": [{"position": {"keyframes": [[0, [0, 0, 0]], [1, [2, 0, -2]]]}}],
        "wind": [{"type": "uniform", "direction": {"keyframes": [[0, [2, 0, 0]], [1, [0, 0, 3]]]}}]})");
    EXPECT_TRUE(s.dynamics.wind_weight.is_animated());
    EXPECT_FLOAT_EQ(s.dynamics.wind_weight.at(-1.0), 0.0f);
    EXPECT_FLOAT_EQ(s.dynamics.wind_weight.at(0.5), 0.25f);
    EXPECT_FLOAT_EQ(s.dynamics.wind_weight.at(5.0), 1.0f);
    EXPECT_EQ(s.emitters[0].position.at(0.5), glm::vec3(1.0f, 0.0f, -1.0f));
    // Each keyframed direction is normalized.
    ASSERT_EQ(s.wind[0].direction.keys().size(), 2u);
    EXPECT_EQ(s.wind[0].direction.keys()[0].second, glm::vec3(1.0f, 0.0f, 0.0f));
    EXPECT_EQ(s.wind[0].direction.keys()[1].second, glm::vec3(0.0f, 0.0f, 1.0f));
}

TEST(SceneValidation, CommentKeysAreAllowedInEveryObject)
{
    parse_ok(R"({"comment": 1, "emitters": [{"comment": [1, 2]}],
                 "dynamics": {"comment": "x", "cooling": {"comment": "ramp", "keyframes": [[0, 1]]}},
                 "spline": {"comment": null}, "separation": {"comment": {}}, "fire": {"comment": true},
                 "wind": [{"type": "sink", "comment": "x"}],
                 "render": {"comment": "x", "camera": {"comment": "x"}}})");
}

TEST(SceneValidation, IntegersWrittenAsFloatsAreAccepted)
{
    EXPECT_EQ(parse_ok(with(R"("frames": 24.0, "substeps": 1e1)")).substeps, 10);
}

TEST(SceneValidation, FrequencyNullMeansAutomatic)
{
    EXPECT_FALSE(parse_ok(with(R"("separation": {"frequency": null})")).separation.frequency.has_value());
    const Scene s = parse_ok(with(R"("separation": {"frequency": {"keyframes": [[0, 2], [1, 4]]}})"));
    ASSERT_TRUE(s.separation.frequency.has_value());
    EXPECT_FLOAT_EQ(s.separation.frequency->at(0.5), 3.0f);
}

TEST(SceneValidation, ProblemLineJoinsPathAndMessage)
{
    EXPECT_EQ((SceneProblem{"a.b", "bad (expected good)"}).line(), "a.b: bad (expected good)");
    EXPECT_EQ((SceneProblem{"", "bad (expected good)"}).line(), "bad (expected good)");
}

// JSON-level problems ------------------------------------------------------------

TEST(SceneValidation, MalformedJsonGivesLineAndColumn)
{
    const SceneParseResult r = parse("{\n  \"emitters\": [{}],\n  \"dynamics\": {\"cooling\": 2,}\n}");
    ASSERT_EQ(r.problems.size(), 1u) << all_lines(r);
    EXPECT_TRUE(has_problem(r, "", "malformed JSON at line 3, column 29: unexpected '}'"));
    EXPECT_NE(r.problems[0].message.find("(expected string literal)"), std::string::npos);
}

TEST(SceneValidation, MalformedJsonColumnCountsCharactersNotBytes)
{
    // "é" is two bytes; the stray x is the 29th character of the line.
    EXPECT_TRUE(has_problem(parse("{\"emitters\":[{\"name\": \"\xc3\xa9\xc3\xa9\", x}]}"), "",
                            "line 1, column 29"));
}

TEST(SceneValidation, TrailingTextAndEmptyInputAreMalformed)
{
    EXPECT_TRUE(has_problem(parse(R"({"emitters": [{}]} x)"), "", "column 20"));
    EXPECT_TRUE(has_problem(parse(""), "", "malformed JSON at line 1, column 1: unexpected end of input"));
}

TEST(SceneValidation, DuplicateKeyIsReported)
{
    const SceneParseResult r = parse(R"({"emitters": [{"radius": 0.1, "radius": 0.2}], "frames": 2})");
    EXPECT_TRUE(has_problem(r, "emitters[0].radius", "duplicate key"));
    EXPECT_EQ(r.problems.size(), 1u) << all_lines(r);
}

TEST(SceneValidation, DuplicateAndOverflowPathsInsideArrays)
{
    const SceneParseResult r = parse(R"({"emitters": [{}, {"position": [0, 0, 1e999]}],
                                         "wind": [{"type": "sink"}, {"type": "sink", "type": "vortex"}]})");
    EXPECT_TRUE(has_problem(r, "wind[1].type", "duplicate key"));
    EXPECT_TRUE(has_problem(r, "emitters[1].position[2]", "1e999 is not a finite number"));
}

TEST(SceneValidation, DeepNestingIsRefusedEvenInAComment)
{
    const int depth = 100000;
    const std::string deep = std::string(depth, '[') + std::string(depth, ']');
    const SceneParseResult r = parse(with("\"comment\": " + deep));
    ASSERT_EQ(r.problems.size(), 1u) << all_lines(r);
    EXPECT_EQ(r.problems[0].path.rfind("comment[0][0]", 0), 0u) << all_lines(r);
    EXPECT_NE(r.problems[0].message.find("is nested more than 64 levels deep"), std::string::npos) << all_lines(r);
}

TEST(SceneValidation, TopLevelMustBeAnObject)
{
    EXPECT_TRUE(has_problem(parse("[1, 2]"), "", "is not an object (expected an object with keys seed"));
}

// Unknown keys -------------------------------------------------------------------

TEST(SceneValidation, UnknownKeySuggestsTheClosestKey)
{
    const SceneParseResult r = parse(with(R"("dynamics": {"coolng": 5})"));
    EXPECT_TRUE(has_problem(r, "dynamics.coolng", "unknown key (expected one of wind_weight"));
    EXPECT_TRUE(has_problem(r, "dynamics.coolng", "did you mean \"cooling\"?)"));
    EXPECT_TRUE(has_problem(parse(with(R"("fsp": 24)")), "fsp", "did you mean \"fps\"?"));
    EXPECT_TRUE(has_problem(parse(with(R"("render": {"camera": {"look_ta": [0, 0, 0]}})")),
                            "render.camera.look_ta", "did you mean \"look_at\"?"));
}

TEST(SceneValidation, UnknownKeyFarFromAnyKeyHasNoSuggestion)
{
    const SceneParseResult r = parse(with(R"("spline": {"wobble": 5})"));
    EXPECT_TRUE(has_problem(r, "spline.wobble", "unknown key (expected one of growth, control_points"));
    ASSERT_FALSE(r.problems.empty());
    EXPECT_EQ(r.problems[0].message.find("did you mean"), std::string::npos);
}

// Types --------------------------------------------------------------------------

TEST(SceneValidation, IntegersRejectFractionsStringsAndBools)
{
    EXPECT_TRUE(has_problem(parse(with(R"("frames": 2.5)")), "frames", "2.5 is not an integer (expected an integer >= 1"));
    EXPECT_TRUE(has_problem(parse(with(R"("substeps": "4")")), "substeps", "\"4\" is not an integer"));
    EXPECT_TRUE(has_problem(parse(with(R"("spline": {"growth": true})")), "spline.growth", "true is not an integer"));
}

TEST(SceneValidation, BoolsRejectNumbers)
{
    EXPECT_TRUE(has_problem(parse(with(R"("render": {"png": 1})")), "render.png",
                            "1 is not a boolean (expected true or false)"));
    EXPECT_TRUE(has_problem(parse(with(R"("separation": {"enabled": 0})")), "separation.enabled", "not a boolean"));
}

TEST(SceneValidation, NumbersRejectStringsAndBools)
{
    EXPECT_TRUE(has_problem(parse(with(R"("fps": "24")")), "fps", "\"24\" is not a number (expected a number >= 1"));
    EXPECT_TRUE(has_problem(parse(with(R"("dynamics": {"gravity": false})")), "dynamics.gravity", "false is not a number"));
}

TEST(SceneValidation, Vec3NeedsExactlyThreeFiniteNumbers)
{
    const SceneParseResult r = parse(R"({"emitters": [{"position": [1, 2]}, {"position": [1, "a", 3]},
                                          {"position": 5}, {"position": [1, 2, 3, 4]}]})");
    EXPECT_TRUE(has_problem(r, "emitters[0].position", "[1, 2] is not a vec3 (expected an array of exactly 3"));
    EXPECT_TRUE(has_problem(r, "emitters[1].position[1]", "\"a\" is not a number"));
    EXPECT_TRUE(has_problem(r, "emitters[2].position", "5 is not a vec3"));
    EXPECT_TRUE(has_problem(r, "emitters[3].position", "is not a vec3"));
}

TEST(SceneValidation, StringsRejectNumbers)
{
    EXPECT_TRUE(has_problem(parse(R"({"emitters": [{"name": 5}]})"), "emitters[0].name", "5 is not a string"));
    EXPECT_TRUE(has_problem(parse(with(R"("wind": [{"type": 1}])")), "wind[0].type", "1 is not a string"));
}

TEST(SceneValidation, ObjectsAndArraysRejectOtherTypes)
{
    EXPECT_TRUE(has_problem(parse(with(R"("dynamics": 5)")), "dynamics", "5 is not an object"));
    EXPECT_TRUE(has_problem(parse(R"({"emitters": {}})"), "emitters", "is not an array (expected an array of 1 to 1000"));
    EXPECT_TRUE(has_problem(parse(R"({"emitters": [3]})"), "emitters[0]", "3 is not an object"));
}

TEST(SceneValidation, PlainValuesCannotBeAnimated)
{
    EXPECT_TRUE(has_problem(parse(with(R"("spline": {"growth": {"keyframes": [[0, 1]]}})")), "spline.growth",
                            "cannot be animated (expected an integer"));
    EXPECT_TRUE(has_problem(parse(with(R"("render": {"background": {"keyframes": [[0, [0, 0, 0]]]}})")),
                            "render.background", "cannot be animated"));
}

// Ranges -------------------------------------------------------------------------

TEST(SceneValidation, OutOfRangeNamesTheRangeAndUnit)
{
    const SceneParseResult r = parse(R"({"emitters": [{"radius": -0.1}]})");
    EXPECT_TRUE(has_problem(r, "emitters[0].radius",
                            "-0.1 is out of range (expected a number > 0 and <= 100, metres)"));
    EXPECT_TRUE(has_problem(parse(with(R"("render": {"camera": {"fov": 180}})")), "render.camera.fov",
                            "(expected a number > 0 and < 180, degrees"));
    EXPECT_TRUE(has_problem(parse(with(R"("fps": 0)")), "fps", "0 is out of range"));
    EXPECT_TRUE(has_problem(parse(with(R"("dynamics": {"wind_weight": 101})")), "dynamics.wind_weight",
                            "(expected a number >= -100 and <= 100)"));
    EXPECT_TRUE(has_problem(parse(with(R"("render": {"background": [0, -1, 0]})")), "render.background[1]",
                            "-1 is out of range (expected a number >= 0 and <= 1000000)"));
    EXPECT_TRUE(has_problem(parse(with(R"("fire": {"profile": [0.5, 1.5]})")), "fire.profile[1]", "1.5 is out of range"));
    EXPECT_TRUE(has_problem(parse(with(R"("fire": {"profile": [0.5]})")), "fire.profile", "has 1 element (expected an array of 2 to 4096"));
}

TEST(SceneValidation, SeedCoversTheUnsigned32BitRange)
{
    EXPECT_EQ(parse_ok(with(R"("seed": 0)")).seed, 0u);
    EXPECT_TRUE(has_problem(parse(with(R"("seed": 4294967296)")), "seed", "out of range (expected an integer >= 0 and <= 4294967295)"));
}

TEST(SceneValidation, NegativeCountsAreOutOfRange)
{
    const SceneParseResult r = parse(R"({"emitters": [{"splines": -3}], "spline": {"control_points": -1},
                                         "fire": {"particles_per_segment": -5}, "frames": -2})");
    EXPECT_TRUE(has_problem(r, "emitters[0].splines", "-3 is out of range (expected an integer >= 1 and <= 1000)"));
    EXPECT_TRUE(has_problem(r, "spline.control_points", "-1 is out of range (expected an integer >= 0 and <= 64"));
    EXPECT_TRUE(has_problem(r, "fire.particles_per_segment", "-5 is out of range"));
    EXPECT_TRUE(has_problem(r, "frames", "-2 is out of range"));
}

TEST(SceneValidation, ArrayCountsAreChecked)
{
    EXPECT_TRUE(has_problem(parse(R"({"frames": 2})"), "emitters", "missing (expected an array of 1 to 1000"));
    EXPECT_TRUE(has_problem(parse(R"({"emitters": []})"), "emitters", "is empty"));
    std::string many = "{\"emitters\": [{}]";
    many += ", \"wind\": [";
    for (int i = 0; i < 65; ++i) many += std::string(i ? "," : "") + "{\"type\": \"sink\"}";
    many += "]}";
    EXPECT_TRUE(has_problem(parse(many), "wind", "has 65 elements (expected an array of 0 to 64"));
}

TEST(SceneValidation, NonFiniteNumbersAreRefusedAndTheRestIsStillChecked)
{
    const SceneParseResult r = parse(with(R"("dynamics": {"cooling": 1e999, "gravity": -1},
                                            "render": {"background": [0, -1e999, 0]})"));
    EXPECT_TRUE(has_problem(r, "dynamics.cooling", "1e999 is not a finite number (expected a number >= 0 and <= 1000000, K/s)"));
    EXPECT_TRUE(has_problem(r, "render.background[1]", "-1e999 is not a finite number"));
    EXPECT_TRUE(has_problem(r, "dynamics.gravity", "-1 is out of range"));
}

TEST(SceneValidation, FloatOverflowIsOutOfRange)
{
    // Finite as a double, infinite as the float the scene stores.
    EXPECT_TRUE(has_problem(parse(with(R"("render": {"background": [1e300, 0, 0]})")), "render.background[0]",
                            "out of range"));
}

// Keyframes ------------------------------------------------------------------------

TEST(SceneValidation, EmptyKeyframesAreRefused)
{
    EXPECT_TRUE(has_problem(parse(with(R"("dynamics": {"cooling": {"keyframes": []}})")),
                            "dynamics.cooling.keyframes", "has no keys (expected at least one [t, value] key)"));
    EXPECT_TRUE(has_problem(parse(with(R"("dynamics": {"cooling": {}})")), "dynamics.cooling",
                            "keyframe object without \"keyframes\""));
}

TEST(SceneValidation, NonMonotonicKeyframesNameTheKey)
{
    const SceneParseResult r = parse(with(R"("dynamics": {"cooling": {"keyframes": [[0, 1], [2, 2], [1, 3]]}})"));
    EXPECT_TRUE(has_problem(r, "dynamics.cooling.keyframes[2][0]",
                            "time 1 is not after key 1's time 2 (expected strictly increasing times)"));
    EXPECT_TRUE(has_problem(parse(with(R"("dynamics": {"cooling": {"keyframes": [[0.5, 1], [0.5, 2]]}})")),
                            "dynamics.cooling.keyframes[1][0]", "time 0.5 is not after key 0's time 0.5"));
}

TEST(SceneValidation, BadKeyShapesAreRefused)
{
    const SceneParseResult r =
        parse(with(R"("dynamics": {"cooling": {"keyframes": [[1], [1, 2, 3], 5, [0, 1]], "extra": 1},
                                   "aging": {"keyframes": 3}, "gravity": {"keyframes": [["a", 1]]}})"));
    EXPECT_TRUE(has_problem(r, "dynamics.cooling.keyframes[0]", "is not a [t, value] pair (expected an array of exactly 2"));
    EXPECT_TRUE(has_problem(r, "dynamics.cooling.keyframes[1]", "is not a [t, value] pair"));
    EXPECT_TRUE(has_problem(r, "dynamics.cooling.keyframes[2]", "5 is not a [t, value] pair"));
    EXPECT_TRUE(has_problem(r, "dynamics.cooling.extra", "unknown key (expected only keyframes"));
    EXPECT_TRUE(has_problem(r, "dynamics.aging.keyframes", "3 is not an array"));
    EXPECT_TRUE(has_problem(r, "dynamics.gravity.keyframes[0][0]", "\"a\" is not a number"));
}

TEST(SceneValidation, EveryKeyframeValueIsRangeChecked)
{
    const SceneParseResult r = parse(R"({"emitters": [{"radius": {"keyframes": [[0, 0.1], [1, 0], [2, 0.2]]},
                                          "position": {"keyframes": [[0, [0, 0, 0]], [1, [0, 0]]]}}]})");
    EXPECT_TRUE(has_problem(r, "emitters[0].radius.keyframes[1][1]", "0 is out of range (expected a number > 0"));
    EXPECT_TRUE(has_problem(r, "emitters[0].position.keyframes[1][1]", "is not a vec3"));
}

// Wind fields ------------------------------------------------------------------------

TEST(SceneValidation, ZeroLengthDirectionAndAxisAreRefused)
{
    const SceneParseResult r = parse(with(R"("wind": [{"type": "uniform", "direction": [0, 0, 0]},
        {"type": "vortex", "axis": [0, 0, 0]},
        {"type": "uniform", "direction": {"keyframes": [[0, [1, 0, 0]], [1, [0, 0, 0]]]}}],
        "render": {"camera": {"up": [0, 0, 0]}})"));
    EXPECT_TRUE(has_problem(r, "wind[0].direction", "[0, 0, 0] has zero length (expected a non-zero vector"));
    EXPECT_TRUE(has_problem(r, "wind[1].axis", "has zero length"));
    EXPECT_TRUE(has_problem(r, "wind[2].direction.keyframes[1][1]", "has zero length"));
    EXPECT_TRUE(has_problem(r, "render.camera.up", "has zero length"));
}

TEST(SceneValidation, OppositeKeyframedDirectionsAreRefused)
{
    EXPECT_TRUE(has_problem(parse(with(R"("wind": [{"type": "sink", "axis": {"keyframes": [[0, [0, 1, 0]], [1, [0, -3, 0]]]}}])")),
                            "wind[0].axis.keyframes[1][1]", "passes through zero"));
}

TEST(SceneValidation, UnknownWindTypeListsTheFour)
{
    const SceneParseResult r = parse(with(R"("wind": [{"type": "vortx"}, {"type": "tornado"}, {"strength": 1}])"));
    EXPECT_TRUE(has_problem(r, "wind[0].type",
                            "\"vortx\" is not a wind type (expected one of \"uniform\", \"source\", \"sink\", \"vortex\"; "
                            "did you mean \"vortex\"?)"));
    EXPECT_TRUE(has_problem(r, "wind[1].type", "\"tornado\" is not a wind type"));
    EXPECT_TRUE(has_problem(r, "wind[2].type", "missing (expected one of \"uniform\""));
}

TEST(SceneValidation, KeyNotUsedByTheWindTypeIsRefused)
{
    const SceneParseResult r = parse(with(R"("wind": [{"type": "uniform", "axis": [0, 1, 0]},
                                                     {"type": "vortex", "direction": [1, 0, 0]}])"));
    EXPECT_TRUE(has_problem(r, "wind[0].axis", "not used by a uniform field (expected only type, strength, direction)"));
    EXPECT_TRUE(has_problem(r, "wind[1].direction",
                            "not used by a vortex field (expected only type, strength, origin, axis, core_radius)"));
}

// Cross-field rules -----------------------------------------------------------------

TEST(SceneValidation, StartTemperatureMustReachAmbient)
{
    EXPECT_TRUE(has_problem(parse(with(R"("dynamics": {"start_temperature": 250, "ambient_temperature": 300})")),
                            "dynamics.start_temperature",
                            "250 is below dynamics.ambient_temperature (300) at t=0 s (expected start_temperature >= "
                            "ambient_temperature)"));
    // Fine at t=0, broken at the ambient's second key.
    EXPECT_TRUE(has_problem(
        parse(with(R"("dynamics": {"start_temperature": 1000, "ambient_temperature": {"keyframes": [[0, 300], [2, 1200]]}})")),
        "dynamics.start_temperature", "at t=2 s"));
}

TEST(SceneValidation, HeightsMustBeOrdered)
{
    const SceneParseResult r =
        parse(with(R"("separation": {"persistent_height": 0.5, "intermittent_height": 0.5, "max_height": 0.4})"));
    EXPECT_TRUE(has_problem(r, "separation.intermittent_height", "0.5 is not above separation.persistent_height (0.5)"));
    EXPECT_TRUE(has_problem(parse(with(R"("separation": {"persistent_height": 0.5, "max_height": 0.4})")),
                            "separation.max_height", "0.4 is not above separation.persistent_height (0.5)"));
    EXPECT_TRUE(has_problem(
        parse(with(R"("separation": {"max_height": {"keyframes": [[0, 1], [1.5, 0.2]]}})")), "separation.max_height",
        "at t=1.5 s (expected max_height > persistent_height)"));
    // Between H_p and H_i is allowed: puffing holds the flame there.
    EXPECT_TRUE(parse(with(R"("separation": {"max_height": 0.4})")).scene.has_value());
}

TEST(SceneValidation, StartAgeMustBeBelowMaxAge)
{
    EXPECT_TRUE(has_problem(parse(with(R"("dynamics": {"start_age": 1, "max_age": 1})")), "dynamics.start_age",
                            "1 is not below dynamics.max_age (1) at t=0 s (expected start_age < max_age)"));
}

TEST(SceneValidation, TurbulenceScalesMustBeOrdered)
{
    EXPECT_TRUE(has_problem(parse(with(R"("noise": {"turbulence": {"scale_min": 0.5, "scale_max": 0.1}})")),
                            "noise.turbulence.scale_min",
                            "0.5 is above noise.turbulence.scale_max (0.1) at t=0 s (expected scale_min <= scale_max)"));
    EXPECT_TRUE(parse(with(R"("noise": {"turbulence": {"amplitude": 0.01, "scale_min": 0.1, "scale_max": 0.1}})"))
                    .scene.has_value());
    EXPECT_TRUE(has_problem(parse(with(R"("dynamics": {"jitter": "spacey"})")), "dynamics.jitter",
                            "\"spacey\" is not a jitter form (expected one of \"thesis\", \"spacing\")"));
}

TEST(SceneValidation, CrossFieldRuleSkipsAValueAlreadyReported)
{
    // Only the bad type is reported, not a comparison against the default.
    const SceneParseResult r = parse(with(R"("separation": {"persistent_height": 0.8, "intermittent_height": "x"})"));
    EXPECT_EQ(r.problems.size(), 1u) << all_lines(r);
}

TEST(SceneValidation, CameraMustLookSomewhereWithAUsableUp)
{
    EXPECT_TRUE(has_problem(parse(with(R"("render": {"camera": {"position": [1, 2, 3], "look_at": [1, 2, 3]}})")),
                            "render.camera.look_at", "equals render.camera.position at t=0 s"));
    EXPECT_TRUE(has_problem(parse(with(R"("render": {"camera": {"position": [0, 5, 0], "look_at": [0, 0, 0]}})")),
                            "render.camera.up", "is parallel to the view direction"));
    // Parallel only at the position's second key.
    EXPECT_TRUE(has_problem(
        parse(with(R"("render": {"camera": {"position": {"keyframes": [[0, [0, 0, 3]], [4, [0, 3, 0]]]}, "look_at": [0, 0, 0]}})")),
        "render.camera.up", "at t=4 s"));
}

// Memory budget ------------------------------------------------------------------------

TEST(SceneValidation, FrameEstimateCountsEveryBuffer)
{
    Scene s;
    s.emitters.resize(1);
    s.emitters[0].splines = 3;
    s.fps = 24.0;
    s.spline.growth = 1;
    s.spline.control_points = 3;
    s.dynamics.start_age = 0.1f;
    s.dynamics.max_age = 0.9f;
    s.dynamics.aging = 1.0f;
    s.fire.particles_per_segment = 100;
    s.render.width = 10;
    s.render.height = 20;
    // segments = ceil(0.8 / (1 * 1 / 24)) + 2 = 22; 6 splines (3, doubled for plumes)
    const std::uint64_t segments = 22, splines = 6;
    const std::uint64_t points = segments * 4 + 1;
    // A fire candidate: x, y, z, temperature, age, vx, vy, vz (float), id (uint64), 8 bytes of working space.
    const std::uint64_t candidate = 8 * 4 + 8 + 8;
    const std::uint64_t expected =
        splines * (points * 40 + 256 * 12 * 4 + 100 * segments * candidate) + 10 * 20 * 16 * 3;
    EXPECT_EQ(estimate_frame_bytes(s), expected);
}

TEST(SceneValidation, FrameEstimateUsesWorstCaseKeyframes)
{
    Scene s;
    s.emitters.resize(1);
    const std::uint64_t constant = estimate_frame_bytes(s);
    s.dynamics.aging = AnimatedFloat({{0.0, 1.0f}, {1.0, 0.5f}});  // slower aging: longer splines
    EXPECT_GT(estimate_frame_bytes(s), constant);
}

TEST(SceneValidation, AbsurdParticleBudgetIsRefusedWithTheLargestThatFits)
{
    auto scene = [](std::uint64_t pps) {
        return "{\"emitters\": [{\"splines\": 1000}, {\"splines\": 1000}], \"fire\": {\"particles_per_segment\": " +
               std::to_string(pps) + "}}";
    };
    const SceneParseResult r = parse(scene(10000000));
    ASSERT_TRUE(has_problem(r, "fire.particles_per_segment", "(expected particles_per_segment <= "));
    const std::string& message = r.problems[0].message;
    EXPECT_NE(message.find("10000000 "), std::string::npos) << message;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(message, m, std::regex("<= ([0-9]+) for this scene"))) << message;
    const std::uint64_t fits = std::stoull(m[1]);
    ASSERT_GT(fits, 0u);
    // The number given is exactly the boundary.
    EXPECT_TRUE(parse(scene(fits)).problems.empty()) << all_lines(parse(scene(fits)));
    EXPECT_TRUE(has_problem(parse(scene(fits + 1)), "fire.particles_per_segment", "<= " + std::to_string(fits)));
    const std::uint64_t physical = static_cast<std::uint64_t>(sysconf(_SC_PHYS_PAGES)) * sysconf(_SC_PAGE_SIZE);
    // More than 2000 splines x 22 segments x 10^7 candidates x 28 bytes: memory is the limit here.
    if (physical < 20'000'000'000'000ull) {
        EXPECT_NE(message.find("GiB per frame, more than the limit of"), std::string::npos) << message;
    }
}

// Several problems, files ----------------------------------------------------------------

TEST(SceneValidation, SeveralProblemsAreReportedTogether)
{
    const SceneParseResult r = parse(R"({"frames": 0, "emitters": [{"radius": -1}, {"splines": 2.5}],
                                         "render": {"png": "yes"}, "wind": [{"type": "breeze"}]})");
    EXPECT_EQ(r.problems.size(), 5u) << all_lines(r);
    EXPECT_TRUE(has_problem(r, "frames", "out of range"));
    EXPECT_TRUE(has_problem(r, "emitters[0].radius", "out of range"));
    EXPECT_TRUE(has_problem(r, "emitters[1].splines", "not an integer"));
    EXPECT_TRUE(has_problem(r, "render.png", "not a boolean"));
    EXPECT_TRUE(has_problem(r, "wind[0].type", "not a wind type"));
}

TEST(SceneValidation, UnreadableFileNamesTheFileAndReason)
{
    const std::filesystem::path missing = std::filesystem::temp_directory_path() / "dragonfire-no-such-scene.json";
    const SceneParseResult r = parse_scene_file(missing);
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_TRUE(has_problem(r, "", missing.string()));
    EXPECT_TRUE(has_problem(r, "", "No such file or directory"));
    EXPECT_TRUE(has_problem(parse_scene_file(std::filesystem::temp_directory_path()), "", "is a directory"));
}

TEST(SceneValidation, FileIsParsedLikeText)
{
    const std::filesystem::path file =
        std::filesystem::temp_directory_path() / ("dragonfire-scene-test-" + std::to_string(getpid()) + ".json");
    {
        std::ofstream out(file);
        out << kFullScene;
    }
    const SceneParseResult r = parse_scene_file(file);
    std::filesystem::remove(file);
    ASSERT_TRUE(r.scene.has_value()) << all_lines(r);
    EXPECT_EQ(r.scene->frames, 120);
}


// The reference document ---------------------------------------------------------

std::string read_doc()
{
    std::ifstream in(std::string(DRAGONFIRE_SOURCE_DIR) + "/docs/scene-format.md");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

TEST(SceneValidation, EveryCompleteSceneInTheDocsIsValid)
{
    const std::string doc = read_doc();
    ASSERT_FALSE(doc.empty()) << "docs/scene-format.md not found";
    const std::regex block("```json\n([\\s\\S]*?)```");
    int scenes = 0;
    for (std::sregex_iterator it(doc.begin(), doc.end(), block), end; it != end; ++it) {
        const std::string code = (*it)[1];
        if (code.front() != '{' || code.find_last_not_of(" \n") == std::string::npos ||
            code[code.find_last_not_of(" \n")] != '}') {
            continue;  // a fragment, not a scene
        }
        ++scenes;
        const SceneParseResult r = parse(code);
        EXPECT_TRUE(r.problems.empty()) << code << all_lines(r);
    }
    EXPECT_GE(scenes, 2);
}

// Compares every value the documented-defaults test sets (wind fields excluded).
void expect_same(const Scene& a, const Scene& b)
{
    auto same = [](const auto& x, const auto& y, const char* name) { EXPECT_EQ(x.at(0), y.at(0)) << name; };
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.frames, b.frames);
    EXPECT_EQ(a.fps, b.fps);
    EXPECT_EQ(a.substeps, b.substeps);
    const DynamicsSettings &da = a.dynamics, &db = b.dynamics;
    same(da.wind_weight, db.wind_weight, "wind_weight");
    same(da.diffusion_weight, db.diffusion_weight, "diffusion_weight");
    same(da.source_weight, db.source_weight, "source_weight");
    same(da.buoyancy_weight, db.buoyancy_weight, "buoyancy_weight");
    same(da.thermal_expansion, db.thermal_expansion, "thermal_expansion");
    same(da.ambient_temperature, db.ambient_temperature, "ambient_temperature");
    same(da.gravity, db.gravity, "gravity");
    same(da.diffusion, db.diffusion, "diffusion");
    same(da.start_temperature, db.start_temperature, "start_temperature");
    same(da.start_age, db.start_age, "start_age");
    same(da.cooling, db.cooling, "cooling");
    same(da.aging, db.aging, "aging");
    same(da.max_age, db.max_age, "max_age");
    EXPECT_EQ(a.spline.growth, b.spline.growth);
    EXPECT_EQ(a.spline.control_points, b.spline.control_points);
    same(a.spline.tension, b.spline.tension, "tension");
    EXPECT_EQ(a.spline.sampling, b.spline.sampling);
    EXPECT_EQ(a.separation.enabled, b.separation.enabled);
    same(a.separation.persistent_height, b.separation.persistent_height, "persistent_height");
    same(a.separation.intermittent_height, b.separation.intermittent_height, "intermittent_height");
    same(a.separation.max_height, b.separation.max_height, "max_height");
    same(a.separation.plume_lifetime, b.separation.plume_lifetime, "plume_lifetime");
    EXPECT_EQ(a.separation.frequency.has_value(), b.separation.frequency.has_value());
    EXPECT_EQ(a.fire.particles_per_segment, b.fire.particles_per_segment);
    EXPECT_EQ(a.fire.profile, b.fire.profile);
    same(a.fire.radius_scale, b.fire.radius_scale, "radius_scale");
    ASSERT_EQ(a.emitters.size(), b.emitters.size());
    EXPECT_EQ(a.emitters[0].name, b.emitters[0].name);
    same(a.emitters[0].position, b.emitters[0].position, "position");
    EXPECT_EQ(a.emitters[0].velocity.has_value(), b.emitters[0].velocity.has_value());
    EXPECT_EQ(a.emitters[0].splines, b.emitters[0].splines);
    same(a.emitters[0].radius, b.emitters[0].radius, "radius");
    const RenderSettings &ra = a.render, &rb = b.render;
    EXPECT_EQ(ra.width, rb.width);
    EXPECT_EQ(ra.height, rb.height);
    same(ra.camera.position, rb.camera.position, "camera.position");
    same(ra.camera.look_at, rb.camera.look_at, "camera.look_at");
    same(ra.camera.up, rb.camera.up, "camera.up");
    same(ra.camera.fov, rb.camera.fov, "camera.fov");
    same(ra.particle_size, rb.particle_size, "particle_size");
    same(ra.exposure, rb.exposure, "exposure");
    EXPECT_EQ(ra.background, rb.background);
    EXPECT_EQ(ra.darkening, rb.darkening);
    EXPECT_EQ(ra.alpha_by_age, rb.alpha_by_age);
    EXPECT_EQ(ra.png, rb.png);
    EXPECT_EQ(ra.exr, rb.exr);
}

// The Default column of the reference tables, written back as a scene, must
// give exactly core/scene.h's defaults: the document cannot drift from the code.
TEST(SceneValidation, DocumentedDefaultsMatchTheCode)
{
    const std::string doc = read_doc();
    ASSERT_FALSE(doc.empty()) << "docs/scene-format.md not found";
    nlohmann::json scene = {{"emitters", {nlohmann::json::object()}}};
    nlohmann::json* group = nullptr;
    int default_column = -1, values = 0;
    std::istringstream lines(doc);
    for (std::string line; std::getline(lines, line);) {
        if (line.starts_with("#")) {
            default_column = -1;
            group = nullptr;
            if (line == "## Top level") group = &scene;
            for (const char* name : {"dynamics", "spline", "separation", "fire", "render"}) {
                if (line == "## `" + std::string(name) + "`") group = &scene[name];
            }
            if (line == "## `emitters[i]`") group = &scene["emitters"][0];
            if (line == "### `render.camera`") group = &scene["render"]["camera"];
            continue;
        }
        if (group == nullptr || !line.starts_with("|")) continue;
        std::vector<std::string> cells;
        std::stringstream row(line.substr(1));
        for (std::string cell; std::getline(row, cell, '|');) {
            cell.erase(0, cell.find_first_not_of(' '));
            cell.erase(cell.find_last_not_of(' ') + 1);
            cells.push_back(cell);
        }
        if (!cells.empty() && cells[0] == "Key") {
            default_column = static_cast<int>(std::find(cells.begin(), cells.end(), "Default") - cells.begin());
            continue;
        }
        if (default_column < 0 || static_cast<int>(cells.size()) <= default_column || !cells[0].starts_with("`")) continue;
        std::string value = cells[default_column];
        value.erase(std::remove(value.begin(), value.end(), '`'), value.end());
        const nlohmann::json parsed = nlohmann::json::parse(value, nullptr, /*allow_exceptions=*/false);
        if (parsed.is_discarded()) continue;  // "absent", "required", or an object row
        (*group)[cells[0].substr(1, cells[0].size() - 2)] = parsed;
        ++values;
    }
    EXPECT_GE(values, 45);
    Scene expected;
    expected.emitters.resize(1);
    expect_same(parse_ok(scene.dump()), expected);
}

}  // namespace
}  // namespace dragonfire::core
