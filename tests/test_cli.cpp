// The dragonfire executable end to end: arguments, exit statuses, messages,
// the files simulate writes and their determinism. Each test runs the built
// binary (DRAGONFIRE_CLI) in a fresh temporary folder.
#include "backends/registry.h"
#include "core/io/output_layout.h"
#include "core/io/ply_writer.h"
#include "core/io/stats_writer.h"

#include "tests/run_program.h"
#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// Helpers ----------------------------------------------------------------------

using dragonfire::testing::TempDir;

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file, std::ios::binary) << text; }

using CliResult = dragonfire::testing::ProgramRun;
using dragonfire::testing::run_cli;

pid_t spawn_cli(const std::vector<std::string>& args, const fs::path& capture)
{
    return dragonfire::testing::spawn_program(DRAGONFIRE_CLI, args, capture);
}

std::string describe(const CliResult& r)
{
    return "exit " + std::to_string(r.status) + "\n--- stdout:\n" + r.out + "--- stderr:\n" + r.err;
}

std::vector<std::string> sorted_names(const fs::path& folder)
{
    std::vector<std::string> names;
    if (!fs::exists(folder)) return names;
    for (const auto& entry : fs::directory_iterator(folder)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

std::vector<std::string> numbered(const std::string& prefix, int count, const std::string& extension)
{
    std::vector<std::string> names;
    for (int i = 1; i <= count; ++i) {
        char number[16];
        std::snprintf(number, sizeof number, "%04d", i);
        names.push_back(prefix + number + extension);
    }
    return names;
}

// A scene small enough to simulate in well under a second per run.
Json tiny_scene()
{
    return Json::parse(R"({
        "seed": 7,
        "frames": 3,
        "fps": 24,
        "substeps": 1,
        "fire": {"particles_per_segment": 300},
        "emitters": [{"name": "torch", "position": [0, 0, 0], "radius": 0.05, "splines": 2}],
        "wind": [{"type": "vortex", "strength": 0.02, "origin": [0, 0, 0], "axis": [0, 1, 0]}],
        "render": {"width": 64, "height": 48}
    })");
}

fs::path write_scene(const TempDir& dir, const Json& scene, const std::string& name = "scene.json")
{
    const fs::path file = dir / name;
    write_text(file, scene.dump(2));
    return file;
}

// By the rule in docs/cli.md: a last line without its newline is torn, absent.
std::vector<Json> stats_lines(const fs::path& out)
{
    std::vector<Json> lines;
    for (const std::string& line : dragonfire::core::complete_stats_lines(read_text(out / "stats.jsonl"))) {
        lines.push_back(Json::parse(line));
    }
    return lines;
}

std::string stats_without_timings(const fs::path& out)
{
    std::string text;
    for (Json line : stats_lines(out)) {
        line.erase("timings_ms");
        text += line.dump() + "\n";
    }
    return text;
}

bool openmp_available()
{
    const std::vector<std::string> names = dragonfire::core::available_backends();
    return std::find(names.begin(), names.end(), "openmp") != names.end();
}

// File naming -------------------------------------------------------------------

TEST(CliOutputLayout, NumbersAreOneBasedAndPaddedToFourDigitsOrMore)
{
    const dragonfire::core::OutputLayout layout("out");
    EXPECT_EQ(layout.frame_image(1, ".png"), fs::path("out/frames/frame.0001.png"));
    EXPECT_EQ(layout.frame_image(48, ".exr"), fs::path("out/frames/frame.0048.exr"));
    EXPECT_EQ(layout.particle_file(7), fs::path("out/particles/particles.0007.ply"));
    EXPECT_EQ(layout.stats_file(), fs::path("out/stats.jsonl"));
    EXPECT_EQ(layout.padded(12), "0012");
    EXPECT_EQ(layout.padded(9999), "9999");
    // More digits only once the frame number needs them, whatever the run's length.
    EXPECT_EQ(layout.padded(10000), "10000");
    EXPECT_EQ(layout.frame_image(100000, ".png"), fs::path("out/frames/frame.100000.png"));
}

// --help, --version, usage errors ---------------------------------------------------

TEST(Cli, HelpOnEveryCommandExitsZeroAndListsExitStatuses)
{
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"--help"}, {"simulate", "--help"}, {"validate", "--help"}, {"devices", "--help"}}) {
        const CliResult r = run_cli(args);
        EXPECT_EQ(r.status, 0) << args.front() << "\n" << describe(r);
        EXPECT_NE(r.out.find("Exit status"), std::string::npos) << describe(r);
    }
    const CliResult simulate = run_cli({"simulate", "--help"});
    for (const char* option : {"--output", "--frames", "--backend", "--device", "--seed", "--threads", "--particles",
                               "--no-render", "--quiet", "--verbose", "--relaxed-math"}) {
        EXPECT_NE(simulate.out.find(option), std::string::npos) << option;
    }
}

TEST(Cli, VersionPrintsNameAndVersion)
{
    const CliResult r = run_cli({"--version"});
    EXPECT_EQ(r.status, 0) << describe(r);
    EXPECT_EQ(r.out, "dragonfire " DRAGONFIRE_VERSION "\n");
}

TEST(Cli, MissingOrUnknownCommandIsAUsageError)
{
    for (const std::vector<std::string>& args :
         std::vector<std::vector<std::string>>{{}, {"simulat"}, {"simulate"}, {"validate"}}) {
        const CliResult r = run_cli(args);
        EXPECT_EQ(r.status, 2) << describe(r);
        EXPECT_EQ(r.err.rfind("dragonfire: error: ", 0), 0u) << describe(r);
    }
}

TEST(Cli, BadNumericOptionsExitTwoNamingTheOption)
{
    const TempDir dir;
    const std::string scene = write_scene(dir, tiny_scene()).string();
    const std::string out = (dir / "out").string();
    struct Case {
        std::vector<std::string> extra;
        std::string named;
    };
    for (const Case& c : std::vector<Case>{{{"--frames", "0"}, "--frames"},
                                           {{"--frames", "ten"}, "--frames"},
                                           {{"--threads", "-1"}, "--threads"},
                                           {{"--seed", "-1"}, "--seed"},
                                           {{"--seed", "4294967296"}, "--seed"},
                                           {{"--frames", "100001"}, "--frames"},
                                           {{"--quiet", "--verbose"}, "--verbose"}}) {
        std::vector<std::string> args{"simulate", scene, "-o", out};
        args.insert(args.end(), c.extra.begin(), c.extra.end());
        const CliResult r = run_cli(args);
        EXPECT_EQ(r.status, 2) << c.extra.front() << " " << c.extra.back() << "\n" << describe(r);
        EXPECT_NE(r.err.find(c.named), std::string::npos) << describe(r);
        EXPECT_FALSE(fs::exists(out)) << c.extra.front() << " " << c.extra.back();
    }
}

TEST(Cli, UnknownBackendNamesTheAvailableOnes)
{
    const TempDir dir;
    const CliResult r =
        run_cli({"simulate", write_scene(dir, tiny_scene()).string(), "-o", (dir / "out").string(), "--backend",
                 "cuda"});
    EXPECT_NE(r.status, 0) << describe(r);
    EXPECT_NE(r.err.find("cuda"), std::string::npos) << describe(r);
    for (const std::string& name : dragonfire::core::available_backends()) {
        EXPECT_NE(r.err.find(name), std::string::npos) << name << "\n" << describe(r);
    }
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, OutputThatIsAFileIsRefusedAndLeftAlone)
{
    const TempDir dir;
    write_text(dir / "taken", "mine");
    const CliResult r =
        run_cli({"simulate", write_scene(dir, tiny_scene()).string(), "-o", (dir / "taken").string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_NE(r.err.find("taken"), std::string::npos) << describe(r);
    EXPECT_EQ(read_text(dir / "taken"), "mine");
}

TEST(Cli, OutputThatCannotBeCreatedIsARuntimeFailure)
{
    const TempDir dir;
    write_text(dir / "file", "x");
    const CliResult r =
        run_cli({"simulate", write_scene(dir, tiny_scene()).string(), "-o", (dir / "file" / "out").string()});
    EXPECT_EQ(r.status, 1) << describe(r);
    EXPECT_NE(r.err.find("file/out"), std::string::npos) << describe(r);
}

TEST(Cli, DevicesListsTheCompiledInBackends)
{
    const CliResult r = run_cli({"devices"});
    EXPECT_EQ(r.status, 0) << describe(r);
    for (const std::string& name : dragonfire::core::available_backends()) {
        EXPECT_NE(r.out.find(name), std::string::npos) << name << "\n" << describe(r);
    }
}

// validate -------------------------------------------------------------------------

TEST(CliValidate, GoodSceneExitsZeroWithASummary)
{
    const TempDir dir;
    const fs::path scene = write_scene(dir, tiny_scene());
    const CliResult r = run_cli({"validate", scene.string()});
    EXPECT_EQ(r.status, 0) << describe(r);
    EXPECT_EQ(r.out.rfind(scene.string() + ": ok", 0), 0u) << describe(r);
    for (const char* part : {"3 frames", "1 emitter", "1 wind field", "per frame"}) {
        EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << describe(r);
    }
    EXPECT_EQ(r.err, "");
}

TEST(CliValidate, MissingFileExitsTwoNamingIt)
{
    const TempDir dir;
    const CliResult r = run_cli({"validate", (dir / "nope.json").string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_NE(r.err.find("nope.json"), std::string::npos) << describe(r);
}

struct BadScene {
    std::string name;
    std::function<std::string()> text;  // the scene file's content
    std::string named;                  // what the problem line must contain
};

// CTest lists a parameter by what gtest prints for it: the case's name.
void PrintTo(const BadScene& scene, std::ostream* out) { *out << scene.name; }

std::string with(const std::function<void(Json&)>& edit)
{
    Json scene = tiny_scene();
    edit(scene);
    return scene.dump(2);
}

std::vector<BadScene> bad_scenes()
{
    return {
        {"malformed_json", [] { return std::string("{\n  \"frames\": 3,\n  \"fps\": ,\n}\n"); },
         "line 3, column"},
        {"unknown_key", [] { return with([](Json& s) { s["framez"] = 3; }); }, "framez"},
        {"wrong_type", [] { return with([](Json& s) { s["frames"] = "ten"; }); }, "frames"},
        {"out_of_range", [] { return with([](Json& s) { s["emitters"][0]["radius"] = -1.0; }); },
         "emitters[0].radius"},
        {"empty_keyframes",
         [] { return with([](Json& s) { s["dynamics"]["wind_weight"] = Json::parse(R"({"keyframes": []})"); }); },
         "dynamics.wind_weight"},
        {"non_monotonic_keyframes",
         [] {
             return with([](Json& s) {
                 s["dynamics"]["wind_weight"] = Json::parse(R"({"keyframes": [[1.0, 0.5], [0.5, 1.0]]})");
             });
         },
         "dynamics.wind_weight.keyframes"},
        {"zero_length_axis", [] { return with([](Json& s) { s["wind"][0]["axis"] = {0, 0, 0}; }); }, "wind[0].axis"},
        {"unknown_wind_type", [] { return with([](Json& s) { s["wind"][0]["type"] = "tornado"; }); },
         "wind[0].type"},
        {"negative_count", [] { return with([](Json& s) { s["emitters"][0]["splines"] = -2; }); },
         "emitters[0].splines"},
        {"absurd_particle_budget",
         [] {
             return with([](Json& s) {
                 s["fire"]["particles_per_segment"] = 10000000;
                 s["emitters"][0]["splines"] = 1000;
             });
         },
         "fire.particles_per_segment"},
    };
}

class CliBadScene : public ::testing::TestWithParam<BadScene> {};

TEST_P(CliBadScene, ValidateExitsTwoNamingTheKey)
{
    const TempDir dir;
    const fs::path scene = dir / "bad.json";
    write_text(scene, GetParam().text());
    const CliResult r = run_cli({"validate", scene.string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_NE(r.err.find(GetParam().named), std::string::npos) << describe(r);
    EXPECT_NE(r.err.find("(expected"), std::string::npos) << describe(r);
    EXPECT_EQ(r.out, "");
}

TEST_P(CliBadScene, SimulateExitsTwoAndCreatesNoOutputFolder)
{
    const TempDir dir;
    const fs::path scene = dir / "bad.json";
    write_text(scene, GetParam().text());
    const fs::path out = dir / "out";
    const CliResult r = run_cli({"simulate", scene.string(), "-o", out.string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_NE(r.err.find(GetParam().named), std::string::npos) << describe(r);
    EXPECT_FALSE(fs::exists(out));
}

INSTANTIATE_TEST_SUITE_P(Scenes, CliBadScene, ::testing::ValuesIn(bad_scenes()),
                         [](const auto& info) { return info.param.name; });

TEST(CliValidate, EveryProblemGetsItsOwnLine)
{
    const TempDir dir;
    const fs::path scene = write_scene(dir, Json::parse(with([](Json& s) {
                                           s["framez"] = 3;
                                           s["emitters"][0]["radius"] = -1.0;
                                       })));
    const CliResult r = run_cli({"validate", scene.string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    int framez = 0, radius = 0;
    for (const std::string& line : lines_of(r.err)) {
        framez += line.rfind("framez", 0) == 0;
        radius += line.rfind("emitters[0].radius: ", 0) == 0;
    }
    EXPECT_EQ(framez, 1) << describe(r);
    EXPECT_EQ(radius, 1) << describe(r);
}

TEST(CliSimulate, OverriddenFramesAreCheckedByTheSceneRulesBeforeAnythingIsWritten)
{
    const TempDir dir;
    // The scene's own frames are fine; the override is what breaks it.
    const CliResult r = run_cli(
        {"simulate", write_scene(dir, tiny_scene()).string(), "-o", (dir / "out").string(), "--frames", "100001"});
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_NE(r.err.find("--frames"), std::string::npos) << describe(r);
    EXPECT_FALSE(fs::exists(dir / "out"));
}

// simulate: outputs -------------------------------------------------------------------

void expect_image(const fs::path& file, int width, int height)
{
    auto input = OIIO::ImageInput::open(file.string());
    ASSERT_TRUE(input) << file << ": " << OIIO::geterror();
    EXPECT_EQ(input->spec().width, width) << file;
    EXPECT_EQ(input->spec().height, height) << file;
    EXPECT_EQ(input->spec().nchannels, 4) << file;
    std::vector<float> pixels(static_cast<std::size_t>(width) * height * 4);
    EXPECT_TRUE(input->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, pixels.data())) << file;
    EXPECT_TRUE(std::all_of(pixels.begin(), pixels.end(), [](float v) { return std::isfinite(v); })) << file;
}

TEST(CliSimulate, WritesFramesStatsAndParticlesForEveryFrame)
{
    const TempDir dir;
    const fs::path out = dir / "out";
    const CliResult r = run_cli({"simulate", write_scene(dir, tiny_scene()).string(), "-o", out.string(),
                                 "--frames", "4", "--backend", "serial", "--particles"});
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_NE(r.out.find("4 frames written to " + out.string()), std::string::npos) << describe(r);
    EXPECT_NE(r.out.find("s/frame"), std::string::npos) << describe(r);
    EXPECT_EQ(r.err, "") << "no progress output when stderr is not a terminal";

    EXPECT_EQ(sorted_names(out), (std::vector<std::string>{"frames", "particles", "stats.jsonl"}));
    EXPECT_EQ(sorted_names(out / "frames"), numbered("frame.", 4, ".png"));
    for (int i = 1; i <= 4; ++i) expect_image(out / "frames" / numbered("frame.", 4, ".png")[i - 1], 64, 48);
    EXPECT_EQ(sorted_names(out / "particles"), numbered("particles.", 4, ".ply"));

    const std::vector<Json> stats = stats_lines(out);
    ASSERT_EQ(stats.size(), 4u);
    std::size_t particles_total = 0;
    for (std::size_t i = 0; i < stats.size(); ++i) {
        const Json& s = stats[i];
        EXPECT_EQ(s["frame"], i + 1);
        EXPECT_NEAR(s["time"].get<double>(), (i + 1) / 24.0, 1e-9);
        for (const char* key : {"attached_splines", "separated_splines", "segments", "control_points",
                                "fire_particles", "separations", "transfer_bytes"}) {
            ASSERT_TRUE(s.contains(key) && s[key].is_number_integer()) << key << " in " << s;
        }
        ASSERT_TRUE(s["flame_length"].is_number()) << s;
        ASSERT_TRUE(s["fire_centroid"].is_array() && s["fire_centroid"].size() == 3) << s;
        ASSERT_TRUE(s["fire_bbox"].is_array() && s["fire_bbox"].size() == 2 && s["fire_bbox"][0].size() == 3 &&
                    s["fire_bbox"][1].size() == 3)
            << s;
        EXPECT_EQ(s["backend"], "serial");
        ASSERT_TRUE(s["timings_ms"].is_object()) << s;
        for (const char* phase : {"render", "write_images", "write_particles"}) {
            EXPECT_TRUE(s["timings_ms"].contains(phase) && s["timings_ms"][phase].is_number()) << phase << " " << s;
        }
        particles_total += s["fire_particles"].get<std::size_t>();

        // The PLY of the same frame holds exactly the counted particles.
        const std::string ply = read_text(out / "particles" / numbered("particles.", 4, ".ply")[i]);
        const std::string count_line = "element vertex " + std::to_string(s["fire_particles"].get<std::size_t>()) + "\n";
        EXPECT_NE(ply.find(count_line), std::string::npos) << "frame " << i + 1;
        EXPECT_NE(ply.find("comment dragonfire " DRAGONFIRE_VERSION " frame " + std::to_string(i + 1) + "\n"),
                  std::string::npos);
        const std::size_t payload = ply.size() - (ply.find("end_header\n") + 11);
        EXPECT_EQ(payload, s["fire_particles"].get<std::size_t>() * dragonfire::core::ply_vertex_bytes) << "frame " << i + 1;
    }
    EXPECT_GT(particles_total, 0u) << "the tiny scene must produce fire";
}

TEST(CliSimulate, NoRenderWritesNoImages)
{
    const TempDir dir;
    const fs::path out = dir / "out";
    const CliResult r =
        run_cli({"simulate", write_scene(dir, tiny_scene()).string(), "-o", out.string(), "--no-render", "--quiet"});
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_EQ(r.out, "") << "--quiet prints no summary";
    EXPECT_EQ(sorted_names(out), std::vector<std::string>{"stats.jsonl"});
    EXPECT_EQ(stats_lines(out).size(), 3u);
}

TEST(CliSimulate, ExrOnlyWhenTheSceneAsksAndNoPngWhenItSaysSo)
{
    const TempDir dir;
    Json scene = tiny_scene();
    scene["render"]["exr"] = true;
    scene["render"]["png"] = false;
    const fs::path out = dir / "out";
    const CliResult r = run_cli({"simulate", write_scene(dir, scene).string(), "-o", out.string(), "--frames", "2"});
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_EQ(sorted_names(out / "frames"), numbered("frame.", 2, ".exr"));
    expect_image(out / "frames" / "frame.0001.exr", 64, 48);
}

TEST(CliSimulate, VerboseReportsEveryFrameOnStderr)
{
    const TempDir dir;
    const CliResult r = run_cli({"simulate", write_scene(dir, tiny_scene()).string(), "-o", (dir / "out").string(),
                                 "--backend", "serial", "--verbose", "--no-render"});
    ASSERT_EQ(r.status, 0) << describe(r);
    int frame_lines = 0;
    for (const std::string& line : lines_of(r.err)) {
        if (line.rfind("frame ", 0) != 0) continue;
        ++frame_lines;
        EXPECT_NE(line.find("backend serial"), std::string::npos) << line;
        EXPECT_NE(line.find(" ms"), std::string::npos) << line;
        EXPECT_NE(line.find("transfer "), std::string::npos) << line;
    }
    EXPECT_EQ(frame_lines, 3) << describe(r);
}

TEST(CliSimulate, RerunIntoTheSameFolderReplacesFilesWhole)
{
    const TempDir dir;
    const std::string scene = write_scene(dir, tiny_scene()).string();
    const fs::path out = dir / "out";
    ASSERT_EQ(run_cli({"simulate", scene, "-o", out.string(), "--particles"}).status, 0);
    const CliResult r = run_cli({"simulate", scene, "-o", out.string(), "--particles", "--frames", "2"});
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_EQ(stats_lines(out).size(), 2u) << "stats.jsonl describes the latest run only";
    for (const auto& entry : fs::recursive_directory_iterator(out)) {
        EXPECT_NE(entry.path().filename().string().front(), '.') << "temporary file left: " << entry.path();
    }
}

// simulate: determinism ---------------------------------------------------------------

struct RunFiles {
    std::string stats;  // stats.jsonl without timings_ms
    std::vector<std::string> ply;
    std::vector<std::string> png;
};

RunFiles simulate_files(const TempDir& dir, const std::string& name, const std::vector<std::string>& extra)
{
    const fs::path out = dir / name;
    std::vector<std::string> args{"simulate", (dir / "scene.json").string(), "-o", out.string(), "--particles"};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.status, 0) << describe(r);
    RunFiles files;
    files.stats = stats_without_timings(out);
    for (const std::string& f : sorted_names(out / "particles")) files.ply.push_back(read_text(out / "particles" / f));
    for (const std::string& f : sorted_names(out / "frames")) files.png.push_back(read_text(out / "frames" / f));
    return files;
}

TEST(CliDeterminism, SameSeedGivesIdenticalStatsAndParticlesDifferentSeedDoesNot)
{
    const TempDir dir;
    write_scene(dir, tiny_scene());
    const RunFiles a = simulate_files(dir, "a", {"--backend", "serial", "--seed", "11"});
    const RunFiles b = simulate_files(dir, "b", {"--backend", "serial", "--seed", "11"});
    const RunFiles c = simulate_files(dir, "c", {"--backend", "serial", "--seed", "12"});
    ASSERT_EQ(a.ply.size(), 3u);
    EXPECT_EQ(a.stats, b.stats);
    EXPECT_TRUE(a.ply == b.ply) << "same seed: PLY files must be byte-identical";
    EXPECT_TRUE(a.png == b.png) << "same seed: PNG files must be byte-identical";
    EXPECT_FALSE(a.ply == c.ply) << "a different --seed must change the particles";
}

TEST(CliDeterminism, OpenMPThreadCountDoesNotChangeTheOutput)
{
    if (!openmp_available()) GTEST_SKIP() << "the openmp backend is not compiled into this build";
    const TempDir dir;
    write_scene(dir, tiny_scene());
    const RunFiles one = simulate_files(dir, "t1", {"--backend", "openmp", "--threads", "1"});
    const RunFiles two = simulate_files(dir, "t2", {"--backend", "openmp", "--threads", "2"});
    ASSERT_EQ(one.ply.size(), 3u);
    ASSERT_EQ(one.png.size(), 3u);
    EXPECT_EQ(one.stats, two.stats);
    EXPECT_TRUE(one.ply == two.ply) << "--threads 1 and 2 must give byte-identical PLY";
    EXPECT_TRUE(one.png == two.png) << "--threads 1 and 2 must give byte-identical PNG";
}

// simulate: interruption ----------------------------------------------------------------

TEST(CliSimulate, SigintStopsAfterTheCurrentFrameLeavingOnlyCompleteFiles)
{
    const TempDir dir;
    const fs::path out = dir / "out";
    const fs::path capture = dir / "capture";
    fs::create_directories(capture);
    const pid_t pid = spawn_cli({"simulate", write_scene(dir, tiny_scene()).string(), "-o", out.string(), "--frames",
                                 "100000", "--backend", "serial", "--particles"},
                                capture);
    ASSERT_GT(pid, 0);
    // Wait until at least one frame is complete (stats.jsonl exists, empty,
    // from the start of the run), then interrupt.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (stats_lines(out).empty() && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_FALSE(stats_lines(out).empty());
    ::kill(pid, SIGINT);
    const CliResult r = dragonfire::testing::finish_program(pid, capture);
    EXPECT_EQ(r.status, 130) << describe(r);
    EXPECT_NE(r.err.find("SIGINT"), std::string::npos) << describe(r);

    const std::size_t frames = stats_lines(out).size();
    EXPECT_GE(frames, 1u);
    EXPECT_LT(frames, 100000u);
    EXPECT_EQ(sorted_names(out / "frames").size(), frames);
    EXPECT_EQ(sorted_names(out / "particles").size(), frames);
    for (const auto& entry : fs::recursive_directory_iterator(out)) {
        EXPECT_NE(entry.path().filename().string().front(), '.') << "temporary file left: " << entry.path();
    }
}

}  // namespace
