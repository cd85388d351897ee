// The volume renderer (render.mode "volume", kernels/df_march.h): the serial
// reference against the closed form of a uniform medium, exact empty-space
// skipping, the smoke puffs drawn at their size, light that agrees with the
// splatter's, and every backend equal to the serial reference bit for bit.
#include "backends/registry.h"
#include "backends/serial/serial_backend.h"
#include "core/model/scene.h"
#include "core/render/camera.h"
#include "core/render/volume_medium.h"
#include "core/scene/scene_parse.h"
#include "core/sim/backend.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

// A camera on +z looking down -z at the origin, 41 x 41 pixels, so the
// middle pixel's ray runs along the z axis.
df_render_params axis_camera()
{
    df_render_params p{};
    p.camera.position[2] = 5.0f;
    p.camera.right[0] = 1.0f;
    p.camera.up[1] = 1.0f;
    p.camera.forward[2] = -1.0f;
    p.camera.focal_px = 40.0f;
    p.camera.width = p.camera.height = 41;
    p.near_plane = 0.01f;
    return p;
}

void set_lattice(df_march_lattice& l, float origin, float size, int n)
{
    for (float& o : l.origin) o = origin;
    l.size = size;
    l.inv_size = 1.0f / size;
    l.nx = l.ny = l.nz = n;
}

// An n^3 fire medium of voxel size h centred on the origin, every voxel
// alike, without soot.
VolumeMedium uniform_medium(int n, float h, float absorption, float emission, float coverage)
{
    VolumeMedium m;
    df_march_params& p = m.params;
    set_lattice(p.fire, -0.5f * float(n) * h, h, n);
    set_lattice(p.bricks, -0.5f * float(n) * h, h * DF_MARCH_BRICK, (n + DF_MARCH_BRICK - 1) / DF_MARCH_BRICK);
    p.step = 0.25f * h;
    p.inv_step = 1.0f / p.step;
    p.exposure = 1.0f;
    p.seed = 7;
    p.skip_empty = 1;
    p.cutoff_optical_depth = 12.0f;
    m.fire.assign(std::size_t(n) * n * n * DF_MARCH_CHANNELS, 0.0f);
    for (std::size_t v = 0; v < m.fire_voxels(); ++v) {
        float* x = m.fire.data() + v * DF_MARCH_CHANNELS;
        x[DF_MC_ABSORPTION] = absorption;
        x[DF_MC_LIGHT] = x[DF_MC_LIGHT + 1] = x[DF_MC_LIGHT + 2] = emission;
        x[DF_MC_COVERAGE] = coverage;
    }
    mark_bricks(m);
    return m;
}

const float* centre_pixel(const Image& image) { return image.pixel(image.width / 2, image.height / 2); }

TEST(VolumeMarch, AUniformMediumGivesTheClosedFormOfEmissionAndAbsorption)
{
    // sigma = 2 /m over L = 1 m (40 voxels; the trilinear ramps at the two
    // faces add half a voxel each and take half a voxel each).
    const float sigma = 2.0f, emission = 3.0f, coverage = 0.5f, length = 1.0f;
    const VolumeMedium m = uniform_medium(40, 0.025f, sigma, emission, coverage);
    Image image;
    make_serial_backend()->march(m, axis_camera(), image);
    ASSERT_EQ(image.width, 41);
    const float* rgba = centre_pixel(image);
    const double light = emission / sigma * (1.0 - std::exp(-sigma * length));
    const double alpha = 1.0 - std::exp(-coverage * length);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rgba[c], light, 0.01 * light) << c;
    EXPECT_NEAR(rgba[3], alpha, 0.01 * alpha);
}

TEST(VolumeMarch, AGlowingMediumWithoutAbsorptionAddsItsLightAlongTheRay)
{
    const VolumeMedium m = uniform_medium(40, 0.025f, 0.0f, 2.0f, 0.0f);
    Image image;
    make_serial_backend()->march(m, axis_camera(), image);
    const float* rgba = centre_pixel(image);
    EXPECT_NEAR(rgba[0], 2.0f, 0.02f);  // E x L
    EXPECT_EQ(rgba[3], 0.0f);           // no coverage: light that adds in compositing
    // A ray that misses the box sees nothing at all.
    EXPECT_EQ(image.pixel(0, 0)[0], 0.0f);
}

TEST(VolumeMarch, AnOpaqueMediumEndsTheRayAndHidesWhatIsBehind)
{
    // Opaque in front (z > 0), very bright behind: early termination leaves
    // the bright half unseen, within e^-12 of it.
    VolumeMedium m = uniform_medium(40, 0.025f, 0.0f, 0.0f, 0.0f);
    const df_march_lattice& l = m.params.fire;
    for (int k = 0; k < l.nz; ++k)
        for (int j = 0; j < l.ny; ++j)
            for (int i = 0; i < l.nx; ++i) {
                float* x = m.fire.data() + (std::size_t(i) + std::size_t(l.nx) * (j + std::size_t(l.ny) * k)) * DF_MARCH_CHANNELS;
                const bool front = k >= l.nz / 2;
                x[DF_MC_ABSORPTION] = front ? 200.0f : 0.0f;
                x[DF_MC_COVERAGE] = front ? 200.0f : 0.0f;
                x[DF_MC_LIGHT] = front ? 1.0f : 1.0e4f;
            }
    mark_bricks(m);
    Image image;
    make_serial_backend()->march(m, axis_camera(), image);
    const float* rgba = centre_pixel(image);
    EXPECT_NEAR(rgba[0], 1.0f / 200.0f, 1e-4f);  // E / sigma of the front half alone
    EXPECT_NEAR(rgba[3], 1.0f, 1e-5f);
}

// A frame of the small campfire, its grid and its shaded medium.
struct CampfireFrame {
    Scene scene;
    std::unique_ptr<Backend> backend = make_serial_backend();
    std::unique_ptr<Simulation> simulation;
    df_render_params render{};

    explicit CampfireFrame(int frames, bool passes = false)
    {
        const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
        EXPECT_TRUE(parsed.scene.has_value());
        scene = *parsed.scene;
        scene.fire.particles_per_segment = 600;
        scene.render.width = 160;
        scene.render.height = 120;
        scene.render.passes = passes;
        scene.render.mode = RenderMode::volume;
        scene.volume.voxel_size = 0.02f;
        simulation = std::make_unique<Simulation>(scene, *backend);
        for (int n = 0; n < frames; ++n) simulation->step();
        render = make_render_params(scene, simulation->time());
    }

    VolumeMedium medium()
    {
        const VolumeGrid& grid = simulation->volume();
        VolumeMedium m;
        begin_medium(scene, simulation->time(), grid, simulation->smoke(), m);
        shade_medium(scene, simulation->time(), grid, render, m, 0, m.fire_voxels());
        for (int axis = 0; axis < 3; ++axis) spread_fire(m, axis, 0, fire_lines(m, axis));
        add_soot(scene, simulation->time(), simulation->smoke(), m);
        mark_bricks(m);
        return m;
    }
};

bool same_bits(const std::vector<float>& a, const std::vector<float>& b)
{
    if (a.size() != b.size()) return false;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (std::memcmp(&a[i], &b[i], sizeof(float)) == 0) continue;
        if (differ++ < 3) ADD_FAILURE() << "index " << i << ": " << a[i] << " vs " << b[i];
    }
    return differ == 0;
}

double sum_of(const std::vector<float>& v, int channel, int stride)
{
    double s = 0.0;
    for (std::size_t i = channel; i < v.size(); i += stride) s += v[i];
    return s;
}

TEST(VolumeMarch, SkippingEmptyBricksChangesNoBit)
{
    CampfireFrame frame(30, true);
    VolumeMedium m = frame.medium();
    const std::size_t occupied = std::count(m.bricks.begin(), m.bricks.end(), 1);
    ASSERT_GT(occupied, 0u);
    ASSERT_LT(occupied, m.bricks.size()) << "the test needs empty bricks to skip";
    Image skipped, marched;
    frame.backend->march(m, frame.render, skipped);
    m.params.skip_empty = 0;
    frame.backend->march(m, frame.render, marched);
    EXPECT_GT(sum_of(skipped.rgba, 0, 4), 0.0);
    EXPECT_TRUE(same_bits(skipped.rgba, marched.rgba));
    EXPECT_TRUE(same_bits(skipped.depth, marched.depth));
    EXPECT_TRUE(same_bits(skipped.temperature, marched.temperature));
    EXPECT_TRUE(same_bits(skipped.emission, marched.emission));
    EXPECT_TRUE(same_bits(skipped.smoke, marched.smoke));
}

TEST(VolumeMarch, SmokePuffsAreDrawnAtTheirSizeWithTheSplattersOpticalDepth)
{
    CampfireFrame frame(0);
    // One puff alone: its optical depth along a diameter is soot_absorption x density.
    SmokeParticles one;
    one.resize(1);
    one.x[0] = 0.0f, one.y[0] = 0.5f, one.z[0] = 0.0f;
    one.size[0] = 0.4f;
    one.density[0] = 0.3f;
    VolumeGrid grid;
    grid.voxel_size = 0.01f;
    grid.lattice[0] = -10, grid.lattice[1] = 40, grid.lattice[2] = -10;
    grid.nx = grid.ny = grid.nz = 21;
    for (int a = 0; a < 3; ++a) grid.origin[a] = float(grid.lattice[a]) * grid.voxel_size;
    for (auto* c : {&grid.density, &grid.temperature, &grid.flame, &grid.vel_x, &grid.vel_y, &grid.vel_z, &grid.soot})
        c->assign(grid.voxels(), 0.0f);
    VolumeMedium m;
    begin_medium(frame.scene, 0.0, grid, one, m);
    // The soot lattice is four voxels a side and holds the whole puff.
    const df_march_lattice& l = m.params.soot;
    EXPECT_FLOAT_EQ(l.size, 0.04f);
    for (int a = 0; a < 3; ++a) {
        EXPECT_LE(l.origin[a], (a == 1 ? 0.5f : 0.0f) - 0.2f + 1e-6f) << a;
        EXPECT_GE(l.origin[a] + l.size * float(a == 0 ? l.nx : a == 1 ? l.ny : l.nz), (a == 1 ? 0.5f : 0.0f) + 0.2f - 1e-6f)
            << a;
    }
    shade_medium(frame.scene, 0.0, grid, frame.render, m, 0, m.fire_voxels());
    add_soot(frame.scene, 0.0, one, m);
    // Along the diameter through the centre's column (x = 0 lies on a voxel
    // face, so average the two columns beside it).
    double depth = 0.0;
    const int i = int(std::floor((0.0f - l.origin[0]) / l.size)), j = int(std::floor((0.5f - l.origin[1]) / l.size));
    for (int k = 0; k < l.nz; ++k)
        for (int di : {-1, 0})
            for (int dj : {-1, 0})
                depth += 0.25 * m.soot[std::size_t(i + di) + std::size_t(l.nx) * (std::size_t(j + dj) + std::size_t(l.ny) * k)] *
                         l.size;
    EXPECT_NEAR(depth, 0.3, 0.03);
}

TEST(VolumeMarch, SpreadingKeepsTheTotalAndAnySplitGivesTheSameBits)
{
    CampfireFrame frame(20);
    frame.scene.render.particle_size = AnimatedFloat(0.06f);  // a 3 cm disc radius
    const VolumeGrid& grid = frame.simulation->volume();
    VolumeMedium whole, split;
    for (VolumeMedium* m : {&whole, &split}) {
        begin_medium(frame.scene, frame.simulation->time(), grid, frame.simulation->smoke(), *m);
        shade_medium(frame.scene, frame.simulation->time(), grid, frame.render, *m, 0, m->fire_voxels());
    }
    // 6 cm particles on 2 cm voxels reach one voxel each side (1.5, rounded down).
    ASSERT_EQ(whole.spread, 1);
    const double before = sum_of(whole.fire, DF_MC_COVERAGE, DF_MARCH_CHANNELS);
    for (int axis = 0; axis < 3; ++axis) {
        const std::size_t lines = fire_lines(whole, axis);
        spread_fire(whole, axis, 0, lines);
        for (std::size_t first = 0; first < lines; first += 7) spread_fire(split, axis, first, std::min(lines, first + 7));
    }
    EXPECT_NEAR(sum_of(whole.fire, DF_MC_COVERAGE, DF_MARCH_CHANNELS), before, 1e-4 * before);
    EXPECT_TRUE(same_bits(whole.fire, split.fire));
}

TEST(VolumeMarch, TheFiresLightAgreesWithTheSplatters)
{
    // Without absorption, age fading or smoke, marching the grid and
    // splatting the particles should give the same light: the medium's
    // coverage is the splat disc's area per particle.
    CampfireFrame frame(36);
    frame.scene.render.volume.density_absorption = AnimatedFloat(0.0f);
    frame.scene.render.alpha_by_age = false;
    frame.scene.smoke.enabled = false;
    Simulation& sim = *frame.simulation;
    VolumeMedium m = frame.medium();
    Image marched, splatted;
    frame.backend->march(m, frame.render, marched);
    df_render_params splat = make_render_params(frame.scene, sim.time());
    frame.backend->splat(sim.fire(), splat, splatted);
    const double a = sum_of(marched.rgba, 0, 4) + sum_of(marched.rgba, 1, 4);
    const double b = sum_of(splatted.rgba, 0, 4) + sum_of(splatted.rgba, 1, 4);
    ASSERT_GT(b, 0.0);
    EXPECT_NEAR(a / b, 1.0, 0.15) << "marched " << a << ", splatted " << b;
}

TEST(VolumeMarch, RenderModeVolumeRendersThroughTheSimulation)
{
    CampfireFrame frame(24, true);
    Image image;
    frame.simulation->render(image);
    ASSERT_EQ(image.width, 160);
    ASSERT_EQ(image.height, 120);
    EXPECT_GT(sum_of(image.rgba, 0, 4), 0.0);
    EXPECT_EQ(image.depth.size(), image.pixels());
    EXPECT_EQ(image.smoke.size(), image.pixels());
    EXPECT_TRUE(image.motion.empty()) << "the grid is of one instant: no motion pass";
    // Where fire or smoke shows, the depth lies around the fire (2.8 m away);
    // where the fire glows, its temperature is above the ambient 300 K.
    std::size_t covered = 0, glowing = 0;
    for (std::size_t i = 0; i < image.pixels(); ++i) {
        if (image.rgba[i * 4 + 3] >= 0.5f) {
            ++covered;
            EXPECT_GT(image.depth[i], 2.0f);
            EXPECT_LT(image.depth[i], 3.6f);
        }
        if (image.emission[i] > 0.01f) {
            ++glowing;
            EXPECT_GT(image.temperature[i], 300.0f);
        }
    }
    EXPECT_GT(covered, 0u);
    EXPECT_GT(glowing, 0u);
}

TEST(VolumeMarch, HostilePuffsAreSkippedAndTooMuchSmokeIsRefusedNamingTheKey)
{
    CampfireFrame frame(0);
    VolumeGrid grid;  // no fire
    SmokeParticles smoke;
    smoke.resize(3);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float values[3][5] = {{0.0f, 0.5f, 0.0f, 0.2f, 0.3f},   // x y z size density
                                {nan, 0.5f, 0.0f, 0.2f, 0.3f},    // no position
                                {0.0f, 0.5f, 0.0f, nan, 0.3f}};   // no size
    for (std::size_t q = 0; q < 3; ++q) {
        smoke.x[q] = values[q][0], smoke.y[q] = values[q][1], smoke.z[q] = values[q][2];
        smoke.size[q] = values[q][3], smoke.density[q] = values[q][4];
    }
    grid.voxel_size = 0.01f;
    VolumeMedium m;
    begin_medium(frame.scene, 0.0, grid, smoke, m);
    add_soot(frame.scene, 0.0, smoke, m);
    mark_bricks(m);
    ASSERT_GT(m.soot.size(), 0u);
    for (float v : m.soot) ASSERT_TRUE(std::isfinite(v));
    // The first puff alone makes soot.
    double total = 0.0;
    for (float v : m.soot) total += v;
    EXPECT_GT(total, 0.0);
    Image image;
    make_serial_backend()->march(m, frame.render, image);
    for (float v : image.rgba) ASSERT_TRUE(std::isfinite(v));

    // Puffs 100 m apart need 2500 x 5 x 5 soot voxels of 4 cm, over a limit of 10000.
    smoke.x[1] = 100.0f;
    try {
        begin_medium(frame.scene, 0.0, grid, smoke, m, 10000);
        FAIL() << "expected VolumeTooLarge";
    } catch (const VolumeTooLarge& e) {
        EXPECT_EQ(std::string(e.what()).rfind("volume.voxel_size: ", 0), 0u) << e.what();
    }
}

TEST(VolumeMarch, ScenesNameABadRenderMode)
{
    const std::string base = R"({"emitters": [{}], "render": )";
    for (const char* bad : {R"({"mode": "raytrace"}})", R"({"volume": {"step": 0}}})",
                            R"({"volume": {"density_absorption": -1}}})", R"({"volume": {"soot": 1}}})"}) {
        const SceneParseResult r = parse_scene_text(base + bad);
        ASSERT_FALSE(r.scene.has_value()) << bad;
        ASSERT_FALSE(r.problems.empty()) << bad;
        EXPECT_EQ(r.problems[0].path.rfind("render.", 0), 0u) << r.problems[0].line();
    }
    const SceneParseResult good = parse_scene_text(base + R"({"mode": "volume", "volume": {"step": 0.25}}})");
    ASSERT_TRUE(good.scene.has_value());
    EXPECT_EQ(good.scene->render.mode, RenderMode::volume);
    EXPECT_EQ(good.scene->render.volume.step, 0.25f);
}

// Every backend against the serial reference ----------------------------------

class MarchEquivalence : public ::testing::TestWithParam<std::string> {};

TEST_P(MarchEquivalence, CampfireFramesMatchSerialBitForBit)
{
    std::unique_ptr<Backend> backend;
    try {
        backend = make_backend(GetParam());
    } catch (const BackendError& e) {
        GTEST_SKIP() << "backend '" << GetParam() << "' cannot start here: " << e.what();
    }
    for (bool passes : {false, true}) {
        CampfireFrame frame(32, passes);
        const VolumeMedium m = frame.medium();
        Image want, got;
        frame.backend->march(m, frame.render, want);
        backend->march(m, frame.render, got);
        const std::string where = GetParam() + (passes ? " with passes" : "");
        EXPECT_GT(sum_of(want.rgba, 0, 4), 0.0) << where;
        EXPECT_TRUE(same_bits(want.rgba, got.rgba)) << where;
        EXPECT_TRUE(same_bits(want.depth, got.depth)) << where;
        EXPECT_TRUE(same_bits(want.temperature, got.temperature)) << where;
        EXPECT_TRUE(same_bits(want.emission, got.emission)) << where;
        EXPECT_TRUE(same_bits(want.smoke, got.smoke)) << where;
    }
}

TEST(MarchEquivalence, EveryOpenMPThreadCountGivesTheSameBits)
{
    const std::vector<std::string> names = available_backends();
    if (std::find(names.begin(), names.end(), "openmp") == names.end())
        GTEST_SKIP() << "the openmp backend is not compiled into this build";
    CampfireFrame frame(28);
    const VolumeMedium m = frame.medium();
    Image want;
    frame.backend->march(m, frame.render, want);
    for (int threads : {1, 2, 3, 7}) {
        BackendOptions options;
        options.threads = threads;
        Image got;
        make_backend("openmp", options)->march(m, frame.render, got);
        EXPECT_TRUE(same_bits(want.rgba, got.rgba)) << threads << " threads";
    }
}

std::string backend_name(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

INSTANTIATE_TEST_SUITE_P(Backends, MarchEquivalence, ::testing::ValuesIn(available_backends()), backend_name);

}  // namespace
}  // namespace dragonfire::core
