// dragonfire render SCENE --skeleton DIR (issue 10 item 3, docs/cli.md): any
// frames made from the skeleton cache of `simulate --skeleton-only` are byte
// for byte those of a full run (stats.jsonl without its timings); a cache
// that lacks a frame, or belongs to another seed, is refused with exit 2
// before OUT is touched.
#include "backends/registry.h"
#include "core/io/stats_writer.h"

#include "tests/run_program.h"
#include "tests/small_campfire.h"
#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using dragonfire::testing::ProgramRun;
using dragonfire::testing::run_cli;
using dragonfire::testing::TempDir;

constexpr int kFrames = 14;

// The small campfire, kFrames long, with an EXR beside each PNG.
std::string write_campfire(const TempDir& dir)
{
    dragonfire::testing::SmallCampfire campfire;
    campfire.frames = kFrames;
    campfire.width = 120;
    campfire.height = 90;
    campfire.exr = true;
    return dragonfire::testing::write_small_campfire(dir, campfire);
}

std::string describe(const ProgramRun& r)
{
    return "exit " + std::to_string(r.status) + "\n--- stdout:\n" + r.out + "--- stderr:\n" + r.err;
}

std::vector<std::string> stats_without_timings(const fs::path& out)
{
    std::vector<std::string> lines;
    for (const std::string& line : dragonfire::core::complete_stats_lines(read_text(out / "stats.jsonl"))) {
        Json json = Json::parse(line);
        json.erase("timings_ms");
        lines.push_back(json.dump());
    }
    return lines;
}

std::vector<std::string> files_under(const fs::path& root)
{
    std::vector<std::string> names;
    for (const auto& entry : fs::recursive_directory_iterator(root))
        if (entry.is_regular_file()) names.push_back(fs::relative(entry.path(), root).string());
    std::sort(names.begin(), names.end());
    return names;
}

class SkeletonRender : public ::testing::Test {
protected:
    void SetUp() override
    {
        scene_ = write_campfire(dir_);
        const ProgramRun r = run_cli({"simulate", scene_, "-o", cache().string(), "--skeleton-only", "--quiet"});
        ASSERT_EQ(r.status, 0) << describe(r);
    }
    fs::path cache() const { return dir_ / "cache"; }

    TempDir dir_;
    std::string scene_;
};

TEST_F(SkeletonRender, FramesOfARangeAreThoseOfAFullRunByteForByte)
{
    const fs::path full = dir_ / "full", rendered = dir_ / "rendered";
    ASSERT_EQ(run_cli({"simulate", scene_, "-o", full.string(), "--particles", "--frame-range", "3-14x4",
                       "--quiet"}).status, 0);
    // The render on another backend than the full run where one is built: the bits are every backend's.
    const std::vector<std::string> built = dragonfire::core::available_backends();
    const bool openmp = std::find(built.begin(), built.end(), "openmp") != built.end();
    const ProgramRun r = run_cli({"render", scene_, "--skeleton", cache().string(), "--frame-range", "3-14x4", "-o",
                                  rendered.string(), "--particles", "--backend", openmp ? "openmp" : "serial",
                                  "--threads", "2"});
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_NE(r.out.find("3 frames written to"), std::string::npos) << describe(r);
    const std::vector<std::string> names = files_under(full);
    EXPECT_EQ(files_under(rendered), names);
    EXPECT_EQ(std::count_if(names.begin(), names.end(), [](const std::string& n) { return n.ends_with(".exr"); }), 3);
    for (const std::string& name : names) {
        if (name == "stats.jsonl") continue;
        EXPECT_TRUE(read_text(rendered / name) == read_text(full / name)) << name << " differs from the full run's";
    }
    EXPECT_EQ(stats_without_timings(rendered), stats_without_timings(full));
}

TEST_F(SkeletonRender, EveryFrameByDefaultAndTheSkeletonFolderItselfIsTaken)
{
    const fs::path full = dir_ / "full", rendered = dir_ / "rendered";
    ASSERT_EQ(run_cli({"simulate", scene_, "-o", full.string(), "--quiet"}).status, 0);
    const ProgramRun r =
        run_cli({"render", scene_, "--skeleton", (cache() / "skeleton").string(), "-o", rendered.string(), "-q"});
    ASSERT_EQ(r.status, 0) << describe(r);
    for (int f = 1; f <= kFrames; ++f) {
        const std::string name = "frames/frame." + std::string(f < 10 ? "000" : "00") + std::to_string(f) + ".png";
        EXPECT_TRUE(read_text(rendered / name) == read_text(full / name)) << name;
    }
}

TEST_F(SkeletonRender, AMissingFrameOrAnotherSeedIsRefusedBeforeOutIsTouched)
{
    const fs::path out = dir_ / "out";
    ProgramRun r = run_cli({"render", scene_, "--skeleton", cache().string(), "--frame-range", "10-15", "-o",
                            out.string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_NE(r.err.find("--skeleton"), std::string::npos) << describe(r);
    EXPECT_NE(r.err.find("no skeleton of frame 15"), std::string::npos) << describe(r);
    r = run_cli({"render", scene_, "--skeleton", cache().string(), "--seed", "99", "-o", out.string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_NE(r.err.find("seed"), std::string::npos) << describe(r);
    r = run_cli({"render", scene_, "--skeleton", (dir_ / "nowhere").string(), "-o", out.string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    r = run_cli({"render", scene_, "-o", out.string()});
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_NE(r.err.find("--skeleton DIR is required"), std::string::npos) << describe(r);
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace
