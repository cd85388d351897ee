// Motion blur (render.motion_blur): the shutter in seconds, the splatter's
// streaks (energy kept, spanning the shutter's motion, a still disc where
// nothing moves), the smoke's streaks, and the scene keys.
#include "backends/serial/serial_backend.h"
#include "core/render/camera.h"
#include "core/render/smoke_composite.h"
#include "core/scene/scene_parse.h"
#include "kernels/df_splat.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

constexpr int kWidth = 200;
constexpr int kHeight = 120;

// A camera 2 m up the +Z axis looking at the origin, +Y up, 24 fps.
Scene test_scene(bool blur)
{
    Scene scene;
    scene.fps = 24.0;
    scene.render.width = kWidth;
    scene.render.height = kHeight;
    scene.render.camera.position = glm::vec3(0.0f, 0.0f, 2.0f);
    scene.render.camera.look_at = glm::vec3(0.0f, 0.0f, 0.0f);
    scene.render.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    scene.render.camera.fov = 40.0f;
    scene.render.particle_size = 0.1f;  // ~4 px radius
    scene.render.alpha_by_age = false;
    scene.render.motion_blur.enabled = blur;
    scene.render.motion_blur.shutter_open = -0.5f;
    scene.render.motion_blur.shutter_close = 0.5f;
    return scene;
}

FireParticles one_particle(float vx, float vy, float vz, bool with_velocity = true)
{
    FireParticles p;
    p.x = {0.01f};
    p.y = {-0.02f};
    p.z = {0.0f};
    p.temperature = {1400.0f};
    p.age = {0.1f};
    if (with_velocity) {
        p.vx = {vx};
        p.vy = {vy};
        p.vz = {vz};
    }
    return p;
}

Image render(const FireParticles& particles, const df_render_params& params)
{
    Image image;
    splat_serial(particles, params, image);
    return image;
}

// The accumulated coverage (optical depth) of the image, undoing alpha's tone curve.
double coverage(const Image& image)
{
    double sum = 0.0;
    for (std::size_t i = 3; i < image.rgba.size(); i += 4) sum -= std::log1p(-static_cast<double>(image.rgba[i]));
    return sum;
}

double red(const Image& image)
{
    double sum = 0.0;
    for (std::size_t i = 0; i < image.rgba.size(); i += 4) sum += image.rgba[i];
    return sum;
}

// The lit pixels' bounding box: x0, x1, y0, y1.
std::vector<int> lit_box(const Image& image)
{
    std::vector<int> box = {image.width, -1, image.height, -1};
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            if (image.pixel(x, y)[3] > 0.0f) {
                box[0] = std::min(box[0], x);
                box[1] = std::max(box[1], x);
                box[2] = std::min(box[2], y);
                box[3] = std::max(box[3], y);
            }
    return box;
}

TEST(MotionBlur, TheShutterIsInSecondsAndShutWhenOff)
{
    const df_render_params on = make_render_params(test_scene(true), 0.0);
    EXPECT_FLOAT_EQ(on.shutter_open, -0.5f / 24.0f);
    EXPECT_FLOAT_EQ(on.shutter_close, 0.5f / 24.0f);
    const df_render_params off = make_render_params(test_scene(false), 0.0);
    EXPECT_EQ(off.shutter_open, 0.0f);
    EXPECT_EQ(off.shutter_close, 0.0f);
}

TEST(MotionBlur, AStreakKeepsTheDiscsLight)
{
    const df_render_params blurred = make_render_params(test_scene(true), 0.0);
    const Image still = render(one_particle(0.0f, 0.0f, 0.0f), make_render_params(test_scene(false), 0.0));
    // 4 m/s over 1/24 s: about 14 px, three radii.
    for (const auto& v : {std::vector<float>{4.0f, 0.0f, 0.0f}, std::vector<float>{0.0f, 4.0f, 0.0f},
                          std::vector<float>{2.3f, -3.0f, 1.0f}}) {
        const Image streak = render(one_particle(v[0], v[1], v[2]), blurred);
        EXPECT_NEAR(coverage(streak), coverage(still), 0.02 * coverage(still));
        EXPECT_NEAR(red(streak), red(still), 0.02 * red(still));
        // Spread out: the brightest pixel is dimmer than the disc's centre.
        const auto peak = [](const Image& image) {
            float m = 0.0f;
            for (std::size_t i = 3; i < image.rgba.size(); i += 4) m = std::max(m, image.rgba[i]);
            return m;
        };
        EXPECT_LT(peak(streak), 0.8f * peak(still));
    }
}

TEST(MotionBlur, AStreakSpansWhereTheShutterTakesTheDisc)
{
    const Scene scene = test_scene(true);
    const df_render_params p = make_render_params(scene, 0.0);
    const Image still = render(one_particle(0.0f, 0.0f, 0.0f), make_render_params(test_scene(false), 0.0));
    const Image streak = render(one_particle(4.0f, 0.0f, 0.0f), p);
    const std::vector<int> a = lit_box(still), b = lit_box(streak);
    // Vertically as the disc; horizontally longer by the screen motion over the shutter.
    EXPECT_EQ(b[2], a[2]);
    EXPECT_EQ(b[3], a[3]);
    float x0 = 0, y0 = 0, z0 = 0, x1 = 0, y1 = 0, z1 = 0;
    ASSERT_TRUE(df_splat_project(0.01f + 4.0f * p.shutter_open, -0.02f, 0.0f, &p, &x0, &y0, &z0));
    ASSERT_TRUE(df_splat_project(0.01f + 4.0f * p.shutter_close, -0.02f, 0.0f, &p, &x1, &y1, &z1));
    const float motion = x1 - x0;
    ASSERT_GT(motion, 10.0f);
    EXPECT_NEAR((b[1] - b[0]) - (a[1] - a[0]), motion, 2.0f);
    // Centred on the particle: a shutter centred on the frame.
    EXPECT_NEAR(0.5 * (b[0] + b[1]), 0.5 * (a[0] + a[1]), 1.0);
    // Left to right it is even: no brighter end.
    const int y = (a[2] + a[3]) / 2;
    const int middle = (b[0] + b[1]) / 2;
    EXPECT_NEAR(streak.pixel(middle - 4, y)[3], streak.pixel(middle + 4, y)[3], 0.02f);
}

TEST(MotionBlur, WhatDoesNotMoveIsTheStillDiscBitForBit)
{
    const Image still = render(one_particle(0.9f, 0.4f, 0.0f), make_render_params(test_scene(false), 0.0));
    const df_render_params blurred = make_render_params(test_scene(true), 0.0);
    // At rest, or without velocity columns, a blurred render is the still one.
    EXPECT_EQ(render(one_particle(0.0f, 0.0f, 0.0f), blurred).rgba, still.rgba);
    EXPECT_EQ(render(one_particle(0.0f, 0.0f, 0.0f, false), blurred).rgba, still.rgba);
    // A shutter of no length is no blur.
    Scene shut = test_scene(true);
    shut.render.motion_blur.shutter_open = shut.render.motion_blur.shutter_close = 0.25f;
    EXPECT_EQ(render(one_particle(0.9f, 0.4f, 0.0f), make_render_params(shut, 0.0)).rgba, still.rgba);
}

TEST(MotionBlur, ExtremeVelocitiesStayFiniteAndInTheImage)
{
    const df_render_params p = make_render_params(test_scene(true), 0.0);
    const float inf = std::numeric_limits<float>::infinity();
    for (const auto& v : {std::vector<float>{1.0e30f, 0.0f, 0.0f}, std::vector<float>{0.0f, 0.0f, 1.0e6f},
                          std::vector<float>{inf, 0.0f, 0.0f}, std::vector<float>{std::nanf(""), 1.0f, 0.0f}}) {
        const Image image = render(one_particle(v[0], v[1], v[2]), p);
        for (float c : image.rgba) ASSERT_TRUE(std::isfinite(c));
        for (std::size_t i = 3; i < image.rgba.size(); i += 4) ASSERT_LE(image.rgba[i], 1.0f);
    }
}

TEST(MotionBlur, SmokeStreaksKeepTheirOpticalDepth)
{
    SmokeParticles smoke;
    smoke.x = {0.0f};
    smoke.y = {0.0f};
    smoke.z = {0.0f};
    smoke.size = {0.2f};
    smoke.density = {0.5f};
    smoke.vx = {0.0f};
    smoke.vy = {1.5f};
    smoke.vz = {0.0f};
    std::vector<float> still, streak;
    accumulate_smoke_depth(smoke, make_render_params(test_scene(false), 0.0), still);
    accumulate_smoke_depth(smoke, make_render_params(test_scene(true), 0.0), streak);
    const double a = std::accumulate(still.begin(), still.end(), 0.0);
    const double b = std::accumulate(streak.begin(), streak.end(), 0.0);
    EXPECT_NEAR(b, a, 0.02 * a);
    EXPECT_LT(*std::max_element(streak.begin(), streak.end()), 0.9f * *std::max_element(still.begin(), still.end()));
}

TEST(MotionBlur, TheShutterMustNotCloseBeforeItOpens)
{
    const SceneParseResult bad = parse_scene_text(
        R"({"emitters": [{}], "render": {"motion_blur": {"enabled": true, "shutter_open": 0.5, "shutter_close": 0.25}}})");
    ASSERT_FALSE(bad.scene.has_value());
    ASSERT_FALSE(bad.problems.empty());
    EXPECT_EQ(bad.problems.front().path, "render.motion_blur.shutter_open");
    EXPECT_NE(bad.problems.front().message.find("shutter_open <= shutter_close"), std::string::npos);

    const SceneParseResult far = parse_scene_text(R"({"emitters": [{}], "render": {"motion_blur": {"shutter_close": 3}}})");
    ASSERT_FALSE(far.problems.empty());
    EXPECT_EQ(far.problems.front().path, "render.motion_blur.shutter_close");

    const SceneParseResult ok = parse_scene_text(R"({"emitters": [{}], "render": {"motion_blur": {"enabled": true}}})");
    ASSERT_TRUE(ok.scene.has_value());
    EXPECT_TRUE(ok.scene->render.motion_blur.enabled);
    EXPECT_EQ(ok.scene->render.motion_blur.shutter_open, -0.25f);
    EXPECT_EQ(ok.scene->render.motion_blur.shutter_close, 0.25f);
}

}  // namespace
}  // namespace dragonfire::core
