// The public C++ interface (include/dragonfire) against the CLI it must match:
// the same problem lines, the same output files byte for byte, the same bits
// on every CPU backend and on several threads at once, and its error kinds.
#include <dragonfire/dragonfire.h>

#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>

namespace {

namespace fs = std::filesystem;
using dragonfire::testing::TempDir;

const std::string campfire = std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json";

// Runs the CLI with its stderr captured; returns the exit status.
int run_cli(const std::string& arguments, const fs::path& stderr_file)
{
    const std::string command = std::string("'") + DRAGONFIRE_CLI + "' " + arguments + " >/dev/null 2>'" +
                                stderr_file.string() + "'";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool has_backend(const std::string& name)
{
    const std::vector<std::string> names = dragonfire::backends();
    return std::find(names.begin(), names.end(), name) != names.end();
}

// Every fire particle attribute after `frames` steps, flat.
std::vector<float> particles_after(const dragonfire::Scene& scene, const std::string& backend, int frames)
{
    dragonfire::SimulationOptions options;
    options.backend = backend;
    options.threads = 2;
    dragonfire::Simulation simulation(scene, options);
    for (int i = 0; i < frames; ++i) simulation.step();
    const dragonfire::FireView fire = simulation.fire();
    std::vector<float> flat;
    for (const dragonfire::View<float>& v : {fire.x, fire.y, fire.z, fire.temperature, fire.age}) {
        flat.insert(flat.end(), v.begin(), v.end());
    }
    return flat;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b)
{
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::vector<std::string> problem_lines(const dragonfire::SceneError& error)
{
    std::vector<std::string> lines;
    for (const dragonfire::Problem& problem : error.problems()) lines.push_back(problem.line());
    return lines;
}

// A stats.jsonl line without its timings, which differ run to run.
nlohmann::json without_timings(const std::string& line)
{
    nlohmann::json value = nlohmann::json::parse(line);
    value.erase("timings_ms");
    return value;
}

const char* const bad_scene = R"({"frames": -3, "emitters": [{"radius": -1}]})";

}  // namespace

TEST(PublicApi, SceneProblemsAreTheLinesTheCliPrints)
{
    TempDir dir;
    std::ofstream(dir / "bad.json") << bad_scene;
    ASSERT_EQ(run_cli("validate '" + (dir / "bad.json").string() + "'", dir / "err.txt"), 2);
    std::vector<std::string> cli = lines_of(read_text(dir / "err.txt"));
    ASSERT_GE(cli.size(), 2u);
    cli.pop_back();  // the CLI's own summary, "dragonfire: error: FILE: scene rejected (...)"

    try {
        dragonfire::Scene::from_file((dir / "bad.json").string());
        FAIL() << "from_file accepted an invalid scene";
    } catch (const dragonfire::SceneError& error) {
        EXPECT_EQ(error.kind(), dragonfire::Error::Kind::scene);
        EXPECT_EQ(problem_lines(error), cli);
    }
    try {
        dragonfire::Scene::from_json(bad_scene);
        FAIL() << "from_json accepted an invalid scene";
    } catch (const dragonfire::SceneError& error) {
        EXPECT_EQ(problem_lines(error), cli);
    }
}

TEST(PublicApi, SetFramesIsHeldToTheRuleOfTheFilesKey)
{
    dragonfire::Scene scene = dragonfire::Scene::from_file(campfire);
    scene.set_frames(0);
    std::vector<std::string> from_file;
    try {
        dragonfire::Scene::from_json(R"({"frames": 0, "emitters": [{}]})");
        FAIL() << "frames 0 accepted in a file";
    } catch (const dragonfire::SceneError& error) {
        from_file = problem_lines(error);
    }
    std::vector<std::string> from_code;
    for (const dragonfire::Problem& problem : scene.problems()) from_code.push_back(problem.line());
    EXPECT_EQ(from_code, from_file);
    EXPECT_THROW(scene.validate(), dragonfire::SceneError);
    EXPECT_THROW(dragonfire::Simulation{scene}, dragonfire::SceneError);

    scene.set_frames(3);
    EXPECT_EQ(scene.frames(), 3);
    EXPECT_TRUE(scene.problems().empty());
}

TEST(PublicApi, SetSeedChangesTheParticlesAndTheSameSeedRepeatsThem)
{
    dragonfire::Scene scene = dragonfire::Scene::from_file(campfire);
    scene.set_seed(4294967295u);
    EXPECT_EQ(scene.seed(), 4294967295u);
    EXPECT_TRUE(scene.problems().empty());
    const std::vector<float> first = particles_after(scene, "serial", 3);
    EXPECT_TRUE(same_bits(first, particles_after(scene, "serial", 3)));
    scene.set_seed(1);
    EXPECT_FALSE(same_bits(first, particles_after(scene, "serial", 3)));
}

TEST(PublicApi, SerialAndOpenmpGiveTheSameBits)
{
    if (!has_backend("openmp")) GTEST_SKIP() << "the OpenMP backend is not compiled in";
    const dragonfire::Scene scene = dragonfire::Scene::from_file(campfire);
    const std::vector<float> serial = particles_after(scene, "serial", 5);
    ASSERT_FALSE(serial.empty());
    EXPECT_TRUE(same_bits(serial, particles_after(scene, "openmp", 5)));
}

TEST(PublicApi, TwoSimulationsOnTwoThreadsGiveTheBitsOfEachAlone)
{
    dragonfire::Scene a = dragonfire::Scene::from_file(campfire);
    dragonfire::Scene b = dragonfire::Scene::from_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/torch.json");
    b.set_seed(99);
    // One of them on OpenMP where it is compiled in: its thread pool must
    // not disturb a serial simulation beside it.
    const std::string backend_b = has_backend("openmp") ? "openmp" : "serial";
    const std::vector<float> alone_a = particles_after(a, "serial", 6);
    const std::vector<float> alone_b = particles_after(b, backend_b, 6);
    ASSERT_FALSE(alone_a.empty());
    ASSERT_FALSE(alone_b.empty());

    for (int round = 0; round < 2; ++round) {
        std::vector<float> together_a, together_b;
        std::thread thread_a([&] { together_a = particles_after(a, "serial", 6); });
        std::thread thread_b([&] { together_b = particles_after(b, backend_b, 6); });
        thread_a.join();
        thread_b.join();
        EXPECT_TRUE(same_bits(together_a, alone_a)) << "round " << round;
        EXPECT_TRUE(same_bits(together_b, alone_b)) << "round " << round;
    }
}

TEST(PublicApi, RenderNeedsABufferOfExactlyWidthTimesHeightTimesFour)
{
    dragonfire::Scene scene = dragonfire::Scene::from_file(campfire);
    dragonfire::SimulationOptions options;
    options.backend = "serial";
    dragonfire::Simulation simulation(scene, options);
    simulation.step();
    simulation.step();
    const std::size_t floats = std::size_t(simulation.width()) * simulation.height() * 4;
    std::vector<float> rgba(floats + 1, -1.0f);
    EXPECT_THROW(simulation.render(rgba.data(), floats - 1), dragonfire::Error);
    EXPECT_THROW(simulation.render(rgba.data(), floats + 1), dragonfire::Error);
    EXPECT_EQ(rgba[0], -1.0f);  // nothing written on refusal
    simulation.render(rgba.data(), floats);
    EXPECT_TRUE(std::any_of(rgba.begin(), rgba.begin() + floats, [](float v) { return v > 0.0f; }));
    EXPECT_EQ(rgba[floats], -1.0f);  // nothing past the buffer
}

TEST(PublicApi, WriteFrameWritesTheFilesOfTheCliByteForByte)
{
    TempDir dir;
    ASSERT_EQ(run_cli("simulate '" + campfire + "' -o '" + (dir / "cli").string() +
                          "' --frames 3 --seed 5 --backend serial -q",
                      dir / "err.txt"),
              0)
        << read_text(dir / "err.txt");

    dragonfire::Scene scene = dragonfire::Scene::from_file(campfire);
    scene.set_frames(3);
    scene.set_seed(5);
    dragonfire::SimulationOptions options;
    options.backend = "serial";
    dragonfire::Simulation simulation(scene, options);
    for (int i = 0; i < 3; ++i) {
        simulation.step();
        simulation.write_frame((dir / "api").string());
    }
    for (const char* frame : {"frames/frame.0001.png", "frames/frame.0002.png", "frames/frame.0003.png"}) {
        ASSERT_TRUE(fs::is_regular_file(dir / "api" / frame)) << frame;
        EXPECT_TRUE(read_text(dir / "api" / frame) == read_text(dir / "cli" / frame)) << frame << " differs";
    }
    const std::vector<std::string> api = lines_of(read_text(dir / "api/stats.jsonl"));
    const std::vector<std::string> cli = lines_of(read_text(dir / "cli/stats.jsonl"));
    ASSERT_EQ(api.size(), 3u);
    ASSERT_EQ(cli.size(), 3u);
    for (std::size_t i = 0; i < api.size(); ++i) EXPECT_EQ(without_timings(api[i]), without_timings(cli[i]));
}

TEST(PublicApi, ErrorsCarryTheirKind)
{
    auto kind_of = [](auto&& action) {
        try {
            action();
        } catch (const dragonfire::Error& error) {
            return error.kind();
        }
        ADD_FAILURE() << "no dragonfire::Error thrown";
        return dragonfire::Error::Kind::scene;
    };
    using Kind = dragonfire::Error::Kind;
    const dragonfire::Scene scene = dragonfire::Scene::from_file(campfire);
    EXPECT_EQ(kind_of([] { dragonfire::Scene::from_file("/nonexistent/scene.json"); }), Kind::scene);
    EXPECT_EQ(kind_of([] { dragonfire::Scene::from_json("{"); }), Kind::scene);
    EXPECT_EQ(kind_of([&] {
                  dragonfire::SimulationOptions options;
                  options.backend = "no-such-backend";
                  dragonfire::Simulation simulation(scene, options);
              }),
              Kind::backend);
    EXPECT_EQ(kind_of([&] {
                  dragonfire::SimulationOptions options;
                  options.backend = "serial";
                  options.threads = -1;
                  dragonfire::Simulation simulation(scene, options);
              }),
              Kind::backend);

    TempDir dir;
    std::ofstream(dir / "a_file") << "not a folder";
    dragonfire::SimulationOptions options;
    options.backend = "serial";
    dragonfire::Simulation simulation(scene, options);
    EXPECT_EQ(kind_of([&] { simulation.write_frame((dir / "out").string()); }), Kind::io);  // before step()
    simulation.step();
    EXPECT_EQ(kind_of([&] { simulation.write_frame((dir / "a_file" / "out").string()); }), Kind::io);
    EXPECT_FALSE(fs::exists(dir / "out"));
}
