// --frame-range A-B[xSTEP] (issue 10, item 1): parsing, and a ranged run's
// files are byte for byte those of a full run's same frames.
#include "cli/exit_status.h"
#include "cli/frame_range.h"

#include "tests/run_program.h"
#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using dragonfire::cli::FrameRange;
using dragonfire::cli::InvalidInput;
using dragonfire::cli::parse_frame_range;
using dragonfire::testing::run_cli;
using dragonfire::testing::TempDir;

TEST(FrameRange, ParsesTheHoudiniForms)
{
    const FrameRange every = parse_frame_range("1-48");
    EXPECT_EQ(every.first, 1);
    EXPECT_EQ(every.last, 48);
    EXPECT_EQ(every.step, 1);
    EXPECT_EQ(every.count(), 48);
    const FrameRange stepped = parse_frame_range("10-40x3");
    EXPECT_EQ(stepped.count(), 11);  // 10, 13, ..., 40
    EXPECT_TRUE(stepped.contains(10));
    EXPECT_TRUE(stepped.contains(40));
    EXPECT_FALSE(stepped.contains(11));
    EXPECT_FALSE(stepped.contains(43));
    const FrameRange one = parse_frame_range("0007");
    EXPECT_EQ(one.first, 7);
    EXPECT_EQ(one.last, 7);
    EXPECT_EQ(one.count(), 1);
    EXPECT_EQ(parse_frame_range("5-5x9").count(), 1);
    EXPECT_EQ(parse_frame_range("1-100000").last, 100000);
}

TEST(FrameRange, BadRangesNameTheOptionAndTheForm)
{
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"0-3", "out of range"},      {"5-2", "ends before it starts"}, {"abc", "is not a frame range"},
        {"3-", "is not a frame range"}, {"-4", "is not a frame range"}, {"1-5x0", "out of range"},
        {"1-100001", "out of range"}, {"", "an empty value"},          {"1-5x2x1", "is not a frame range"},
        {"+3", "is not a frame range"}, {"1 - 5", "is not a frame range"},
        {"99999999999999999999", "out of range"}};
    for (const auto& [text, why] : cases) {
        try {
            parse_frame_range(text);
            ADD_FAILURE() << "accepted " << text;
        } catch (const InvalidInput& e) {
            const std::string message = e.what();
            EXPECT_EQ(message.rfind("--frame-range: ", 0), 0u) << message;
            EXPECT_NE(message.find(why), std::string::npos) << message;
            EXPECT_NE(message.find("(expected A-B[xSTEP]"), std::string::npos) << message;
        }
    }
}

std::string bytes_of(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(FrameRangeCli, WritesOnlyItsFramesAndEachAsAFullRunDoes)
{
    const TempDir dir;
    const std::string scene = std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/candle.json";
    const auto full = run_cli({"simulate", scene, "-o", (dir / "full").string(), "--frames", "7", "--particles", "-q",
                               "--backend", "serial"});
    ASSERT_EQ(full.status, 0) << full.err;
    const auto part = run_cli({"simulate", scene, "-o", (dir / "part").string(), "--frame-range", "3-7x2",
                               "--particles", "-q", "--backend", "serial"});
    ASSERT_EQ(part.status, 0) << part.err;
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir / "part" / "frames")) names.push_back(entry.path().filename());
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"frame.0003.png", "frame.0005.png", "frame.0007.png"}));
    for (const char* n : {"0003", "0005", "0007"}) {
        const std::string png = std::string("frames/frame.") + n + ".png";
        const std::string ply = std::string("particles/particles.") + n + ".ply";
        EXPECT_EQ(bytes_of(dir / "part" / png), bytes_of(dir / "full" / png)) << png;
        EXPECT_EQ(bytes_of(dir / "part" / ply), bytes_of(dir / "full" / ply)) << ply;
    }
    const std::vector<std::string> stats = lines_of(read_text(dir / "part" / "stats.jsonl"));
    ASSERT_EQ(stats.size(), 3u);
    EXPECT_NE(stats[0].find("\"frame\":3"), std::string::npos) << stats[0];
}

TEST(FrameRangeCli, BadRangeOrBothFrameOptionsExitTwoAndWriteNothing)
{
    const TempDir dir;
    const std::string scene = std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/candle.json";
    for (const std::vector<std::string>& extra :
         {std::vector<std::string>{"--frame-range", "9-3"}, std::vector<std::string>{"--frame-range", "1-3", "--frames", "3"}}) {
        std::vector<std::string> args{"simulate", scene, "-o", (dir / "out").string()};
        args.insert(args.end(), extra.begin(), extra.end());
        const auto r = run_cli(args);
        EXPECT_EQ(r.status, 2) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find("--frame-range"), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(dir / "out"));
    }
}

}  // namespace
