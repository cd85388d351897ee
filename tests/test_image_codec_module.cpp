// The command's image codec module (cli/image_codec_loader.cpp): OpenImageIO
// loads with the first image, not at the start of every run, and a missing,
// damaged or foreign module is one clear line with no frame written.
#include "tests/run_program.h"
#include "tests/temp_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using dragonfire::testing::run_program;
using dragonfire::testing::TempDir;

const std::string kScene = std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json";

// The command's stderr with the dynamic loader's list of the files it opened.
std::string loaded_files(const std::vector<std::string>& args)
{
    std::vector<std::string> all{"LD_DEBUG=files", DRAGONFIRE_CLI};
    all.insert(all.end(), args.begin(), args.end());
    return run_program("/usr/bin/env", all).err;
}

TEST(ImageCodecModule, OpenImageIOLoadsWithTheFirstImageOnly)
{
#ifdef DRAGONFIRE_SHARED_LIBRARY
    GTEST_SKIP() << "a shared libdragonfire links OpenImageIO itself";
#endif
    const TempDir dir;
    const std::string validate = loaded_files({"validate", kScene});
    EXPECT_EQ(validate.find("libOpenImageIO"), std::string::npos) << validate.substr(0, 2000);
    const std::string skeleton =
        loaded_files({"simulate", kScene, "-o", (dir / "skeleton").string(), "--frames", "2", "--skeleton-only", "-q"});
    EXPECT_EQ(skeleton.find("libOpenImageIO"), std::string::npos);
    const std::string frames = loaded_files({"simulate", kScene, "-o", (dir / "frames").string(), "--frames", "1", "-q"});
    EXPECT_NE(frames.find("dragonfire_image_codec.so"), std::string::npos);
    EXPECT_NE(frames.find("libOpenImageIO"), std::string::npos);
    EXPECT_TRUE(fs::exists(dir / "frames" / "frames" / "frame.0001.png"));
}

TEST(ImageCodecModule, AMissingModuleIsOneLineAndNoFrame)
{
    const TempDir dir;
    const fs::path alone = dir / "dragonfire";  // the command without the module beside it
    fs::copy_file(DRAGONFIRE_CLI, alone);
    const auto run = run_program(alone.string(), {"simulate", kScene, "-o", (dir / "out").string(), "--frames", "1", "-q"});
    EXPECT_EQ(run.status, 1) << run.err;
    EXPECT_NE(run.err.find("the image codec module dragonfire_image_codec.so is missing"), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << run.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "frames" / "frame.0001.png"));
    // What needs no image still runs.
    EXPECT_EQ(run_program(alone.string(), {"validate", kScene}).status, 0);
}

// The command beside a module file that is not the codec: what it does
// with it, in one line, and no frame.
dragonfire::testing::ProgramRun run_beside_module(const TempDir& dir, const fs::path& module)
{
    const fs::path alone = dir / "dragonfire";
    fs::copy_file(DRAGONFIRE_CLI, alone);
    fs::copy_file(module, dir / "dragonfire_image_codec.so");
    return run_program(alone.string(), {"simulate", kScene, "-o", (dir / "out").string(), "--frames", "1", "-q"});
}

TEST(ImageCodecModule, ADamagedModuleIsOneLineNamingItAndNoFrame)
{
    const TempDir dir;
    const fs::path junk = dir / "junk";
    std::ofstream(junk) << "not a shared object\n";
    const auto run = run_beside_module(dir, junk);
    EXPECT_EQ(run.status, 1) << run.err;
    EXPECT_NE(run.err.find("cannot load " + (dir / "dragonfire_image_codec.so").string()), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << run.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "frames" / "frame.0001.png"));
}

TEST(ImageCodecModule, ALibraryThatIsNotTheCodecIsRefusedNamingIt)
{
    // Any shared library without the codec's entry point: zlib's is on every
    // machine that has OpenImageIO.
    fs::path library;
    for (const char* candidate : {"/lib/x86_64-linux-gnu/libz.so.1", "/usr/lib/x86_64-linux-gnu/libz.so.1",
                                  "/lib/aarch64-linux-gnu/libz.so.1", "/usr/lib/aarch64-linux-gnu/libz.so.1",
                                  "/usr/lib64/libz.so.1", "/usr/lib/libz.so.1"}) {
        if (fs::exists(candidate)) {
            library = candidate;
            break;
        }
    }
    if (library.empty()) GTEST_SKIP() << "no libz.so.1 in the usual library folders";
    const TempDir dir;
    const auto run = run_beside_module(dir, library);
    EXPECT_EQ(run.status, 1) << run.err;
    EXPECT_NE(run.err.find("is not the image codec of dragonfire"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("reinstall dragonfire"), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << run.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "frames" / "frame.0001.png"));
}

}  // namespace
