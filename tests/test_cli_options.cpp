// The command line and the backends' failure paths (issue 6): --version on
// every command, did-you-mean for mistyped options and commands, one
// `dragonfire: error:` line per error with a pointer at --help, decimal-only
// integers, the --threads bound, one-line OpenCL errors, and no exception
// leaving an OpenMP region when memory runs out.
#include "backends/registry.h"
#include "cli/diagnostics.h"
#include "cli/exit_status.h"
#ifdef DRAGONFIRE_WITH_OPENMP
#include "backends/openmp/openmp_backend.h"
#endif
#ifdef DRAGONFIRE_WITH_OPENCL
#include "backends/opencl/opencl_backend.h"
#endif
#include "kernels/df_rng.h"
#include "kernels/df_types.h"

#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <gtest/gtest.h>

#include "tests/sanitized.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using dragonfire::testing::TempDir;
namespace cli = dragonfire::cli;

// Running the binary ----------------------------------------------------------------

struct CliRun {
    int status = -1;  // exit status, or 128 + signal
    std::string out, err;
};

// Runs argv (argv[0] is the program) with stdout and stderr captured in dir.
CliRun run_program(std::vector<std::string> args, const TempDir& dir)
{
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const fs::path out = dir / "run.stdout", err = dir / "run.stderr";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    CliRun run;
    int wait_status = 0;
    if (spawned != 0 || ::waitpid(pid, &wait_status, 0) != pid) return run;
    run.status = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
    run.out = read_text(out);
    run.err = read_text(err);
    return run;
}

CliRun run_cli(std::vector<std::string> args, const TempDir& dir)
{
    args.insert(args.begin(), DRAGONFIRE_CLI);
    return run_program(std::move(args), dir);
}

std::string describe(const CliRun& r)
{
    return "exit " + std::to_string(r.status) + "\n--- stdout:\n" + r.out + "--- stderr:\n" + r.err;
}

std::size_t line_count(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

// The promise of docs/cli.md: exactly one line, starting with the prefix.
::testing::AssertionResult one_error_line(const CliRun& r)
{
    if (line_count(r.err) != 1 || r.err.rfind("dragonfire: error: ", 0) != 0 || r.err.back() != '\n')
        return ::testing::AssertionFailure() << "not one 'dragonfire: error:' line\n" << describe(r);
    return ::testing::AssertionSuccess();
}

const char* kTinyScene = R"({"seed": 7, "frames": 2, "substeps": 1, "fire": {"particles_per_segment": 50},
    "emitters": [{"position": [0, 0, 0], "radius": 0.05, "splines": 1}], "render": {"width": 32, "height": 24}})";

std::string write_scene(const TempDir& dir, const std::string& text = kTinyScene)
{
    const fs::path file = dir / "scene.json";
    std::ofstream(file, std::ios::binary) << text;
    return file.string();
}

std::size_t stats_frames(const fs::path& out) { return line_count(read_text(out / "stats.jsonl")); }

bool has_backend(const std::string& name)
{
    const std::vector<std::string> names = dragonfire::core::available_backends();
    return std::find(names.begin(), names.end(), name) != names.end();
}

// Decimal integers ------------------------------------------------------------------

long long decimal(const std::string& text, long long low = 0, long long high = 1000000)
{
    return cli::parse_decimal("--frames", text, low, high, "an integer");
}

std::string decimal_error(const std::string& text, long long low = 0, long long high = 1000000)
{
    try {
        decimal(text, low, high);
    } catch (const cli::InvalidInput& e) {
        return e.what();
    }
    return "(accepted)";
}

TEST(CliOptions, IntegersAreDecimalWithLeadingZerosAllowed)
{
    EXPECT_EQ(decimal("24"), 24);
    EXPECT_EQ(decimal("0024"), 24);  // CLI11 read it as octal 20
    EXPECT_EQ(decimal("0048"), 48);  // CLI11 rejected it as a bad octal number
    EXPECT_EQ(decimal("0010"), 10);
    EXPECT_EQ(decimal("0"), 0);
    EXPECT_EQ(decimal("000"), 0);
    EXPECT_EQ(cli::parse_decimal("--seed", "4294967295", 0, 4294967295LL, "a seed"), 4294967295LL);
}

TEST(CliOptions, HexOctalSignsSpacesAndJunkAreNotDecimalIntegers)
{
    for (const char* text : {"0x10", "0X10", "+5", " 5", "5 ", "5abc", "1e3", "5.0", "", "-", "--5", "0b1", "\xd9\xa3"}) {
        const std::string message = decimal_error(text);
        EXPECT_EQ(message.rfind("--frames: ", 0), 0u) << "'" << text << "': " << message;
        EXPECT_NE(message.find("is not a decimal integer (expected an integer)"), std::string::npos)
            << "'" << text << "': " << message;
    }
    EXPECT_NE(decimal_error("").find("an empty value"), std::string::npos);
}

TEST(CliOptions, OutOfRangeIntegersSayWhatWasExpected)
{
    EXPECT_EQ(decimal_error("-1"), "--frames: -1 is out of range (expected an integer)");
    EXPECT_EQ(decimal_error("0", 1), "--frames: 0 is out of range (expected an integer)");
    EXPECT_EQ(decimal_error("1000001"), "--frames: 1000001 is out of range (expected an integer)");
    // Beyond long long: still a range error, not a conversion failure.
    EXPECT_EQ(decimal_error("99999999999999999999999"),
              "--frames: 99999999999999999999999 is out of range (expected an integer)");
    EXPECT_EQ(decimal_error("-99999999999999999999999"),
              "--frames: -99999999999999999999999 is out of range (expected an integer)");
}

TEST(CliOptions, ALongValueIsNotEchoedWhole)
{
    const std::string message = decimal_error(std::string(100000, '7'));
    EXPECT_LT(message.size(), 200u) << message;
    EXPECT_NE(message.find("more bytes"), std::string::npos) << message;
}

// Suggestions and one-line messages -------------------------------------------------

TEST(CliOptions, NearestNameFindsTheLikelyTypo)
{
    const std::vector<std::string> options{"--output", "--frames", "--backend", "--device", "--seed",
                                           "--threads", "--particles", "--no-render", "--quiet", "--verbose"};
    EXPECT_EQ(cli::nearest_name("--partciles", options), "--particles");  // a transposition is one edit
    EXPECT_EQ(cli::nearest_name("--particle", options), "--particles");
    EXPECT_EQ(cli::nearest_name("-particles", options), "--particles");
    EXPECT_EQ(cli::nearest_name("--Frames", options), "--frames");
    EXPECT_EQ(cli::nearest_name("--thread=4", options), "--threads");
    EXPECT_EQ(cli::nearest_name("--norender", options), "--no-render");
    const std::vector<std::string> commands{"simulate", "validate", "devices"};
    EXPECT_EQ(cli::nearest_name("simulte", commands), "simulate");
    EXPECT_EQ(cli::nearest_name("valdiate", commands), "validate");
    EXPECT_EQ(cli::nearest_name("device", commands), "devices");
    // Nothing plausible: no suggestion rather than a wild one.
    EXPECT_EQ(cli::nearest_name("render", commands), "");
    const std::vector<std::string> backends{"auto", "serial", "openmp", "opencl"};
    EXPECT_EQ(cli::nearest_name("cuda", backends), "");
    EXPECT_EQ(cli::nearest_name("opencll", backends), "opencl");
    EXPECT_EQ(cli::nearest_name(std::string(100000, 'x'), backends), "");
}

TEST(CliOptions, MessagesAreMadeOneLine)
{
    EXPECT_EQ(cli::one_line("devices:\n  [0] cpu\n  [1] gpu\n"), "devices: | [0] cpu | [1] gpu");
    EXPECT_EQ(cli::one_line("a\r\nb"), "a | b");
    EXPECT_EQ(cli::one_line("tab\there"), "tab here");
    EXPECT_EQ(cli::one_line("bell\a"), "bell\\x07");
    // Valid UTF-8 stays, a broken sequence is escaped byte by byte.
    EXPECT_EQ(cli::one_line("caf\xc3\xa9"), "caf\xc3\xa9");
    EXPECT_EQ(cli::one_line("bad \xc3( \xed\xa0\x80"), "bad \\xC3( \\xED\\xA0\\x80");
    // A cut falls between characters and says how much was left out.
    const std::string long_text = std::string(10, 'a') + "\xc3\xa9" + std::string(10, 'b');
    EXPECT_EQ(cli::one_line(long_text, 11), "aaaaaaaaaa\xc3\xa9... (10 more bytes)");
    EXPECT_EQ(cli::echo_argument("two\nlines"), "two\\x0Alines");
}

TEST(CliOptions, PrintErrorWritesExactlyOneLine)
{
    ::testing::internal::CaptureStderr();
    cli::print_error("first\nsecond\n");
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(err, "dragonfire: error: first | second\n");
}

// --version and did-you-mean, end to end ------------------------------------------------

TEST(CliOptions, VersionOnEveryCommandPrintsTheVersionAndExitsZero)
{
    const TempDir dir;
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"--version"}, {"simulate", "--version"}, {"validate", "--version"}, {"devices", "--version"},
             {"simulate", "scene.json", "-o", "out", "--version"}}) {
        const CliRun r = run_cli(args, dir);
        EXPECT_EQ(r.status, 0) << args.front() << "\n" << describe(r);
        EXPECT_EQ(r.out, "dragonfire " DRAGONFIRE_VERSION "\n") << describe(r);
        EXPECT_EQ(r.err, "") << describe(r);
    }
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliOptions, MistypedCommandSuggestsTheNearestOne)
{
    const TempDir dir;
    CliRun r = run_cli({"simulte", "scene.json"}, dir);
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_TRUE(one_error_line(r));
    EXPECT_EQ(r.err, "dragonfire: error: simulte: unknown command (did you mean simulate?); see 'dragonfire --help'\n");
    r = run_cli({"paint"}, dir);
    EXPECT_EQ(r.err,
              "dragonfire: error: paint: unknown command (expected simulate, render, validate, schema, devices or farm); see "
              "'dragonfire --help'\n");
    r = run_cli({"--verison"}, dir);
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_NE(r.err.find("did you mean --version?"), std::string::npos) << describe(r);
}

TEST(CliOptions, MistypedOptionSuggestsTheNearestOne)
{
    const TempDir dir;
    const std::string scene = write_scene(dir);
    const std::string out = (dir / "out").string();
    CliRun r = run_cli({"simulate", scene, "-o", out, "--partciles"}, dir);
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_EQ(r.err,
              "dragonfire: error: --partciles: unknown option for simulate (did you mean --particles?); see "
              "'dragonfire simulate --help'\n");
    r = run_cli({"simulate", scene, "-o", out, "--thread", "2"}, dir);
    EXPECT_NE(r.err.find("--thread: unknown option for simulate (did you mean --threads?)"), std::string::npos)
        << describe(r);
    // The typo is named even when it also leaves a required argument missing.
    r = run_cli({"simulate", "--partciles"}, dir);
    EXPECT_NE(r.err.find("--partciles: unknown option for simulate (did you mean --particles?)"), std::string::npos)
        << describe(r);
    r = run_cli({"simulate", scene, "-o", out, "-x"}, dir);
    EXPECT_EQ(r.err, "dragonfire: error: -x: unknown option for simulate; see 'dragonfire simulate --help'\n");
    r = run_cli({"simulate", scene, "-o", out, "--backend", "opencll"}, dir);
    EXPECT_NE(r.err.find("--backend opencll: unknown backend (did you mean opencl?)"), std::string::npos)
        << describe(r);
    r = run_cli({"validate", scene, "--strict"}, dir);
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_TRUE(one_error_line(r));
    EXPECT_NE(r.err.find("see 'dragonfire validate --help'"), std::string::npos) << describe(r);
    EXPECT_FALSE(fs::exists(out));
}

// Argument errors: one line each, ending with the pointer at --help -----------------------

TEST(CliOptions, EveryArgumentErrorIsOneLineEndingWithAPointerAtHelp)
{
    const TempDir dir;
    const std::string scene = write_scene(dir);
    std::ofstream(dir / "taken") << "mine";
    const std::string out = (dir / "out").string();
    const std::string simulate_help = "; see 'dragonfire simulate --help'\n";
    const std::vector<std::vector<std::string>> cases{
        {"--frames", "0x10"},      {"--frames", "0"},       {"--frames", "ten"},   {"--frames"},
        {"--seed", "-1"},          {"--seed", "0x10"},      {"--seed", "4294967296"},
        {"--threads", "-1"},       {"--threads", "70000"},  {"--backend", "cuda"}, {"--quiet", "--verbose"},
        {"--partciles"},           {"extra.json"},          {"-o", (dir / "taken").string()}};
    for (const std::vector<std::string>& extra : cases) {
        std::vector<std::string> args{"simulate", scene, "-o", out};
        args.insert(args.end(), extra.begin(), extra.end());
        const CliRun r = run_cli(args, dir);
        const std::string what = extra.front() + (extra.size() > 1 ? " " + extra.back() : "");
        EXPECT_EQ(r.status, 2) << what << "\n" << describe(r);
        EXPECT_TRUE(one_error_line(r)) << what;
        EXPECT_TRUE(r.err.ends_with(simulate_help)) << what << "\n" << describe(r);
        EXPECT_FALSE(fs::exists(out)) << what;
    }
    for (const std::vector<std::string>& args :
         std::vector<std::vector<std::string>>{{"simulate"}, {"simulate", scene}, {"validate"}, {"devices", "x"}}) {
        const CliRun r = run_cli(args, dir);
        EXPECT_EQ(r.status, 2) << args.back() << "\n" << describe(r);
        EXPECT_TRUE(one_error_line(r)) << args.back();
        EXPECT_NE(r.err.find("; see 'dragonfire " + args.front() + " --help'"), std::string::npos) << describe(r);
    }
    EXPECT_EQ(read_text(dir / "taken"), "mine");
}

TEST(CliOptions, UnknownBackendAndOutputFileAreCaughtBeforeTheScene)
{
    const TempDir dir;
    std::ofstream(dir / "taken") << "mine";
    // The scene does not exist: these are refused on the arguments alone.
    CliRun r = run_cli({"simulate", (dir / "missing.json").string(), "-o", (dir / "out").string(), "--backend", "cuda"},
                    dir);
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_EQ(r.err,
              "dragonfire: error: --backend cuda: unknown backend (expected auto, serial, openmp or opencl); see "
              "'dragonfire simulate --help'\n");
    const std::string taken = (dir / "taken").string();
    r = run_cli({"simulate", (dir / "missing.json").string(), "-o", taken}, dir);
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_EQ(r.err, "dragonfire: error: -o " + taken +
                         ": exists and is not a directory (expected a folder to write into); see 'dragonfire "
                         "simulate --help'\n");
    EXPECT_EQ(read_text(dir / "taken"), "mine");
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliOptions, PaddedIntegersAreReadAsDecimal)
{
    const TempDir dir;
    const std::string scene = write_scene(dir);
    for (const auto& [text, frames] : std::vector<std::pair<std::string, std::size_t>>{{"0024", 24}, {"0009", 9}}) {
        const fs::path out = dir / ("out" + text);
        const CliRun r = run_cli({"simulate", scene, "-o", out.string(), "--frames", text, "--no-render", "-q"}, dir);
        ASSERT_EQ(r.status, 0) << describe(r);
        EXPECT_EQ(stats_frames(out), frames) << text;
    }
    // --seed 0010 is seed 10: the same run as --seed 10.
    const fs::path padded = dir / "padded", plain = dir / "plain";
    ASSERT_EQ(run_cli({"simulate", scene, "-o", padded.string(), "--seed", "0010", "--no-render", "--particles", "-q",
                       "--backend", "serial"},
                      dir)
                  .status,
              0);
    ASSERT_EQ(run_cli({"simulate", scene, "-o", plain.string(), "--seed", "10", "--no-render", "--particles", "-q",
                       "--backend", "serial"},
                      dir)
                  .status,
              0);
    EXPECT_EQ(read_text(padded / "particles" / "particles.0002.ply"), read_text(plain / "particles" / "particles.0002.ply"));
}

// --threads -----------------------------------------------------------------------------

TEST(CliOptions, ThreadsAreBoundedBeforeOutIsTouched)
{
    const TempDir dir;
    const std::string scene = write_scene(dir);
    const int limit = dragonfire::core::max_threads();
    EXPECT_GE(limit, 1);
    EXPECT_LE(limit, 1024);
    for (const std::string& threads : {std::string("70000"), std::string("2147483647"), std::string("99999999999"),
                                       std::to_string(limit + 1)}) {
        const fs::path out = dir / "out";
        const CliRun r = run_cli({"simulate", scene, "-o", out.string(), "--backend", "openmp", "--threads", threads}, dir);
        EXPECT_EQ(r.status, 2) << threads << "\n" << describe(r);
        EXPECT_TRUE(one_error_line(r)) << threads;
        EXPECT_NE(r.err.find("--threads: " + threads + " is out of range (expected an integer from 0 to " +
                             std::to_string(limit)),
                  std::string::npos)
            << describe(r);
        EXPECT_FALSE(fs::exists(out)) << threads;
    }
    if (!has_backend("openmp")) GTEST_SKIP() << "the openmp backend is not compiled into this build";
    const fs::path out = dir / "at_limit";
    const CliRun r = run_cli(
        {"simulate", scene, "-o", out.string(), "--backend", "openmp", "--threads", std::to_string(limit), "-q"}, dir);
    EXPECT_EQ(r.status, 0) << describe(r);
    EXPECT_EQ(stats_frames(out), 2u);
}

#ifdef DRAGONFIRE_WITH_OPENMP
TEST(OpenMPBackendLimits, ThreadCountsOutsideTheBoundAreABackendError)
{
    const int limit = dragonfire::core::openmp_max_threads();
    EXPECT_EQ(limit, dragonfire::core::max_threads());
    for (int threads : {-1, limit + 1, 70000}) {
        try {
            dragonfire::core::make_openmp_backend({threads, "", false});
            ADD_FAILURE() << threads << " threads were accepted";
        } catch (const dragonfire::core::BackendError& e) {
            EXPECT_NE(std::string(e.what()).find("up to " + std::to_string(limit)), std::string::npos) << e.what();
        }
    }
    EXPECT_NO_THROW(dragonfire::core::make_openmp_backend({limit, "", false}));
}

// Out of memory inside the OpenMP fire region ----------------------------------------

// One straight spline with a cylinder profile (most candidates accepted).
struct BigFire {
    std::vector<df_fire_spline> splines;
    std::vector<float> tables, profiles{1.0f, 1.0f};
    explicit BigFire(std::uint32_t candidates)
    {
        for (int e = 0; e < DF_TABLE_SIZE; ++e) {
            float row[DF_TABLE_STRIDE] = {};
            row[DF_T_PY] = 0.5f * static_cast<float>(e) / (DF_TABLE_SIZE - 1);
            row[DF_T_NX] = 1.0f;
            row[DF_T_BZ] = 1.0f;
            row[DF_T_TEMPERATURE] = 1500.0f;
            row[DF_T_AGE] = 0.5f;
            tables.insert(tables.end(), row, row + DF_TABLE_STRIDE);
        }
        df_fire_spline s{};
        s.key = df_key(5u, DF_STREAM_FIRE, 1u, 0u);
        s.candidates = candidates;
        s.profile_size = 2;
        s.radius = 0.05f;
        splines.push_back(s);
    }
    dragonfire::core::FireRequest request() const { return {splines, tables, profiles}; }
};

std::size_t address_space_bytes()
{
    std::ifstream statm("/proc/self/statm");
    std::size_t pages = 0;
    statm >> pages;
    return pages * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

// Runs in a child: the first call sizes the backend's staging buffers and
// starts the thread team; the second, under an address-space limit that leaves
// no room for the output, fails in `out.resize` inside the parallel region.
// Exit 0: std::bad_alloc came out of generate_fire. An exception escaping the
// region instead ends the process through std::terminate (SIGABRT).
[[noreturn]] void fire_out_of_memory_in_region()
{
    const BigFire fire(8u << 20);  // 8 Mi candidates: 160 MiB of staging, a similar output
    auto backend = dragonfire::core::make_openmp_backend({2, "", false});
    dragonfire::core::FireParticles first;
    backend->generate_fire(fire.request(), first);
    if (first.size() < (1u << 20)) std::_Exit(5);  // too few accepted for the limit to bite
    const rlim_t limit = address_space_bytes() + (1u << 20);
    const rlimit rl{limit, RLIM_INFINITY};
    if (::setrlimit(RLIMIT_AS, &rl) != 0) std::_Exit(6);
    dragonfire::core::FireParticles second;  // empty: must grow by about as much as `first` holds
    try {
        backend->generate_fire(fire.request(), second);
    } catch (const std::bad_alloc&) {
        std::_Exit(0);
    } catch (...) {
        std::_Exit(3);
    }
    std::_Exit(4);  // the output fitted after all
}

TEST(OpenMPBackendDeathTest, OutOfMemoryInsideTheFireRegionIsAnExceptionNotAnAbort)
{
#ifdef DRAGONFIRE_TEST_SANITIZED
    GTEST_SKIP() << "an address-space limit does not work under a sanitizer";
#else
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    EXPECT_EXIT(fire_out_of_memory_in_region(), ::testing::ExitedWithCode(0), "");
#endif
}
#endif

// Out of memory end to end: every backend fails cleanly under `ulimit -v` ------------------

// Under the limit the memory budget may refuse the scene up front (exit 2,
// its problem lines), or a frame's allocation fails (exit 1, one line); never
// an abort.
TEST(CliOptions, OutOfMemoryUnderUlimitFailsCleanlyOnEveryBackend)
{
#ifdef DRAGONFIRE_TEST_SANITIZED
    GTEST_SKIP() << "an address-space limit does not work under a sanitizer";
#else
    const TempDir dir;
    // The scene of issue 6: its fire buffer outgrows 1.5 GiB of address space
    // within a few frames (or the memory budget refuses it up front).
    const std::string scene =
        write_scene(dir, R"({"emitters": [{}], "fire": {"particles_per_segment": 10000000}, "frames": 14})");
    for (const std::string& backend : dragonfire::core::available_backends()) {
        const fs::path out = dir / ("out_" + backend);
        const CliRun r = run_program({"/bin/sh", "-c", "ulimit -v 1572864 && exec \"$0\" \"$@\"", DRAGONFIRE_CLI,
                                   "simulate", scene, "-o", out.string(), "--backend", backend, "--no-render", "-q"},
                                  dir);
        EXPECT_TRUE(r.status == 1 || r.status == 2) << backend << "\n" << describe(r);
        if (r.status == 1) {
            EXPECT_TRUE(one_error_line(r)) << backend;
            EXPECT_TRUE(r.err.find("memory") != std::string::npos || r.err.find("MEMORY") != std::string::npos ||
                        r.err.find("allocate") != std::string::npos)
                << backend << "\n" << describe(r);
        } else {
            EXPECT_NE(r.err.find("fire.particles_per_segment: "), std::string::npos) << backend << "\n" << describe(r);
            EXPECT_FALSE(fs::exists(out)) << backend;
        }
    }
#endif
}

// OpenCL: every failure one line, naming the devices ---------------------------------------

#ifdef DRAGONFIRE_WITH_OPENCL
std::string opencl_error(const dragonfire::core::BackendOptions& options)
{
    try {
        dragonfire::core::make_opencl_backend(options);
    } catch (const dragonfire::core::BackendError& e) {
        return e.what();
    }
    return "";
}

TEST(OpenCLMessages, DeviceErrorsAreOneLineNamingTheDevices)
{
    const std::string probe = opencl_error({});
    if (!probe.empty()) {
        // No usable device: that error is one line too.
        EXPECT_EQ(probe.find('\n'), std::string::npos) << probe;
        GTEST_SKIP() << "no usable OpenCL device: " << probe;
    }
    for (const std::string& selector : {std::string("999"), std::string("no-such-device-xyz")}) {
        const std::string message = opencl_error({0, selector, false});
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
        EXPECT_NE(message.find(selector), std::string::npos) << message;
        EXPECT_NE(message.find("devices: [0] "), std::string::npos) << message;
    }
    // With --backend auto a named device must start too; no silent CPU fallback.
    try {
        dragonfire::core::make_backend("auto", {0, "no-such-device-xyz", false});
        ADD_FAILURE() << "auto ran without the named device";
    } catch (const dragonfire::core::BackendError& e) {
        EXPECT_NE(std::string(e.what()).find("no-such-device-xyz"), std::string::npos) << e.what();
    }
    const TempDir dir;
    const CliRun r = run_cli({"simulate", write_scene(dir), "-o", (dir / "out").string(), "--backend", "opencl",
                           "--device", "999"},
                          dir);
    EXPECT_EQ(r.status, 1) << describe(r);
    EXPECT_TRUE(one_error_line(r));
    EXPECT_NE(r.err.find("[0] "), std::string::npos) << describe(r);
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(OpenCLMessages, KernelBuildLogIsOnTheErrorsLine)
{
    std::unique_ptr<dragonfire::core::Backend> backend;
    try {
        backend = dragonfire::core::make_opencl_backend({});
    } catch (const dragonfire::core::BackendError& e) {
        GTEST_SKIP() << "no usable OpenCL device: " << e.what();
    }
    const std::string broken = "__kernel void broken(__global float* x)\n{\n    x[0] = first_undeclared;\n"
                               "    x[1] = second_undeclared;\n}\n";
    try {
        dynamic_cast<dragonfire::core::OpenCLBackend&>(*backend).build_source("broken.cl", broken);
        FAIL() << "a broken kernel built";
    } catch (const dragonfire::core::BackendError& e) {
        const std::string message = e.what();
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
        EXPECT_NE(message.find("build log: "), std::string::npos) << message;
        EXPECT_NE(message.find("first_undeclared"), std::string::npos) << message;
        EXPECT_LT(message.size(), 2600u) << message;
    }
}
#endif

TEST(CliOptions, DevicesListingIsOneLinePerEntry)
{
    const TempDir dir;
    const CliRun r = run_cli({"devices"}, dir);
    EXPECT_EQ(r.status, 0) << describe(r);
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) EXPECT_FALSE(line.empty()) << describe(r);
    EXPECT_EQ(r.out.rfind("backends: ", 0), 0u) << describe(r);
}

}  // namespace
