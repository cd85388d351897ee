// simulate --checkpoint-every and --resume (issue 10 item 2, docs/cli.md): a
// run killed with SIGKILL at several points and resumed in the same OUT ends
// with every file byte-identical to an uninterrupted run's (stats.jsonl
// without its timings); --frame-range starts from the nearest checkpoint; a
// checkpoint of another seed or scene, or a damaged one, is refused with one
// line and exit 2 before OUT is touched.
#include "backends/registry.h"
#include "core/io/stats_writer.h"

#include "tests/run_program.h"
#include "tests/small_campfire.h"
#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using dragonfire::testing::ProgramRun;
using dragonfire::testing::run_cli;
using dragonfire::testing::TempDir;

constexpr int kFrames = 16;
constexpr const char* kEvery = "4";

// The small campfire, kFrames long; another seed with seed_offset.
std::string write_campfire(const TempDir& dir, int seed_offset = 0)
{
    dragonfire::testing::SmallCampfire campfire;
    campfire.file = "campfire" + std::to_string(seed_offset) + ".json";
    campfire.frames = kFrames;
    campfire.seed_offset = seed_offset;
    return dragonfire::testing::write_small_campfire(dir, campfire);
}

std::vector<std::string> simulate_args(const std::string& scene, const fs::path& out, const std::string& backend,
                                       std::vector<std::string> extra = {})
{
    std::vector<std::string> args{"simulate", scene,         "-o",      out.string(), "--particles",
                                  "--backend", backend,      "--quiet", "--checkpoint-every", kEvery};
    if (backend == "openmp") extra.insert(extra.end(), {"--threads", "2"});
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
}

std::string describe(const ProgramRun& r)
{
    return "exit " + std::to_string(r.status) + "\n--- stdout:\n" + r.out + "--- stderr:\n" + r.err;
}

std::size_t stats_line_count(const fs::path& out)
{
    return dragonfire::core::complete_stats_lines(read_text(out / "stats.jsonl")).size();
}

std::string stats_without_timings(const fs::path& out)
{
    std::string text;
    for (const std::string& line : dragonfire::core::complete_stats_lines(read_text(out / "stats.jsonl"))) {
        Json json = Json::parse(line);
        json.erase("timings_ms");
        text += json.dump() + "\n";
    }
    return text;
}

// Every file under `out` but stats.jsonl, by relative path, with its bytes.
std::map<std::string, std::string> files_of(const fs::path& out)
{
    std::map<std::string, std::string> files;
    for (const auto& entry : fs::recursive_directory_iterator(out)) {
        if (!entry.is_regular_file()) continue;
        const std::string name = fs::relative(entry.path(), out).string();
        if (name != "stats.jsonl") files[name] = read_text(entry.path());
    }
    return files;
}

// Same names, same bytes, and the same stats lines once timings are dropped.
void expect_same_outputs(const fs::path& expected, const fs::path& actual)
{
    const auto want = files_of(expected), got = files_of(actual);
    std::vector<std::string> want_names, got_names;
    for (const auto& [name, bytes] : want) want_names.push_back(name);
    for (const auto& [name, bytes] : got) got_names.push_back(name);
    EXPECT_EQ(got_names, want_names);
    for (const auto& [name, bytes] : want) {
        const auto it = got.find(name);
        if (it != got.end()) EXPECT_TRUE(it->second == bytes) << name << " differs";
    }
    EXPECT_EQ(stats_without_timings(actual), stats_without_timings(expected));
}

ProgramRun reference_run(const TempDir& dir, const std::string& scene, const fs::path& out,
                         const std::string& backend)
{
    const ProgramRun r = run_cli(simulate_args(scene, out, backend));
    EXPECT_EQ(r.status, 0) << describe(r);
    EXPECT_EQ(stats_line_count(out), std::size_t(kFrames));
    return r;
}

// Starts the run, waits until `ready` holds, kills it with SIGKILL.
template <typename Ready>
bool kill_when(const std::vector<std::string>& args, const fs::path& capture, Ready ready)
{
    fs::create_directories(capture);
    const pid_t pid = dragonfire::testing::spawn_program(DRAGONFIRE_CLI, args, capture);
    if (pid <= 0) return false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!ready() && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ::kill(pid, SIGKILL);
    const ProgramRun r = dragonfire::testing::finish_program(pid, capture);
    return r.status == 128 + SIGKILL;
}

enum class KillPoint { first_frame, middle_frame, after_checkpoint };

struct KillCase {
    KillPoint point;
    const char* backend;
};

class ResumeAfterSigkill : public ::testing::TestWithParam<KillCase> {};

TEST_P(ResumeAfterSigkill, ResumedOutputsAreByteIdenticalToAnUninterruptedRun)
{
    const KillCase c = GetParam();
    const std::vector<std::string> built = dragonfire::core::available_backends();
    if (std::find(built.begin(), built.end(), c.backend) == built.end())
        GTEST_SKIP() << "the " << c.backend << " backend is not compiled in (the portable build is serial only)";
    const TempDir dir;
    const std::string scene = write_campfire(dir);
    const fs::path reference = dir / "reference", out = dir / "out";
    reference_run(dir, scene, reference, c.backend);

    const std::vector<std::string> args = simulate_args(scene, out, c.backend);
    const fs::path first_checkpoint = out / "checkpoints" / "state.0004.dfstate";
    const bool killed = kill_when(args, dir / "capture", [&] {
        switch (c.point) {
        case KillPoint::first_frame: return stats_line_count(out) >= 1;
        case KillPoint::middle_frame: return stats_line_count(out) >= std::size_t(kFrames / 2 + 1);
        case KillPoint::after_checkpoint: return fs::exists(first_checkpoint);
        }
        return true;
    });
    ASSERT_TRUE(killed) << "the run ended before SIGKILL reached it";
    const std::size_t complete = stats_line_count(out);
    ASSERT_LT(complete, std::size_t(kFrames)) << "nothing left to resume";

    std::vector<std::string> resume = args;
    resume.erase(std::find(resume.begin(), resume.end(), "--quiet"));
    resume.push_back("--resume");
    const ProgramRun r = run_cli(resume);
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_NE(r.err.find("dragonfire: resuming after frame " + std::to_string(complete)), std::string::npos)
        << describe(r);
    EXPECT_NE(r.out.find(std::to_string(kFrames - complete) + " frame"), std::string::npos) << describe(r);
    expect_same_outputs(reference, out);
}

INSTANTIATE_TEST_SUITE_P(Points, ResumeAfterSigkill,
                         ::testing::Values(KillCase{KillPoint::first_frame, "serial"},
                                           KillCase{KillPoint::middle_frame, "serial"},
                                           KillCase{KillPoint::after_checkpoint, "serial"},
                                           KillCase{KillPoint::middle_frame, "openmp"}),
                         [](const ::testing::TestParamInfo<KillCase>& info) {
                             const char* point = info.param.point == KillPoint::first_frame    ? "AfterFrame1"
                                                 : info.param.point == KillPoint::middle_frame ? "MidRun"
                                                                                               : "JustAfterACheckpoint";
                             return std::string(point) + "_" + info.param.backend;
                         });

TEST(Resume, ATornLastStatsLineIsDroppedAndItsFrameWrittenAgain)
{
    const TempDir dir;
    const std::string scene = write_campfire(dir);
    const fs::path reference = dir / "reference", out = dir / "out";
    reference_run(dir, scene, reference, "serial");
    // Frames 1-6 of the same shot, then half of frame 7's line.
    ASSERT_EQ(run_cli(simulate_args(scene, out, "serial", {"--frame-range", "1-6"})).status, 0);
    const std::string line7 = dragonfire::core::complete_stats_lines(read_text(reference / "stats.jsonl"))[6];
    std::ofstream(out / "stats.jsonl", std::ios::app) << line7.substr(0, line7.size() / 2);
    const ProgramRun r = run_cli(simulate_args(scene, out, "serial", {"--resume"}));
    ASSERT_EQ(r.status, 0) << describe(r);
    expect_same_outputs(reference, out);
}

TEST(Resume, WithNoEarlierRunStartsAfreshAndACompleteRunWritesNothing)
{
    const TempDir dir;
    const std::string scene = write_campfire(dir);
    const fs::path reference = dir / "reference", out = dir / "out";
    reference_run(dir, scene, reference, "serial");
    ProgramRun r = run_cli(simulate_args(scene, out, "serial", {"--resume"}));
    ASSERT_EQ(r.status, 0) << describe(r);
    expect_same_outputs(reference, out);

    const std::string stats = read_text(out / "stats.jsonl");
    const auto before = fs::last_write_time(out / "frames" / "frame.0016.png");
    std::vector<std::string> again = simulate_args(scene, out, "serial", {"--resume"});
    again.erase(std::find(again.begin(), again.end(), "--quiet"));
    r = run_cli(again);
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_NE(r.out.find("0 frames written"), std::string::npos) << describe(r);
    EXPECT_EQ(read_text(out / "stats.jsonl"), stats);
    EXPECT_EQ(fs::last_write_time(out / "frames" / "frame.0016.png"), before);
}

TEST(Resume, AFrameRangeStartsFromTheNearestCheckpointWithTheFullRunsFrames)
{
    const TempDir dir;
    const std::string scene = write_campfire(dir);
    const fs::path reference = dir / "reference", out = dir / "out";
    reference_run(dir, scene, reference, "serial");
    fs::create_directories(out);
    fs::copy(reference / "checkpoints", out / "checkpoints");
    fs::remove(out / "checkpoints" / "state.0008.dfstate");
    const ProgramRun r = run_cli({"simulate", scene, "-o", out.string(), "--particles", "--backend", "serial",
                                  "--frame-range", "10-13", "--verbose"});
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_NE(r.err.find("restored " + (out / "checkpoints" / "state.0004.dfstate").string()), std::string::npos)
        << "the newest checkpoint before frame 10 left\n"
        << describe(r);
    for (int f = 10; f <= 13; ++f) {
        const std::string n = "00" + std::to_string(f);
        EXPECT_TRUE(read_text(out / "frames" / ("frame." + n + ".png")) ==
                    read_text(reference / "frames" / ("frame." + n + ".png")))
            << f;
        EXPECT_TRUE(read_text(out / "particles" / ("particles." + n + ".ply")) ==
                    read_text(reference / "particles" / ("particles." + n + ".ply")))
            << f;
    }
    const std::vector<std::string> all = dragonfire::core::complete_stats_lines(stats_without_timings(reference));
    EXPECT_EQ(stats_without_timings(out), all[9] + "\n" + all[10] + "\n" + all[11] + "\n" + all[12] + "\n");
}

// One line "dragonfire: error: checkpoint FILE: why", exit 2, OUT as it was.
void expect_refused(const ProgramRun& r, const fs::path& file, const std::string& why)
{
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_EQ(lines_of(r.err).size(), 1u) << describe(r);
    EXPECT_EQ(r.err.rfind("dragonfire: error: checkpoint " + file.string() + ": ", 0), 0u) << describe(r);
    EXPECT_NE(r.err.find(why), std::string::npos) << describe(r);
}

TEST(Resume, CheckpointsOfAnotherSeedOrSceneOrDamagedOnesAreRefusedBeforeOutIsTouched)
{
    const TempDir dir;
    const std::string scene = write_campfire(dir);
    const fs::path out = dir / "out";
    reference_run(dir, scene, out, "serial");
    const std::string stats = read_text(out / "stats.jsonl");
    const fs::path checkpoint = out / "checkpoints" / "state.0008.dfstate";

    expect_refused(run_cli({"simulate", write_campfire(dir, 1), "-o", out.string(), "--frame-range", "9-10"}),
                   checkpoint, "written with seed");
    Json other = Json::parse(read_text(scene));
    other["fire"]["particles_per_segment"] = 301;
    const fs::path other_file = dir / "other.json";
    std::ofstream(other_file) << other.dump();
    expect_refused(run_cli({"simulate", other_file.string(), "-o", out.string(), "--frame-range", "9-10"}),
                   checkpoint, "written for another scene");
    EXPECT_EQ(read_text(out / "stats.jsonl"), stats) << "a refused run leaves OUT alone";

    std::string bytes = read_text(checkpoint);
    bytes[bytes.size() / 2] ^= 0x01;
    std::ofstream(checkpoint, std::ios::binary) << bytes;
    expect_refused(run_cli({"simulate", scene, "-o", out.string(), "--frame-range", "9-10"}), checkpoint,
                   "checksum mismatch");
    std::ofstream(checkpoint, std::ios::binary) << bytes.substr(0, 100);
    expect_refused(run_cli({"simulate", scene, "-o", out.string(), "--frame-range", "9-10"}), checkpoint,
                   "truncated");
    EXPECT_EQ(read_text(out / "stats.jsonl"), stats);
}

TEST(Resume, AFullFreshRunReplacesTheCheckpointsOfAnEarlierRun)
{
    const TempDir dir;
    const std::string scene = write_campfire(dir);
    const fs::path out = dir / "out";
    ASSERT_EQ(run_cli({"simulate", scene, "-o", out.string(), "--no-render", "--checkpoint-every", "3"}).status, 0);
    ASSERT_TRUE(fs::exists(out / "checkpoints" / "state.0003.dfstate"));
    ASSERT_EQ(run_cli({"simulate", scene, "-o", out.string(), "--no-render", "--checkpoint-every", "8"}).status, 0);
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(out / "checkpoints")) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"state.0008.dfstate", "state.0016.dfstate"}));
}

TEST(Resume, TheSkeletonPassWritesTheFullRunsStatesAndNoFireParticlesOrImages)
{
    const TempDir dir;
    const std::string scene = write_campfire(dir);
    const fs::path full = dir / "full", skeleton = dir / "skeleton";
    ASSERT_EQ(run_cli({"simulate", scene, "-o", full.string(), "--no-render", "--checkpoint-every", "1"}).status, 0);
    const ProgramRun r = run_cli({"simulate", scene, "-o", skeleton.string(), "--skeleton-only", "--particles"});
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_FALSE(fs::exists(skeleton / "frames"));
    EXPECT_FALSE(fs::exists(skeleton / "particles"));
    for (int f = 1; f <= kFrames; ++f) {
        const std::string n = (f < 10 ? "000" : "00") + std::to_string(f);
        const std::string bytes = read_text(skeleton / "skeleton" / ("skeleton." + n + ".dfstate"));
        EXPECT_FALSE(bytes.empty()) << f;
        EXPECT_TRUE(bytes == read_text(full / "checkpoints" / ("state." + n + ".dfstate")))
            << "frame " << f << ": the skeleton is the full run's state";
    }
    const std::vector<std::string> lines = dragonfire::core::complete_stats_lines(read_text(skeleton / "stats.jsonl"));
    ASSERT_EQ(lines.size(), std::size_t(kFrames));
    const std::vector<std::string> full_lines = dragonfire::core::complete_stats_lines(read_text(full / "stats.jsonl"));
    ASSERT_EQ(full_lines.size(), std::size_t(kFrames));
    for (std::size_t i = 0; i < lines.size(); ++i) {
        const Json a = Json::parse(lines[i]), b = Json::parse(full_lines[i]);
        EXPECT_EQ(a["fire_particles"], 0);
        for (const char* key : {"frame", "time", "attached_splines", "separated_splines", "segments", "control_points",
                                "smoke_particles", "separations", "flame_length"})
            EXPECT_EQ(a[key], b[key]) << "frame " << i + 1 << " " << key;
    }
    EXPECT_EQ(run_cli({"simulate", scene, "-o", skeleton.string(), "--skeleton-only", "--frame-range", "1-2"}).status,
              2);
}

TEST(Resume, BadCheckpointEveryValuesAreRefusedWithExit2)
{
    const TempDir dir;
    const std::string scene = write_campfire(dir);
    for (const char* value : {"0", "-1", "x", "1.5", "100001"}) {
        const ProgramRun r = run_cli({"simulate", scene, "-o", (dir / "out").string(), "--checkpoint-every", value});
        EXPECT_EQ(r.status, 2) << value << "\n" << describe(r);
        EXPECT_NE(r.err.find("--checkpoint-every"), std::string::npos) << describe(r);
        EXPECT_FALSE(fs::exists(dir / "out")) << value;
    }
}

}  // namespace
