// The EXR's passes (issue 9 item 6, docs/rendering.md "Passes"): the
// splatter's depth, temperature and motion sums on every backend, bit for bit,
// the values of known particles, and the channels a compositor reads back.
#include "backends/opencl/opencl_backend.h"
#include "backends/registry.h"
#include "backends/serial/serial_backend.h"
#include "core/io/exr_metadata.h"
#include "core/io/image_io.h"
#include "core/model/scene.h"
#include "core/render/camera.h"
#include "core/render/image.h"
#include "core/scene/scene_parse.h"
#include "core/sim/backend.h"
#include "core/sim/simulation.h"
#include "kernels/df_splat.h"

#include "tests/temp_dir.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

namespace fs = std::filesystem;
using dragonfire::testing::TempDir;

constexpr float kFrameTime = 1.0f / 24.0f;

// A camera 2 m from the origin on +Z looking at it, 64 x 48 pixels.
Scene pass_scene()
{
    Scene scene;
    scene.render.width = 64;
    scene.render.height = 48;
    scene.render.camera.position = AnimatedVec3(glm::vec3(0.0f, 0.0f, 2.0f));
    scene.render.camera.look_at = AnimatedVec3(glm::vec3(0.0f, 0.0f, 0.0f));
    scene.render.particle_size = AnimatedFloat(0.2f);
    scene.render.alpha_by_age = false;
    return scene;
}

void add(FireParticles& p, float x, float y, float z, float temperature, float vx = 0.0f, float vy = 0.0f,
         float vz = 0.0f)
{
    p.x.push_back(x);
    p.y.push_back(y);
    p.z.push_back(z);
    p.temperature.push_back(temperature);
    p.age.push_back(0.0f);
    p.vx.push_back(vx);
    p.vy.push_back(vy);
    p.vz.push_back(vz);
}

Image splat_with_passes(Backend& backend, const FireParticles& particles, const df_render_params& params)
{
    Image image;
    image.request.passes = true;
    image.request.frame_time = kFrameTime;
    backend.splat(particles, params, image);
    return image;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b)
{
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

TEST(SplatPasses, OneParticlesDepthTemperatureAndMotion)
{
    const Scene scene = pass_scene();
    const df_render_params p = make_render_params(scene, 0.0);
    FireParticles one;
    // 0.24 m/s right and 0.48 m/s up: 1 cm and 2 cm over a frame at 2 m.
    add(one, 0.0f, 0.0f, 0.0f, 1234.5f, 0.24f, 0.48f, 0.0f);
    const Image image = splat_with_passes(*make_serial_backend(), one, p);
    ASSERT_EQ(image.depth.size(), image.pixels());
    ASSERT_EQ(image.temperature.size(), image.pixels());
    ASSERT_EQ(image.motion.size(), 2 * image.pixels());
    const double px_per_m = p.camera.focal_px / 2.0;
    std::size_t covered = 0;
    for (std::size_t i = 0; i < image.pixels(); ++i) {
        if (image.rgba[i * 4 + 3] == 0.0f) {
            EXPECT_EQ(image.depth[i], Image::kEmptyDepth);
            EXPECT_EQ(image.temperature[i], 0.0f);
            EXPECT_EQ(image.motion[i], 0.0f);
            continue;
        }
        ++covered;
        EXPECT_NEAR(image.depth[i], 2.0, 0.5 / DF_PASS_DEPTH_SCALE) << i;
        EXPECT_NEAR(image.temperature[i], 1234.5, 0.5 / DF_PASS_TEMPERATURE_SCALE) << i;
        EXPECT_NEAR(image.motion[i], 0.01 * px_per_m, 0.5 / DF_PASS_MOTION_SCALE + 1e-4) << i;  // +x right
        EXPECT_NEAR(image.motion[image.pixels() + i], 0.02 * px_per_m, 0.5 / DF_PASS_MOTION_SCALE + 1e-4) << i;  // +y up
    }
    EXPECT_GT(covered, 20u);
}

// Overlapping particles: each pass is the coverage-weighted mean of their
// quantized values, exactly, with the alpha increments as the weights.
TEST(SplatPasses, OverlapGivesTheCoverageWeightedMeanExactly)
{
    const Scene scene = pass_scene();
    const df_render_params p = make_render_params(scene, 0.0);
    FireParticles two;
    add(two, 0.0f, 0.0f, 0.0f, 1500.0f, 0.0f, 0.0f, 0.0f);
    add(two, 0.03f, 0.01f, -0.5f, 900.0f, -1.0f, 0.0f, 0.5f);
    const Image image = splat_with_passes(*make_serial_backend(), two, p);

    std::map<std::size_t, std::pair<double, std::int64_t>> expected;  // pixel -> (weight, depth sum)
    for (std::size_t k = 0; k < 2; ++k) {
        df_splat_particle s;
        ASSERT_TRUE(df_splat_prepare(two.x[k], two.y[k], two.z[k], two.temperature[k], 0.0f, &p, &s));
        df_splat_pass q;
        df_splat_prepare_pass(two.x[k], two.y[k], two.z[k], two.temperature[k], two.vx[k], two.vy[k], two.vz[k],
                              kFrameTime, &p, &q);
        for (int y = s.y0; y <= s.y1; ++y)
            for (int x = s.x0; x <= s.x1; ++x) {
                df_u32 inc[4];
                df_splat_weight(x, y, &s, inc);
                auto& e = expected[std::size_t(y) * scene.render.width + std::size_t(x)];
                e.first += inc[3];
                e.second += std::int64_t(inc[3]) * q.q[0];
            }
    }
    std::size_t between = 0;
    for (const auto& [pixel, e] : expected) {
        if (e.first == 0.0) continue;
        EXPECT_EQ(image.depth[pixel], float(double(e.second) / (e.first * DF_PASS_DEPTH_SCALE))) << pixel;
        between += image.depth[pixel] > 2.0f + 1e-3f && image.depth[pixel] < 2.5f - 1e-3f;
    }
    EXPECT_GT(between, 0u) << "some pixels see both particles";
}

// A random cloud, moving: every backend (OpenCL both by tiles and by
// atomics, OpenMP at several thread counts) gives the serial image and
// passes bit for bit, and asking for passes leaves the beauty's bits alone.
TEST(SplatPasses, EveryBackendMatchesSerialBitForBit)
{
    Scene scene = pass_scene();
    scene.render.width = 150;
    scene.render.height = 90;
    scene.render.particle_size = AnimatedFloat(0.05f);
    const df_render_params p = make_render_params(scene, 0.0);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> across(-0.6f, 0.6f), deep(-1.0f, 1.5f), temp(250.0f, 1600.0f),
        speed(-3.0f, 3.0f);
    FireParticles cloud;
    for (int i = 0; i < 30000; ++i)
        add(cloud, across(rng), across(rng), deep(rng), temp(rng), speed(rng), speed(rng), speed(rng));
    const std::unique_ptr<Backend> serial = make_serial_backend();
    const Image expected = splat_with_passes(*serial, cloud, p);
    Image beauty;
    serial->splat(cloud, p, beauty);
    EXPECT_TRUE(same_bits(beauty.rgba, expected.rgba)) << "passes must not change the beauty";
    EXPECT_TRUE(beauty.depth.empty()) << "no passes unless asked for";

    const auto check = [&](Backend& backend, const std::string& what) {
        SCOPED_TRACE(what);
        const Image got = splat_with_passes(backend, cloud, p);
        EXPECT_TRUE(same_bits(got.rgba, expected.rgba));
        EXPECT_TRUE(same_bits(got.depth, expected.depth));
        EXPECT_TRUE(same_bits(got.temperature, expected.temperature));
        EXPECT_TRUE(same_bits(got.motion, expected.motion));
        Image plain;
        backend.splat(cloud, p, plain);
        EXPECT_TRUE(same_bits(plain.rgba, expected.rgba));
        EXPECT_TRUE(plain.depth.empty());
    };
    const std::vector<std::string> names = available_backends();
    std::size_t checked = 0;
    for (const std::string& name : names) {
        if (name == "serial") continue;
        if (name == "openmp") {
            for (int threads : {1, 2, 3}) {
                BackendOptions options;
                options.threads = threads;
                check(*make_backend(name, options), "openmp, " + std::to_string(threads) + " threads");
                ++checked;
            }
            continue;
        }
        std::unique_ptr<Backend> backend;
        try {
            backend = make_backend(name);
        } catch (const BackendError& e) {
            std::printf("skipping %s: %s\n", name.c_str(), e.what());
            continue;
        }
        if (auto* cl = dynamic_cast<OpenCLBackend*>(backend.get())) {
            for (bool tiles : {true, false}) {
                cl->set_splat_by_tiles(tiles);
                check(*backend, name + (tiles ? ", tiles" : ", atomics"));
            }
        } else {
            check(*backend, name);
        }
        ++checked;
    }
    if (checked == 0) GTEST_SKIP() << "only the serial backend is built";
}

// The EXR ------------------------------------------------------------------------

Scene passes_campfire()
{
    const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
    EXPECT_TRUE(parsed.scene.has_value());
    Scene scene = *parsed.scene;
    scene.fire.particles_per_segment = 600;
    scene.render.width = 160;
    scene.render.height = 120;
    scene.render.passes = true;
    scene.render.exr = true;
    return scene;
}

// Renders frame 12 of the scene on serial and writes its EXR.
Image render_frame(const Scene& scene, const fs::path& file)
{
    const std::unique_ptr<Backend> backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 12; ++f) sim.step();
    Image image;
    sim.render(image);
    const ExrMetadata metadata = exr_metadata(scene, make_camera(scene.render, sim.time()), 12);
    write_exr(image, file, &metadata);
    return image;
}

std::string bytes_of(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ExrPasses, ChannelsReadBackWithTheirValues)
{
    const TempDir dir;
    const Scene scene = passes_campfire();
    const Image image = render_frame(scene, dir.path() / "frame.0012.exr");
    ASSERT_EQ(image.emission.size(), 3 * image.pixels());
    ASSERT_EQ(image.smoke.size(), image.pixels());

    auto in = OIIO::ImageInput::open((dir.path() / "frame.0012.exr").string());
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec spec = in->spec();
    std::vector<std::string> names(spec.channelnames.begin(), spec.channelnames.end());
    std::vector<std::string> sorted = names;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::vector<std::string>{"A", "B", "G", "R", "Z", "emission.B", "emission.G", "emission.R",
                                                 "motion.X", "motion.Y", "smoke.A", "temperature.Y"}));
    EXPECT_EQ(names[spec.alpha_channel], "A");
    ASSERT_GE(spec.z_channel, 0);
    EXPECT_EQ(names[spec.z_channel], "Z");
    std::vector<float> data(image.pixels() * names.size());
    ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data())) << in->geterror();
    in->close();
    const auto channel = [&](const std::string& name) {
        return std::size_t(std::find(names.begin(), names.end(), name) - names.begin());
    };
    const std::size_t n = image.pixels(), stride = names.size();
    const auto half_near = [](float got, float want) { return std::abs(got - want) <= 1e-3f * std::abs(want) + 1e-7f; };
    std::size_t bad = 0, above_one = 0, smoky = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const float* px = data.data() + i * stride;
        for (int c = 0; c < 4; ++c) bad += !half_near(px[channel(std::string(1, "RGBA"[c]))], image.rgba[i * 4 + c]);
        for (int c = 0; c < 3; ++c)
            bad += !half_near(px[channel(std::string("emission.") + "RGB"[c])], image.emission[c * n + i]);
        bad += !half_near(px[channel("smoke.A")], image.smoke[i]);
        // Data passes are 32-bit floats: exact.
        bad += px[channel("Z")] != image.depth[i];
        bad += px[channel("temperature.Y")] != image.temperature[i];
        bad += px[channel("motion.X")] != image.motion[i];
        bad += px[channel("motion.Y")] != image.motion[n + i];
        above_one += px[channel("R")] > 1.0f;
        smoky += image.smoke[i] > 0.0f;
    }
    EXPECT_EQ(bad, 0u);
    EXPECT_GT(above_one, 0u) << "scene-linear: the cores are brighter than 1";
    EXPECT_GT(smoky, 0u) << "the campfire's smoke shows in smoke.A";
}

TEST(ExrPasses, IdenticalRunsGiveIdenticalBytesAndTheHeaderNukeReads)
{
    const TempDir dir;
    const Scene scene = passes_campfire();
    render_frame(scene, dir.path() / "a.exr");
    render_frame(scene, dir.path() / "b.exr");
    const std::string a = bytes_of(dir.path() / "a.exr");
    EXPECT_EQ(a, bytes_of(dir.path() / "b.exr"));
    // OpenEXR's standard attribute names, as Nuke shows them under exr/.
    for (const char* name : {"worldToCamera", "worldToScreen", "worldToNDC", "framesPerSecond", "chromaticities",
                             "dragonfire:frame", "dragonfire:scene_hash", "dragonfire:version"})
        EXPECT_NE(a.find(std::string(name) + '\0'), std::string::npos) << name;
    EXPECT_EQ(a.find("capDate"), std::string::npos) << "no time stamp";
}

// Without render.passes the EXR stays R G B A, and nothing of the passes runs.
TEST(ExrPasses, OffByDefault)
{
    EXPECT_FALSE(Scene{}.render.passes);
    const TempDir dir;
    Scene scene = passes_campfire();
    scene.render.passes = false;
    const Image image = render_frame(scene, dir.path() / "plain.exr");
    EXPECT_TRUE(image.depth.empty() && image.temperature.empty() && image.motion.empty() &&
                image.emission.empty() && image.smoke.empty());
    auto in = OIIO::ImageInput::open((dir.path() / "plain.exr").string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().nchannels, 4);
}

}  // namespace
}  // namespace dragonfire::core
