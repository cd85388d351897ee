// The first renderer: pinhole camera, fixed-point particle splatting, shading
// switches, and PNG/EXR output through OpenImageIO.
#include "backends/serial/serial_backend.h"
#include "core/render/camera.h"
#include "core/render/display.h"
#include "core/io/image_io.h"
#include "kernels/df_splat.h"

#include <OpenImageIO/imageio.h>
#include <glm/geometric.hpp>
#include "tests/temp_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace dragonfire::core {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 160;
constexpr int kHeight = 120;

// A camera 2 m up the +Z axis looking at the origin, +Y up.
Scene test_scene()
{
    Scene scene;
    scene.render.width = kWidth;
    scene.render.height = kHeight;
    scene.render.camera.position = glm::vec3(0.0f, 0.0f, 2.0f);
    scene.render.camera.look_at = glm::vec3(0.0f, 0.0f, 0.0f);
    scene.render.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    scene.render.camera.fov = 40.0f;
    scene.render.particle_size = 0.05f;  // ~2 px radius
    scene.dynamics.ambient_temperature = 300.0f;
    scene.dynamics.start_temperature = 1500.0f;
    scene.dynamics.max_age = 1.0f;
    return scene;
}

void add_particle(FireParticles& p, float x, float y, float z, float temperature, float age)
{
    p.x.push_back(x);
    p.y.push_back(y);
    p.z.push_back(z);
    p.temperature.push_back(temperature);
    p.age.push_back(age);
}

Image render(const FireParticles& particles, const df_render_params& params)
{
    Image image;
    splat_serial(particles, params, image);
    return image;
}

double channel_sum(const Image& image, int channel)
{
    double sum = 0.0;
    for (std::size_t i = static_cast<std::size_t>(channel); i < image.rgba.size(); i += 4) sum += image.rgba[i];
    return sum;
}

bool all_zero(const Image& image)
{
    return std::all_of(image.rgba.begin(), image.rgba.end(), [](float v) { return v == 0.0f; });
}

using dragonfire::testing::TempDir;

// Camera ------------------------------------------------------------------------

TEST(RenderCamera, ParamsFollowTheSceneAtTimeT)
{
    Scene scene = test_scene();
    scene.render.exposure = AnimatedFloat({{0.0, 1.0f}, {2.0, 3.0f}});
    scene.dynamics.ambient_temperature = AnimatedFloat({{0.0, 300.0f}, {2.0, 400.0f}});
    scene.dynamics.start_temperature = 1200.0f;
    scene.dynamics.max_age = 0.5f;
    scene.render.darkening = false;
    scene.render.alpha_by_age = true;
    const df_render_params p = make_render_params(scene, 1.0);
    EXPECT_FLOAT_EQ(p.exposure, 2.0f);
    EXPECT_FLOAT_EQ(p.ambient_temperature, 350.0f);
    EXPECT_FLOAT_EQ(p.start_temperature, 1200.0f);
    EXPECT_FLOAT_EQ(p.max_age, 0.5f);
    EXPECT_FLOAT_EQ(p.inv_max_age, 2.0f);
    EXPECT_FLOAT_EQ(p.inv_temperature_range, 1.0f / 850.0f);
    EXPECT_EQ(p.darkening, 0);
    EXPECT_EQ(p.alpha_by_age, 1);
    EXPECT_FLOAT_EQ(p.particle_size, 0.05f);
    EXPECT_EQ(p.camera.width, kWidth);
    EXPECT_EQ(p.camera.height, kHeight);
    const double focal = 0.5 * kHeight / std::tan(20.0 * M_PI / 180.0);
    EXPECT_NEAR(p.camera.focal_px, focal, 1e-4 * focal);
    EXPECT_NEAR(p.radius_scale_px, 0.5 * 0.05 * focal, 1e-4);
}

TEST(RenderCamera, BasisIsOrthonormalAndRightHanded)
{
    const df_camera c = make_camera(test_scene().render, 0.0);
    EXPECT_FLOAT_EQ(c.forward[2], -1.0f);
    EXPECT_FLOAT_EQ(c.right[0], 1.0f);  // looking down -Z with +Y up: +X is right
    EXPECT_FLOAT_EQ(c.up[1], 1.0f);
}

TEST(RenderCamera, UpParallelToViewStillGivesAFiniteBasis)
{
    Scene scene = test_scene();
    scene.render.camera.up = glm::vec3(0.0f, 0.0f, 1.0f);  // along the view axis
    for (const glm::vec3 look : {glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, 2.0f)}) {  // second: look_at == position
        scene.render.camera.look_at = look;
        const df_camera c = make_camera(scene.render, 0.0);
        const glm::vec3 r(c.right[0], c.right[1], c.right[2]);
        const glm::vec3 u(c.up[0], c.up[1], c.up[2]);
        const glm::vec3 f(c.forward[0], c.forward[1], c.forward[2]);
        for (const glm::vec3& v : {r, u, f}) {
            ASSERT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z));
            EXPECT_NEAR(glm::length(v), 1.0f, 1e-6f);
        }
        EXPECT_NEAR(glm::dot(r, u), 0.0f, 1e-6f);
        EXPECT_NEAR(glm::dot(r, f), 0.0f, 1e-6f);
        EXPECT_NEAR(glm::dot(u, f), 0.0f, 1e-6f);
    }
}

TEST(RenderCamera, OpticalAxisProjectsToTheImageCentre)
{
    Scene scene = test_scene();
    scene.render.camera.position = glm::vec3(1.0f, 2.0f, 3.0f);
    scene.render.camera.look_at = glm::vec3(-2.0f, 0.5f, -1.0f);
    const df_render_params p = make_render_params(scene, 0.0);
    df_splat_particle s;
    // A point on the axis halfway to the look-at point.
    ASSERT_TRUE(df_splat_prepare(-0.5f, 1.25f, 1.0f, 1500.0f, 0.0f, &p, &s));
    EXPECT_NEAR(s.sx, kWidth * 0.5f, 1e-4f);
    EXPECT_NEAR(s.sy, kHeight * 0.5f, 1e-4f);
}

TEST(RenderCamera, OffAxisPointsLandWhereThePinholePutsThem)
{
    const df_render_params p = make_render_params(test_scene(), 0.0);
    df_splat_particle s;
    // 0.5 m right of and 0.25 m above the axis at 2 m depth; image y grows down.
    ASSERT_TRUE(df_splat_prepare(0.5f, 0.25f, 0.0f, 1500.0f, 0.0f, &p, &s));
    EXPECT_NEAR(s.sx, kWidth * 0.5f + p.camera.focal_px * 0.5f / 2.0f, 1e-3f);
    EXPECT_NEAR(s.sy, kHeight * 0.5f - p.camera.focal_px * 0.25f / 2.0f, 1e-3f);
    EXPECT_NEAR(s.radius, p.radius_scale_px / 2.0f, 1e-4f);
    EXPECT_GT(s.radius, p.min_radius_px);
}

TEST(RenderCamera, PointsBehindTheCameraAreSkipped)
{
    const df_render_params p = make_render_params(test_scene(), 0.0);
    df_splat_particle s;
    EXPECT_FALSE(df_splat_prepare(0.0f, 0.0f, 3.0f, 1500.0f, 0.0f, &p, &s));   // behind
    EXPECT_FALSE(df_splat_prepare(0.0f, 0.0f, 2.0f, 1500.0f, 0.0f, &p, &s));   // at the eye
    EXPECT_FALSE(df_splat_prepare(0.0f, 0.0f, 1.9995f, 1500.0f, 0.0f, &p, &s)); // inside the near plane
    EXPECT_FALSE(df_splat_prepare(50.0f, 0.0f, 0.0f, 1500.0f, 0.0f, &p, &s));  // off-screen
    FireParticles particles;
    add_particle(particles, 0.0f, 0.0f, 3.0f, 1500.0f, 0.0f);
    add_particle(particles, 0.1f, -0.1f, 9.0f, 1500.0f, 0.0f);
    EXPECT_TRUE(all_zero(render(particles, p)));
}

// Splatting -------------------------------------------------------------------

TEST(RenderSplat, NoParticlesGiveExactlyTransparentBlack)
{
    const Image image = render(FireParticles{}, make_render_params(test_scene(), 0.0));
    EXPECT_EQ(image.width, kWidth);
    EXPECT_EQ(image.height, kHeight);
    ASSERT_EQ(image.rgba.size(), static_cast<std::size_t>(kWidth * kHeight * 4));
    EXPECT_TRUE(all_zero(image));
}

TEST(RenderSplat, SingleParticleFootprintIsSymmetric)
{
    Scene scene = test_scene();
    scene.render.particle_size = 0.4f;  // ~16 px radius
    const df_render_params p = make_render_params(scene, 0.0);
    FireParticles particles;
    add_particle(particles, 0.0f, 0.0f, 0.0f, 1200.0f, 0.2f);
    const Image image = render(particles, p);
    int lit = 0;
    for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < kWidth; ++x) {
            const float* a = image.pixel(x, y);
            const float* mx = image.pixel(kWidth - 1 - x, y);
            const float* my = image.pixel(x, kHeight - 1 - y);
            for (int c = 0; c < 4; ++c) {
                ASSERT_EQ(a[c], mx[c]) << "x mirror at " << x << "," << y;
                ASSERT_EQ(a[c], my[c]) << "y mirror at " << x << "," << y;
            }
            lit += a[3] > 0.0f;
        }
    }
    EXPECT_GT(lit, 100);
    // Brightest at the centre, dark far from it.
    EXPECT_GT(image.pixel(kWidth / 2, kHeight / 2)[3], image.pixel(kWidth / 2 + 8, kHeight / 2)[3]);
    EXPECT_EQ(image.pixel(0, 0)[3], 0.0f);
}

TEST(RenderSplat, FootprintEnergyMatchesTheFalloffIntegral)
{
    Scene scene = test_scene();
    scene.render.particle_size = 0.25f;  // ~10 px radius
    const df_render_params p = make_render_params(scene, 0.0);
    df_splat_particle s;
    ASSERT_TRUE(df_splat_prepare(0.013f, -0.021f, 0.0f, 1500.0f, 0.0f, &p, &s));
    ASSERT_GT(s.radius, 8.0f);
    ASSERT_LT(s.radius, 20.0f);
    EXPECT_FLOAT_EQ(s.peak[3], DF_SPLAT_SCALE);  // fresh, full size: full coverage
    double alpha_counts = 0.0;
    for (int y = s.y0; y <= s.y1; ++y)
        for (int x = s.x0; x <= s.x1; ++x) {
            df_u32 inc[4];
            df_splat_weight(x, y, &s, inc);
            alpha_counts += inc[3];
        }
    // (1 - d^2/r^2)^2 integrates to pi r^2 / 3 over the disc.
    const double expected = M_PI * s.radius * s.radius / 3.0 * s.peak[3];
    EXPECT_NEAR(alpha_counts, expected, 0.01 * expected);

    // The image holds 1 - exp(-sum): undoing the tone curve gives the same total.
    FireParticles particles;
    add_particle(particles, 0.013f, -0.021f, 0.0f, 1500.0f, 0.0f);
    const Image image = render(particles, p);
    double recovered = 0.0;
    for (std::size_t i = 3; i < image.rgba.size(); i += 4) recovered -= std::log1p(-double(image.rgba[i]));
    EXPECT_NEAR(recovered * DF_SPLAT_SCALE, alpha_counts, 1e-3 * alpha_counts);
}

TEST(RenderSplat, SubPixelParticlesKeepTheEnergyOfTheirTrueSize)
{
    Scene scene = test_scene();
    scene.render.particle_size = 0.01f;  // ~0.4 px radius at 2 m
    const df_render_params p = make_render_params(scene, 0.0);
    df_splat_particle s;
    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 1500.0f, 0.0f, &p, &s));
    EXPECT_FLOAT_EQ(s.radius, p.min_radius_px);
    const float true_radius = p.radius_scale_px / 2.0f;
    EXPECT_NEAR(s.peak[3], DF_SPLAT_SCALE * true_radius * true_radius, 0.01f * s.peak[3]);
}

TEST(RenderSplat, HotterIsBrighterAndYellowerWithDarkening)
{
    Scene scene = test_scene();
    scene.render.alpha_by_age = false;
    scene.render.darkening = true;
    df_render_params p = make_render_params(scene, 0.0);
    df_splat_particle hot, cold;
    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 1400.0f, 0.0f, &p, &hot));
    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 600.0f, 0.0f, &p, &cold));
    EXPECT_GT(hot.peak[0], cold.peak[0]);
    EXPECT_GT(hot.peak[1] / hot.peak[0], cold.peak[1] / cold.peak[0]);
    EXPECT_EQ(hot.peak[3], cold.peak[3]);  // temperature changes colour, not coverage
    df_splat_particle ambient;
    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 300.0f, 0.0f, &p, &ambient));
    EXPECT_EQ(ambient.peak[0], 0.0f);  // darkening falls to 0 at T0
    EXPECT_GT(ambient.peak[3], 0.0f);

    // The same in the finished image.
    FireParticles a, b;
    add_particle(a, 0.0f, 0.0f, 0.0f, 1400.0f, 0.0f);
    add_particle(b, 0.0f, 0.0f, 0.0f, 600.0f, 0.0f);
    const Image ia = render(a, p), ib = render(b, p);
    EXPECT_GT(channel_sum(ia, 0), channel_sum(ib, 0));
    EXPECT_GT(channel_sum(ia, 1) / channel_sum(ia, 0), channel_sum(ib, 1) / channel_sum(ib, 0));
}

TEST(RenderSplat, WithoutDarkeningTemperatureChangesOnlyHue)
{
    Scene scene = test_scene();
    scene.render.alpha_by_age = false;
    scene.render.darkening = false;
    const df_render_params p = make_render_params(scene, 0.0);
    df_splat_particle hot, cold;
    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 1400.0f, 0.0f, &p, &hot));
    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 600.0f, 0.0f, &p, &cold));
    EXPECT_EQ(hot.peak[0], cold.peak[0]);  // same brightness (the ramp's peak channel)
    EXPECT_GT(hot.peak[1], cold.peak[1]);
    EXPECT_GT(hot.peak[2], cold.peak[2]);
}

TEST(RenderSplat, AlphaByAgeFadesOlderParticlesOnlyWhenOn)
{
    Scene scene = test_scene();
    scene.render.darkening = false;
    scene.render.alpha_by_age = true;
    df_render_params on = make_render_params(scene, 0.0);
    scene.render.alpha_by_age = false;
    df_render_params off = make_render_params(scene, 0.0);

    df_splat_particle young, old, dead;
    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 1000.0f, 0.1f, &on, &young));
    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 1000.0f, 0.75f, &on, &old));
    EXPECT_FLOAT_EQ(young.peak[3], 0.9f * DF_SPLAT_SCALE);
    EXPECT_FLOAT_EQ(old.peak[3], 0.25f * DF_SPLAT_SCALE);
    EXPECT_FLOAT_EQ(old.peak[0], 0.25f * DF_SPLAT_SCALE);  // premultiplied: colour fades with alpha
    EXPECT_FALSE(df_splat_prepare(0.0f, 0.0f, 0.0f, 1000.0f, 1.5f, &on, &dead));  // past max_age: transparent

    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 1000.0f, 0.1f, &off, &young));
    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 1000.0f, 0.75f, &off, &old));
    EXPECT_EQ(young.peak[3], old.peak[3]);
    EXPECT_EQ(young.peak[3], DF_SPLAT_SCALE);
    EXPECT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 1000.0f, 1.5f, &off, &dead));
}

FireParticles random_cloud(std::size_t n, std::uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> pos(-0.9f, 0.9f), depth(-1.5f, 1.5f), temp(250.0f, 1600.0f),
        age(0.0f, 1.2f);
    FireParticles p;
    for (std::size_t i = 0; i < n; ++i) add_particle(p, pos(rng), pos(rng) * 0.7f, depth(rng), temp(rng), age(rng));
    return p;
}

TEST(RenderSplat, ParticleOrderDoesNotChangeTheImage)
{
    Scene scene = test_scene();
    scene.render.particle_size = 0.08f;
    const df_render_params p = make_render_params(scene, 0.0);
    const FireParticles cloud = random_cloud(20000, 7);
    std::vector<std::size_t> order(cloud.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937(99));
    FireParticles shuffled;
    for (std::size_t i : order)
        add_particle(shuffled, cloud.x[i], cloud.y[i], cloud.z[i], cloud.temperature[i], cloud.age[i]);
    const Image a = render(cloud, p);
    const Image b = render(shuffled, p);
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) differing += a.rgba[i] != b.rgba[i];
    EXPECT_EQ(differing, 0u);
    EXPECT_GT(channel_sum(a, 3), 100.0);  // the cloud is actually in view
}

// The image is scene-linear: colour is exposure x the summed emission (above
// 1 in dense cores, nothing clipped), alpha the coverage 1 - exp(-sum) in
// [0, 1]; only the display transform brings the colour into [0, 1].
TEST(RenderSplat, ColourIsSceneLinearAndAlphaStaysInUnitRange)
{
    Scene scene = test_scene();
    scene.render.exposure = 4.0f;
    const df_render_params p = make_render_params(scene, 0.0);
    FireParticles dense;
    for (int i = 0; i < 5000; ++i) add_particle(dense, 0.0f, 0.0f, 0.0f, 1500.0f, 0.0f);
    const Image image = render(dense, p);
    for (std::size_t i = 0; i < image.rgba.size(); ++i) {
        ASSERT_GE(image.rgba[i], 0.0f);
        if (i % 4 == 3) ASSERT_LE(image.rgba[i], 1.0f);
    }
    const float* centre = image.pixel(kWidth / 2, kHeight / 2);
    EXPECT_GT(centre[0], 100.0f);  // 5000 full-strength discs: linear light far above 1
    EXPECT_GT(display_tone(centre[0]), 0.99f);
    EXPECT_LE(display_tone(centre[0]), 1.0f);

    // One particle: the colour sum is exposure x the summed increments.
    FireParticles one;
    add_particle(one, 0.0f, 0.0f, 0.0f, 1500.0f, 0.0f);
    df_splat_particle s;
    ASSERT_TRUE(df_splat_prepare(0.0f, 0.0f, 0.0f, 1500.0f, 0.0f, &p, &s));
    double red_counts = 0.0;
    for (int y = s.y0; y <= s.y1; ++y)
        for (int x = s.x0; x <= s.x1; ++x) {
            df_u32 inc[4];
            df_splat_weight(x, y, &s, inc);
            red_counts += inc[0];
        }
    EXPECT_NEAR(channel_sum(render(one, p), 0), 4.0 * red_counts / DF_SPLAT_SCALE, 1e-6 * red_counts);
}

TEST(RenderSplat, ExtremeInputsNeverProduceNaN)
{
    constexpr float inf = std::numeric_limits<float>::infinity();
    constexpr float nan = std::numeric_limits<float>::quiet_NaN();
    constexpr float big = std::numeric_limits<float>::max();
    FireParticles particles;
    for (float v : {nan, inf, -inf, big, -big, 1e-30f, 0.0f, 1.9999f, 2.0f}) {
        add_particle(particles, v, 0.0f, 0.0f, 1500.0f, 0.0f);
        add_particle(particles, 0.0f, v, 0.0f, 1500.0f, 0.0f);
        add_particle(particles, 0.0f, 0.0f, v, 1500.0f, 0.0f);
        add_particle(particles, 0.0f, 0.0f, 0.0f, v, 0.0f);
        add_particle(particles, 0.0f, 0.0f, 0.0f, 1500.0f, v);
        add_particle(particles, 0.01f, 0.02f, 1.99f, v, v);
    }
    std::vector<Scene> scenes;
    {
        Scene s = test_scene();
        scenes.push_back(s);
        s.render.exposure = 1e30f;
        s.render.particle_size = 1e30f;
        s.render.camera.fov = 179.9f;
        scenes.push_back(s);
        s.render.exposure = nan;
        s.render.particle_size = nan;
        s.render.camera.fov = 0.0f;
        s.render.camera.up = glm::vec3(0.0f, 0.0f, 1.0f);
        s.dynamics.start_temperature = 300.0f;  // no temperature span
        s.dynamics.max_age = 0.0f;
        scenes.push_back(s);
        s.render.camera.position = glm::vec3(nan, 0.0f, 0.0f);
        s.render.camera.look_at = glm::vec3(inf);
        s.dynamics.ambient_temperature = nan;
        scenes.push_back(s);
    }
    for (const Scene& scene : scenes) {
        const df_render_params p = make_render_params(scene, 0.0);
        const Image image = render(particles, p);
        for (std::size_t i = 0; i < image.rgba.size(); ++i) {
            const float v = image.rgba[i];
            ASSERT_TRUE(std::isfinite(v) && v >= 0.0f && (i % 4 != 3 || v <= 1.0f)) << v;
        }
    }
}

TEST(RenderSplat, PortableMathMatchesTheLibrary)
{
    for (float x = 0.0f; x <= 87.0f; x += 0.0371f) {
        const double expected = std::exp(-double(x));
        EXPECT_NEAR(df_splat_exp_neg(x), expected, 4e-7 * expected) << x;
    }
    for (float x = 1e-3f; x < 1e6f; x *= 1.37f) EXPECT_NEAR(df_splat_rcp(x) * double(x), 1.0, 3e-7) << x;
    EXPECT_EQ(df_splat_tone(0.0f), 0.0f);
    EXPECT_EQ(df_splat_tone(nan("")), 0.0f);
    EXPECT_EQ(df_splat_tone(1e30f), 1.0f);
}

// Image files -------------------------------------------------------------------

// A 3x2 premultiplied image with a transparent pixel, an opaque one, partial
// coverage, and emission brighter than its coverage.
Image sample_image()
{
    Image image;
    image.resize(3, 2);
    const float values[6][4] = {{0.0f, 0.0f, 0.0f, 0.0f}, {0.8f, 0.5f, 0.1f, 1.0f}, {0.2f, 0.1f, 0.05f, 0.4f},
                                {0.6f, 0.3f, 0.0f, 0.2f}, {0.01f, 0.004f, 0.0f, 0.02f}, {1.0f, 1.0f, 1.0f, 1.0f}};
    for (int i = 0; i < 6; ++i) std::copy(values[i], values[i] + 4, image.rgba.data() + i * 4);
    return image;
}

float srgb_decode(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }

TEST(RenderImageIo, PngRoundTripsAsStraightSrgb)
{
    TempDir dir;
    const fs::path file = dir.path() / "frame.0001.png";
    const Image image = sample_image();
    write_png(image, file);
    EXPECT_EQ(dir.entries(), 1u);  // no temporary left behind

    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // read the stored straight values
    auto in = OIIO::ImageInput::open(file.string(), &config);
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.width, 3);
    EXPECT_EQ(spec.height, 2);
    EXPECT_EQ(spec.nchannels, 4);
    EXPECT_EQ(spec.format, OIIO::TypeDesc::UINT8);
    std::vector<std::uint8_t> bytes(3 * 2 * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, bytes.data())) << in->geterror();
    in->close();

    EXPECT_EQ(bytes[0], 0);
    EXPECT_EQ(bytes[3], 0);  // transparent stays transparent
    EXPECT_EQ(bytes[5 * 4 + 3], 255);
    for (int i = 0; i < 6; ++i) {
        const float* src = image.rgba.data() + i * 4;
        const float alpha = bytes[i * 4 + 3] / 255.0f;
        // The display transform first: each colour channel toned into [0, 1].
        const float shown[3] = {display_tone(src[0]), display_tone(src[1]), display_tone(src[2])};
        EXPECT_NEAR(alpha, std::max({src[3], shown[0], shown[1], shown[2]}), 0.5f / 255.0f + 1e-6f) << i;
        for (int c = 0; c < 3; ++c) {
            // Straight sRGB times alpha gives back the premultiplied toned value.
            const float premultiplied = srgb_decode(bytes[i * 4 + c] / 255.0f) * alpha;
            EXPECT_NEAR(premultiplied, shown[c], 0.01f * alpha + 1e-4f) << "pixel " << i << " channel " << c;
        }
    }
}

TEST(RenderImageIo, PngOverABackgroundIsOpaque)
{
    TempDir dir;
    const fs::path file = dir.path() / "frame.0001.png";
    const Image image = sample_image();
    const glm::vec3 background(0.2f, 0.1f, 0.05f);
    write_png(image, file, background);
    auto in = OIIO::ImageInput::open(file.string());
    ASSERT_TRUE(in) << OIIO::geterror();
    std::vector<std::uint8_t> bytes(3 * 2 * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, bytes.data())) << in->geterror();
    in->close();
    for (int i = 0; i < 6; ++i) {
        const float* src = image.rgba.data() + i * 4;
        EXPECT_EQ(bytes[i * 4 + 3], 255) << "pixel " << i;
        for (int c = 0; c < 3; ++c) {
            // Premultiplied over: toned fire + background * (1 - coverage).
            const float expected = std::min(display_tone(src[c]) + background[c] * (1.0f - src[3]), 1.0f);
            EXPECT_NEAR(srgb_decode(bytes[i * 4 + c] / 255.0f), expected, 0.01f) << "pixel " << i << " channel " << c;
        }
    }
}

TEST(RenderImageIo, ExrRoundTripsAsLinearHalfPremultiplied)
{
    TempDir dir;
    const fs::path file = dir.path() / "frame.0001.exr";
    const Image image = sample_image();
    write_exr(image, file);
    EXPECT_EQ(dir.entries(), 1u);

    auto in = OIIO::ImageInput::open(file.string());
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.width, 3);
    EXPECT_EQ(spec.height, 2);
    ASSERT_EQ(spec.nchannels, 4);
    EXPECT_EQ(spec.format, OIIO::TypeDesc::HALF);
    EXPECT_EQ(spec.channel_name(3), "A");
    std::vector<float> data(3 * 2 * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, data.data())) << in->geterror();
    in->close();
    for (std::size_t i = 0; i < data.size(); ++i)
        EXPECT_NEAR(data[i], image.rgba[i], 1e-3f * image.rgba[i] + 1e-7f) << i;  // half: 11-bit mantissa
}

TEST(RenderImageIo, NonFiniteValuesNeverReachTheFile)
{
    TempDir dir;
    Image image;
    image.resize(2, 1);
    image.rgba = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), 1e9f, -1.0f,
                  0.5f, 0.5f, 0.5f, 0.5f};
    const fs::path file = dir.path() / "bad.exr";
    write_exr(image, file);
    auto in = OIIO::ImageInput::open(file.string());
    ASSERT_TRUE(in);
    std::vector<float> data(8);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, data.data()));
    for (float v : data) EXPECT_TRUE(std::isfinite(v));
    EXPECT_EQ(data[0], 0.0f);
    EXPECT_EQ(data[3], 0.0f);
}

TEST(RenderImageIo, WritingIntoAMissingFolderThrowsAndLeavesNothing)
{
    TempDir dir;
    const fs::path missing = dir.path() / "no_such_folder";
    for (const char* name : {"frame.png", "frame.exr"}) {
        const fs::path file = missing / name;
        try {
            if (file.extension() == ".png")
                write_png(sample_image(), file);
            else
                write_exr(sample_image(), file);
            FAIL() << "expected an exception for " << file;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
        }
        EXPECT_FALSE(fs::exists(missing));
    }
    EXPECT_EQ(dir.entries(), 0u);
}

TEST(RenderImageIo, OiioFailureLeavesNoTemporaryFile)
{
    TempDir dir;
    const fs::path file = dir.path() / "frame.not_an_image_format";
    EXPECT_THROW(write_png(sample_image(), file), std::runtime_error);
    EXPECT_EQ(dir.entries(), 0u);
}

TEST(RenderImageIo, OverwritesAnExistingFrameWhole)
{
    TempDir dir;
    const fs::path file = dir.path() / "frame.png";
    write_png(sample_image(), file);
    Image other;
    other.resize(5, 4);
    write_png(other, file);
    EXPECT_EQ(dir.entries(), 1u);
    auto in = OIIO::ImageInput::open(file.string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().width, 5);
    EXPECT_EQ(in->spec().height, 4);
}

TEST(RenderImageIo, MalformedImageIsRejectedWithItsSize)
{
    TempDir dir;
    Image image;
    image.width = 4;
    image.height = 4;
    image.rgba.assign(10, 0.0f);
    try {
        write_png(image, dir.path() / "x.png");
        FAIL() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("4x4"), std::string::npos) << e.what();
    }
    EXPECT_EQ(dir.entries(), 0u);
}

}  // namespace
}  // namespace dragonfire::core
