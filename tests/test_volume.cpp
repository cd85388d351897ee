// Volume grids (docs/volumes.md): the serial reference against hand-computed
// trilinear deposits, mass conservation, the lattice that follows the fire,
// hostile values and the voxel cap, the scene keys, and every backend equal to
// the serial reference bit for bit on the campfire and the dragon's breath.
#include "backends/registry.h"
#include "backends/serial/serial_backend.h"
#include "core/model/scene.h"
#include "core/render/volume_grid.h"
#include "core/scene/scene_parse.h"
#include "core/sim/backend.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

constexpr float kT0 = 300.0f;
constexpr float kTi = 1500.0f;

// A 4 x 4 x 4 grid of 0.25 m voxels at the origin: every coordinate below is
// a binary fraction, so the expected weights are exact.
df_volume_params small_grid()
{
    df_volume_params p{};
    p.voxel_size = 0.25f;
    p.inv_voxel_size = 4.0f;
    p.nx = p.ny = p.nz = 4;
    p.ambient_temperature = kT0;
    p.inv_temperature_range = 1.0f / (kTi - kT0);
    return p;
}

void add_fire(FireParticles& f, float x, float y, float z, float t, float vx = 0, float vy = 0, float vz = 0)
{
    const std::size_t n = f.size();
    f.resize(n + 1);
    f.x[n] = x, f.y[n] = y, f.z[n] = z, f.temperature[n] = t, f.age[n] = 0.0f;
    f.vx[n] = vx, f.vy[n] = vy, f.vz[n] = vz;
    f.id[n] = n;
}

void add_smoke(SmokeParticles& s, float x, float y, float z, float density)
{
    const std::size_t n = s.count();
    s.resize(n + 1);
    s.x[n] = x, s.y[n] = y, s.z[n] = z, s.density[n] = density;
}

double total(const std::vector<float>& v)
{
    double sum = 0.0;
    for (float x : v) sum += x;
    return sum;
}

TEST(VolumeReference, ParticleAtAVoxelCentreFillsThatVoxelAlone)
{
    FireParticles fire;
    add_fire(fire, 0.375f, 0.625f, 0.125f, 900.0f, 1.0f, -2.0f, 0.5f);  // centre of voxel (1, 2, 0)
    VolumeGrid g;
    rasterize_serial(fire, SmokeParticles{}, small_grid(), g);
    ASSERT_EQ(g.voxels(), 64u);
    const std::size_t v = g.index(1, 2, 0);
    EXPECT_EQ(g.density[v], 1.0f);
    EXPECT_EQ(g.temperature[v], 900.0f);
    EXPECT_EQ(g.flame[v], 0.5f);  // (900 - 300) / (1500 - 300)
    EXPECT_EQ(g.vel_x[v], 1.0f);
    EXPECT_EQ(g.vel_y[v], -2.0f);
    EXPECT_EQ(g.vel_z[v], 0.5f);
    EXPECT_EQ(g.soot[v], 0.0f);
    EXPECT_EQ(total(g.density), 1.0);
    // Empty voxels: no density, ambient temperature, no motion.
    const std::size_t empty = g.index(3, 3, 3);
    EXPECT_EQ(g.density[empty], 0.0f);
    EXPECT_EQ(g.temperature[empty], kT0);
    EXPECT_EQ(g.vel_x[empty], 0.0f);
    EXPECT_EQ(g.flame[empty], 0.0f);
}

TEST(VolumeReference, ParticleBetweenVoxelsSplitsByTrilinearWeights)
{
    FireParticles fire;
    // x half-way between the centres of voxels 1 and 2; y a quarter of the
    // way from the centre of 1 to that of 2; z at the centre of voxel 1.
    add_fire(fire, 0.5f, 0.4375f, 0.375f, 1500.0f);
    VolumeGrid g;
    rasterize_serial(fire, SmokeParticles{}, small_grid(), g);
    EXPECT_EQ(g.density[g.index(1, 1, 1)], 0.375f);  // 0.5 * 0.75
    EXPECT_EQ(g.density[g.index(2, 1, 1)], 0.375f);
    EXPECT_EQ(g.density[g.index(1, 2, 1)], 0.125f);  // 0.5 * 0.25
    EXPECT_EQ(g.density[g.index(2, 2, 1)], 0.125f);
    EXPECT_EQ(g.density[g.index(1, 1, 2)], 0.0f);
    EXPECT_EQ(g.flame[g.index(1, 2, 1)], 0.125f);  // t = 1 times the weight
    EXPECT_EQ(g.temperature[g.index(2, 2, 1)], 1500.0f);
    EXPECT_EQ(total(g.density), 1.0);
}

TEST(VolumeReference, TemperatureAndVelocityAreDensityWeightedMeansAndSootAdds)
{
    FireParticles fire;
    add_fire(fire, 0.375f, 0.375f, 0.375f, 1000.0f, 2.0f, 0.0f, 0.0f);
    add_fire(fire, 0.375f, 0.375f, 0.375f, 500.0f, 0.0f, 4.0f, 0.0f);
    add_fire(fire, 0.375f, 0.375f, 0.375f, 600.0f, 1.0f, 2.0f, 3.0f);
    SmokeParticles smoke;
    add_smoke(smoke, 0.375f, 0.375f, 0.375f, 0.25f);
    add_smoke(smoke, 0.875f, 0.875f, 0.875f, 0.5f);
    VolumeGrid g;
    rasterize_serial(fire, smoke, small_grid(), g);
    const std::size_t v = g.index(1, 1, 1);
    EXPECT_EQ(g.density[v], 3.0f);
    EXPECT_EQ(g.temperature[v], 700.0f);
    EXPECT_EQ(g.vel_x[v], 1.0f);
    EXPECT_EQ(g.vel_y[v], 2.0f);
    EXPECT_EQ(g.vel_z[v], 1.0f);
    EXPECT_EQ(g.soot[v], 0.25f);
    // Soot alone is not fire: no density, the ambient temperature.
    const std::size_t s = g.index(3, 3, 3);
    EXPECT_EQ(g.soot[s], 0.5f);
    EXPECT_EQ(g.density[s], 0.0f);
    EXPECT_EQ(g.temperature[s], kT0);
}

// Random particles over a box sized by volume_params.
void random_particles(std::size_t n, std::size_t m, FireParticles& fire, SmokeParticles& smoke, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> lateral(-0.1f, 0.1f), height(0.0f, 0.4f), temp(300.0f, 1600.0f),
        speed(-3.0f, 3.0f), dens(0.0f, 0.3f);
    for (std::size_t i = 0; i < n; ++i)
        add_fire(fire, lateral(rng), height(rng), lateral(rng), temp(rng), speed(rng), speed(rng), speed(rng));
    for (std::size_t i = 0; i < m; ++i) add_smoke(smoke, lateral(rng), height(rng) + 0.3f, lateral(rng), dens(rng));
}

TEST(VolumeReference, DensitySumsToTheParticleCountAndSootToTheDensities)
{
    FireParticles fire;
    SmokeParticles smoke;
    random_particles(20000, 3000, fire, smoke, 7);
    const df_volume_params p = volume_params(0.01f, kT0, kTi, fire, smoke);
    VolumeGrid g;
    rasterize_serial(fire, smoke, p, g);
    ASSERT_GT(g.voxels(), 0u);
    // Every particle's eight weights sum to exactly one in fixed point; the
    // only error is each voxel's rounding to float.
    EXPECT_NEAR(total(g.density), 20000.0, 20000.0 * 1e-6);
    double soot = 0.0;
    for (float d : smoke.density) soot += d;
    EXPECT_NEAR(total(g.soot), soot, soot * 1e-4 + 1e-3);  // densities quantized to 1/65536
    for (std::size_t v = 0; v < g.voxels(); ++v) {
        ASSERT_GE(g.density[v], 0.0f);
        ASSERT_LE(g.flame[v], g.density[v] * (1.0f + 1e-6f));
        if (g.density[v] > 0.0f) {
            ASSERT_GE(g.temperature[v], 300.0f - 0.02f);
            ASSERT_LE(g.temperature[v], 1600.0f + 0.02f);
        }
    }
}

TEST(VolumeLattice, BoundsFollowTheFireSnappedToTheWorldLattice)
{
    FireParticles fire;
    add_fire(fire, 0.013f, 0.102f, -0.047f, 1000.0f);
    add_fire(fire, 0.211f, 0.517f, 0.033f, 1000.0f);
    const df_volume_params p = volume_params(0.02f, kT0, kTi, fire, SmokeParticles{});
    std::int64_t lattice[3];
    volume_lattice_of(p, lattice);
    // One voxel beyond each particle's cell on every side.
    EXPECT_EQ(lattice[0], 0 - 1);
    EXPECT_EQ(lattice[1], 5 - 1);
    EXPECT_EQ(lattice[2], -3 - 1);
    EXPECT_EQ(p.nx, (10 + 1) - (0 - 1) + 1);
    EXPECT_EQ(p.ny, (25 + 1) - (5 - 1) + 1);
    EXPECT_EQ(p.nz, (1 + 1) - (-3 - 1) + 1);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(p.origin[a], float(double(lattice[a]) * 0.02f));
    // A fire that moves within its cells keeps the lattice: same origin, same dims.
    fire.x[0] += 0.004f;
    fire.y[1] -= 0.003f;
    const df_volume_params q = volume_params(0.02f, kT0, kTi, fire, SmokeParticles{});
    EXPECT_EQ(std::memcmp(&p, &q, sizeof p), 0);
    // Every particle deposits all of its weight inside the box.
    VolumeGrid g;
    rasterize_serial(fire, SmokeParticles{}, q, g);
    EXPECT_EQ(total(g.density), 2.0);
}

TEST(VolumeLattice, AStillCampfireKeepsItsLatticeFromFrameToFrameUpToWholeVoxels)
{
    const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
    ASSERT_TRUE(parsed.scene.has_value());
    std::unique_ptr<Backend> serial = make_serial_backend();
    Simulation sim(*parsed.scene, *serial);
    for (int n = 0; n < 6; ++n) {
        sim.step();
        const df_volume_params p = volume_params(*parsed.scene, sim.time(), sim.fire(), sim.smoke());
        std::int64_t lattice[3];
        volume_lattice_of(p, lattice);
        // The origin is a whole number of voxels from the world origin.
        for (int a = 0; a < 3; ++a)
            EXPECT_EQ(p.origin[a], float(double(lattice[a]) * double(parsed.scene->volume.voxel_size)));
        VolumeGrid g;
        serial->rasterize(sim.fire(), sim.smoke(), p, g);
        EXPECT_NEAR(total(g.density), double(sim.fire().size()), double(sim.fire().size()) * 1e-6);
    }
}

TEST(VolumeHostile, NonFiniteParticlesAreSkippedAndNonFiniteValuesNeutral)
{
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    FireParticles fire;
    add_fire(fire, nan, 0.3f, 0.3f, 1000.0f);
    add_fire(fire, 0.3f, inf, 0.3f, 1000.0f);
    add_fire(fire, 0.375f, 0.375f, 0.375f, nan, nan, 1e30f, -inf);  // counts, ambient, velocity clamped
    add_fire(fire, 1e30f, 0.3f, 0.3f, 1000.0f);  // far outside the given grid
    SmokeParticles smoke;
    add_smoke(smoke, 0.375f, 0.375f, 0.375f, nan);
    add_smoke(smoke, 0.375f, 0.375f, 0.375f, -1.0f);
    VolumeGrid g;
    rasterize_serial(fire, smoke, small_grid(), g);
    const std::size_t v = g.index(1, 1, 1);
    EXPECT_EQ(total(g.density), 1.0);
    EXPECT_EQ(g.density[v], 1.0f);
    EXPECT_EQ(g.temperature[v], kT0);
    EXPECT_EQ(g.flame[v], 0.0f);
    EXPECT_EQ(g.vel_x[v], 0.0f);
    EXPECT_EQ(g.vel_y[v], DF_VOLUME_V_MAX);
    EXPECT_EQ(g.vel_z[v], -DF_VOLUME_V_MAX);
    EXPECT_EQ(total(g.soot), 0.0);
    for (std::size_t i = 0; i < g.voxels(); ++i) ASSERT_TRUE(std::isfinite(g.temperature[i]));
}

TEST(VolumeHostile, NoParticlesGiveAnEmptyGrid)
{
    FireParticles fire;
    add_fire(fire, std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f, 1000.0f);
    const df_volume_params p = volume_params(0.01f, kT0, kTi, fire, SmokeParticles{});
    EXPECT_EQ(p.nx * p.ny * p.nz, 0);
    VolumeGrid g;
    rasterize_serial(fire, SmokeParticles{}, p, g);
    EXPECT_EQ(g.voxels(), 0u);
}

TEST(VolumeHostile, TooManyVoxelsAndBadSizesAreRefusedNamingTheKey)
{
    FireParticles fire;
    add_fire(fire, -1.0f, 0.0f, -1.0f, 1000.0f);
    add_fire(fire, 1.0f, 3.0f, 1.0f, 1000.0f);
    try {
        volume_params(0.001f, kT0, kTi, fire, SmokeParticles{});
        FAIL() << "a 2 x 3 x 2 m fire at 1 mm voxels must be refused";
    } catch (const VolumeTooLarge& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("volume.voxel_size"), std::string::npos) << what;
        EXPECT_NE(what.find("expected a voxel size of at least"), std::string::npos) << what;
    }
    // 1 cm fits (203 x 303 x 203 voxels).
    EXPECT_NO_THROW(volume_params(0.01f, kT0, kTi, fire, SmokeParticles{}));
    for (float bad : {0.0f, -0.01f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()})
        EXPECT_THROW(volume_params(bad, kT0, kTi, fire, SmokeParticles{}), VolumeTooLarge) << bad;
}

TEST(VolumeScene, VoxelSizeAndHalfAreScenekeysWithRanges)
{
    const std::string base = R"({"emitters": [{}], "volume": )";
    const SceneParseResult ok = parse_scene_text(base + R"({"voxel_size": 0.02, "half": true}})");
    ASSERT_TRUE(ok.scene.has_value()) << (ok.problems.empty() ? "" : ok.problems[0].line());
    EXPECT_EQ(ok.scene->volume.voxel_size, 0.02f);
    EXPECT_TRUE(ok.scene->volume.half);
    const SceneParseResult defaults = parse_scene_text(R"({"emitters": [{}]})");
    ASSERT_TRUE(defaults.scene.has_value());
    EXPECT_EQ(defaults.scene->volume.voxel_size, 0.01f);
    EXPECT_FALSE(defaults.scene->volume.half);
    for (const char* bad : {R"({"voxel_size": 0}})", R"({"voxel_size": -1}})", R"({"voxel_size": "big"}})",
                            R"({"voxel_size": 1e9}})", R"({"half": 1}})"}) {
        const SceneParseResult r = parse_scene_text(base + bad);
        ASSERT_FALSE(r.scene.has_value()) << bad;
        ASSERT_FALSE(r.problems.empty()) << bad;
        EXPECT_EQ(r.problems[0].path.rfind("volume.", 0), 0u) << r.problems[0].line();
    }
}

// Every backend against the serial reference ---------------------------------------

class VolumeEquivalence : public ::testing::TestWithParam<std::string> {
protected:
    void SetUp() override
    {
        try {
            backend_ = make_backend(GetParam());
        } catch (const BackendError& e) {
            GTEST_SKIP() << "backend '" << GetParam() << "' cannot start here: " << e.what();
        }
        reference_ = make_serial_backend();
    }

    // Frames `frames` of the scene, each rasterized by both; every channel
    // must be equal bit for bit.
    void expect_scene_matches(const std::string& file, int frames, float voxel_size)
    {
        const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/" + file);
        ASSERT_TRUE(parsed.scene.has_value()) << file;
        Scene scene = *parsed.scene;
        scene.volume.voxel_size = voxel_size;
        Simulation sim(scene, *reference_);
        std::size_t smoke_seen = 0;
        for (int n = 0; n < frames; ++n) {
            sim.step();
            if (n % 4 != 3) continue;
            const df_volume_params p = volume_params(scene, sim.time(), sim.fire(), sim.smoke());
            VolumeGrid want, got;
            reference_->rasterize(sim.fire(), sim.smoke(), p, want);
            backend_->rasterize(sim.fire(), sim.smoke(), p, got);
            smoke_seen += sim.smoke().count();
            ASSERT_GT(want.voxels(), 0u);
            expect_equal(want, got, file + " frame " + std::to_string(n + 1));
        }
        if (scene.smoke.enabled) EXPECT_GT(smoke_seen, 0u) << file << ": the test should cover soot";
    }

    static void expect_equal(const VolumeGrid& want, const VolumeGrid& got, const std::string& where)
    {
        ASSERT_EQ(want.nx, got.nx) << where;
        ASSERT_EQ(want.ny, got.ny) << where;
        ASSERT_EQ(want.nz, got.nz) << where;
        for (int a = 0; a < 3; ++a) ASSERT_EQ(want.lattice[a], got.lattice[a]) << where;
        const std::vector<float> VolumeGrid::*channels[] = {&VolumeGrid::density, &VolumeGrid::temperature,
                                                            &VolumeGrid::flame,   &VolumeGrid::vel_x,
                                                            &VolumeGrid::vel_y,   &VolumeGrid::vel_z,
                                                            &VolumeGrid::soot};
        const char* names[] = {"density", "temperature", "flame", "vel_x", "vel_y", "vel_z", "soot"};
        for (int c = 0; c < 7; ++c) {
            const std::vector<float>& a = want.*channels[c];
            const std::vector<float>& b = got.*channels[c];
            ASSERT_EQ(a.size(), b.size());
            std::size_t differ = 0, first = 0;
            for (std::size_t v = 0; v < a.size(); ++v) {
                if (std::memcmp(&a[v], &b[v], sizeof(float)) != 0 && differ++ == 0) first = v;
            }
            EXPECT_EQ(differ, 0u) << where << ": " << names[c] << " differs in " << differ << " voxels, first "
                                  << first << " (" << (differ ? a[first] : 0.0f) << " vs "
                                  << (differ ? b[first] : 0.0f) << ")";
        }
    }

    std::unique_ptr<Backend> backend_, reference_;
};

TEST_P(VolumeEquivalence, CampfireMatchesSerialBitForBit) { expect_scene_matches("campfire.json", 12, 0.01f); }

TEST_P(VolumeEquivalence, DragonBreathMatchesSerialBitForBit) { expect_scene_matches("dragon_breath.json", 8, 0.02f); }

TEST_P(VolumeEquivalence, HostileParticlesMatchSerial)
{
    FireParticles fire;
    SmokeParticles smoke;
    random_particles(30000, 5000, fire, smoke, 11);
    fire.x[5] = std::numeric_limits<float>::quiet_NaN();
    fire.temperature[6] = std::numeric_limits<float>::quiet_NaN();
    fire.vy[7] = 1e30f;
    smoke.density[3] = -1.0f;
    // A grid smaller than the particles' box: corners outside are dropped alike.
    df_volume_params p = volume_params(0.01f, kT0, kTi, fire, smoke);
    p.nz -= 5;
    VolumeGrid want, got;
    reference_->rasterize(fire, smoke, p, want);
    backend_->rasterize(fire, smoke, p, got);
    expect_equal(want, got, "random particles");
}

std::string backend_name(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

INSTANTIATE_TEST_SUITE_P(Backends, VolumeEquivalence, ::testing::ValuesIn(available_backends()), backend_name);

TEST(VolumeOpenMP, EveryThreadCountGivesTheSameBits)
{
    const std::vector<std::string> names = available_backends();
    if (std::find(names.begin(), names.end(), "openmp") == names.end())
        GTEST_SKIP() << "the openmp backend is not compiled into this build";
    FireParticles fire;
    SmokeParticles smoke;
    random_particles(50000, 5000, fire, smoke, 3);
    // A fine grid (OpenMP cuts it into slabs) and a coarse one with over 8
    // particles a voxel (each thread fills its own copy of the sums).
    for (const float voxel_size : {0.005f, 0.05f}) {
        SCOPED_TRACE(std::to_string(voxel_size) + " m voxels");
        const df_volume_params p = volume_params(voxel_size, kT0, kTi, fire, smoke);
        const std::size_t voxels = std::size_t(p.nx) * std::size_t(p.ny) * std::size_t(p.nz);
        if (voxel_size > 0.01f) EXPECT_LE(voxels * 8, fire.size() + smoke.count()) << "the coarse grid should be dense";
        VolumeGrid want;
        rasterize_serial(fire, smoke, p, want);
        for (int threads : {1, 2, 3, 7, max_threads()}) {
            BackendOptions options;
            options.threads = threads;
            const std::unique_ptr<Backend> omp = make_backend("openmp", options);
            VolumeGrid got;
            omp->rasterize(fire, smoke, p, got);
            ASSERT_EQ(got.voxels(), want.voxels());
            for (const std::vector<float> VolumeGrid::*c : {&VolumeGrid::density, &VolumeGrid::temperature,
                                                            &VolumeGrid::flame, &VolumeGrid::vel_x, &VolumeGrid::vel_y,
                                                            &VolumeGrid::vel_z, &VolumeGrid::soot})
                EXPECT_EQ(std::memcmp((got.*c).data(), (want.*c).data(), want.voxels() * sizeof(float)), 0) << threads;
        }
    }
}

}  // namespace
}  // namespace dragonfire::core
