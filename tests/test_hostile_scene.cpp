// The scene reader against hostile input (issue 6): nesting depth, overrides
// applied to the parsed scene, UTF-8 in echoes, many keys, extreme numbers,
// huge keys, files that are not regular or too large, many problems, and the
// memory limit of the process rather than of the machine. Every case must end
// in clear problems (exit 2 from the CLI), never a crash, a hang or exit 1.
#include "core/scene/scene_parse.h"

#include "tests/run_program.h"
#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <gtest/gtest.h>

#include "tests/sanitized.h"
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dragonfire::core {
namespace {

namespace fs = std::filesystem;
using dragonfire::testing::TempDir;
using Clock = std::chrono::steady_clock;

// Helpers ----------------------------------------------------------------------

std::string all_lines(const SceneParseResult& result)
{
    std::string text;
    for (const SceneProblem& p : result.problems) text += "  " + p.line().substr(0, 300) + "\n";
    return text.empty() ? "  (no problems)\n" : text;
}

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

std::string with(const std::string& extra) { return "{\"emitters\": [{}], " + extra + "}"; }

Scene parse_ok(const std::string& text)
{
    const SceneParseResult result = parse_scene_text(text);
    EXPECT_TRUE(result.problems.empty()) << all_lines(result);
    return result.scene.value_or(Scene{});
}

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Strict UTF-8: no overlong forms, surrogates or code points past U+10FFFF.
bool valid_utf8(std::string_view text)
{
    for (std::size_t i = 0; i < text.size();) {
        const auto b = static_cast<unsigned char>(text[i]);
        std::size_t n = 0;
        unsigned lo = 0x80, hi = 0xBF;
        if (b < 0x80) n = 0;
        else if (b >= 0xC2 && b <= 0xDF) n = 1;
        else if (b >= 0xE0 && b <= 0xEF) {
            n = 2;
            if (b == 0xE0) lo = 0xA0;
            if (b == 0xED) hi = 0x9F;
        } else if (b >= 0xF0 && b <= 0xF4) {
            n = 3;
            if (b == 0xF0) lo = 0x90;
            if (b == 0xF4) hi = 0x8F;
        } else {
            return false;
        }
        for (std::size_t k = 1; k <= n; ++k) {
            if (i + k >= text.size()) return false;
            const auto c = static_cast<unsigned char>(text[i + k]);
            if (c < (k == 1 ? lo : 0x80) || c > (k == 1 ? hi : 0xBF)) return false;
        }
        i += n + 1;
    }
    return true;
}

// Every problem line is valid UTF-8 and one line.
::testing::AssertionResult printable(const SceneParseResult& result)
{
    for (const SceneProblem& p : result.problems) {
        const std::string line = p.line();
        if (!valid_utf8(line)) return ::testing::AssertionFailure() << "not UTF-8: " << line.substr(0, 200);
        for (unsigned char c : line) {
            if (c < 0x20) return ::testing::AssertionFailure() << "control character in: " << line.substr(0, 200);
        }
    }
    return ::testing::AssertionSuccess();
}

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file, std::ios::binary) << text; }

using CliRun = dragonfire::testing::ProgramRun;
using dragonfire::testing::run_cli;
using dragonfire::testing::run_program;

std::string describe(const CliRun& r)
{
    return "exit " + std::to_string(r.status) + (r.timed_out ? " (timed out)" : "") + "\n--- stdout:\n" +
           r.out.substr(0, 2000) + "--- stderr:\n" + r.err.substr(0, 2000);
}

std::string nested_comment(std::size_t depth)
{
    std::string text = "{\"emitters\": [{}], \"comment\": ";
    for (std::size_t i = 0; i < depth; ++i) text += "{\"comment\": ";
    text += "1";
    text += std::string(depth, '}');
    return text + "}";
}

// A scene small enough to simulate a few frames in well under a second.
const char* const kTinyScene = R"({"frames": 3, "substeps": 1, "fire": {"particles_per_segment": 100},
                                    "emitters": [{}], "render": {"width": 32, "height": 24}})";

// 1. Nesting depth ---------------------------------------------------------------------

TEST(HostileScene, NestingIsCappedAt64Levels)
{
    // The root object is level 1, each nested comment one more.
    EXPECT_TRUE(parse_scene_text(nested_comment(kMaxNestingDepth - 1)).scene.has_value());
    const SceneParseResult r = parse_scene_text(nested_comment(kMaxNestingDepth));
    ASSERT_EQ(r.problems.size(), 1u) << all_lines(r);
    std::string path = "comment";
    for (std::size_t i = 1; i < kMaxNestingDepth; ++i) path += ".comment";
    EXPECT_TRUE(has_problem(r, path,
                            "is nested more than 64 levels deep (expected at most 64 levels of nested objects and "
                            "arrays)"));
}

TEST(HostileScene, CommentNested70000DeepIsOneProblem)
{
    const SceneParseResult r = parse_scene_text(nested_comment(70000));
    ASSERT_EQ(r.problem_count(), 1u) << all_lines(r);
    EXPECT_NE(r.problems[0].message.find("nested more than 64 levels deep"), std::string::npos);
    const SceneParseResult arrays = parse_scene_text(with("\"comment\": " + std::string(70000, '[') +
                                                          std::string(70000, ']')));
    ASSERT_EQ(arrays.problem_count(), 1u) << all_lines(arrays);
    EXPECT_EQ(arrays.problems[0].path.rfind("comment[0][0]", 0), 0u);
}

TEST(HostileSceneCli, DeepCommentIsRefusedByValidateAndSimulateWithOverrides)
{
    const TempDir dir;
    const fs::path scene = dir / "deep.json";
    write_text(scene, nested_comment(70000));
    const CliRun validate = run_cli({"validate", scene.string()});
    EXPECT_EQ(validate.status, 2) << describe(validate);
    EXPECT_NE(validate.err.find("nested more than 64 levels deep"), std::string::npos) << describe(validate);
    for (const std::vector<std::string>& extra :
         {std::vector<std::string>{}, {"--frames", "2"}, {"--seed", "5"}, {"--frames", "2", "--seed", "5"}}) {
        std::vector<std::string> args{"simulate", scene.string(), "-o", (dir / "out").string()};
        args.insert(args.end(), extra.begin(), extra.end());
        const CliRun r = run_cli(args);
        EXPECT_EQ(r.status, 2) << describe(r);
        EXPECT_NE(r.err.find("dragonfire: error: comment.comment"), std::string::npos) << describe(r);
        EXPECT_FALSE(fs::exists(dir / "out"));
    }
}

// 2. Overrides applied to the parsed scene --------------------------------------------

TEST(HostileScene, OverridesAreHeldToTheFileRules)
{
    Scene scene = parse_ok(with("\"frames\": 10, \"seed\": 3"));
    std::vector<SceneProblem> problems = apply_overrides(scene, {.frames = 100001, .seed = -1});
    ASSERT_EQ(problems.size(), 2u);
    EXPECT_EQ(problems[0].line(), "frames: 100001 is out of range (expected an integer >= 1 and <= 100000)");
    EXPECT_EQ(problems[1].line(), "seed: -1 is out of range (expected an integer >= 0 and <= 4294967295)");
    EXPECT_EQ(scene.frames, 10);  // untouched on problems
    EXPECT_EQ(scene.seed, 3u);
    EXPECT_EQ(apply_overrides(scene, {.frames = 0}).at(0).line(),
              "frames: 0 is out of range (expected an integer >= 1 and <= 100000)");

    problems = apply_overrides(scene, {.frames = 100000, .seed = 4294967295});
    EXPECT_TRUE(problems.empty()) << problems.front().line();
    EXPECT_EQ(scene.frames, 100000);
    EXPECT_EQ(scene.seed, 4294967295u);
}

TEST(HostileScene, OverridesRecheckTheRulesOverTheWholeScene)
{
    // A scene that no longer meets a cross-field rule, or the memory budget,
    // is refused after an override although the override itself is fine.
    Scene cold = parse_ok(with("\"frames\": 10"));
    cold.dynamics.start_temperature = 100.0f;  // below the ambient 300 K
    std::vector<SceneProblem> problems = apply_overrides(cold, {.frames = 20});
    ASSERT_EQ(problems.size(), 1u);
    EXPECT_EQ(problems[0].path, "dynamics.start_temperature");
    EXPECT_NE(problems[0].message.find("is below dynamics.ambient_temperature"), std::string::npos);
    EXPECT_EQ(cold.frames, 10);

    Scene heavy = parse_ok(R"({"emitters": [{"splines": 1000}, {"splines": 1000}]})");
    heavy.fire.particles_per_segment = 10000000;
    problems = apply_overrides(heavy, {.seed = 8});
    ASSERT_EQ(problems.size(), 1u);
    EXPECT_EQ(problems[0].path, "fire.particles_per_segment");
    EXPECT_NE(problems[0].message.find("(expected particles_per_segment <= "), std::string::npos);
}

TEST(HostileSceneCli, OverrideProblemsNameTheOption)
{
    const TempDir dir;
    const fs::path scene = dir / "scene.json";
    write_text(scene, kTinyScene);
    const CliRun r = run_cli({"simulate", scene.string(), "-o", (dir / "out").string(), "--frames", "100001"});
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_NE(r.err.find("dragonfire: error: --frames: 100001 is out of range (expected an integer >= 1 and <= "
                         "100000)\n"),
              std::string::npos)
        << describe(r);
    EXPECT_FALSE(fs::exists(dir / "out"));

    // A valid override is applied: the run has the overridden length.
    const CliRun ok = run_cli({"simulate", scene.string(), "-o", (dir / "ok").string(), "--frames", "2", "--seed", "9",
                            "--backend", "serial", "--no-render", "-q"});
    ASSERT_EQ(ok.status, 0) << describe(ok);
    EXPECT_EQ(lines_of(read_text(dir / "ok" / "stats.jsonl")).size(), 2u);
}

// 3. UTF-8 in echoes --------------------------------------------------------------------

TEST(HostileScene, LongWrongStringIsCutOnACharacterBoundary)
{
    // The issue's case: byte 37 falls inside "é".
    const SceneParseResult r =
        parse_scene_text(R"({"emitters": [{}], "fps": "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaébcdef", "frames": 0})");
    EXPECT_TRUE(has_problem(r, "fps", "\"" + std::string(36, 'a') + "…\" is not a number (expected a number"));
    EXPECT_TRUE(has_problem(r, "frames", "0 is out of range"));  // the other problem is still reported
    EXPECT_TRUE(printable(r));

    // Every cut position against characters of 2, 3 and 4 bytes.
    for (const std::string wide : {"é", "€", "😀"}) {
        for (std::size_t prefix = 30; prefix <= 42; ++prefix) {
            std::string value(prefix, 'a');
            for (int i = 0; i < 6; ++i) value += wide;
            const SceneParseResult cut = parse_scene_text(with("\"fps\": \"" + value + "\""));
            ASSERT_EQ(cut.problems.size(), 1u) << all_lines(cut);
            EXPECT_TRUE(printable(cut)) << wide << " after " << prefix;
            EXPECT_NE(cut.problems[0].message.find("…\" is not a number"), std::string::npos) << all_lines(cut);
        }
    }
}

TEST(HostileScene, InvalidUtf8IsOneMalformedJsonProblem)
{
    for (const std::string bad : {"\xff", "\xe2\x82", "\x80", "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80"}) {
        for (const std::string& text :
             {with("\"a" + bad + "b\": 1"), with("\"fps\": \"x" + bad + "\""), with("\"comment\": \"" + bad + "\"")}) {
            const SceneParseResult r = parse_scene_text(text);
            ASSERT_EQ(r.problems.size(), 1u) << all_lines(r);
            EXPECT_EQ(r.problems[0].path, "");
            EXPECT_EQ(r.problems[0].message.rfind("malformed JSON at line 1, column ", 0), 0u) << all_lines(r);
            EXPECT_TRUE(printable(r));
        }
    }
}

TEST(HostileScene, KeysAreEscapedAndCutInPaths)
{
    // Escapes in the file decode to control characters and quotes in the key.
    SceneParseResult r = parse_scene_text(with(R"("a\nb": 1, "q\"\u0001": 2, "dynamics": {"x\ty": 3})"));
    EXPECT_TRUE(has_problem(r, "a\\nb", "unknown key"));
    EXPECT_TRUE(has_problem(r, "q\\\"\\u0001", "unknown key"));
    EXPECT_TRUE(has_problem(r, "dynamics.x\\ty", "unknown key"));
    EXPECT_TRUE(printable(r));

    // Non-ASCII keys are shown as they are, cut after 64 bytes between characters.
    std::string long_key;
    for (int i = 0; i < 1000; ++i) long_key += "€";
    r = parse_scene_text(with("\"größe\": 1, \"" + long_key + "\": 2, \"render\": {\"" + long_key + "\": 3}"));
    EXPECT_TRUE(has_problem(r, "größe", "unknown key"));
    std::string shown;
    for (int i = 0; i < 20; ++i) shown += "€";  // 60 bytes; a 21st would pass 61 + "…"
    EXPECT_TRUE(has_problem(r, shown + "…", "unknown key"));
    EXPECT_TRUE(has_problem(r, "render." + shown + "…", "unknown key"));
    EXPECT_TRUE(printable(r));

    // Duplicate keys are reported under escaped paths too.
    r = parse_scene_text(with(R"("comment": {"z\n": 1, "z\n": 2})"));
    EXPECT_TRUE(has_problem(r, "comment.z\\n", "duplicate key"));
}

TEST(HostileScene, EchoTextEscapesAndCuts)
{
    EXPECT_EQ(echo_text("plain.json"), "plain.json");
    EXPECT_EQ(echo_text("a\nb\x01"), "a\\nb\\u0001");
    EXPECT_EQ(echo_text("bad\xff" "byte"), "bad\xef\xbf\xbd" "byte");  // U+FFFD
    EXPECT_EQ(echo_text("trunc\xe2\x82"), "trunc\xef\xbf\xbd");
    EXPECT_EQ(echo_text(std::string(100, 'k'), 10), std::string(7, 'k') + "…");
    EXPECT_EQ(echo_text("aaaaaaéééé", 10), "aaaaaa…");  // 7 bytes fit before "…"; byte 7 is inside an é
}

TEST(HostileSceneCli, UnusualFileNamesStayOnOneLine)
{
    const TempDir dir;
    const fs::path scene = dir / "two\nlines\xff.json";
    write_text(scene, R"({"emitters": [{}], "fps": "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaébcdef"})");
    const CliRun r = run_cli({"validate", scene.string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    const std::vector<std::string> lines = lines_of(r.err);
    ASSERT_EQ(lines.size(), 2u) << describe(r);
    EXPECT_EQ(lines[0].rfind("fps: \"", 0), 0u) << describe(r);
    EXPECT_NE(lines[1].find("two\\nlines"), std::string::npos) << describe(r);
    EXPECT_TRUE(valid_utf8(r.err)) << describe(r);
}

// 4. Many keys in one object --------------------------------------------------------------

std::string many_keys(std::size_t n, const std::string& prefix = "k")
{
    std::string text;
    text.reserve(n * 12);
    for (std::size_t i = 0; i < n; ++i) text += (i ? ",\"" : "\"") + prefix + std::to_string(i) + "\":0";
    return text;
}

TEST(HostileScene, ManyKeysParseInLinearTime)
{
    // Quadratic duplicate detection took over 120 s for 200k keys; linear takes
    // a fraction of a second. 10 s cannot flake, and would catch the quadratic form.
    const std::string comment = with("\"comment\": {" + many_keys(200000) + "}");
    ASSERT_GT(comment.size(), 2'000'000u);
    Clock::time_point start = Clock::now();
    EXPECT_TRUE(parse_scene_text(comment).scene.has_value());
    const double comment_seconds = seconds_since(start);
    EXPECT_LT(comment_seconds, 10.0);

    // Unknown keys at the top level: every one is a problem, the first 1000 listed.
    start = Clock::now();
    const SceneParseResult unknown = parse_scene_text("{\"emitters\": [{}], " + many_keys(200000) + "}");
    const double unknown_seconds = seconds_since(start);
    EXPECT_LT(unknown_seconds, 10.0);
    EXPECT_EQ(unknown.problem_count(), 200000u);
    EXPECT_EQ(unknown.problems.size(), kMaxListedProblems);

    // Each of 100k keys given twice: duplicates replace their earlier slot directly.
    start = Clock::now();
    const SceneParseResult twice =
        parse_scene_text(with("\"comment\": {" + many_keys(100000) + "," + many_keys(100000) + "}"));
    const double twice_seconds = seconds_since(start);
    EXPECT_LT(twice_seconds, 10.0);
    EXPECT_EQ(twice.problem_count(), 100000u);
    EXPECT_TRUE(has_problem(twice, "comment.k0", "duplicate key"));
    std::printf("200k keys: comment %.3f s, unknown %.3f s, 100k duplicates %.3f s\n", comment_seconds,
                unknown_seconds, twice_seconds);
}

TEST(HostileScene, LongKeyframeListsAreCheckedInLinearTime)
{
#ifdef DRAGONFIRE_TEST_SANITIZED
    GTEST_SKIP() << "its time bound does not hold at a sanitizer's speed";
#endif
    // The cross-field rules look at every key time: evaluating each one from
    // the first key took quadratic time (100k keys: 6 s; 300k: about a minute).
    const std::size_t n = 300000;
    std::string temperatures, positions;
    for (std::size_t i = 0; i < n; ++i) {
        temperatures += (i ? ",[" : "[") + std::to_string(i) + "," + std::to_string(1000 + i % 7) + "]";
        positions += (i ? ",[" : "[") + std::to_string(i) + ",[0," + std::to_string(i % 5) + ",3]]";
    }
    const Clock::time_point start = Clock::now();
    const SceneParseResult r =
        parse_scene_text(with(R"("dynamics": {"start_temperature": {"keyframes": [)" + temperatures +
                              R"(]}}, "render": {"camera": {"position": {"keyframes": [)" + positions + "]}}}"));
    const double seconds = seconds_since(start);
    EXPECT_TRUE(r.scene.has_value()) << all_lines(r);
    EXPECT_LT(seconds, 10.0);
    std::printf("300k keyframes on two values: %.3f s\n", seconds);
}

TEST(HostileScene, NulBytesAreMalformedJson)
{
    // nlohmann alone stops at a NUL byte, so whatever follows would be ignored.
    using namespace std::string_literals;
    const SceneParseResult r = parse_scene_text("{\"emitters\": [{}]}\n\0{\"frames\": \"x\"}"s);
    ASSERT_EQ(r.problems.size(), 1u) << all_lines(r);
    EXPECT_EQ(r.problems[0].line(),
              "malformed JSON at line 2, column 1: a NUL byte (expected JSON text, which has none)");
}

// 5. Every number's range keeps derived quantities finite ------------------------------------

TEST(HostileScene, ExtremeNumbersAreRefused)
{
    struct Case {
        std::string extra;
        std::string path;
    };
    const std::vector<Case> cases{
        {R"("fps": 5e-324)", "fps"},
        {R"("fps": 0.5)", "fps"},
        {R"("fps": 1000.5)", "fps"},
        {R"("wind": [{"type": "vortex", "core_radius": 1e-30}])", "wind[0].core_radius"},
        {R"("wind": [{"type": "source", "core_radius": 0.0009}])", "wind[0].core_radius"},
        {R"("wind": [{"type": "sink", "origin": [0, 1e7, 0]}])", "wind[0].origin[1]"},
        {R"("wind": [{"type": "uniform", "direction": [3e38, 0, 0]}])", "wind[0].direction[0]"},
        {R"("render": {"camera": {"position": [-3e38, 0, 0]}})", "render.camera.position[0]"},
        {R"("render": {"camera": {"up": [0, 1e30, 0]}})", "render.camera.up[1]"},
        {R"("render": {"background": [0, 0, 2e6]})", "render.background[2]"},
        {R"("dynamics": {"cooling": {"keyframes": [[-1e300, 1], [1e300, 2]]}})",
         "dynamics.cooling.keyframes[0][0]"},
        {R"("dynamics": {"cooling": {"keyframes": [[0, 1], [1000001, 2]]}})", "dynamics.cooling.keyframes[1][0]"},
        {R"("dynamics": {"gravity": 1e-400, "aging": 1e-50})", "dynamics.aging"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.extra);
        const SceneParseResult r = parse_scene_text(with(c.extra));
        EXPECT_TRUE(has_problem(r, c.path, "is out of range (expected a number"));
    }
    // The emitter's position and velocity (m/s) are bounded the same way.
    const SceneParseResult r = parse_scene_text(
        R"({"emitters": [{"position": [0, 0, 1000001], "velocity": {"keyframes": [[0, [0, 1e30, 0]]]}}]})");
    EXPECT_TRUE(has_problem(r, "emitters[0].position[2]", "(expected a number >= -1000000 and <= 1000000, metres)"));
    EXPECT_TRUE(has_problem(r, "emitters[0].velocity.keyframes[0][1][1]",
                            "(expected a number >= -1000000 and <= 1000000, m/s)"));
}

// Every bound at once, each at the end that makes things fastest, largest or
// longest-lived, and the run stays finite.
const char* const kCornerScene = R"({"frames": 4, "fps": 1, "substeps": 100,
  "dynamics": {"wind_weight": 100, "diffusion_weight": 100, "source_weight": -100, "buoyancy_weight": 100,
    "thermal_expansion": 1, "ambient_temperature": 1e-30, "gravity": 100, "diffusion": 1,
    "start_temperature": 10000, "start_age": 0, "cooling": 0, "aging": 1, "max_age": 1000},
  "spline": {"growth": 1, "control_points": 64, "tension": 10, "sampling": 10000},
  "separation": {"persistent_height": 0, "intermittent_height": 1000, "max_height": 1000, "plume_lifetime": 60,
    "frequency": 1000},
  "fire": {"particles_per_segment": 10, "radius_scale": 100},
  "emitters": [{"position": {"keyframes": [[-1e6, [-1e6, -1e6, -1e6]], [1e6, [1e6, 1e6, 1e6]]]}, "radius": 100,
    "splines": 3, "velocity": [1e6, -1e6, 1e6]}],
  "wind": [{"type": "uniform", "strength": 10000, "direction": [1e6, 1e6, 1e6]},
           {"type": "source", "strength": 10000, "core_radius": 0.001, "origin": [1e6, 0, 0]},
           {"type": "vortex", "strength": -10000, "core_radius": 0.001, "origin": [0, 1e6, 0]}],
  "render": {"width": 32, "height": 32, "particle_size": 100, "exposure": 1e6, "background": [1e6, 1e6, 1e6],
    "camera": {"position": [1e6, 1e6, 1e6], "look_at": [-1e6, -1e6, -1e6], "up": [0, 1e6, 0], "fov": 1e-30}}})";

TEST(HostileScene, BoundsAreAcceptedAndTheirDerivedQuantitiesAreFinite)
{
    const Scene s = parse_ok(kCornerScene);
    EXPECT_TRUE(std::isfinite(1.0 / (s.fps * s.substeps)));
    EXPECT_TRUE(std::isfinite(100000 / s.fps));
    const SceneParseResult lowest = parse_scene_text(with(R"("fps": 1, "frames": 100000)"));
    ASSERT_TRUE(lowest.scene.has_value()) << all_lines(lowest);
    EXPECT_EQ(lowest.scene->frames / lowest.scene->fps, 100000.0);
    EXPECT_TRUE(parse_scene_text(with(R"("fps": 1000, "substeps": 100)")).scene.has_value());
}

TEST(HostileSceneCli, TheCornerSceneSimulatesToFiniteStatistics)
{
    const TempDir dir;
    const fs::path scene = dir / "corner.json";
    write_text(scene, kCornerScene);
    const CliRun r = run_cli({"simulate", scene.string(), "-o", (dir / "out").string(), "--backend", "serial", "-q"});
    ASSERT_EQ(r.status, 0) << describe(r);
    const std::vector<std::string> lines = lines_of(read_text(dir / "out" / "stats.jsonl"));
    ASSERT_EQ(lines.size(), 4u);
    for (const std::string& line : lines) {
        EXPECT_EQ(line.find("null"), std::string::npos) << line;  // a non-finite number is written as null
        const nlohmann::json stats = nlohmann::json::parse(line);
        EXPECT_TRUE(std::isfinite(stats["time"].get<double>()));
    }
}

// 6. A huge unknown key -----------------------------------------------------------------------

TEST(HostileScene, HugeUnknownKeyIsCutAndCheap)
{
    // The did-you-mean table was 10 MB x 11 entries (1 GB, 7 s) and the key was echoed whole.
    const std::string key(10'000'000, 'x');
    const Clock::time_point start = Clock::now();
    const SceneParseResult r = parse_scene_text(with("\"" + key + "\": 1, \"dynamics\": {\"" + key + "\": 2}"));
    const double seconds = seconds_since(start);
    ASSERT_EQ(r.problems.size(), 2u) << all_lines(r);
    EXPECT_TRUE(has_problem(r, std::string(61, 'x') + "…", "unknown key (expected one of seed, frames"));
    EXPECT_TRUE(has_problem(r, "dynamics." + std::string(61, 'x') + "…", "unknown key"));
    for (const SceneProblem& p : r.problems) {
        EXPECT_LT(p.line().size(), 400u);
        EXPECT_EQ(p.message.find("did you mean"), std::string::npos);
    }
    EXPECT_LT(seconds, 5.0);
    // A short typo still gets its suggestion.
    EXPECT_TRUE(has_problem(parse_scene_text(with("\"framez\": 1")), "framez", "did you mean \"frames\"?"));
}

// 7. Files that are not regular, or too large --------------------------------------------------

TEST(HostileScene, OnlyRegularFilesAreRead)
{
    const TempDir dir;
    EXPECT_TRUE(has_problem(parse_scene_file(dir.path()), "",
                            "is a directory (expected a regular file holding a JSON scene)"));
    EXPECT_TRUE(has_problem(parse_scene_file("/dev/zero"), "",
                            "cannot read scene file /dev/zero: is a character device (expected a regular file"));
    const fs::path fifo = dir / "fifo.json";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // Refused without opening it, which would wait for a writer.
    EXPECT_TRUE(has_problem(parse_scene_file(fifo), "", "is a FIFO (named pipe)"));
    // A symlink to a regular file is read.
    write_text(dir / "real.json", R"({"emitters": [{}]})");
    fs::create_symlink(dir / "real.json", dir / "link.json");
    EXPECT_TRUE(parse_scene_file(dir / "link.json").scene.has_value());
}

TEST(HostileScene, FilesOverTheSizeLimitAreRefused)
{
    const TempDir dir;
    const fs::path big = dir / "big.json";
    write_text(big, R"({"emitters": [{}]})");
    fs::resize_file(big, kMaxSceneFileBytes + 1);  // sparse: costs no disk
    EXPECT_TRUE(has_problem(parse_scene_file(big), "",
                            "is 67108865 bytes, more than the 67108864 bytes (64 MiB) a scene may have (expected a "
                            "JSON scene file of at most 64 MiB)"));
    // Exactly at the limit the file is read; here the padding is NUL bytes,
    // which nlohmann alone would take for the end of the input.
    fs::resize_file(big, kMaxSceneFileBytes);
    EXPECT_TRUE(has_problem(parse_scene_file(big), "",
                            "malformed JSON at line 1, column 19: a NUL byte (expected JSON text, which has none)"));
    // A regular file whose size says 0 but that reads on: checked while reading.
    if (fs::exists("/proc/self/pagemap")) {
        EXPECT_TRUE(has_problem(parse_scene_file("/proc/self/pagemap"), "",
                                "grew past 67108864 bytes (64 MiB) while being read"));
    }
}

TEST(HostileSceneCli, DevicesAndFifosAreRefusedAtOnce)
{
    const TempDir dir;
    const fs::path fifo = dir / "fifo.json";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    for (const std::string& file : {std::string("/dev/zero"), fifo.string()}) {
        const CliRun r = run_cli({"validate", file}, std::chrono::seconds(30));
        EXPECT_FALSE(r.timed_out) << file;
        EXPECT_EQ(r.status, 2) << describe(r);
        EXPECT_NE(r.err.find("(expected a regular file holding a JSON scene)"), std::string::npos) << describe(r);
    }
}

// 8. Many problems ------------------------------------------------------------------------------

std::string bad_keyframes(std::size_t n)
{
    std::string text = R"({"emitters": [{}], "dynamics": {"cooling": {"keyframes": [)";
    for (std::size_t i = 0; i < n; ++i) text += (i ? ",[" : "[") + std::to_string(i) + ",\"x\"]";
    return text + "]}}}";
}

TEST(HostileScene, ProblemsPastTheListAreCounted)
{
    const SceneParseResult r = parse_scene_text(bad_keyframes(5000));
    EXPECT_EQ(r.problems.size(), kMaxListedProblems);
    EXPECT_EQ(r.problem_count(), 5000u);
    EXPECT_FALSE(r.scene.has_value());
    EXPECT_TRUE(has_problem(r, "dynamics.cooling.keyframes[0][1]", "\"x\" is not a number"));
}

TEST(HostileSceneCli, AMillionBadKeyframesPrintAHundredLines)
{
    const TempDir dir;
    const fs::path scene = dir / "bad.json";
    write_text(scene, bad_keyframes(1000000));
    const CliRun validate = run_cli({"validate", scene.string()});
    EXPECT_EQ(validate.status, 2) << describe(validate);
    std::vector<std::string> lines = lines_of(validate.err);
    ASSERT_EQ(lines.size(), 102u) << describe(validate);
    EXPECT_EQ(lines[0], "dynamics.cooling.keyframes[0][1]: \"x\" is not a number (expected a number >= 0 and <= "
                        "1000000, K/s)");
    EXPECT_EQ(lines[100], "... and 999900 more problems");
    EXPECT_EQ(lines[101], "dragonfire: error: " + scene.string() + ": scene rejected (1000000 problems)");

    // simulate: every line is an error line.
    write_text(scene, bad_keyframes(150));
    const CliRun simulate = run_cli({"simulate", scene.string(), "-o", (dir / "out").string()});
    EXPECT_EQ(simulate.status, 2) << describe(simulate);
    lines = lines_of(simulate.err);
    ASSERT_GE(lines.size(), 102u) << describe(simulate);
    for (std::size_t i = 0; i < 102; ++i) EXPECT_EQ(lines[i].rfind("dragonfire: error: ", 0), 0u) << lines[i];
    EXPECT_EQ(lines[100], "dragonfire: error: ... and 50 more problems");
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(HostileSceneCli, ValidateKeepsTheDocumentedProblemForm)
{
    const TempDir dir;
    const fs::path scene = dir / "bad.json";
    write_text(scene, R"({"framez": 3, "emitters": [{"radius": -1}]})");
    const CliRun r = run_cli({"validate", scene.string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(lines_of(r.err),
              (std::vector<std::string>{
                  "framez: unknown key (expected one of seed, frames, fps, substeps, dynamics, spline, separation, "
                  "fire, noise, smoke, emitters, wind, render, volume; did you mean \"frames\"?)",
                  "emitters[0].radius: -1 is out of range (expected a number > 0 and <= 100, metres)",
                  "dragonfire: error: " + scene.string() + ": scene rejected (2 problems)"}));
    const CliRun simulate = run_cli({"simulate", scene.string(), "-o", (dir / "out").string()});
    EXPECT_EQ(simulate.status, 2);
    ASSERT_GE(lines_of(simulate.err).size(), 3u) << describe(simulate);
    EXPECT_EQ(lines_of(simulate.err)[1],
              "dragonfire: error: emitters[0].radius: -1 is out of range (expected a number > 0 and <= 100, metres)");
}

// 9. The memory limit of the process ------------------------------------------------------------

TEST(HostileSceneCli, AddressSpaceLimitBoundsTheParticleBudget)
{
#ifdef DRAGONFIRE_TEST_SANITIZED
    GTEST_SKIP() << "an address-space limit does not work under a sanitizer";
#endif
    const TempDir dir;
    const fs::path scene = dir / "heavy.json";
    auto write_scene = [&](long long pps) {
        write_text(scene, R"({"emitters": [{}], "fire": {"particles_per_segment": )" + std::to_string(pps) +
                              R"(}, "frames": 14})");
    };
    // 1.5 GiB, plus the 8 MiB per hardware thread the budget keeps for thread
    // stacks, so the share left for the frame is the same on every machine.
    const long long kib = 1572864 + 8192LL * std::max(1u, std::thread::hardware_concurrency());
    auto limited = [&](const std::string& command) {
        return run_program("/bin/sh", {"-c", "ulimit -v " + std::to_string(kib) + " && exec \"$0\" \"$@\"",
                                       DRAGONFIRE_CLI, command, scene.string(), "-o", (dir / "out").string()});
    };
    auto validate_limited = [&] {
        return run_program("/bin/sh", {"-c", "ulimit -v " + std::to_string(kib) + " && exec \"$0\" \"$@\"",
                                       DRAGONFIRE_CLI, "validate", scene.string()});
    };
    write_scene(10000000);
    const CliRun r = validate_limited();
    ASSERT_EQ(r.status, 2) << describe(r);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.err, m,
                                  std::regex("fire\\.particles_per_segment: 10000000 needs about [0-9.]+ GiB per frame, "
                                             "more than the limit of [0-9.]+ GiB \\(RLIMIT_AS, ulimit -v, of [0-9.]+ "
                                             "GiB less [0-9.]+ GiB mapped now or kept for runtimes and thread "
                                             "stacks\\) \\(expected particles_per_segment <= ([0-9]+) for this "
                                             "scene\\)")))
        << describe(r);
    const long long fits = std::stoll(m[1]);
    EXPECT_GT(fits, 0);
    EXPECT_LT(fits, 10000000);

    // Without the limit the same scene is checked against RAM and the cgroup only.
    rlimit own{};
    if (::getrlimit(RLIMIT_AS, &own) == 0 && own.rlim_cur == RLIM_INFINITY) {
        const CliRun unlimited = run_cli({"validate", scene.string()});
        EXPECT_EQ(unlimited.err.find("RLIMIT_AS"), std::string::npos) << describe(unlimited);
    }

    // Under simulate the refusal is an error line and nothing is written.
    const CliRun simulate = limited("simulate");
    EXPECT_EQ(simulate.status, 2) << describe(simulate);
    EXPECT_EQ(simulate.err.rfind("dragonfire: error: fire.particles_per_segment: 10000000 needs about", 0), 0u)
        << describe(simulate);
    EXPECT_FALSE(fs::exists(dir / "out"));

    // Somewhat below the largest value that fits, the scene is accepted.
    write_scene(fits * 9 / 10);
    const CliRun smaller = validate_limited();
    EXPECT_EQ(smaller.status, 0) << describe(smaller);
}

// Shipped scenes -------------------------------------------------------------------------------

TEST(HostileScene, EveryShippedSceneIsStillValid)
{
    int scenes = 0;
    for (const auto& entry : fs::directory_iterator(fs::path(DRAGONFIRE_SOURCE_DIR) / "scenes")) {
        if (entry.path().extension() != ".json") continue;
        ++scenes;
        const SceneParseResult r = parse_scene_file(entry.path());
        EXPECT_TRUE(r.scene.has_value()) << entry.path() << "\n" << all_lines(r);
    }
    EXPECT_GE(scenes, 9);
}

}  // namespace
}  // namespace dragonfire::core
