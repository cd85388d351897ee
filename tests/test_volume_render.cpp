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

    explicit CampfireFrame(int frames, bool passes = false, bool blur = false)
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
        scene.render.motion_blur.enabled = blur;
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
        blur_fire(grid, m);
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
    EXPECT_EQ(image.motion.size(), 2 * image.pixels());
    // Where fire or smoke shows, the depth lies around the fire (2.8 m away);
    // where the fire glows, its temperature is above the ambient 300 K.
    // The gas rises: the motion pass points up the image where it glows.
    std::size_t covered = 0, glowing = 0, rising = 0;
    for (std::size_t i = 0; i < image.pixels(); ++i) {
        if (image.rgba[i * 4 + 3] >= 0.5f) {
            ++covered;
            EXPECT_GT(image.depth[i], 2.0f);
            EXPECT_LT(image.depth[i], 3.6f);
        }
        if (image.emission[i] > 0.01f) {
            ++glowing;
            EXPECT_GT(image.temperature[i], 300.0f);
            rising += image.motion[image.pixels() + i] > 0.0f;
        }
        EXPECT_TRUE(std::isfinite(image.motion[i]) && std::isfinite(image.motion[image.pixels() + i]));
    }
    EXPECT_GT(covered, 0u);
    EXPECT_GT(glowing, 0u);
    EXPECT_GT(rising, glowing * 9 / 10);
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

// Motion blur ---------------------------------------------------------------------

// A 1 cm grid of 9^3 voxels around the origin with fire in the middle voxel
// alone, moving at velocity (m/s).
VolumeGrid one_moving_voxel(float vx, float vy, float vz)
{
    VolumeGrid grid;
    grid.voxel_size = 0.01f;
    grid.ambient_temperature = 300.0f;
    for (auto& l : grid.lattice) l = -4;
    grid.nx = grid.ny = grid.nz = 9;
    for (int a = 0; a < 3; ++a) grid.origin[a] = float(grid.lattice[a]) * grid.voxel_size;
    for (auto* c : {&grid.density, &grid.flame, &grid.vel_x, &grid.vel_y, &grid.vel_z, &grid.soot})
        c->assign(grid.voxels(), 0.0f);
    grid.temperature.assign(grid.voxels(), 300.0f);
    const std::size_t v = grid.index(4, 4, 4);
    grid.density[v] = 2.0f;
    grid.flame[v] = 1.5f;
    grid.temperature[v] = 1300.0f;
    grid.vel_x[v] = vx;
    grid.vel_y[v] = vy;
    grid.vel_z[v] = vz;
    return grid;
}

// The medium of grid without spreading, blurred as the scene says; the
// coverage-weighted centre of the fire, in metres, in centre[].
VolumeMedium blurred_medium(const Scene& scene, const VolumeGrid& grid, double centre[3])
{
    VolumeMedium m;
    begin_medium(scene, 0.0, grid, SmokeParticles{}, m);
    m.spread = 0;
    shade_medium(scene, 0.0, grid, make_render_params(scene, 0.0), m, 0, m.fire_voxels());
    blur_fire(grid, m);
    const df_march_lattice& l = m.params.fire;
    double total = 0.0, moment[3] = {0.0, 0.0, 0.0};
    for (int k = 0; k < l.nz; ++k)
        for (int j = 0; j < l.ny; ++j)
            for (int i = 0; i < l.nx; ++i) {
                const double c = m.fire[(std::size_t(i) + std::size_t(l.nx) * (j + std::size_t(l.ny) * k)) *
                                            DF_MARCH_CHANNELS + DF_MC_COVERAGE];
                const int v[3] = {i, j, k};
                total += c;
                for (int a = 0; a < 3; ++a) moment[a] += c * (l.origin[a] + (v[a] + 0.5) * l.size);
            }
    for (int a = 0; a < 3; ++a) centre[a] = total > 0.0 ? moment[a] / total : 0.0;
    return m;
}

TEST(VolumeMotionBlur, AVoxelsLightIsLaidAlongItsPathOverTheShutter)
{
    CampfireFrame frame(0);
    Scene& scene = frame.scene;
    scene.render.particle_size = AnimatedFloat(0.005f);  // no spreading
    scene.render.motion_blur.enabled = true;
    scene.render.motion_blur.shutter_open = 0.0f;  // opens at the frame, closes half a frame later
    scene.render.motion_blur.shutter_close = 0.5f;
    const VolumeGrid grid = one_moving_voxel(1.2f, 0.0f, -0.6f);
    double still[3], moved[3];
    Scene off = scene;
    off.render.motion_blur.enabled = false;
    const VolumeMedium a = blurred_medium(off, grid, still);
    const VolumeMedium b = blurred_medium(scene, grid, moved);
    EXPECT_EQ(a.blur, 0);
    ASSERT_GT(b.blur, 0);
    // Nothing gained or lost, in any channel.
    for (int c = 0; c < DF_MARCH_CHANNELS; ++c) {
        const double before = sum_of(a.fire, c, DF_MARCH_CHANNELS), after = sum_of(b.fire, c, DF_MARCH_CHANNELS);
        EXPECT_NEAR(after, before, 1e-5 * std::abs(before) + 1e-9) << "channel " << c;
    }
    // Its centre moves to where it is at mid-shutter, a quarter frame on.
    const double t = 0.25 / scene.fps;
    EXPECT_NEAR(moved[0] - still[0], 1.2 * t, 1e-4);
    EXPECT_NEAR(moved[1] - still[1], 0.0, 1e-6);
    EXPECT_NEAR(moved[2] - still[2], -0.6 * t, 1e-4);
    // And it is spread over the path, 2.5 cm of it: no voxel keeps half.
    float peak = 0.0f;
    for (std::size_t v = 0; v < b.fire_voxels(); ++v) peak = std::max(peak, b.fire[v * DF_MARCH_CHANNELS + DF_MC_COVERAGE]);
    EXPECT_LT(peak, 0.5 * sum_of(a.fire, DF_MC_COVERAGE, DF_MARCH_CHANNELS));
    // A still voxel or a shut shutter changes nothing, bit for bit.
    double ignored[3];
    const VolumeMedium c = blurred_medium(scene, one_moving_voxel(0.0f, 0.0f, 0.0f), ignored);
    EXPECT_EQ(c.blur, 0);
    Scene shut = scene;
    shut.render.motion_blur.shutter_open = shut.render.motion_blur.shutter_close;
    const VolumeMedium d = blurred_medium(shut, grid, ignored);
    EXPECT_TRUE(same_bits(d.fire, a.fire));
}

TEST(VolumeMotionBlur, AVeryFastVoxelStaysInsideTheWindow)
{
    CampfireFrame frame(0);
    frame.scene.render.motion_blur.enabled = true;
    double centre[3];
    const VolumeMedium m = blurred_medium(frame.scene, one_moving_voxel(1.0e4f, 0.0f, 0.0f), centre);
    EXPECT_LE(m.blur, 32);
    const VolumeMedium still = blurred_medium(frame.scene, one_moving_voxel(0.0f, 0.0f, 0.0f), centre);
    EXPECT_NEAR(sum_of(m.fire, DF_MC_COVERAGE, DF_MARCH_CHANNELS), sum_of(still.fire, DF_MC_COVERAGE, DF_MARCH_CHANNELS),
                1e-4 * sum_of(still.fire, DF_MC_COVERAGE, DF_MARCH_CHANNELS));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const VolumeMedium bad = blurred_medium(frame.scene, one_moving_voxel(nan, 1.0f, 0.0f), centre);
    for (float v : bad.fire) ASSERT_TRUE(std::isfinite(v));
}

TEST(VolumeMotionBlur, APuffIsLaidAlongItsPathWithItsSoot)
{
    CampfireFrame frame(0);
    SmokeParticles one;
    one.resize(1);
    one.x[0] = 0.0f, one.y[0] = 0.5f, one.z[0] = 0.0f;
    one.size[0] = 0.2f;
    one.density[0] = 0.3f;
    one.vx[0] = 0.0f, one.vy[0] = 4.0f, one.vz[0] = 0.0f;
    VolumeGrid empty;  // no fire, 1 cm voxels: 4 cm soot voxels
    empty.voxel_size = 0.01f;
    const auto soot = [&](bool blur) {
        Scene scene = frame.scene;
        scene.render.motion_blur.enabled = blur;
        scene.render.motion_blur.shutter_open = -0.5f;
        scene.render.motion_blur.shutter_close = 0.5f;
        VolumeMedium m;
        begin_medium(scene, 0.0, empty, one, m);
        add_soot(scene, 0.0, one, m);
        return m;
    };
    const VolumeMedium still = soot(false), moving = soot(true);
    const double a = sum_of(still.soot, 0, 1), b = sum_of(moving.soot, 0, 1);
    ASSERT_GT(a, 0.0);
    // Over a frame at 4 m/s it travels 17 cm, as far as it is wide: the same
    // soot (the lattice holds the whole path), taller and fainter.
    EXPECT_NEAR(b * std::pow(double(moving.params.soot.size), 3), a * std::pow(double(still.params.soot.size), 3),
                0.02 * a * std::pow(double(still.params.soot.size), 3));
    EXPECT_GT(moving.params.soot.ny, still.params.soot.ny);
    EXPECT_LT(*std::max_element(moving.soot.begin(), moving.soot.end()),
              0.8f * *std::max_element(still.soot.begin(), still.soot.end()));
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
    for (const auto& [passes, blur] : {std::pair{false, false}, std::pair{true, false}, std::pair{true, true}}) {
        CampfireFrame frame(32, passes, blur);
        const VolumeMedium m = frame.medium();
        if (blur) EXPECT_GT(m.blur, 0);
        Image want, got;
        frame.backend->march(m, frame.render, want);
        backend->march(m, frame.render, got);
        const std::string where = GetParam() + (passes ? " with passes" : "") + (blur ? " and motion blur" : "");
        EXPECT_TRUE(same_bits(want.motion, got.motion)) << where;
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
