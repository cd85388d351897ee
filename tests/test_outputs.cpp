// The output files' formats: PLY header and payload, stats.jsonl lines, and
// the atomic writes behind both.
#include "core/io/atomic_file.h"
#include "core/model/fire_particles.h"
#include "core/io/ply_writer.h"
#include "core/render/shading.h"
#include "core/sim/simulation.h"
#include "core/io/stats_writer.h"

#include "tests/temp_dir.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

namespace dragonfire::core {
namespace {

namespace fs = std::filesystem;

using dragonfire::testing::TempDir;

std::string read_bytes(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> folder_entries(const fs::path& folder)
{
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder)) names.push_back(entry.path().filename().string());
    return names;
}

// A minimal PLY reader, independent of the writer: header lines, then the
// little-endian payload: each vertex's 4-byte properties as floats (uint bits
// kept), its uchar properties apart.
struct ParsedPly {
    std::vector<std::string> header_lines;
    std::size_t vertex_count = 0;
    std::vector<std::string> properties;  // "float x", ...
    std::vector<float> payload;           // the 4-byte properties, vertex after vertex
    std::vector<unsigned char> bytes;     // the uchar properties, vertex after vertex
    std::size_t trailing_bytes = 0;       // payload bytes beyond vertex_count vertices
};

ParsedPly parse_ply(const std::string& bytes)
{
    ParsedPly ply;
    const std::string end = "end_header\n";
    const std::size_t header_end = bytes.find(end);
    if (header_end == std::string::npos) throw std::runtime_error("no end_header");
    std::istringstream header(bytes.substr(0, header_end + end.size()));
    for (std::string line; std::getline(header, line);) {
        ply.header_lines.push_back(line);
        if (line.rfind("element vertex ", 0) == 0) ply.vertex_count = std::stoull(line.substr(15));
        if (line.rfind("property ", 0) == 0) ply.properties.push_back(line.substr(9));
    }
    const std::size_t payload_begin = header_end + end.size();
    const std::size_t payload_bytes = bytes.size() - payload_begin;
    std::size_t stride = 0;
    for (const std::string& property : ply.properties) stride += property.rfind("uchar ", 0) == 0 ? 1 : 4;
    const std::size_t expected = ply.vertex_count * stride;
    if (payload_bytes < expected) throw std::runtime_error("payload shorter than the header says");
    ply.trailing_bytes = payload_bytes - expected;
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + payload_begin);
    for (std::size_t v = 0; v < ply.vertex_count; ++v) {
        for (const std::string& property : ply.properties) {
            if (property.rfind("uchar ", 0) == 0) {
                ply.bytes.push_back(*p++);
                continue;
            }
            const std::uint32_t bits = std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
                                       std::uint32_t{p[3]} << 24;
            ply.payload.push_back(std::bit_cast<float>(bits));
            p += 4;
        }
    }
    return ply;
}

FireParticles random_particles(std::size_t n)
{
    FireParticles particles;
    particles.resize(n);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> any(-3.0f, 3.0f);
    for (std::size_t i = 0; i < n; ++i) {
        particles.x[i] = any(rng);
        particles.y[i] = any(rng);
        particles.z[i] = any(rng);
        particles.temperature[i] = 300.0f + 1000.0f * std::abs(any(rng));
        particles.age[i] = std::abs(any(rng));
        particles.vx[i] = any(rng);
        particles.vy[i] = any(rng);
        particles.vz[i] = any(rng);
        particles.id[i] = (std::uint64_t(rng()) << 32) | rng();
    }
    return particles;
}

// PLY ------------------------------------------------------------------------

TEST(PlyWriter, HeaderListsFormatCommentVertexCountAndProperties)
{
    const std::string header = ply_header(12345, 7);
    EXPECT_EQ(header,
              "ply\n"
              "format binary_little_endian 1.0\n"
              "comment dragonfire " DRAGONFIRE_VERSION " frame 7\n"
              "element vertex 12345\n"
              "property float x\n"
              "property float y\n"
              "property float z\n"
              "property float temperature\n"
              "property float age\n"
              "property float vx\n"
              "property float vy\n"
              "property float vz\n"
              "property float density\n"
              "property float pscale\n"
              "property float red\n"
              "property float green\n"
              "property float blue\n"
              "property uint spline\n"
              "property uint id\n"
              "property uchar kind\n"
              "end_header\n");
}

TEST(PlyWriter, PayloadRoundTripsBitForBitAcrossChunkBoundaries)
{
    const TempDir dir;
    // More than one 4096-particle chunk and not a multiple of it.
    const FireParticles particles = random_particles(4096 * 2 + 123);
    const fs::path file = dir.path() / "particles.0003.ply";
    write_ply(particles, 3, file);

    const std::string bytes = read_bytes(file);
    const ParsedPly ply = parse_ply(bytes);
    ASSERT_EQ(ply.header_lines.front(), "ply");
    EXPECT_EQ(ply.header_lines[1], "format binary_little_endian 1.0");
    EXPECT_EQ(ply.header_lines[2], "comment dragonfire " DRAGONFIRE_VERSION " frame 3");
    EXPECT_EQ(ply.vertex_count, particles.size());
    EXPECT_EQ(ply.properties, (std::vector<std::string>{"float x", "float y", "float z", "float temperature",
                                                         "float age", "float vx", "float vy", "float vz",
                                                         "float density", "float pscale", "float red", "float green",
                                                         "float blue", "uint spline", "uint id", "uchar kind"}));
    EXPECT_EQ(ply.trailing_bytes, 0u);
    EXPECT_EQ(bytes.size(), ply_header(particles.size(), 3).size() + particles.size() * ply_vertex_bytes);

    // Without a scene's look: a default scene's particle_size and ramp colour.
    const PlyLook& look = default_ply_look();
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < particles.size(); ++i) {
        const glm::vec3 cd = particle_color(look.render, particles.temperature[i]);
        const std::uint32_t expected[15] = {
            std::bit_cast<std::uint32_t>(particles.x[i]),  std::bit_cast<std::uint32_t>(particles.y[i]),
            std::bit_cast<std::uint32_t>(particles.z[i]),  std::bit_cast<std::uint32_t>(particles.temperature[i]),
            std::bit_cast<std::uint32_t>(particles.age[i]), std::bit_cast<std::uint32_t>(particles.vx[i]),
            std::bit_cast<std::uint32_t>(particles.vy[i]), std::bit_cast<std::uint32_t>(particles.vz[i]),
            0u /* density: fire carries no soot */,        std::bit_cast<std::uint32_t>(0.006f) /* 0.012 m / 2 */,
            std::bit_cast<std::uint32_t>(cd.x),             std::bit_cast<std::uint32_t>(cd.y),
            std::bit_cast<std::uint32_t>(cd.z),             std::uint32_t(particles.id[i] >> 32),
            std::uint32_t(particles.id[i])};
        if (ply.bytes[i] != 0 && ++mismatches <= 5) ADD_FAILURE() << "vertex " << i << ": kind is not 0 (fire)";
        for (int k = 0; k < 15; ++k) {
            const std::uint32_t got = std::bit_cast<std::uint32_t>(ply.payload[i * 15 + k]);
            if (got != expected[k]) {
                if (++mismatches <= 5) ADD_FAILURE() << "vertex " << i << " property " << k << ": got bits " << got
                                                     << ", expected " << expected[k];
            }
        }
    }
    EXPECT_EQ(mismatches, 0u);
}

// Particles made elsewhere than a simulation may lack velocities and ids: they
// are written as zero velocity and the particle's index.
TEST(PlyWriter, AbsentVelocitiesAndIdsAreWrittenAsZeroAndIndex)
{
    const TempDir dir;
    FireParticles particles = random_particles(5);
    for (auto* v : {&particles.vx, &particles.vy, &particles.vz}) v->clear();
    particles.id.clear();
    const fs::path file = dir.path() / "bare.ply";
    write_ply(particles, 1, file);
    const ParsedPly ply = parse_ply(read_bytes(file));
    ASSERT_EQ(ply.payload.size(), 75u);
    for (std::size_t i = 0; i < 5; ++i) {
        for (int k = 5; k < 8; ++k) EXPECT_EQ(ply.payload[i * 15 + k], 0.0f);
        EXPECT_EQ(std::bit_cast<std::uint32_t>(ply.payload[i * 15 + 13]), 0u);
        EXPECT_EQ(std::bit_cast<std::uint32_t>(ply.payload[i * 15 + 14]), std::uint32_t(i));
    }
}

TEST(PlyWriter, ZeroParticlesGiveAValidEmptyFile)
{
    const TempDir dir;
    const fs::path file = dir.path() / "empty.ply";
    write_ply(FireParticles{}, 1, file);
    const std::string bytes = read_bytes(file);
    EXPECT_EQ(bytes, ply_header(0, 1));
    const ParsedPly ply = parse_ply(bytes);
    EXPECT_EQ(ply.vertex_count, 0u);
    EXPECT_EQ(ply.properties.size(), 16u);
    EXPECT_TRUE(ply.payload.empty());
}

// pscale and Cd follow the scene's look: half the billboard diameter, and the
// splatter's colour (here blackbody, hotter particles brighter; the ramp's
// darkening makes colder ones darker).
TEST(PlyWriter, PscaleAndColourAreTheSplattersLook)
{
    const TempDir dir;
    Scene scene;
    scene.render.particle_size = AnimatedFloat(0.03f);
    scene.render.color = ColorMode::blackbody;
    const PlyLook look = ply_look(scene, 0.0);
    FireParticles particles = random_particles(3);
    particles.temperature = {scene.dynamics.start_temperature.at(0.0), 1000.0f, 200.0f};
    const fs::path file = dir.path() / "look.ply";
    write_ply(particles, 1, file, look);
    const ParsedPly ply = parse_ply(read_bytes(file));
    ASSERT_EQ(ply.payload.size(), 45u);
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(ply.payload[i * 15 + 9], 0.015f);
        const glm::vec3 cd = particle_color(look.render, particles.temperature[i]);
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(ply.payload[i * 15 + 10 + c], cd[c]);
            EXPECT_GE(cd[c], 0.0f);
            EXPECT_LE(cd[c], 1.0f);
        }
    }
    // At T_i the blackbody's largest channel is 2^blackbody_exposure = 1; below T0 it is all but black.
    EXPECT_FLOAT_EQ(std::max({ply.payload[10], ply.payload[11], ply.payload[12]}), 1.0f);
    EXPECT_LT(ply.payload[15 + 10], ply.payload[10]);
    EXPECT_LT(ply.payload[30 + 10] + ply.payload[30 + 11] + ply.payload[30 + 12], 1e-6f);
}

TEST(PlyWriter, RefusesColumnsOfDifferentLengths)
{
    const TempDir dir;
    FireParticles particles = random_particles(10);
    particles.age.pop_back();
    const fs::path file = dir.path() / "bad.ply";
    EXPECT_THROW(write_ply(particles, 1, file), std::runtime_error);
    EXPECT_FALSE(fs::exists(file));
    EXPECT_TRUE(folder_entries(dir.path()).empty());
}

TEST(PlyWriter, UnwritableFolderThrowsAndLeavesNothing)
{
    const TempDir dir;
    const fs::path file = dir.path() / "missing_folder" / "p.ply";
    EXPECT_THROW(write_ply(random_particles(3), 1, file), std::exception);
    EXPECT_TRUE(folder_entries(dir.path()).empty());
}

TEST(PlyWriter, ReplacesAnExistingFileWholeAndLeavesNoTemporaryFiles)
{
    const TempDir dir;
    const fs::path file = dir.path() / "particles.0001.ply";
    write_ply(random_particles(5000), 1, file);
    write_ply(random_particles(2), 1, file);
    EXPECT_EQ(parse_ply(read_bytes(file)).vertex_count, 2u);
    EXPECT_EQ(folder_entries(dir.path()), std::vector<std::string>{"particles.0001.ply"});
}

// stats.jsonl ------------------------------------------------------------------

FrameStats sample_stats()
{
    FrameStats stats;
    stats.frame = 4;
    stats.time = 5.0 / 24.0;
    stats.attached_splines = 3;
    stats.separated_splines = 2;
    stats.segments = 17;
    stats.control_points = 51;
    stats.fire_particles = 123456;
    stats.separations = 1;
    stats.flame_length = 0.4375;
    stats.fire_centroid = {0.1f, 0.35f, -0.02f};
    stats.fire_bbox_min = {-0.2f, 0.0f, -0.25f};
    stats.fire_bbox_max = {0.2f, 0.9f, 0.25f};
    stats.timings_ms = {{"emit", 0.01}, {"integrate", 1.5}, {"render", 2.25}};
    stats.transfer_bytes = 4096;
    return stats;
}

TEST(StatsWriter, LineHasEveryFieldWithTheRightType)
{
    const std::string line = format_stats_line(sample_stats(), {"openmp", {{"write_images", 3.0}}});
    EXPECT_EQ(line.find('\n'), std::string::npos) << "one line per frame";
    const nlohmann::json j = nlohmann::json::parse(line);
    ASSERT_TRUE(j.is_object());

    for (const char* key : {"frame", "attached_splines", "separated_splines", "segments", "control_points",
                            "fire_particles", "separations", "transfer_bytes"}) {
        ASSERT_TRUE(j.contains(key)) << key;
        EXPECT_TRUE(j[key].is_number_integer()) << key;
    }
    for (const char* key : {"time", "flame_length"}) {
        ASSERT_TRUE(j.contains(key)) << key;
        EXPECT_TRUE(j[key].is_number()) << key;
    }
    EXPECT_EQ(j["frame"], 5) << "frame is 1-based, matching the file numbers";
    EXPECT_EQ(j["fire_particles"], 123456);
    EXPECT_EQ(j["transfer_bytes"], 4096);
    EXPECT_DOUBLE_EQ(j["time"].get<double>(), 5.0 / 24.0);
    EXPECT_DOUBLE_EQ(j["flame_length"].get<double>(), 0.4375);
    EXPECT_EQ(j["backend"], "openmp");

    ASSERT_TRUE(j["fire_centroid"].is_array());
    ASSERT_EQ(j["fire_centroid"].size(), 3u);
    EXPECT_EQ(j["fire_centroid"][1].get<float>(), 0.35f);
    ASSERT_TRUE(j["fire_bbox"].is_array());
    ASSERT_EQ(j["fire_bbox"].size(), 2u);
    EXPECT_EQ(j["fire_bbox"][0], nlohmann::json::parse("[-0.2, 0.0, -0.25]"));
    EXPECT_EQ(j["fire_bbox"][1], nlohmann::json::parse("[0.2, 0.9, 0.25]"));

    ASSERT_TRUE(j["timings_ms"].is_object());
    EXPECT_EQ(j["timings_ms"].size(), 4u);
    EXPECT_DOUBLE_EQ(j["timings_ms"]["integrate"].get<double>(), 1.5);
    EXPECT_DOUBLE_EQ(j["timings_ms"]["write_images"].get<double>(), 3.0);
}

TEST(StatsWriter, FloatsPrintInShortestFormAndKeysKeepTheirOrder)
{
    const std::string line = format_stats_line(sample_stats(), {"serial", {}});
    EXPECT_NE(line.find("\"fire_centroid\":[0.1,0.35,-0.02]"), std::string::npos) << line;
    EXPECT_LT(line.find("\"frame\""), line.find("\"time\""));
    EXPECT_LT(line.find("\"fire_bbox\""), line.find("\"timings_ms\""));
}

TEST(StatsWriter, ExtraPhaseWithTheSameNameReplacesRatherThanDuplicates)
{
    const std::string line = format_stats_line(sample_stats(), {"serial", {{"render", 9.5}}});
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_EQ(j["timings_ms"].size(), 3u);
    EXPECT_DOUBLE_EQ(j["timings_ms"]["render"].get<double>(), 9.5);
}

TEST(StatsWriter, NonFiniteValuesBecomeNullNotInvalidJson)
{
    FrameStats stats = sample_stats();
    stats.flame_length = std::numeric_limits<double>::quiet_NaN();
    stats.fire_centroid.x = std::numeric_limits<float>::infinity();
    const nlohmann::json j = nlohmann::json::parse(format_stats_line(stats, {"serial", {}}));
    EXPECT_TRUE(j["flame_length"].is_null());
    EXPECT_TRUE(j["fire_centroid"][0].is_null());
}

TEST(StatsWriter, SameStatsGiveTheSameLine)
{
    EXPECT_EQ(format_stats_line(sample_stats(), {"serial", {}}), format_stats_line(sample_stats(), {"serial", {}}));
}

// Atomic writes ------------------------------------------------------------------

TEST(AtomicFile, RewritingLeavesOnlyTheTargetWithTheLatestContent)
{
    const TempDir dir;
    const fs::path file = dir.path() / "stats.jsonl";
    std::string text;
    for (int frame = 1; frame <= 5; ++frame) {
        text += format_stats_line(sample_stats(), {"serial", {}}) + "\n";
        write_file_atomically(file, text);
    }
    EXPECT_EQ(read_bytes(file), text);
    EXPECT_EQ(folder_entries(dir.path()), std::vector<std::string>{"stats.jsonl"});
}

TEST(AtomicFile, FailedWriteLeavesTargetUntouchedAndNoTemporaryFile)
{
    const TempDir dir;
    const fs::path file = dir.path() / "stats.jsonl";
    write_file_atomically(file, "old\n");
    EXPECT_THROW(write_atomically(file,
                                  [](AtomicFile& tmp) {
                                      tmp.write("partial");
                                      throw std::runtime_error("disk full");
                                  }),
                 std::runtime_error);
    EXPECT_EQ(read_bytes(file), "old\n");
    EXPECT_EQ(folder_entries(dir.path()), std::vector<std::string>{"stats.jsonl"});
}

}  // namespace
}  // namespace dragonfire::core
