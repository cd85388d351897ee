// Outputs that are safe, durable and consistent (issue 6): temporaries that a
// planted symlink cannot redirect, stale temporaries cleared, stats.jsonl
// appended one whole line per frame and consistent with the files after any
// failure, frame numbers padded independently of the run's length,
// byte-identical reruns, exit statuses on signals, out of memory and a full
// disk.
#include "core/io/output_layout.h"
#include "core/io/atomic_file.h"
#include "core/model/fire_particles.h"
#include "core/render/image.h"
#include "core/io/image_io.h"
#include "core/io/ply_writer.h"
#include "core/io/stats_writer.h"

#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <gtest/gtest.h>

#include "tests/sanitized.h"
#include <nlohmann/json.hpp>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using dragonfire::testing::TempDir;

// Helpers ----------------------------------------------------------------------

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file, std::ios::binary) << text; }

std::vector<std::string> sorted_names(const fs::path& folder)
{
    std::vector<std::string> names;
    if (!fs::exists(folder)) return names;
    for (const auto& entry : fs::directory_iterator(folder)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

// Every temporary (or other hidden file) anywhere under folder.
std::vector<std::string> hidden_files(const fs::path& folder)
{
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(folder)) {
        if (entry.path().filename().string().front() == '.') found.push_back(entry.path().string());
    }
    return found;
}

bool is_link(const fs::path& file) { return fs::is_symlink(fs::symlink_status(file)); }

// stats.jsonl read by the documented rule: a torn last line is absent.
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

struct Limits {
    std::optional<rlim_t> file_size;  // RLIMIT_FSIZE, bytes
    std::optional<rlim_t> data;       // RLIMIT_DATA, bytes (heap and private mappings)
};

// Starts the binary with stdout and stderr in files in `capture`, under
// limits. Between fork and exec only async-signal-safe calls.
pid_t start_cli(const std::vector<std::string>& args, const fs::path& capture, const Limits& limits = {})
{
    std::vector<std::string> text{DRAGONFIRE_CLI};
    text.insert(text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : text) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string out = (capture / "cli.stdout").string();
    const std::string err = (capture / "cli.stderr").string();

    const pid_t pid = ::fork();
    if (pid != 0) return pid;
    const int in_fd = ::open("/dev/null", O_RDONLY);
    const int out_fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err_fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in_fd < 0 || out_fd < 0 || err_fd < 0) ::_exit(126);
    ::dup2(in_fd, STDIN_FILENO);
    ::dup2(out_fd, STDOUT_FILENO);
    ::dup2(err_fd, STDERR_FILENO);
    if (limits.file_size) {
        // As `ulimit -f` in a shell that ignores SIGXFSZ: writes fail with EFBIG.
        ::signal(SIGXFSZ, SIG_IGN);
        const rlimit limit{*limits.file_size, *limits.file_size};
        if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(126);
    }
    if (limits.data) {
        const rlimit limit{*limits.data, *limits.data};
        if (::setrlimit(RLIMIT_DATA, &limit) != 0) ::_exit(126);
    }
    ::execv(DRAGONFIRE_CLI, argv.data());
    ::_exit(127);
}

struct CliResult {
    int status = -1;  // exit status, or 128 + signal when killed
    std::string out;
    std::string err;
};

CliResult finish_cli(pid_t pid, const fs::path& capture)
{
    CliResult result;
    int wait_status = 0;
    if (pid <= 0 || ::waitpid(pid, &wait_status, 0) != pid) return result;
    result.status = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
    result.out = read_text(capture / "cli.stdout");
    result.err = read_text(capture / "cli.stderr");
    return result;
}

// Captures live in their own folder so they never appear inside OUT.
class Capture {
public:
    Capture(const TempDir& dir) : path_(dir / "capture") { fs::create_directories(path_); }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

CliResult run_cli(const TempDir& dir, const std::vector<std::string>& args, const Limits& limits = {})
{
    const Capture capture(dir);
    return finish_cli(start_cli(args, capture.path(), limits), capture.path());
}

std::string describe(const CliResult& r)
{
    return "exit " + std::to_string(r.status) + "\n--- stdout:\n" + r.out + "--- stderr:\n" + r.err;
}

// Every stderr line is one message starting "dragonfire: ", none empty.
void expect_prefixed_lines(const CliResult& r)
{
    for (const std::string& line : lines_of(r.err)) {
        EXPECT_EQ(line.rfind("dragonfire: ", 0), 0u) << "line: '" << line << "'\n" << describe(r);
    }
}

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

std::string write_scene(const TempDir& dir, const Json& scene)
{
    const fs::path file = dir / "scene.json";
    write_text(file, scene.dump(2));
    return file.string();
}

// Polls until stats.jsonl in out holds at least `lines` complete lines.
bool wait_for_stats_lines(const fs::path& out, std::size_t lines, std::chrono::seconds timeout)
{
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        if (dragonfire::core::complete_stats_lines(read_text(out / "stats.jsonl")).size() >= lines) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
}

// Returns once the wall clock has moved to its next second, so two writes
// around this call would differ in any time stamp they carried.
void wait_for_next_second()
{
    const std::time_t start = std::time(nullptr);
    while (std::time(nullptr) == start) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

dragonfire::core::Image sample_image()
{
    dragonfire::core::Image image;
    image.resize(8, 4);
    for (std::size_t i = 0; i < image.rgba.size(); ++i) image.rgba[i] = static_cast<float>(i % 7) / 7.0f;
    return image;
}

dragonfire::core::FireParticles sample_particles(std::size_t n)
{
    dragonfire::core::FireParticles particles;
    for (std::size_t i = 0; i < n; ++i) {
        const float v = static_cast<float>(i);
        particles.x.push_back(v);
        particles.y.push_back(v * 2.0f);
        particles.z.push_back(-v);
        particles.temperature.push_back(1000.0f + v);
        particles.age.push_back(v / 10.0f);
    }
    return particles;
}

// Temporary files --------------------------------------------------------------

TEST(OutputSafetyTemporaries, NamesAreUnpredictableRecognisableAndKeepTheExtension)
{
    const TempDir dir;
    const fs::path target = dir / "frame.0001.png";
    std::set<std::string> names;
    {
        dragonfire::core::AtomicFile a(target);
        dragonfire::core::AtomicFile b(target);
        for (const dragonfire::core::AtomicFile* file : {&a, &b}) {
            const std::string name = file->temporary().filename().string();
            EXPECT_EQ(name.rfind(".frame.0001.tmp-", 0), 0u) << name;
            EXPECT_EQ(name.substr(name.size() - 4), ".png") << name;
            EXPECT_TRUE(dragonfire::core::is_temporary_name(name)) << name;
            EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(file->temporary()))) << name;
            names.insert(name);
        }
    }
    EXPECT_EQ(names.size(), 2u) << "two temporaries for one target get different names";
    EXPECT_EQ(dir.entries(), 0u) << "uncommitted temporaries are removed";
}

TEST(OutputSafetyTemporaries, RecognisesOnlyOurTemporaryNames)
{
    for (const char* ours : {".frame.0001.tmp-AbCdEfGhIj12.png", ".stats.tmp-000000000000.jsonl",
                             ".particles.0003.tmp4242_7.ply", ".stats.tmp1_0.jsonl"}) {
        EXPECT_TRUE(dragonfire::core::is_temporary_name(ours)) << ours;
    }
    for (const char* other : {"frame.0001.png", ".hidden", "frame.0001.tmp-AbCdEfGhIj12.png",
                              ".frame.0001.tmp-short.png", ".frame.0001.tmp-AbCdEfGhIj1!.png", ".tmp-AbCdEfGhIj12",
                              ".frame.tmpx_1.png", "notes.txt"}) {
        EXPECT_FALSE(dragonfire::core::is_temporary_name(other)) << other;
    }
}

// Each writer, aimed at a target in a folder an attacker can write to.
struct Writer {
    std::string name;
    std::string target;  // file name
    std::function<void(const fs::path&)> write;
};

std::vector<Writer> writers()
{
    return {
        {"bytes", "stats.jsonl", [](const fs::path& f) { dragonfire::core::write_file_atomically(f, "line\n"); }},
        {"png", "frame.0001.png", [](const fs::path& f) { dragonfire::core::write_png(sample_image(), f); }},
        {"exr", "frame.0001.exr", [](const fs::path& f) { dragonfire::core::write_exr(sample_image(), f); }},
        {"ply", "particles.0001.ply",
         [](const fs::path& f) { dragonfire::core::write_ply(sample_particles(10), 1, f); }},
        {"stats_log", "stats.jsonl",
         [](const fs::path& f) {
             dragonfire::core::StatsLog log(f);
             log.append("{\"frame\":1}");
         }},
    };
}

TEST(OutputSafetyTemporaries, PlantedSymlinksAtPredictableNamesAndAtTheTargetAreNeverFollowed)
{
    for (const Writer& writer : writers()) {
        SCOPED_TRACE(writer.name);
        const TempDir dir;
        const fs::path shared = dir / "shared";
        const fs::path elsewhere = dir / "elsewhere";
        fs::create_directories(shared);
        fs::create_directories(elsewhere);
        const fs::path victim = elsewhere / "victim";
        const fs::path victim_of_target = elsewhere / "victim_of_target";
        write_text(victim, "precious");
        write_text(victim_of_target, "precious too");

        // The names the old scheme used, ".<stem>.tmp<pid>_<n><ext>", with n
        // counted from 0 in each process (ctest runs each test in its own).
        const fs::path target = shared / writer.target;
        const std::string stem = target.stem().string();
        const std::string extension = target.extension().string();
        for (int n = 0; n < 100; ++n) {
            fs::create_symlink(victim,
                               shared / ("." + stem + ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(n) +
                                         extension));
        }
        fs::create_symlink(victim_of_target, target);

        writer.write(target);

        EXPECT_EQ(read_text(victim), "precious");
        EXPECT_EQ(read_text(victim_of_target), "precious too");
        EXPECT_FALSE(is_link(target)) << "the target's symlink is replaced, not followed";
        EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(target)));
        EXPECT_GT(fs::file_size(target), 0u);
        EXPECT_EQ(sorted_names(shared).size(), 101u) << "the planted names are left alone; no temporary remains";
    }
}

TEST(OutputSafetyTemporaries, RegularFileAtATemporaryNameIsNeverOpened)
{
    // O_EXCL: even a name collision with an existing file cannot clobber it.
    const TempDir dir;
    const fs::path target = dir / "frame.0001.png";
    dragonfire::core::write_png(sample_image(), target);
    const std::string first = read_text(target);
    // Hard link the result under many plausible temporary names: none may change.
    for (int n = 0; n < 50; ++n) {
        fs::create_hard_link(target, dir / (".frame.0001.tmp" + std::to_string(::getpid()) + "_" + std::to_string(n) +
                                            ".png"));
    }
    dragonfire::core::Image other = sample_image();
    std::fill(other.rgba.begin(), other.rgba.end(), 1.0f);
    dragonfire::core::write_png(other, target);
    EXPECT_NE(read_text(target), first);
    EXPECT_EQ(read_text(dir / (".frame.0001.tmp" + std::to_string(::getpid()) + "_0.png")), first);
}

TEST(OutputSafetyTemporaries, StaleCleanupRemovesOnlyOurRegularTemporaryFiles)
{
    const TempDir dir;
    const fs::path victim = dir / "victim";
    write_text(victim, "precious");
    const fs::path folder = dir / "frames";
    fs::create_directories(folder);
    for (const char* ours : {".frame.0001.tmp-AbCdEfGhIj12.png", ".frame.0002.tmp4242_7.png"}) {
        write_text(folder / ours, "partial");
    }
    const std::vector<std::string> kept{".frame.0001.tmp-short.png", ".frame.0003.tmp-ZZZZZZZZZZZZ.png",
                                        ".frame.0004.tmp1_1.png", ".hidden", "frame.0001.png", "notes.txt"};
    write_text(folder / ".frame.0001.tmp-short.png", "x");
    fs::create_symlink(victim, folder / ".frame.0003.tmp-ZZZZZZZZZZZZ.png");  // a symlink is never ours
    fs::create_directories(folder / ".frame.0004.tmp1_1.png");               // nor is a folder
    write_text(folder / ".hidden", "x");
    write_text(folder / "frame.0001.png", "x");
    write_text(folder / "notes.txt", "x");

    EXPECT_EQ(dragonfire::core::remove_stale_temporaries(folder), 2u);
    EXPECT_EQ(sorted_names(folder), kept);
    EXPECT_EQ(read_text(victim), "precious");
    EXPECT_EQ(dragonfire::core::remove_stale_temporaries(dir / "missing"), 0u);
}

// Determinism of the encoders ---------------------------------------------------

TEST(OutputSafetyDeterminism, ExrCarriesNoTimeStampAndIsIdenticalAcrossSeconds)
{
    const TempDir dir;
    dragonfire::core::write_exr(sample_image(), dir / "a.exr");
    wait_for_next_second();
    dragonfire::core::write_exr(sample_image(), dir / "b.exr");
    const std::string a = read_text(dir / "a.exr");
    EXPECT_EQ(a, read_text(dir / "b.exr")) << "identical images must give byte-identical EXRs";
    EXPECT_EQ(a.find("capDate"), std::string::npos);

    auto in = OIIO::ImageInput::open((dir / "a.exr").string());
    ASSERT_TRUE(in) << OIIO::geterror();
    EXPECT_EQ(in->spec().find_attribute("DateTime"), nullptr);
    const dragonfire::core::Image image = sample_image();
    std::vector<float> pixels(image.rgba.size());
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, pixels.data())) << in->geterror();
    for (std::size_t i = 0; i < pixels.size(); ++i) EXPECT_NEAR(pixels[i], image.rgba[i], 1e-3f) << i;
}

TEST(OutputSafetyDeterminism, PngIsIdenticalAcrossSeconds)
{
    const TempDir dir;
    dragonfire::core::write_png(sample_image(), dir / "a.png");
    wait_for_next_second();
    dragonfire::core::write_png(sample_image(), dir / "b.png");
    EXPECT_EQ(read_text(dir / "a.png"), read_text(dir / "b.png"));
}

// stats.jsonl --------------------------------------------------------------------

TEST(OutputSafetyStats, LogStartsEmptyAndAppendsWholeLinesInPlace)
{
    const TempDir dir;
    const fs::path file = dir / "stats.jsonl";
    write_text(file, "{\"frame\":1,\"from\":\"an earlier, longer run\"}\n{\"frame\":2}\n");
    dragonfire::core::StatsLog log(file);
    EXPECT_EQ(read_text(file), "") << "a run starts stats.jsonl afresh";
    struct stat before {};
    ASSERT_EQ(::stat(file.c_str(), &before), 0);
    log.append("{\"frame\":1}");
    log.append("{\"frame\":2}");
    log.append("{\"frame\":3}");
    struct stat after {};
    ASSERT_EQ(::stat(file.c_str(), &after), 0);
    EXPECT_EQ(before.st_ino, after.st_ino) << "lines are appended to the file, not rewritten under a new one";
    EXPECT_EQ(read_text(file), "{\"frame\":1}\n{\"frame\":2}\n{\"frame\":3}\n");
    EXPECT_EQ(sorted_names(dir.path()), std::vector<std::string>{"stats.jsonl"});
}

TEST(OutputSafetyStats, ATornLastLineCountsAsAbsent)
{
    using dragonfire::core::complete_stats_lines;
    EXPECT_EQ(complete_stats_lines(""), std::vector<std::string>{});
    EXPECT_EQ(complete_stats_lines("{\"frame\":1}\n"), std::vector<std::string>{"{\"frame\":1}"});
    EXPECT_EQ(complete_stats_lines("{\"frame\":1}\n{\"frame\":2}\n{\"fra"),
              (std::vector<std::string>{"{\"frame\":1}", "{\"frame\":2}"}));
    EXPECT_EQ(complete_stats_lines("{\"fra"), std::vector<std::string>{});
}

// simulate end to end --------------------------------------------------------------

TEST(OutputSafetyCli, PlantedSymlinksInOutDoNotRedirectAnyOutput)
{
    const TempDir dir;
    Json scene = tiny_scene();
    scene["render"]["exr"] = true;
    const fs::path out = dir / "out";
    fs::create_directories(out / "frames");
    fs::create_directories(out / "particles");
    const fs::path victim = dir / "victim";
    write_text(victim, "precious");
    for (const fs::path& planted : {out / "stats.jsonl", out / "frames" / "frame.0001.png",
                                    out / "frames" / "frame.0001.exr", out / "particles" / "particles.0001.ply"}) {
        fs::create_symlink(victim, planted);
    }
    const CliResult r = run_cli(dir, {"simulate", write_scene(dir, scene), "-o", out.string(), "--particles",
                                      "--backend", "serial", "--quiet"});
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_EQ(read_text(victim), "precious");
    for (const fs::path& written : {out / "stats.jsonl", out / "frames" / "frame.0001.png",
                                    out / "frames" / "frame.0001.exr", out / "particles" / "particles.0001.ply"}) {
        EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(written))) << written;
    }
    EXPECT_EQ(stats_lines(out).size(), 3u);
}

TEST(OutputSafetyCli, StaleTemporariesOfKilledRunsAreRemovedAndNothingElse)
{
    const TempDir dir;
    const fs::path out = dir / "out";
    fs::create_directories(out / "frames");
    fs::create_directories(out / "particles");
    const fs::path victim = dir / "victim";
    write_text(victim, "precious");
    for (const fs::path& stale : {out / ".stats.tmp4242_7.jsonl", out / "frames" / ".frame.0001.tmp-AbCdEfGhIj12.png",
                                  out / "particles" / ".particles.0003.tmp99_0.ply"}) {
        write_text(stale, "partial");
    }
    write_text(out / "notes.txt", "mine");
    write_text(out / ".hidden", "mine");
    write_text(out / "frames" / "frame.0009.png", "an earlier run's frame");
    fs::create_symlink(victim, out / "frames" / ".frame.0002.tmp-ZZZZZZZZZZZZ.png");

    const CliResult r = run_cli(dir, {"simulate", write_scene(dir, tiny_scene()), "-o", out.string(), "--particles",
                                      "--backend", "serial", "--quiet"});
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_EQ(sorted_names(out),
              (std::vector<std::string>{".hidden", "frames", "notes.txt", "particles", "stats.jsonl"}));
    EXPECT_EQ(sorted_names(out / "frames"),
              (std::vector<std::string>{".frame.0002.tmp-ZZZZZZZZZZZZ.png", "frame.0001.png", "frame.0002.png",
                                        "frame.0003.png", "frame.0009.png"}));
    EXPECT_EQ(sorted_names(out / "particles"),
              (std::vector<std::string>{"particles.0001.ply", "particles.0002.ply", "particles.0003.ply"}));
    EXPECT_EQ(read_text(victim), "precious");
    EXPECT_EQ(read_text(out / "notes.txt"), "mine");
}

TEST(OutputSafetyCli, ASecondRunIntoAFolderInUseIsRefusedAndTouchesNothing)
{
    const TempDir dir;
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const fs::path stale = out / ".stats.tmp1_0.jsonl";
    write_text(stale, "another run's file in progress");
    const int held = ::open(out.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    ASSERT_GE(held, 0);
    ASSERT_EQ(::flock(held, LOCK_EX | LOCK_NB), 0);
    const CliResult r = run_cli(dir, {"simulate", write_scene(dir, tiny_scene()), "-o", out.string()});
    ::close(held);
    EXPECT_EQ(r.status, 1) << describe(r);
    ASSERT_EQ(lines_of(r.err).size(), 1u) << describe(r);
    EXPECT_EQ(r.err.rfind("dragonfire: error: -o " + out.string() + ": another dragonfire run", 0), 0u) << describe(r);
    EXPECT_TRUE(fs::exists(stale)) << "the other run's temporaries are not cleared";
    EXPECT_FALSE(fs::exists(out / "stats.jsonl"));
}

TEST(OutputSafetyCli, IdenticalRunsGiveByteIdenticalFilesOfEveryKind)
{
    const TempDir dir;
    Json scene = tiny_scene();
    scene["render"]["exr"] = true;
    const std::string scene_file = write_scene(dir, scene);
    auto run = [&](const std::string& name) {
        const fs::path out = dir / name;
        const CliResult r = run_cli(dir, {"simulate", scene_file, "-o", out.string(), "--particles", "--backend",
                                          "serial", "--quiet"});
        EXPECT_EQ(r.status, 0) << describe(r);
        return out;
    };
    const fs::path a = run("a");
    wait_for_next_second();  // a time stamp in any file would now differ
    const fs::path b = run("b");

    ASSERT_EQ(sorted_names(a / "frames"), sorted_names(b / "frames"));
    ASSERT_EQ(sorted_names(a / "frames").size(), 6u) << "3 PNG and 3 EXR";
    ASSERT_EQ(sorted_names(a / "particles").size(), 3u);
    for (const char* folder : {"frames", "particles"}) {
        for (const std::string& name : sorted_names(a / folder)) {
            EXPECT_TRUE(read_text(a / folder / name) == read_text(b / folder / name)) << folder << "/" << name;
        }
    }
    EXPECT_EQ(stats_without_timings(a), stats_without_timings(b));
    EXPECT_EQ(stats_lines(a).size(), 3u);
}

TEST(OutputSafetyCli, FrameNumbersHaveFourDigitsWhateverTheRunLengthAndAShorterRerunLeavesTheRest)
{
    const TempDir dir;
    const std::string scene = write_scene(dir, tiny_scene());
    const fs::path out = dir / "out";
    ASSERT_EQ(run_cli(dir, {"simulate", scene, "-o", out.string(), "--frames", "3", "--quiet"}).status, 0);
    EXPECT_EQ(sorted_names(out / "frames"),
              (std::vector<std::string>{"frame.0001.png", "frame.0002.png", "frame.0003.png"}));
    const CliResult r = run_cli(dir, {"simulate", scene, "-o", out.string(), "--frames", "2", "--quiet"});
    ASSERT_EQ(r.status, 0) << describe(r);
    EXPECT_EQ(sorted_names(out / "frames"),
              (std::vector<std::string>{"frame.0001.png", "frame.0002.png", "frame.0003.png"}))
        << "the longer run's later frame stays (docs/cli.md)";
    const std::vector<Json> stats = stats_lines(out);
    ASSERT_EQ(stats.size(), 2u) << "stats.jsonl describes only the new run";
    EXPECT_EQ(stats.back()["frame"], 2);

    // A 10000-frame run (stopped early) still writes frame.0001, not frame.00001.
    const fs::path long_out = dir / "long";
    const Capture capture(dir);
    const pid_t pid = start_cli({"simulate", scene, "-o", long_out.string(), "--frames", "10000", "--no-render",
                                 "--particles", "--backend", "serial"},
                                capture.path());
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(wait_for_stats_lines(long_out, 2, std::chrono::seconds(60)));
    ::kill(pid, SIGTERM);
    const CliResult stopped = finish_cli(pid, capture.path());
    EXPECT_EQ(stopped.status, 143) << describe(stopped);
    const std::vector<std::string> names = sorted_names(long_out / "particles");
    ASSERT_GE(names.size(), 2u);
    EXPECT_EQ(names[0], "particles.0001.ply");
    EXPECT_EQ(names[1], "particles.0002.ply");
}

// Signals ------------------------------------------------------------------------

// Each frame after the first takes a few hundred milliseconds, far longer
// than the 2 ms the test needs to notice a new stats line.
Json slow_scene(int frames)
{
    Json scene = tiny_scene();
    scene["frames"] = frames;
    scene["fire"]["particles_per_segment"] = 1000000;
    scene["emitters"][0]["splines"] = 4;
    return scene;
}

TEST(OutputSafetyCli, SigintDuringTheLastFrameFinishesItAndExits130)
{
    const TempDir dir;
    const fs::path out = dir / "out";
    const Capture capture(dir);
    const pid_t pid = start_cli({"simulate", write_scene(dir, slow_scene(4)), "-o", out.string(), "--backend",
                                 "serial", "--particles"},
                                capture.path());
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(wait_for_stats_lines(out, 3, std::chrono::seconds(60)));
    // The line is visible before its fsync returns; let frame 4 of 4 begin.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ::kill(pid, SIGINT);
    const CliResult r = finish_cli(pid, capture.path());
    EXPECT_EQ(r.status, 130) << describe(r);
    expect_prefixed_lines(r);
    EXPECT_NE(r.err.find("dragonfire: stopped by SIGINT after frame 4 of 4; " + out.string() +
                         " holds 4 complete frames"),
              std::string::npos)
        << describe(r);
    EXPECT_EQ(r.out, "") << "no success summary after a signal";
    EXPECT_EQ(stats_lines(out).size(), 4u);
    EXPECT_EQ(sorted_names(out / "frames").size(), 4u);
    EXPECT_EQ(sorted_names(out / "particles").size(), 4u);
    EXPECT_TRUE(hidden_files(out).empty());
}

TEST(OutputSafetyCli, SigtermStopsWith143AndStatsWasAppendedInPlace)
{
    const TempDir dir;
    const fs::path out = dir / "out";
    const Capture capture(dir);
    const pid_t pid = start_cli({"simulate", write_scene(dir, tiny_scene()), "-o", out.string(), "--frames",
                                 "100000", "--backend", "serial", "--particles", "--no-render"},
                                capture.path());
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(wait_for_stats_lines(out, 1, std::chrono::seconds(60)));
    struct stat first {};
    ASSERT_EQ(::stat((out / "stats.jsonl").c_str(), &first), 0);
    ASSERT_TRUE(wait_for_stats_lines(out, 5, std::chrono::seconds(60)));
    struct stat later {};
    ASSERT_EQ(::stat((out / "stats.jsonl").c_str(), &later), 0);
    ::kill(pid, SIGTERM);
    const CliResult r = finish_cli(pid, capture.path());
    EXPECT_EQ(r.status, 143) << describe(r);
    expect_prefixed_lines(r);
    EXPECT_NE(r.err.find("dragonfire: stopped by SIGTERM"), std::string::npos) << describe(r);
    EXPECT_EQ(first.st_ino, later.st_ino) << "stats.jsonl is appended to, not rewritten every frame";
    const std::size_t frames = stats_lines(out).size();
    EXPECT_GE(frames, 5u);
    EXPECT_EQ(sorted_names(out / "particles").size(), frames) << "a clean stop leaves exactly the listed frames";
    EXPECT_TRUE(hidden_files(out).empty());
}

// Resource failures in the frame loop ---------------------------------------------

// After a failure the files and stats.jsonl agree: the listed frames are
// complete, the failed frame left nothing, and no temporary remains.
void expect_consistent(const fs::path& out, std::size_t frames, bool particles)
{
    const std::vector<Json> stats = stats_lines(out);
    ASSERT_EQ(stats.size(), frames);
    const std::string text = read_text(out / "stats.jsonl");
    EXPECT_TRUE(text.empty() || text.back() == '\n') << "no torn line is left after a failure";
    if (particles) {
        std::vector<std::string> expected;
        for (std::size_t i = 1; i <= frames; ++i) {
            expected.push_back("particles." + dragonfire::core::OutputLayout::padded(static_cast<int>(i)) + ".ply");
        }
        EXPECT_EQ(sorted_names(out / "particles"), expected);
        for (std::size_t i = 0; i < frames; ++i) {
            const std::string ply = read_text(out / "particles" / expected[i]);
            const std::size_t count = stats[i]["fire_particles"].get<std::size_t>();
            EXPECT_EQ(ply.size(), dragonfire::core::ply_header(count, static_cast<int>(i + 1)).size() + count * dragonfire::core::ply_vertex_bytes)
                << expected[i] << " is complete";
        }
    }
    EXPECT_TRUE(hidden_files(out).empty());
}

void expect_one_error_line(const CliResult& r, const std::string& start, const std::string& holds)
{
    EXPECT_EQ(r.status, 1) << describe(r);
    ASSERT_EQ(lines_of(r.err).size(), 1u) << describe(r);
    EXPECT_EQ(r.err.rfind(start, 0), 0u) << describe(r);
    EXPECT_NE(r.err.find(holds), std::string::npos) << describe(r);
}

TEST(OutputSafetyCli, FileSizeLimitOnAParticleFileEndsWithOneErrorLineAndConsistentOutputs)
{
    const TempDir dir;
    const std::string scene = write_scene(dir, tiny_scene());
    // Calibrate on an unlimited run: the limit lets frames 1..k-1 (and their
    // stats lines, with room for timings_ms of another length) fit, and frame
    // k's PLY not.
    const fs::path free_run = dir / "free";
    ASSERT_EQ(run_cli(dir, {"simulate", scene, "-o", free_run.string(), "--frames", "8", "--no-render", "--particles",
                            "--backend", "serial", "--quiet"})
                  .status,
              0);
    std::uintmax_t largest = 0;
    std::size_t stats_bytes = 0;
    int failing = 0;
    const std::vector<std::string> lines = dragonfire::core::complete_stats_lines(read_text(free_run / "stats.jsonl"));
    for (int k = 1; k <= 8 && failing == 0; ++k) {
        const std::uintmax_t size =
            fs::file_size(free_run / "particles" / ("particles." + dragonfire::core::OutputLayout::padded(k) + ".ply"));
        if (k >= 2 && size > std::max<std::uintmax_t>(largest, stats_bytes)) {
            failing = k;
        } else {
            largest = std::max(largest, size);
            stats_bytes += lines[static_cast<std::size_t>(k - 1)].size() + 1 + 100;
        }
    }
    ASSERT_GE(failing, 2) << "the particle files must grow for this test";
    const rlim_t limit = std::max<std::uintmax_t>(largest, stats_bytes);

    const fs::path out = dir / "out";
    const CliResult r = run_cli(dir,
                                {"simulate", scene, "-o", out.string(), "--frames", "8", "--no-render", "--particles",
                                 "--backend", "serial", "--quiet"},
                                Limits{limit, std::nullopt});
    expect_one_error_line(r, "dragonfire: error: frame " + std::to_string(failing) + ": cannot write ",
                          "; " + out.string() + " holds " + std::to_string(failing - 1) + " complete frame");
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << describe(r);
    expect_consistent(out, static_cast<std::size_t>(failing - 1), true);
}

TEST(OutputSafetyCli, FileSizeLimitOnStatsLeavesOnlyCompleteLinesAndNoFilesOfTheFailedFrame)
{
    const TempDir dir;
    const std::string scene = write_scene(dir, tiny_scene());
    const fs::path free_run = dir / "free";
    ASSERT_EQ(run_cli(dir, {"simulate", scene, "-o", free_run.string(), "--frames", "6", "--no-render", "--backend",
                            "serial", "--quiet"})
                  .status,
              0);
    const std::vector<std::string> lines = dragonfire::core::complete_stats_lines(read_text(free_run / "stats.jsonl"));
    ASSERT_EQ(lines.size(), 6u);
    // Room for three lines and part of the fourth: the fourth is torn by the
    // limit (timings_ms lengths vary by far less than half a line).
    const rlim_t limit = lines[0].size() + lines[1].size() + lines[2].size() + 3 + lines[3].size() / 2;

    const fs::path out = dir / "out";
    const CliResult r = run_cli(dir,
                                {"simulate", scene, "-o", out.string(), "--frames", "6", "--no-render", "--backend",
                                 "serial", "--quiet"},
                                Limits{limit, std::nullopt});
    expect_one_error_line(r, "dragonfire: error: frame 4: cannot write " + (out / "stats.jsonl").string() + ": ",
                          "; " + out.string() + " holds 3 complete frames");
    std::string first_three;
    for (std::size_t i = 0; i < 3; ++i) {
        Json line = Json::parse(lines[i]);
        line.erase("timings_ms");
        first_three += line.dump() + "\n";
    }
    EXPECT_EQ(stats_without_timings(out), first_three);
    expect_consistent(out, 3, false);
}

TEST(OutputSafetyCli, OutOfMemoryInTheFrameLoopNamesTheCauseAndTheCompleteFrames)
{
#ifdef DRAGONFIRE_TEST_SANITIZED
    GTEST_SKIP() << "a heap limit does not work under a sanitizer";
#endif
    // About 1.3 GiB per frame once the flame has grown, within the memory
    // budget checked up front (RAM, cgroup, RLIMIT_AS), but the heap is
    // limited to 256 MiB: an allocation fails after a few frames.
    const TempDir dir;
    const std::string scene = write_scene(
        dir, Json::parse(R"({"emitters": [{}], "fire": {"particles_per_segment": 2000000}, "frames": 14})"));
    const fs::path out = dir / "out";
    const CliResult r = run_cli(dir, {"simulate", scene, "-o", out.string(), "--backend", "serial", "--no-render",
                                      "--quiet"},
                                Limits{std::nullopt, rlim_t{256} << 20});
    if (r.status == 2 && !fs::exists(out)) GTEST_SKIP() << "the memory budget refuses this scene up front: " << r.err;
    ASSERT_EQ(r.status, 1) << describe(r);
    ASSERT_EQ(lines_of(r.err).size(), 1u) << describe(r);
    const std::size_t frames = stats_lines(out).size();
    EXPECT_EQ(r.err, "dragonfire: error: frame " + std::to_string(frames + 1) +
                         ": out of memory (try fewer fire.particles_per_segment or a smaller render); " +
                         out.string() + " holds " + std::to_string(frames) +
                         (frames == 1 ? " complete frame\n" : " complete frames\n"));
    EXPECT_GE(frames, 1u) << "the failure is inside the frame loop, after complete frames";
    expect_consistent(out, frames, false);
}

}  // namespace
