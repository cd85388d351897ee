// The EXR header a compositor reads (issue 9 item 6): camera matrices in
// OpenEXR's convention, frame rate, primaries, frame and scene hash; equal
// runs give equal bytes.
#include "core/io/exr_metadata.h"
#include "core/render/camera.h"
#include "core/scene/scene_parse.h"
#include "kernels/df_splat.h"

#include "tests/run_program.h"
#include "tests/temp_dir.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <iterator>
#include <string>

namespace dragonfire::core {
namespace {

namespace fs = std::filesystem;
using dragonfire::testing::run_cli;
using dragonfire::testing::TempDir;

// p M for a row vector (x, y, z, 1).
std::array<float, 4> apply(const std::array<float, 16>& m, float x, float y, float z)
{
    std::array<float, 4> out{};
    for (int c = 0; c < 4; ++c) out[c] = x * m[c] + y * m[4 + c] + z * m[8 + c] + m[12 + c];
    return out;
}

Scene looking_down_z()
{
    Scene s;
    s.fps = 24.0;
    s.render.width = 640;
    s.render.height = 480;
    s.render.camera.position = AnimatedVec3(glm::vec3(1.0f, 2.0f, 5.0f));
    s.render.camera.look_at = AnimatedVec3(glm::vec3(1.0f, 2.0f, 0.0f));
    return s;
}

TEST(ExrMetadata, CameraMatricesFollowOpenExrsConvention)
{
    const Scene scene = looking_down_z();
    const df_camera camera = make_camera(scene.render, 0.0);
    const ExrMetadata m = exr_metadata(scene, camera, 3);
    // The camera sits at the origin of camera space and looks down -Z.
    const auto eye = apply(m.world_to_camera, 1.0f, 2.0f, 5.0f);
    EXPECT_NEAR(eye[0], 0.0f, 1e-6f);
    EXPECT_NEAR(eye[1], 0.0f, 1e-6f);
    EXPECT_NEAR(eye[2], 0.0f, 1e-6f);
    const auto target = apply(m.world_to_camera, 1.0f, 2.0f, 0.0f);
    EXPECT_NEAR(target[2], -5.0f, 1e-5f);
    const auto above = apply(m.world_to_camera, 1.0f, 3.0f, 0.0f);
    EXPECT_NEAR(above[1], 1.0f, 1e-5f);  // +Y up
    // A point that projects onto the image's right edge has screen x 0.5.
    const float half_width_m = 5.0f * (0.5f * float(camera.width)) / camera.focal_px;
    const auto edge = apply(m.world_to_screen, 1.0f + half_width_m, 2.0f, 0.0f);
    EXPECT_NEAR(edge[0] / edge[3], 0.5f, 1e-5f);
    EXPECT_NEAR(edge[3], 5.0f, 1e-5f);
    EXPECT_EQ(m.fps_numerator, 24);
    EXPECT_EQ(m.fps_denominator, 1);
    EXPECT_EQ(m.frame, 3);
}

TEST(ExrMetadata, WorldToNdcPutsAPointWhereTheRendererDrawsIt)
{
    Scene scene = looking_down_z();
    scene.render.camera.position = AnimatedVec3(glm::vec3(0.7f, 1.1f, 2.5f));
    scene.render.camera.look_at = AnimatedVec3(glm::vec3(0.1f, 0.4f, -0.3f));
    const df_render_params p = make_render_params(scene, 0.0);
    const ExrMetadata m = exr_metadata(scene, p.camera, 1);
    for (const auto& w : {std::array<float, 3>{0.1f, 0.4f, -0.3f}, std::array<float, 3>{0.5f, 0.2f, 0.0f},
                          std::array<float, 3>{-0.4f, 0.9f, -1.0f}}) {
        float sx = 0.0f, sy = 0.0f, depth = 0.0f;
        ASSERT_TRUE(df_splat_project(w[0], w[1], w[2], &p, &sx, &sy, &depth));
        const auto ndc = apply(m.world_to_ndc, w[0], w[1], w[2]);
        // RenderMan's NDC: 0 to 1 across the image, x right, y down; w the depth.
        EXPECT_NEAR(ndc[0] / ndc[3], sx / float(p.camera.width), 1e-4f);
        EXPECT_NEAR(ndc[1] / ndc[3], sy / float(p.camera.height), 1e-4f);
        EXPECT_NEAR(ndc[3], depth, 1e-4f);
    }
}

TEST(ExrMetadata, RatesAndHashes)
{
    Scene ntsc = looking_down_z();
    ntsc.fps = 24000.0 / 1001.0;
    const ExrMetadata m = exr_metadata(ntsc, make_camera(ntsc.render, 0.0), 1);
    EXPECT_EQ(m.fps_numerator, 24000);
    EXPECT_EQ(m.fps_denominator, 1001);
    Scene other = ntsc;
    EXPECT_EQ(scene_hash(other), scene_hash(ntsc));
    EXPECT_EQ(scene_hash(other).size(), 16u);
    other.frames = ntsc.frames + 10;  // a range run's scene: the same frames, the same headers
    EXPECT_EQ(scene_hash(other), scene_hash(ntsc));
    other.seed = ntsc.seed + 1;
    EXPECT_NE(scene_hash(other), scene_hash(ntsc));
}

std::string bytes_of(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ExrMetadata, WrittenFramesCarryItAndRepeatByteForByte)
{
    const TempDir dir;
    const std::string text = "{\"frames\": 2, \"render\": {\"exr\": true, \"png\": false, \"width\": 64, \"height\": 48}, "
                       "\"emitters\": [{\"radius\": 0.01}]}";
    std::ofstream(dir / "scene.json") << text;
    for (const char* out : {"a", "b"}) {
        const auto r = run_cli({"simulate", (dir / "scene.json").string(), "-o", (dir / out).string(), "-q",
                                "--backend", "serial"});
        ASSERT_EQ(r.status, 0) << r.err;
    }
    const fs::path file = dir / "a" / "frames" / "frame.0002.exr";
    EXPECT_EQ(bytes_of(file), bytes_of(dir / "b" / "frames" / "frame.0002.exr"));
    auto in = OIIO::ImageInput::open(file.string());
    ASSERT_TRUE(in);
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.get_int_attribute("dragonfire:frame"), 2);
    EXPECT_EQ(spec.get_string_attribute("dragonfire:version"), DRAGONFIRE_VERSION);
    EXPECT_EQ(spec.get_string_attribute("dragonfire:scene_hash").size(), 16u);
    const OIIO::ParamValue* fps = spec.find_attribute("framesPerSecond");
    ASSERT_TRUE(fps);
    EXPECT_EQ(static_cast<const int*>(fps->data())[0], 24);
    EXPECT_EQ(static_cast<const int*>(fps->data())[1], 1);
    const OIIO::ParamValue* chroma = spec.find_attribute("chromaticities");
    ASSERT_TRUE(chroma);
    EXPECT_FLOAT_EQ(static_cast<const float*>(chroma->data())[0], 0.64f);
    EXPECT_FLOAT_EQ(static_cast<const float*>(chroma->data())[7], 0.3290f);
    const OIIO::ParamValue* w2c = spec.find_attribute("worldtocamera", OIIO::TypeMatrix);
    ASSERT_TRUE(w2c);
    const SceneParseResult parsed = parse_scene_text(text);
    ASSERT_TRUE(parsed.scene);
    const Scene& defaults = *parsed.scene;
    const ExrMetadata expected = exr_metadata(defaults, make_camera(defaults.render, 2.0 / defaults.fps), 2);
    for (int i = 0; i < 16; ++i)
        EXPECT_FLOAT_EQ(static_cast<const float*>(w2c->data())[i], expected.world_to_camera[i]) << i;
    EXPECT_TRUE(spec.find_attribute("worldtoscreen", OIIO::TypeMatrix));
}

}  // namespace
}  // namespace dragonfire::core
