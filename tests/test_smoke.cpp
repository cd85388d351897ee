// Smoke (issue 8 item 7, docs/model.md "Smoke"): soot puffs leave the cooling
// flame, rise ever slower, drift with the wind, grow and fade; they are
// rendered as absorbing "over" the fire, written to the PLY as kind 1 with
// their density, and are the same bits on every backend and thread count.
#include "backends/registry.h"
#include "core/io/image_io.h"
#include "core/io/ply_writer.h"
#include "core/render/camera.h"
#include "core/render/smoke_composite.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"
#include "core/sim/smoke.h"

#include "tests/image_metrics.h"
#include "tests/temp_dir.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

namespace fs = std::filesystem;
using dragonfire::testing::TempDir;

constexpr float kGrey = 0.5f;
constexpr float kDarker = 0.02f;  // "visibly darker": by more than this in linear light

std::string problems_of(const std::vector<SceneProblem>& problems)
{
    std::string text;
    for (const SceneProblem& p : problems) text += "  " + p.line() + "\n";
    return text;
}

Scene shipped(const std::string& name)
{
    const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/" + name);
    EXPECT_TRUE(parsed.scene) << problems_of(parsed.problems);
    return parsed.scene.value_or(Scene{});
}

// One steady flame with no wind, no separation and no eddies: puffs move by
// their rise alone, so its law can be read off them.
Scene still_scene()
{
    Scene s;
    s.seed = 11;
    s.frames = 120;
    s.fps = 24.0;
    s.emitters.resize(1);
    s.separation.enabled = false;
    s.fire.particles_per_segment = 50;
    s.render.width = 96;
    s.render.height = 72;
    s.smoke.enabled = true;
    s.smoke.rate = AnimatedFloat{240.0f};
    s.smoke.lifetime = AnimatedFloat{1.5f};
    s.smoke.turbulence = AnimatedFloat{0.0f};
    s.smoke.rise_speed = AnimatedFloat{1.0f};
    s.smoke.rise_decay = AnimatedFloat{0.8f};
    s.smoke.growth = AnimatedFloat{0.2f};
    s.smoke.size = AnimatedFloat{0.05f};
    EXPECT_EQ(problems_of(validate_scene(s)), "");
    return s;
}

std::unique_ptr<Backend> backend_or_serial(const std::string& name, int threads = 0)
{
    const std::vector<std::string> names = available_backends();
    BackendOptions options;
    options.threads = threads;
    if (std::find(names.begin(), names.end(), name) == names.end()) return make_backend("serial");
    return make_backend(name, options);
}

// The image over an opaque background, premultiplied "over" (as the PNG).
glm::vec3 over(const Image& image, std::size_t pixel, float background)
{
    const float* px = image.rgba.data() + 4 * pixel;
    return {px[0] + background * (1.0f - px[3]), px[1] + background * (1.0f - px[3]),
            px[2] + background * (1.0f - px[3])};
}

// Pixels darker than the grey background by more than kDarker in every channel,
// and the mean row they lie on.
struct Darkened {
    std::size_t count = 0;
    double mean_row = 0.0;
};

Darkened darkened(const Image& image)
{
    Darkened d;
    for (std::size_t i = 0; i < image.rgba.size() / 4; ++i) {
        const glm::vec3 c = over(image, i, kGrey);
        if (std::max({c.x, c.y, c.z}) < kGrey - kDarker) {
            ++d.count;
            d.mean_row += double(i / static_cast<std::size_t>(image.width));
        }
    }
    if (d.count) d.mean_row /= double(d.count);
    return d;
}

// The image row the point p projects to.
double row_of(const Scene& scene, double t, const glm::vec3& p)
{
    const df_camera c = make_camera(scene.render, t);
    const glm::vec3 v = p - glm::vec3(c.position[0], c.position[1], c.position[2]);
    const float y = glm::dot(v, glm::vec3(c.up[0], c.up[1], c.up[2]));
    const float z = glm::dot(v, glm::vec3(c.forward[0], c.forward[1], c.forward[2]));
    return c.height * 0.5 - c.focal_px * y / z;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b)
{
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

bool identical(const SmokeParticles& a, const SmokeParticles& b)
{
    return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z) && same_bits(a.vx, b.vx) &&
           same_bits(a.vy, b.vy) && same_bits(a.vz, b.vz) && same_bits(a.age, b.age) && same_bits(a.size, b.size) &&
           same_bits(a.density, b.density) && a.id == b.id;
}

std::string read_bytes(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

// A PLY reader of its own, by the header's property names and types.
struct Ply {
    std::vector<std::pair<std::string, std::string>> properties;  // (type, name)
    std::size_t count = 0;
    std::vector<std::map<std::string, double>> rows;
};

Ply parse_ply(const std::string& bytes)
{
    Ply ply;
    const std::string end = "end_header\n";
    const std::size_t header_end = bytes.find(end);
    if (header_end == std::string::npos) return ply;
    std::istringstream header(bytes.substr(0, header_end));
    std::size_t stride = 0;
    for (std::string line; std::getline(header, line);) {
        std::istringstream words(line);
        std::string first, type, name;
        words >> first;
        if (first == "element") words >> name >> ply.count;
        if (first != "property") continue;
        words >> type >> name;
        ply.properties.emplace_back(type, name);
        stride += type == "uchar" ? 1 : 4;
    }
    std::size_t at = header_end + end.size();
    for (std::size_t i = 0; i < ply.count && at + stride <= bytes.size(); ++i) {
        std::map<std::string, double>& row = ply.rows.emplace_back();
        for (const auto& [type, name] : ply.properties) {
            const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + at);
            if (type == "uchar") {
                row[name] = b[0];
                at += 1;
                continue;
            }
            const std::uint32_t word = std::uint32_t{b[0]} | std::uint32_t{b[1]} << 8 | std::uint32_t{b[2]} << 16 |
                                       std::uint32_t{b[3]} << 24;
            row[name] = type == "float" ? double(std::bit_cast<float>(word)) : double(word);
            at += 4;
        }
    }
    return ply;
}

// Off ------------------------------------------------------------------------------

TEST(Smoke, OffByDefaultAndThenNothingOfItRuns)
{
    EXPECT_FALSE(Scene{}.smoke.enabled) << "thesis scenes keep their bits";
    Scene scene = shipped("campfire.json");
    scene.smoke.enabled = false;
    scene.fire.particles_per_segment = 200;
    const auto backend = backend_or_serial("openmp");
    Simulation sim(scene, *backend);
    for (int f = 0; f < 30; ++f) sim.step();
    EXPECT_EQ(sim.smoke().count(), 0u);
    EXPECT_EQ(sim.stats().smoke_particles, 0u);
    for (const auto& [phase, ms] : sim.stats().timings_ms) EXPECT_NE(phase, "smoke");
    const TempDir dir;
    write_ply(sim.fire(), sim.smoke(), 30, dir / "p.ply");
    const Ply ply = parse_ply(read_bytes(dir / "p.ply"));
    ASSERT_EQ(ply.rows.size(), sim.fire().size());
    for (const auto& row : ply.rows) EXPECT_EQ(row.at("kind"), 0.0);
}

// The shipped campfire -----------------------------------------------------------------

// Over a grey background the shipped campfire's smoke visibly darkens the air
// above the flame, in the image, the PNG and the EXR. Smoke does not act back
// on the fire, so the same scene with smoke off is the reference: smoke only
// darkens (its colour is darker than the grey).
TEST(Smoke, CampfireDarkensAGreyBackgroundAboveTheFlame)
{
    Scene scene = shipped("campfire.json");
    ASSERT_TRUE(scene.smoke.enabled) << "the shipped campfire has smoke on";
    scene.render.background = glm::vec3(kGrey);
    Scene off = scene;
    off.smoke.enabled = false;
    const auto backend = backend_or_serial("openmp");
    Simulation sim(scene, *backend), fire_only(off, *backend);
    for (int f = 0; f < scene.frames; ++f) {
        sim.step();
        fire_only.step();
    }
    ASSERT_TRUE(same_bits(sim.fire().x, fire_only.fire().x)) << "smoke does not change the fire";
    Image image, reference;
    sim.render(image);
    fire_only.render(reference);
    const std::size_t pixels = image.rgba.size() / 4;
    std::size_t darker = 0, brighter = 0;
    double mean_row = 0.0;
    for (std::size_t i = 0; i < pixels; ++i) {
        const glm::vec3 a = over(image, i, kGrey), b = over(reference, i, kGrey);
        if (std::max({a.x - b.x, a.y - b.y, a.z - b.z}) > 1e-6f) ++brighter;
        if (std::max({a.x, a.y, a.z}) < std::min({b.x, b.y, b.z}) - kDarker) {
            ++darker;
            mean_row += double(i / static_cast<std::size_t>(image.width));
        }
    }
    mean_row /= std::max<double>(double(darker), 1.0);
    const Darkened dark = darkened(image), fire_dark = darkened(reference);
    std::printf("campfire frame %d over grey: smoke darkens %zu of %zu pixels by > %.2f (%zu puffs); darker than "
                "the background: %zu with smoke, %zu with smoke off\n",
                scene.frames, darker, pixels, kDarker, sim.smoke().count(), dark.count, fire_dark.count);
    RecordProperty("darkened_pixels", std::to_string(darker));
    EXPECT_GT(darker, pixels / 50) << "at least 2 % of the frame";
    EXPECT_EQ(brighter, 0u) << "soot only absorbs";
    EXPECT_GT(dark.count, fire_dark.count + pixels / 50);
    EXPECT_GT(sim.stats().smoke_particles, 500u);
    // Above the flame: the darkened rows lie above (a smaller row index than) the fire's centroid.
    EXPECT_LT(mean_row, row_of(scene, sim.time(), sim.stats().fire_centroid));

    // The same in the files: the PNG over render.background, the EXR premultiplied.
    const TempDir dir;
    std::size_t png_dark[2] = {0, 0}, exr_dark[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
        const Image& im = k == 0 ? image : reference;
        write_png(im, dir / "frame.png", scene.render.background);
        write_exr(im, dir / "frame.exr");
        auto png = OIIO::ImageInput::open((dir / "frame.png").string());
        ASSERT_TRUE(png) << OIIO::geterror();
        std::vector<unsigned char> bytes(pixels * 4);
        ASSERT_TRUE(png->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, bytes.data()));
        // sRGB of 0.48 linear is 184 of 255; the grey background, 0.5, is 188.
        for (std::size_t i = 0; i < pixels; ++i)
            png_dark[k] += std::max({bytes[4 * i], bytes[4 * i + 1], bytes[4 * i + 2]}) < 184 ? 1 : 0;
        auto exr = OIIO::ImageInput::open((dir / "frame.exr").string());
        ASSERT_TRUE(exr) << OIIO::geterror();
        Image from_exr;
        from_exr.resize(im.width, im.height);
        ASSERT_TRUE(exr->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, from_exr.rgba.data()));
        exr_dark[k] = darkened(from_exr).count;
    }
    EXPECT_GT(png_dark[0], png_dark[1] + pixels / 50);
    EXPECT_GT(exr_dark[0], exr_dark[1] + pixels / 50);
}

// Smoke is soft: on the shipped campfire it keeps the fire's figures of issue 8
// item 6 (grain <= 0.03; coarse change, lag 1 over lag 4, about as with smoke off).
TEST(Smoke, CampfireStaysSmoothWithSmoke)
{
    const auto figures = [](const Scene& scene, double& grain, double& ratio) {
        const auto backend = backend_or_serial("openmp");
        Simulation sim(scene, *backend);
        for (int f = 0; f < 24; ++f) sim.step();
        std::vector<Image> frames;
        grain = 0.0;
        for (int f = 0; f < 13; ++f) {
            sim.step();
            Image image;
            sim.render(image);
            grain += test::grain(image) / 13.0;
            frames.push_back(std::move(image));
        }
        ratio = test::coarse_change_ratio(frames);
    };
    Scene scene = shipped("campfire.json");
    double grain = 0.0, ratio = 0.0, grain_off = 0.0, ratio_off = 0.0;
    figures(scene, grain, ratio);
    scene.smoke.enabled = false;
    figures(scene, grain_off, ratio_off);
    std::printf("campfire with smoke: grain %.4f, coarse-change ratio %.3f; smoke off: %.4f, %.3f\n", grain, ratio,
                grain_off, ratio_off);
    EXPECT_LE(grain, 0.03);
    EXPECT_LE(ratio, ratio_off + 0.03);
}

// Backends ---------------------------------------------------------------------------

// Smoke is host code: serial, OpenMP on 1 and 2 threads and OpenCL give the
// same puffs, the same images and the same PLY bytes, frame after frame.
TEST(Smoke, EveryBackendAndThreadCountGivesTheSameSmokeImagesAndPly)
{
    Scene scene = shipped("campfire.json");
    scene.fire.particles_per_segment = 300;
    scene.render.width = 160;
    scene.render.height = 120;
    const auto reference_backend = make_backend("serial");
    Simulation reference(scene, *reference_backend);
    std::vector<std::unique_ptr<Backend>> backends;
    std::vector<std::string> labels;
    const std::vector<std::string> names = available_backends();
    const auto has = [&](const char* n) { return std::find(names.begin(), names.end(), n) != names.end(); };
    if (has("openmp")) {
        for (int threads : {1, 2}) {
            BackendOptions options;
            options.threads = threads;
            backends.push_back(make_backend("openmp", options));
            labels.push_back("openmp x" + std::to_string(threads));
        }
    }
    if (has("opencl")) {
        try {
            backends.push_back(make_backend("opencl"));
            labels.push_back("opencl");
        } catch (const std::exception& e) {
            std::printf("opencl cannot start here: %s\n", e.what());
        }
    }
    // The portable build compiles the serial reference alone: nothing to compare.
    if (backends.empty()) GTEST_SKIP() << "no backend besides serial in this build";
    std::vector<Simulation> sims;
    for (auto& b : backends) sims.emplace_back(scene, *b);
    const TempDir dir;
    for (int f = 0; f < 30; ++f) {
        reference.step();
        for (Simulation& s : sims) s.step();
        if (f % 10 != 9) continue;
        Image ref_image;
        reference.render(ref_image);
        write_ply(reference.fire(), reference.smoke(), f + 1, dir / "reference.ply");
        ASSERT_GT(reference.smoke().count(), 0u);
        for (std::size_t i = 0; i < sims.size(); ++i) {
            EXPECT_TRUE(identical(sims[i].smoke(), reference.smoke())) << labels[i] << ", frame " << f + 1;
            Image image;
            sims[i].render(image);
            EXPECT_TRUE(same_bits(image.rgba, ref_image.rgba)) << labels[i] << ", frame " << f + 1;
            write_ply(sims[i].fire(), sims[i].smoke(), f + 1, dir / "other.ply");
            EXPECT_TRUE(read_bytes(dir / "other.ply") == read_bytes(dir / "reference.ply"))
                << labels[i] << ", frame " << f + 1;
        }
    }
}

TEST(Smoke, SameSeedSameSmokeAnotherSeedOtherSmoke)
{
    Scene scene = still_scene();
    const auto backend = make_backend("serial");
    Simulation a(scene, *backend), b(scene, *backend);
    scene.seed += 1;
    Simulation c(scene, *backend);
    for (int f = 0; f < 24; ++f) {
        a.step();
        b.step();
        c.step();
    }
    EXPECT_TRUE(identical(a.smoke(), b.smoke()));
    EXPECT_FALSE(same_bits(a.smoke().x, c.smoke().x));
}

// Dynamics ---------------------------------------------------------------------------

// With no wind and no eddies a puff rises at rise_speed e^(-age / rise_decay)
// (plus its small lateral spread), grows linearly, fades in and out, and lives
// 0.75 to 1.25 lifetimes; the count settles at rate x mean lifetime.
TEST(Smoke, PuffsRiseEverSlowerGrowFadeAndDie)
{
    const Scene scene = still_scene();
    const auto backend = make_backend("serial");
    Simulation sim(scene, *backend);
    for (int f = 0; f < 96; ++f) sim.step();  // 4 s: past the longest life
    const SmokeParticles& p = sim.smoke();
    ASSERT_GT(p.count(), 100u);
    const float rise = 1.0f, decay = 0.8f, lifetime = 1.5f, growth = 0.2f, size = 0.05f, density = 0.15f;
    const float dt = 1.0f / 24.0f;
    double worst_rise = 0.0;
    float oldest = 0.0f;
    for (std::size_t i = 0; i < p.count(); ++i) {
        oldest = std::max(oldest, p.age[i]);
        EXPECT_LT(p.age[i], 1.25f * lifetime);
        EXPECT_NEAR(p.size[i], size + growth * p.age[i], 1e-6f);
        const float spread = size / p.size[i];
        EXPECT_LE(p.density[i], density * spread * spread * 1.000001f);
        EXPECT_NEAR(p.density[i], density * spread * spread * smoke_fade(p.age[i] / p.lifetime[i]), 1e-6f);
        if (p.age[i] < dt) continue;  // born this frame: its velocity is the one at birth
        // The frame's mean of rise e^(-a/decay) over [age - dt, age].
        const float expected = rise * decay * (std::exp(-(p.age[i] - dt) / decay) - std::exp(-p.age[i] / decay)) / dt;
        worst_rise = std::max(worst_rise, double(std::abs(p.vy[i] - expected) / expected));
    }
    EXPECT_GT(oldest, lifetime) << "some puffs outlive the mean lifetime";
    EXPECT_LT(worst_rise, 0.01) << "Euler over 2 substeps follows the exponential within 1 %";
    // Steady state: 240 puffs/s x 1.5 s from one flame.
    EXPECT_NEAR(double(p.count()), 240.0 * 1.5, 0.1 * 240.0 * 1.5);
    // Young puffs are faint, middle-aged ones at full density.
    EXPECT_NEAR(smoke_fade(0.0f), 0.0f, 0.0f);
    EXPECT_NEAR(smoke_fade(1.0f), 0.0f, 0.0f);
    EXPECT_NEAR(smoke_fade(0.3f), 1.0f, 1e-6f);
}

TEST(Smoke, PuffsDriftWithTheWind)
{
    Scene scene = still_scene();
    WindSettings wind;
    wind.type = WindType::uniform;
    wind.strength = AnimatedFloat{0.6f};
    wind.direction = AnimatedVec3{glm::vec3(0.0f, 0.0f, 1.0f)};
    scene.wind.push_back(wind);
    scene.dynamics.wind_weight = AnimatedFloat{0.5f};
    const auto backend = make_backend("serial");
    Simulation sim(scene, *backend);
    for (int f = 0; f < 48; ++f) sim.step();
    const SmokeParticles& p = sim.smoke();
    ASSERT_GT(p.count(), 100u);
    double vz = 0.0, vx = 0.0;
    for (std::size_t i = 0; i < p.count(); ++i) {
        vz += p.vz[i];
        vx += p.vx[i];
    }
    vz /= double(p.count());
    vx /= double(p.count());
    // alpha x strength, plus the lateral spread whose mean is ~0.
    EXPECT_NEAR(vz, 0.3, 0.03);
    EXPECT_NEAR(vx, 0.0, 0.03);
}

// A puff keeps its id from frame to frame, and its reported velocity is its
// motion over the frame just simulated. Ids never clash with fire ids.
TEST(Smoke, IdsAreUniqueKeptAcrossFramesAndVelocityIsTheMotion)
{
    Scene scene = shipped("campfire.json");
    scene.fire.particles_per_segment = 200;
    const auto backend = make_backend("serial");
    Simulation sim(scene, *backend);
    for (int f = 0; f < 20; ++f) sim.step();
    std::map<std::uint64_t, glm::vec3> before;
    for (std::size_t i = 0; i < sim.smoke().count(); ++i)
        before[sim.smoke().id[i]] = {sim.smoke().x[i], sim.smoke().y[i], sim.smoke().z[i]};
    sim.step();
    const SmokeParticles& p = sim.smoke();
    std::set<std::uint64_t> ids;
    std::size_t kept = 0;
    const float dt = float(1.0 / scene.fps);
    for (std::size_t i = 0; i < p.count(); ++i) {
        EXPECT_TRUE(ids.insert(p.id[i]).second) << "id " << p.id[i] << " twice";
        EXPECT_NE(p.id[i] & kSmokeIdBit, 0u);
        const auto found = before.find(p.id[i]);
        if (found == before.end()) continue;
        ++kept;
        const glm::vec3 moved = glm::vec3(p.x[i], p.y[i], p.z[i]) - found->second;
        const glm::vec3 step = glm::vec3(p.vx[i], p.vy[i], p.vz[i]) * dt;
        EXPECT_LT(glm::length(moved - step), 1e-5f) << "puff " << i;
    }
    EXPECT_GT(kept, before.size() * 9 / 10) << "most puffs live on to the next frame";
    for (std::uint64_t id : sim.fire().id) EXPECT_EQ(ids.count(id), 0u);
}

// Rendering --------------------------------------------------------------------------

TEST(SmokeRender, CompositesOverPremultiplied)
{
    Image image;
    image.resize(2, 1);
    const float fire[4] = {0.6f, 0.3f, 0.1f, 0.5f};
    std::copy(fire, fire + 4, image.pixel(0, 0));
    std::copy(fire, fire + 4, image.pixel(1, 0));
    const std::vector<float> depth = {0.7f, 0.0f};
    const glm::vec3 soot(0.05f, 0.04f, 0.03f);
    composite_smoke(depth, soot, image);
    const float a = 1.0f - std::exp(-0.7f);
    EXPECT_FLOAT_EQ(image.pixel(0, 0)[0], soot.x * a + 0.6f * (1.0f - a));
    EXPECT_FLOAT_EQ(image.pixel(0, 0)[1], soot.y * a + 0.3f * (1.0f - a));
    EXPECT_FLOAT_EQ(image.pixel(0, 0)[2], soot.z * a + 0.1f * (1.0f - a));
    EXPECT_FLOAT_EQ(image.pixel(0, 0)[3], a + 0.5f * (1.0f - a));
    for (int c = 0; c < 4; ++c) EXPECT_EQ(image.pixel(1, 0)[c], fire[c]) << "no depth, no change";
}

// A puff's optical depth uses the fire splat's footprint: its centre pixel
// carries the puff's density, nothing outside its projected radius, and the
// total over the image (its soot) is kept when it is too far to cover a pixel.
TEST(SmokeRender, DepthFollowsTheFireFootprint)
{
    Scene scene = still_scene();
    scene.render.width = 200;
    scene.render.height = 200;
    scene.render.camera.position = AnimatedVec3{glm::vec3(0.0f, 0.0f, 2.0f)};
    scene.render.camera.look_at = AnimatedVec3{glm::vec3(0.0f)};
    const df_render_params params = make_render_params(scene, 0.0);
    SmokeParticles puff;
    puff.resize(1);
    puff.size[0] = 0.2f;
    puff.density[0] = 0.4f;
    std::vector<float> depth;
    accumulate_smoke_depth(puff, params, depth);
    const float radius_px = 0.5f * 0.2f * params.camera.focal_px / 2.0f;
    double total = 0.0;
    float peak = 0.0f;
    for (int y = 0; y < 200; ++y) {
        for (int x = 0; x < 200; ++x) {
            const float d = depth[std::size_t(y) * 200 + std::size_t(x)];
            total += d;
            peak = std::max(peak, d);
            if (std::hypot(x + 0.5f - 100.0f, y + 0.5f - 100.0f) > radius_px + 1e-3f) EXPECT_EQ(d, 0.0f);
        }
    }
    EXPECT_NEAR(peak, 0.4f, 0.4f * 0.01f);
    const double expected_total = 0.4 * M_PI * radius_px * radius_px / 3.0;  // the falloff's integral
    EXPECT_NEAR(total, expected_total, 0.02 * expected_total);
    // 100 times farther: under a pixel across, the same soot.
    puff.z[0] = -198.0f;
    accumulate_smoke_depth(puff, params, depth);
    double far_total = 0.0;
    for (float d : depth) far_total += d;
    const double far_radius = radius_px / 100.0;
    EXPECT_NEAR(far_total, 0.4 * M_PI * far_radius * far_radius / 3.0, 0.1 * 0.4 * M_PI * far_radius * far_radius / 3.0);
}

// PLY --------------------------------------------------------------------------------

TEST(SmokePly, FireThenSmokeWithKindAndDensity)
{
    const Scene scene = still_scene();
    const auto backend = make_backend("serial");
    Simulation sim(scene, *backend);
    for (int f = 0; f < 12; ++f) sim.step();
    const TempDir dir;
    write_ply(sim.fire(), sim.smoke(), 12, dir / "p.ply", ply_look(scene, sim.time()));
    const std::string bytes = read_bytes(dir / "p.ply");
    const Ply ply = parse_ply(bytes);
    const std::size_t fires = sim.fire().size(), puffs = sim.smoke().count();
    ASSERT_GT(fires, 0u);
    ASSERT_GT(puffs, 0u);
    ASSERT_EQ(ply.count, fires + puffs);
    ASSERT_EQ(ply.rows.size(), fires + puffs);
    EXPECT_EQ(bytes.size(), ply_header(fires + puffs, 12).size() + (fires + puffs) * ply_vertex_bytes);
    const std::vector<std::pair<std::string, std::string>> layout = {
        {"float", "x"},  {"float", "y"},  {"float", "z"},       {"float", "temperature"}, {"float", "age"},
        {"float", "vx"}, {"float", "vy"}, {"float", "vz"},      {"float", "density"},     {"float", "pscale"},
        {"float", "red"}, {"float", "green"}, {"float", "blue"}, {"uint", "spline"},      {"uint", "id"},
        {"uchar", "kind"}};
    EXPECT_EQ(ply.properties, layout);
    for (std::size_t i = 0; i < fires; ++i) {
        EXPECT_EQ(ply.rows[i].at("kind"), 0.0);
        EXPECT_EQ(ply.rows[i].at("density"), 0.0);
        EXPECT_EQ(ply.rows[i].at("x"), double(sim.fire().x[i]));
        EXPECT_EQ(ply.rows[i].at("pscale"), double(0.5f * scene.render.particle_size.at(sim.time())));
    }
    const SmokeParticles& p = sim.smoke();
    for (std::size_t i = 0; i < puffs; ++i) {
        const auto& row = ply.rows[fires + i];
        EXPECT_EQ(row.at("kind"), 1.0);
        EXPECT_EQ(row.at("density"), double(p.density[i]));
        EXPECT_EQ(row.at("y"), double(p.y[i]));
        EXPECT_EQ(row.at("vy"), double(p.vy[i]));
        EXPECT_EQ(row.at("age"), double(p.age[i]));
        // A puff's render radius is half its current diameter; its colour the soot's.
        EXPECT_EQ(row.at("pscale"), double(0.5f * p.size[i]));
        EXPECT_EQ(row.at("red"), double(scene.smoke.color.x));
        EXPECT_EQ(row.at("blue"), double(scene.smoke.color.z));
        const std::uint64_t id = (std::uint64_t(row.at("spline")) << 32) | std::uint64_t(row.at("id"));
        EXPECT_EQ(id, p.id[i]);
    }
}

// Scene keys -------------------------------------------------------------------------

bool has_problem(const std::vector<SceneProblem>& problems, const std::string& path, const std::string& part)
{
    return std::any_of(problems.begin(), problems.end(), [&](const SceneProblem& p) {
        return p.path == path && p.message.find(part) != std::string::npos;
    });
}

TEST(SmokeScene, KeysAreReadWithKeyframes)
{
    const SceneParseResult r = parse_scene_text(R"({"emitters": [{}], "smoke": {"enabled": true,
        "rate": {"keyframes": [[0, 10], [1, 100]]}, "lifetime": 4, "density": 0.5, "size": 0.1, "growth": 0.3,
        "rise_speed": 1.2, "rise_decay": 2, "turbulence": 0.4, "color": [0.1, 0.2, 0.3]}})");
    ASSERT_TRUE(r.scene) << problems_of(r.problems);
    const SmokeSettings& s = r.scene->smoke;
    EXPECT_TRUE(s.enabled);
    EXPECT_FLOAT_EQ(s.rate.at(0.5), 55.0f);
    EXPECT_FLOAT_EQ(s.lifetime.at(0.0), 4.0f);
    EXPECT_FLOAT_EQ(s.density.at(0.0), 0.5f);
    EXPECT_FLOAT_EQ(s.size.at(0.0), 0.1f);
    EXPECT_FLOAT_EQ(s.growth.at(0.0), 0.3f);
    EXPECT_FLOAT_EQ(s.rise_speed.at(0.0), 1.2f);
    EXPECT_FLOAT_EQ(s.rise_decay.at(0.0), 2.0f);
    EXPECT_FLOAT_EQ(s.turbulence.at(0.0), 0.4f);
    EXPECT_EQ(s.color, glm::vec3(0.1f, 0.2f, 0.3f));
}

TEST(SmokeScene, HostileValuesGetOneClearLineEach)
{
    const SceneParseResult r = parse_scene_text(R"({"emitters": [{}], "smoke": {"enabled": "yes", "lifetime": -1,
        "rate": 1e9, "density": "thick", "rise_decay": 0, "color": [0.1, -0.2, 0.3], "colour": 1}})");
    EXPECT_FALSE(r.scene);
    for (const char* path : {"smoke.enabled", "smoke.lifetime", "smoke.rate", "smoke.density", "smoke.rise_decay",
                             "smoke.color[1]", "smoke.colour"}) {
        EXPECT_TRUE(has_problem(r.problems, path, "")) << path << "\n" << problems_of(r.problems);
    }
    for (const SceneProblem& p : r.problems) EXPECT_EQ(p.line().find('\n'), std::string::npos) << p.line();

    // Built in code: NaN is refused as a file's value would be.
    Scene scene = still_scene();
    scene.smoke.rate = AnimatedFloat{std::numeric_limits<float>::quiet_NaN()};
    EXPECT_TRUE(has_problem(validate_scene(scene), "smoke.rate", "finite")) << problems_of(validate_scene(scene));
}

// A rate and life that would need more memory than there is are refused
// before anything runs, naming smoke.rate; smoke counts in the budget only when on.
TEST(SmokeScene, TheMemoryBudgetCountsPuffs)
{
    Scene scene = still_scene();
    scene.smoke.enabled = false;
    const std::uint64_t off = estimate_frame_bytes(scene);
    scene.smoke.enabled = true;
    const std::uint64_t on = estimate_frame_bytes(scene);
    EXPECT_GT(on, off);
    scene.smoke.rate = AnimatedFloat{1e6f};
    scene.smoke.lifetime = AnimatedFloat{3600.0f};
    scene.emitters[0].splines = 1000;
    const std::vector<SceneProblem> problems = validate_scene(scene);
    EXPECT_TRUE(has_problem(problems, "smoke.rate", "soot puffs alive")) << problems_of(problems);
    EXPECT_EQ(problems.size(), 1u) << problems_of(problems);
}

}  // namespace
}  // namespace dragonfire::core
