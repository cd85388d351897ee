// The documentation's examples, run: the commands under README.md's "Using
// it", every `$ dragonfire ...` example in docs/cli.md with the output shown
// under it, every `dragonfire simulate scenes/...` shown in docs/, and every
// shipped scene. The commands and outputs are read from
// the documents, so a document that drifts from the program fails here.
#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <gtest/gtest.h>

#include "backends/registry.h"
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using dragonfire::testing::TempDir;

const fs::path kSource = DRAGONFIRE_SOURCE_DIR;

std::vector<std::string> words_of(const std::string& text)
{
    std::vector<std::string> words;
    std::istringstream in(text);
    for (std::string word; in >> word;) words.push_back(word);
    return words;
}

struct CliResult {
    int status = -1;  // exit status, or 128 + signal when killed
    std::string out;
    std::string err;
};

std::string describe(const std::vector<std::string>& args, const CliResult& r)
{
    std::string command = "dragonfire";
    for (const std::string& a : args) command += " " + a;
    return command + "\nexit " + std::to_string(r.status) + "\n--- stdout:\n" + r.out + "--- stderr:\n" + r.err;
}

// Runs the binary in `cwd` (the documents' paths are relative to the source
// tree), capturing stdout and stderr in `capture`.
CliResult run_cli(const std::vector<std::string>& args, const fs::path& cwd, const fs::path& capture)
{
    std::vector<std::string> argv_text{DRAGONFIRE_CLI};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);

    const fs::path out = capture / "cli.stdout", err = capture / "cli.stderr";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
    CliResult result;
    pid_t pid = -1;
    const int error = posix_spawn(&pid, DRAGONFIRE_CLI, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    int wait_status = 0;
    if (error != 0 || ::waitpid(pid, &wait_status, 0) != pid) return result;
    result.status = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
    result.out = read_text(out);
    result.err = read_text(err);
    return result;
}

// The fenced code blocks of a Markdown text, in order; with `section`, only
// those under the heading line `section` (up to the next heading of any level).
std::vector<std::vector<std::string>> code_blocks(const std::string& markdown, const std::string& section = "")
{
    std::vector<std::vector<std::string>> blocks;
    std::string heading;
    bool in_block = false, wanted = false;
    for (const std::string& line : lines_of(markdown)) {
        if (line.starts_with("```")) {
            in_block = !in_block;
            wanted = in_block && (section.empty() || heading == section);
            if (wanted) blocks.emplace_back();
        } else if (in_block) {
            if (wanted) blocks.back().push_back(line);
        } else if (line.starts_with("#")) {
            heading = line;
        }
    }
    return blocks;
}

// A command of a document, as run: the program's words after "dragonfire",
// without a trailing "# comment"; -o OUT goes into `out_root`, and a short
// --frames keeps each run a few seconds long.
struct DocCommand {
    std::vector<std::string> args;
    fs::path out;  // the -o folder, empty when there is none
};

DocCommand doc_command(const std::string& line, const fs::path& out_root, int frames)
{
    std::string text = line.substr(0, line.find(" #"));
    std::vector<std::string> words = words_of(text);
    DocCommand command;
    for (std::size_t i = 1; i < words.size(); ++i) {
        if ((words[i] == "-o" || words[i] == "--output") && i + 1 < words.size()) {
            command.out = out_root / words[i + 1];
            command.args.insert(command.args.end(), {words[i], command.out.string()});
            ++i;
        } else {
            command.args.push_back(words[i]);
        }
    }
    if (!command.args.empty() && command.args[0] == "simulate")
        command.args.insert(command.args.end(), {"--frames", std::to_string(frames)});
    return command;
}

bool has(const std::vector<std::string>& args, const std::string& flag)
{
    return std::find(args.begin(), args.end(), flag) != args.end();
}

// What simulate promises in OUT for `frames` frames: stats.jsonl with one
// object per frame (numbered from 1, finite numbers), a PNG per frame unless
// --no-render or --skeleton-only, and a PLY per frame with --particles.
void expect_outputs(const fs::path& out, int frames, const std::vector<std::string>& args, const std::string& context)
{
    // The skeleton pass writes neither (docs/checkpoints.md "Skeleton cache").
    const bool skeleton = has(args, "--skeleton-only");
    const bool particles = has(args, "--particles") && !skeleton, images = !has(args, "--no-render") && !skeleton;
    const std::vector<std::string> stats = lines_of(read_text(out / "stats.jsonl"));
    ASSERT_EQ(stats.size(), static_cast<std::size_t>(frames)) << context;
    for (int f = 1; f <= frames; ++f) {
        const Json line = Json::parse(stats[static_cast<std::size_t>(f - 1)], nullptr, false);
        ASSERT_TRUE(line.is_object()) << context << ": stats line " << f << " is not JSON";
        EXPECT_EQ(line.value("frame", 0), f) << context;
        for (const char* key : {"time", "flame_length"})
            EXPECT_TRUE(line.contains(key) && line[key].is_number() && std::isfinite(line[key].get<double>()))
                << context << ": frame " << f << " " << key;
        char number[16];
        std::snprintf(number, sizeof number, "%04d", f);
        if (images) {
            const fs::path png = out / "frames" / ("frame." + std::string(number) + ".png");
            EXPECT_TRUE(fs::is_regular_file(png) && fs::file_size(png) > 0) << context << ": " << png;
        }
        if (particles) {
            EXPECT_TRUE(fs::exists(out / "particles" / ("particles." + std::string(number) + ".ply"))) << context;
        }
    }
}

bool names_missing_backend(const std::vector<std::string>& args)
{
    const std::vector<std::string> built = dragonfire::core::available_backends();
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
        if (args[i] == "--backend" && args[i + 1] != "auto" &&
            std::find(built.begin(), built.end(), args[i + 1]) == built.end()) {
            return true;
        }
    }
    return false;
}

TEST(DocsExamples, ReadmeUsingItCommandsRun)
{
    TempDir dir;
    const std::vector<std::vector<std::string>> blocks = code_blocks(read_text(kSource / "README.md"), "## Using it");
    ASSERT_FALSE(blocks.empty()) << "README.md has no code block under \"## Using it\"";
    int commands = 0;
    for (const std::string& line : blocks.front()) {
        if (!line.starts_with("dragonfire ")) continue;
        ++commands;
        constexpr int kFrames = 2;
        const DocCommand command = doc_command(line, dir.path(), kFrames);
        // A build without a backend rightly refuses a command that names it.
        if (names_missing_backend(command.args)) continue;
        const CliResult r = run_cli(command.args, kSource, dir.path());
        ASSERT_EQ(r.status, 0) << "README.md: " << describe(command.args, r);
        if (command.args[0] == "simulate") {
            expect_outputs(command.out, kFrames, command.args, line);
        } else {
            EXPECT_FALSE(r.out.empty()) << "README.md: " << describe(command.args, r);
        }
    }
    EXPECT_GE(commands, 3) << "README.md's \"Using it\" block lost its dragonfire commands";
}

// docs/cli.md shows examples as "$ dragonfire ..." followed by what it prints
// (stdout, then stderr); each must print exactly that.
TEST(DocsExamples, CliDocShownOutputsMatch)
{
    TempDir dir;
    int examples = 0;
    for (const std::vector<std::string>& block : code_blocks(read_text(kSource / "docs" / "cli.md"))) {
        for (std::size_t i = 0; i < block.size(); ++i) {
            if (!block[i].starts_with("$ dragonfire ")) continue;
            std::vector<std::string> expected;
            for (std::size_t k = i + 1; k < block.size() && !block[k].starts_with("$ "); ++k) expected.push_back(block[k]);
            ++examples;
            const DocCommand command = doc_command(block[i].substr(2), dir.path(), 2);
            const CliResult r = run_cli(command.args, kSource, dir.path());
            std::vector<std::string> printed = lines_of(r.out);
            for (const std::string& l : lines_of(r.err)) printed.push_back(l);
            EXPECT_EQ(printed, expected) << "docs/cli.md: " << describe(command.args, r);
            const bool shows_error = std::any_of(expected.begin(), expected.end(), [](const std::string& l) {
                return l.starts_with("dragonfire: error:");
            });
            EXPECT_EQ(r.status != 0, shows_error) << "docs/cli.md: " << describe(command.args, r);
        }
    }
    EXPECT_GE(examples, 1) << "docs/cli.md shows no \"$ dragonfire ...\" example";
}

// Every `dragonfire simulate scenes/...` command shown in docs/*.md runs and
// writes what it promises (the synopsis lines, with placeholders, do not
// name a shipped scene and are not run).
TEST(DocsExamples, SimulateCommandsInDocsRun)
{
    TempDir dir;
    int commands = 0;
    for (const fs::directory_entry& doc : fs::directory_iterator(kSource / "docs")) {
        if (doc.path().extension() != ".md") continue;
        for (const std::vector<std::string>& block : code_blocks(read_text(doc.path()))) {
            for (std::string line : block) {
                if (line.starts_with("$ ")) line.erase(0, 2);
                if (!line.starts_with("dragonfire simulate scenes/")) continue;
                ++commands;
                constexpr int kFrames = 2;
                const DocCommand command = doc_command(line, dir.path(), kFrames);
                const CliResult r = run_cli(command.args, kSource, dir.path());
                ASSERT_EQ(r.status, 0) << doc.path().filename() << ": " << describe(command.args, r);
                ASSERT_FALSE(command.out.empty()) << doc.path().filename() << ": " << line;
                expect_outputs(command.out, kFrames, command.args, line);
            }
        }
    }
    EXPECT_GE(commands, 1) << "docs/ shows no `dragonfire simulate scenes/...` command";
}

// Each shipped scene claims a thesis behaviour; every one must at least run
// and write what the docs promise. Found by listing scenes/, so a new scene
// is covered without editing this test.
TEST(DocsExamples, EveryShippedSceneSimulates)
{
    TempDir dir;
    std::vector<fs::path> scenes;
    for (const fs::directory_entry& e : fs::directory_iterator(kSource / "scenes"))
        if (e.path().extension() == ".json") scenes.push_back(e.path());
    std::sort(scenes.begin(), scenes.end());
    ASSERT_GE(scenes.size(), 9u) << "scenes/ lost its shipped scenes";
    constexpr int kFrames = 3;
    for (const fs::path& scene : scenes) {
        const fs::path out = dir / scene.stem().string();
        const std::vector<std::string> args{"simulate", scene.string(), "-o", out.string(), "--frames",
                                            std::to_string(kFrames), "--particles", "--quiet"};
        const CliResult r = run_cli(args, dir.path(), dir.path());
        ASSERT_EQ(r.status, 0) << describe(args, r);
        EXPECT_EQ(r.err, "") << describe(args, r);
        expect_outputs(out, kFrames, args, scene.filename().string());
        // By the last frame every scene has a flame: fire particles around a spline.
        const std::vector<std::string> stats = lines_of(read_text(out / "stats.jsonl"));
        if (stats.empty()) continue;
        const Json last = Json::parse(stats.back(), nullptr, false);
        EXPECT_GT(last.value("fire_particles", 0), 0) << scene.filename() << ": " << stats.back();
        EXPECT_GT(last.value("flame_length", 0.0), 0.0) << scene.filename() << ": " << stats.back();
    }
}

}  // namespace
