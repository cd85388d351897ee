// Flame profiles per emitter, also read from a silhouette image (thesis 3.7):
// the image -> profile math, reading image files and their hostile cases, the
// scene keys, the loaders (CLI, public API) and the profiles reaching the fire
// particles on every backend.
#include "backends/registry.h"
#include "backends/serial/serial_backend.h"
#include "cli/scene_loading.h"
#include "core/io/profile_image.h"
#include "core/model/profile.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"
#include "dragonfire/scene.h"

#include "tests/run_program.h"
#include "tests/temp_dir.h"

#include <gtest/gtest.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

namespace dragonfire::core {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// Synthetic silhouettes --------------------------------------------------------

// A `width` x `height` image, rows top first, lit (1) where lit(x, y_from_bottom).
template <class Lit>
std::vector<float> silhouette(std::size_t width, std::size_t height, Lit lit)
{
    std::vector<float> pixels(width * height, 0.0f);
    for (std::size_t row = 0; row < height; ++row) {
        for (std::size_t x = 0; x < width; ++x) pixels[row * width + x] = lit(x, height - 1 - row) ? 1.0f : 0.0f;
    }
    return pixels;
}

// A triangle standing on its base: half-width (rows - y) - 0.5 pixels about column `rows`.
std::vector<float> triangle(std::size_t rows)
{
    const std::size_t width = 2 * rows + 1;
    return silhouette(width, rows, [&](std::size_t x, std::size_t y) {
        const long half = static_cast<long>(rows - 1 - y);
        return std::labs(static_cast<long>(x) - static_cast<long>(rows)) <= half;
    });
}

TEST(ProfileFromRows, TriangleGivesLinearProfile)
{
    const std::size_t rows = 20;
    const std::vector<float> p = profile_from_rows(triangle(rows), 2 * rows + 1);
    ASSERT_EQ(p.size(), kImageProfileSamples);
    // Row y from the base spans 2 (rows - y) - 1 pixels: radius rows - y - 0.5, widest at the base.
    const double base = rows - 0.5;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double y = double(rows - 1) * double(i) / double(p.size() - 1);
        EXPECT_NEAR(p[i], (base - y) / base, 1e-5) << "sample " << i;
    }
    EXPECT_FLOAT_EQ(p.front(), 1.0f);
    EXPECT_LT(p.back(), 0.05f);
}

TEST(ProfileFromRows, RectangleGivesConstantProfileWhateverTheMargins)
{
    // A 6-pixel-wide block in a larger dark frame: margins above, below and beside are dropped.
    const std::vector<float> pixels =
        silhouette(30, 40, [](std::size_t x, std::size_t y) { return x >= 10 && x < 16 && y >= 5 && y < 31; });
    const std::vector<float> p = profile_from_rows(pixels, 30, 16);
    ASSERT_EQ(p.size(), 16u);
    for (float v : p) EXPECT_FLOAT_EQ(v, 1.0f);
}

TEST(ProfileFromRows, BaseIsTheBottomRow)
{
    // An inverted triangle (widest at the top of the image) gives a profile widening to the tip.
    std::vector<float> pixels = triangle(10);
    std::vector<float> flipped(pixels.size());
    const std::size_t width = 21;
    for (std::size_t row = 0; row < 10; ++row) {
        std::copy_n(pixels.begin() + long(row * width), width, flipped.begin() + long((9 - row) * width));
    }
    const std::vector<float> p = profile_from_rows(flipped, width);
    ASSERT_FALSE(p.empty());
    EXPECT_LT(p.front(), 0.1f);
    EXPECT_FLOAT_EQ(p.back(), 1.0f);
}

TEST(ProfileFromRows, ThresholdIsHalfTheBrightestAndIgnoresNonFinite)
{
    // Row widths 2 and 6 lit at 0.8-1.0; a dim halo of 0.4 and a NaN pixel are dark.
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<float> pixels = {
        0.4f, 0.4f, 1.0f, 0.9f, 0.4f, nan,  0.0f, 0.0f,  // top row: 2 lit pixels
        0.0f, 0.8f, 0.8f, 0.8f, 0.8f, 0.8f, 0.8f, 0.4f,  // bottom row: 6 lit pixels
    };
    const std::vector<float> p = profile_from_rows(pixels, 8, 2);
    ASSERT_EQ(p.size(), 2u);
    EXPECT_FLOAT_EQ(p[0], 1.0f);
    EXPECT_FLOAT_EQ(p[1], 2.0f / 6.0f);
}

TEST(ProfileFromRows, NothingLitOrMisshapenGivesNone)
{
    EXPECT_TRUE(profile_from_rows(std::vector<float>(64, 0.0f), 8).empty());
    const float nan = std::numeric_limits<float>::quiet_NaN();
    EXPECT_TRUE(profile_from_rows(std::vector<float>(8, nan), 4).empty());
    EXPECT_TRUE(profile_from_rows(std::vector<float>(10, 1.0f), 3).empty());  // not whole rows
    EXPECT_TRUE(profile_from_rows(std::vector<float>(10, 1.0f), 0).empty());
    EXPECT_TRUE(profile_from_rows(std::vector<float>(10, 1.0f), 5, 1).empty());
}

// Image files ------------------------------------------------------------------

// Writes `pixels` (width x height x channels floats) as an image; `tile` > 0 writes a tiled file.
void write_image(const fs::path& file, const std::vector<float>& pixels, int width, int height, int channels,
                 OIIO::TypeDesc type = OIIO::TypeDesc::UINT8, int tile = 0)
{
    auto out = OIIO::ImageOutput::create(file.string());
    ASSERT_TRUE(out) << OIIO::geterror();
    OIIO::ImageSpec spec(width, height, channels, type);
    if (tile > 0) spec.tile_width = spec.tile_height = tile;
    ASSERT_TRUE(out->open(file.string(), spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data())) << out->geterror();
    ASSERT_TRUE(out->close());
}

// Gray as RGB, and as white RGBA whose alpha is the gray (transparent is dark).
std::vector<float> as_rgb(const std::vector<float>& gray)
{
    std::vector<float> out;
    for (float v : gray) out.insert(out.end(), {v, v, v});
    return out;
}
std::vector<float> as_white_rgba(const std::vector<float>& gray)
{
    std::vector<float> out;
    for (float v : gray) out.insert(out.end(), {1.0f, 1.0f, 1.0f, v});
    return out;
}

TEST(ProfileImage, PngTiffAndExrGiveTheSilhouettesProfile)
{
    TempDir dir;
    const std::vector<float> gray = triangle(24);
    const std::vector<float> expected = profile_from_rows(gray, 49);
    write_image(dir / "gray.png", gray, 49, 24, 1);
    write_image(dir / "tiled.tif", gray, 49, 24, 1, OIIO::TypeDesc::UINT16, 16);
    write_image(dir / "float.exr", gray, 49, 24, 1, OIIO::TypeDesc::HALF);
    write_image(dir / "rgb.png", as_rgb(gray), 49, 24, 3);
    write_image(dir / "rgba.png", as_white_rgba(gray), 49, 24, 4);
    fs::copy_file(dir / "gray.png", dir / "misnamed.tif");  // read by its bytes, not its name
    for (const char* name : {"gray.png", "tiled.tif", "float.exr", "rgb.png", "rgba.png", "misnamed.tif"}) {
        const ProfileImage image = read_profile_image(dir / name);
        EXPECT_EQ(image.problem, "") << name;
        EXPECT_EQ(image.profile, expected) << name;
    }
}

std::string problem_of(const fs::path& file) { return read_profile_image(file).problem; }

TEST(ProfileImage, HostileFilesAreRefusedWithTheirReason)
{
    TempDir dir;
    const std::string missing = problem_of(dir / "missing.png");
    EXPECT_NE(missing.find("cannot read \"" + (dir / "missing.png").string() + "\": No such file or directory"),
              std::string::npos)
        << missing;
    EXPECT_NE(missing.find("(expected a readable PNG, JPEG, TIFF, OpenEXR or BMP image file)"), std::string::npos);

    EXPECT_NE(problem_of(dir.path()).find("is a directory (expected a regular image file)"), std::string::npos);

    ASSERT_EQ(::mkfifo((dir / "fifo.png").c_str(), 0600), 0);  // must not wait for a writer
    EXPECT_NE(problem_of(dir / "fifo.png").find("is a FIFO"), std::string::npos);

    std::ofstream(dir / "text.png") << "not an image at all";
    EXPECT_NE(problem_of(dir / "text.png").find("is not a PNG, JPEG, TIFF, OpenEXR or BMP image (expected a grayscale "
                                                "image file)"),
              std::string::npos)
        << problem_of(dir / "text.png");

    // A real PNG cut short: the header is fine, the pixels are not.
    write_image(dir / "whole.png", triangle(64), 129, 64, 1);
    std::ifstream whole(dir / "whole.png", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(whole)), {});
    std::ofstream(dir / "cut.png", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    EXPECT_NE(problem_of(dir / "cut.png").find("cannot decode"), std::string::npos) << problem_of(dir / "cut.png");
    EXPECT_NE(problem_of(dir / "cut.png").find("the PNG is truncated"), std::string::npos) << problem_of(dir / "cut.png");

    write_image(dir / "black.png", std::vector<float>(16 * 8, 0.0f), 16, 8, 1);
    EXPECT_NE(problem_of(dir / "black.png").find("has no lit pixel (expected a bright flame silhouette on a dark "
                                                 "background)"),
              std::string::npos);

    write_image(dir / "wide.png", std::vector<float>(8193, 1.0f), 8193, 1, 1);
    EXPECT_NE(problem_of(dir / "wide.png").find("is 8193x1 pixels (expected an image of at most 8192 pixels a side"),
              std::string::npos)
        << problem_of(dir / "wide.png");
    write_image(dir / "many.png", std::vector<float>(8192u * 2049u, 0.0f), 8192, 2049, 1);
    EXPECT_NE(problem_of(dir / "many.png").find("is 8192x2049 pixels"), std::string::npos);

    {
        std::ofstream(dir / "huge.png") << "\x89PNG";
    }
    fs::resize_file(dir / "huge.png", kMaxProfileImageBytes + 1);  // sparse: costs no disk
    EXPECT_NE(problem_of(dir / "huge.png").find("bytes (expected an image file of at most 64 MiB)"),
              std::string::npos)
        << problem_of(dir / "huge.png");
}

// Scene keys -------------------------------------------------------------------

std::string with_emitter(const std::string& keys)
{
    return R"({"frames": 2, "emitters": [{"radius": 0.1)" + keys + "}]}";
}

bool has_problem(const SceneParseResult& r, const std::string& path, const std::string& text)
{
    for (const SceneProblem& p : r.problems) {
        if (p.path == path && p.message.find(text) != std::string::npos) return true;
    }
    return false;
}

TEST(EmitterProfileKeys, AreReadAndChecked)
{
    const SceneParseResult ok = parse_scene_text(with_emitter(R"(, "profile": [1, 0.5, 0])"));
    ASSERT_TRUE(ok.scene);
    EXPECT_EQ(ok.scene->emitters[0].profile, (std::vector<float>{1.0f, 0.5f, 0.0f}));
    EXPECT_FALSE(ok.scene->emitters[0].profile_image);

    const SceneParseResult image = parse_scene_text(with_emitter(R"(, "profile_image": "flame.png")"));
    ASSERT_TRUE(image.scene);
    EXPECT_EQ(image.scene->emitters[0].profile_image, "flame.png");  // kept for the loader
    EXPECT_FALSE(image.scene->emitters[0].profile);

    EXPECT_TRUE(has_problem(parse_scene_text(with_emitter(R"(, "profile": [0.5, 1.5])")), "emitters[0].profile[1]",
                            "1.5 is out of range"));
    EXPECT_TRUE(has_problem(parse_scene_text(with_emitter(R"(, "profile": [0.5])")), "emitters[0].profile",
                            "has 1 element (expected an array of 2 to 4096"));
    EXPECT_TRUE(has_problem(parse_scene_text(with_emitter(R"(, "profile_image": "")")), "emitters[0].profile_image",
                            "\"\" is not a file name (expected a path to a grayscale image file"));
    EXPECT_TRUE(has_problem(parse_scene_text(with_emitter(R"(, "profile_image": "a\u0000b")")),
                            "emitters[0].profile_image", "is not a file name"));
    EXPECT_TRUE(has_problem(parse_scene_text(with_emitter(R"(, "profile_image": 3)")), "emitters[0].profile_image",
                            "3 is not a string"));
    EXPECT_TRUE(has_problem(parse_scene_text(with_emitter(R"(, "profile": [1, 0], "profile_image": "f.png")")),
                            "emitters[0].profile_image", "(expected one of `profile` or `profile_image`, not both)"));
}

TEST(EmitterProfileKeys, CodeBuiltScenesAreHeldToTheSameRules)
{
    Scene scene;
    scene.emitters.emplace_back();
    scene.emitters[0].profile = std::vector<float>{0.5f, 2.0f};
    const std::vector<SceneProblem> problems = validate_scene(scene);
    ASSERT_FALSE(problems.empty());
    EXPECT_EQ(problems[0].path, "emitters[0].profile[1]");
}

// Loaders ----------------------------------------------------------------------

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file, std::ios::binary) << text; }

// A scene in `dir` whose emitter reads `image` (as written in the file).
fs::path image_scene(const TempDir& dir, const std::string& image)
{
    const fs::path file = dir / "scene.json";
    write_text(file, R"({"frames": 2, "render": {"width": 32, "height": 24},
                         "fire": {"particles_per_segment": 50},
                         "emitters": [{"radius": 0.1, "profile_image": ")" + image + R"("}]})");
    return file;
}

TEST(ProfileImageLoading, CliLoaderResolvesRelativeToTheSceneFolder)
{
    TempDir dir;
    fs::create_directory(dir / "profiles");
    write_image(dir / "profiles" / "flame.png", triangle(16), 33, 16, 1);
    const std::optional<Scene> scene = cli::load_scene(image_scene(dir, "profiles/flame.png"));
    ASSERT_TRUE(scene);
    EXPECT_FALSE(scene->emitters[0].profile_image);
    ASSERT_TRUE(scene->emitters[0].profile);
    EXPECT_EQ(*scene->emitters[0].profile, profile_from_rows(triangle(16), 33));
    EXPECT_TRUE(validate_scene(*scene).empty());  // the resolved scene passes the file's rules
}

TEST(ProfileImageLoading, PublicApiFromFileAndFromJson)
{
    TempDir dir;
    write_image(dir / "flame.png", triangle(16), 33, 16, 1);
    EXPECT_NO_THROW(dragonfire::Scene::from_file(image_scene(dir, "flame.png").string()).validate());

    // Text has no folder: a relative path is the working directory's.
    const std::string text = R"({"emitters": [{"profile_image": "flame.png"}]})";
    EXPECT_THROW(dragonfire::Scene::from_json(text), dragonfire::SceneError);  // not in this working directory
    const fs::path cwd = fs::current_path();
    fs::current_path(dir.path());
    EXPECT_NO_THROW(dragonfire::Scene::from_json(text));
    fs::current_path(cwd);
    try {
        dragonfire::Scene::from_json(R"({"emitters": [{}, {"profile_image": "nowhere/flame.png"}]})");
        ADD_FAILURE() << "accepted a missing image";
    } catch (const dragonfire::SceneError& e) {
        ASSERT_EQ(e.problems().size(), 1u);
        EXPECT_EQ(e.problems()[0].path, "emitters[1].profile_image");
        EXPECT_NE(e.problems()[0].message.find("No such file or directory (expected"), std::string::npos);
    }
}

using dragonfire::testing::run_cli;

TEST(ProfileImageLoading, CliSimulatesWithAnImageAndRefusesABadOne)
{
    TempDir dir;
    write_image(dir / "flame.png", triangle(16), 33, 16, 1);
    const fs::path scene = image_scene(dir, "flame.png");
    const auto ok = run_cli({"simulate", scene.string(), "-o", (dir / "out").string(), "--backend", "serial"});
    EXPECT_EQ(ok.status, 0) << ok.err;
    EXPECT_TRUE(fs::exists(dir / "out" / "frames" / "frame.0001.png"));

    write_image(dir / "black.png", std::vector<float>(64, 0.0f), 8, 8, 1);
    for (const char* image : {"missing.png", "black.png", "scene.json"}) {
        const fs::path bad = image_scene(dir, image);
        const auto refused = run_cli({"simulate", bad.string(), "-o", (dir / "refused").string()});
        EXPECT_EQ(refused.status, 2) << image;
        EXPECT_NE(refused.err.find("emitters[0].profile_image: "), std::string::npos) << refused.err;
        EXPECT_NE(refused.err.find("(expected "), std::string::npos) << refused.err;
        EXPECT_FALSE(fs::exists(dir / "refused")) << image;  // nothing written
        const auto validate = run_cli({"validate", bad.string()});
        EXPECT_EQ(validate.status, 2) << image;
        EXPECT_EQ(validate.err.rfind("emitters[0].profile_image: ", 0), 0u) << validate.err;
    }
}

// Per-emitter profiles reach the particles --------------------------------------

// Two flames 2 m apart: the left one a cylinder ([1, 1]), the right one a cone ([1, 0]).
Scene two_profiles()
{
    Scene s;
    s.frames = 24;
    s.separation.enabled = false;
    s.fire.particles_per_segment = 400;
    for (float x : {-1.0f, 1.0f}) {
        EmitterSettings e;
        e.radius = 0.1f;
        e.position = glm::vec3(x, 0.0f, 0.0f);
        e.profile = x < 0.0f ? std::vector<float>{1.0f, 1.0f} : std::vector<float>{1.0f, 0.0f};
        s.emitters.push_back(e);
    }
    return s;
}

// Particles in the top third of a flame's height over those in its bottom third: the
// profile's disk area at each height decides how many candidates it accepts there.
double taper(const FireParticles& fire, float axis_x)
{
    auto mine = [&](std::size_t i) { return (fire.x[i] < 0.0f) == (axis_x < 0.0f); };
    float lo = 1e9f, hi = -1e9f;
    for (std::size_t i = 0; i < fire.size(); ++i) {
        if (!mine(i)) continue;
        lo = std::min(lo, fire.y[i]);
        hi = std::max(hi, fire.y[i]);
    }
    double count[2] = {0, 0};
    for (std::size_t i = 0; i < fire.size(); ++i) {
        if (!mine(i)) continue;
        const float u = (fire.y[i] - lo) / (hi - lo);
        if (u < 1.0f / 3.0f) ++count[0];
        if (u > 2.0f / 3.0f) ++count[1];
    }
    EXPECT_GT(count[0], 100);
    return count[1] / count[0];
}

TEST(EmitterProfiles, EachEmitterShapesItsOwnFlame)
{
    Scene scene = two_profiles();
    ASSERT_TRUE(validate_scene(scene).empty());
    const auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < scene.frames; ++f) sim.step();
    const double cylinder = taper(sim.fire(), -1.0f), cone = taper(sim.fire(), 1.0f);
    EXPECT_LT(cone, 0.25 * cylinder) << "cylinder " << cylinder << ", cone " << cone;

    // Swapped profiles swap the shapes: each flame follows its own emitter's.
    std::swap(scene.emitters[0].profile, scene.emitters[1].profile);
    Simulation swapped(scene, *backend);
    for (int f = 0; f < scene.frames; ++f) swapped.step();
    const double cone2 = taper(swapped.fire(), -1.0f), cylinder2 = taper(swapped.fire(), 1.0f);
    EXPECT_LT(cone2, 0.25 * cylinder2) << "cylinder " << cylinder2 << ", cone " << cone2;
}

TEST(EmitterProfiles, LayoutSharesFireProfileAndAppendsOwnOnes)
{
    Scene scene = two_profiles();
    scene.emitters.insert(scene.emitters.begin() + 1, EmitterSettings{});  // uses fire.profile
    const std::size_t shared = scene.fire.profile.size();
    EXPECT_EQ(emitter_profile_offset(scene, 0), shared);
    EXPECT_EQ(emitter_profile_offset(scene, 1), 0u);
    EXPECT_EQ(emitter_profile_offset(scene, 2), shared + 2);
    const std::vector<float> all = concatenated_profiles(scene);
    ASSERT_EQ(all.size(), shared + 4);
    for (std::size_t e = 0; e < 3; ++e) {
        const std::vector<float>& own = emitter_profile(scene, e);
        EXPECT_TRUE(std::equal(own.begin(), own.end(), all.begin() + long(emitter_profile_offset(scene, e))));
    }
}

TEST(EmitterProfiles, EveryBackendMatchesSerialBitForBit)
{
    const Scene scene = two_profiles();
    const auto serial = make_serial_backend();
    Simulation reference(scene, *serial);
    for (int f = 0; f < 12; ++f) reference.step();
    for (const std::string& name : available_backends()) {
        if (name == "serial") continue;
        std::unique_ptr<Backend> backend;
        try {
            backend = make_backend(name);
        } catch (const std::exception& e) {
            GTEST_LOG_(INFO) << name << " not started: " << e.what();
            continue;
        }
        Simulation sim(scene, *backend);
        for (int f = 0; f < 12; ++f) sim.step();
        ASSERT_EQ(sim.fire().size(), reference.fire().size()) << name;
        EXPECT_EQ(sim.fire().x, reference.fire().x) << name;
        EXPECT_EQ(sim.fire().y, reference.fire().y) << name;
        EXPECT_EQ(sim.fire().z, reference.fire().z) << name;
    }
}

}  // namespace
}  // namespace dragonfire::core
