// The level-2 lattice the host builds (core/sim/turbulence_lattice.h): row by
// row and octave by octave, vectorized and on the backend's threads, it holds
// exactly df_turbulence_node's values, however its rows are split.
#include "backends/registry.h"
#include "core/sim/backend.h"
#include "core/sim/turbulence_lattice.h"
#include "kernels/df_noise.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {
using namespace dragonfire::core;

struct LatticeCase {
    df_turbulence_params p;
    float radius, spacing, t;
    df_i32 heights, angles;
};

std::vector<float> node_by_node(const LatticeCase& c, df_u32 key)
{
    std::vector<float> nodes(df_turbulence_lattice_floats(c.heights, c.angles));
    float* node = nodes.data();
    for (df_i32 i = 0; i < c.heights; ++i)
        for (df_i32 j = 0; j <= c.angles; ++j, node += 3)
            df_turbulence_node(&c.p, key, c.radius, c.spacing, c.angles, i, j, c.t, node);
    return nodes;
}

const LatticeCase kCases[] = {
    {{0.01f, 0.1f, 0.02f, 0.1f}, 0.05f, 0.01f, 1.25f, 37, 31},    // the campfire's defaults, 4 octaves
    {{0.3f, 0.8f, 0.0005f, 2.0f}, 0.4f, 0.00025f, 7.5f, 9, 101},  // 11 octaves, a wide flame
    {{0.02f, 0.05f, 0.05f, 0.0f}, 0.01f, 0.025f, 0.0f, 3, 4},     // one frozen octave, the fewest angles
};

TEST(TurbulenceLattice, RowsHoldTheNodesBitForBitHoweverSplit)
{
    for (const LatticeCase& c : kCases) {
        const std::vector<float> want = node_by_node(c, 0x5eedu);
        std::vector<float> whole(want.size(), -1.0f);
        fill_turbulence_rows(c.p, 0x5eedu, c.radius, c.spacing, c.angles, c.t, 0, std::size_t(c.heights),
                             whole.data());
        EXPECT_EQ(std::memcmp(whole.data(), want.data(), want.size() * sizeof(float)), 0) << c.angles;
        // Rows one at a time, in reverse, touch only their own nodes.
        std::vector<float> rows(want.size(), -1.0f);
        for (std::size_t i = std::size_t(c.heights); i-- > 0;)
            fill_turbulence_rows(c.p, 0x5eedu, c.radius, c.spacing, c.angles, c.t, i, i + 1, rows.data());
        EXPECT_EQ(std::memcmp(rows.data(), want.data(), want.size() * sizeof(float)), 0) << c.angles;
    }
}

TEST(TurbulenceLattice, EveryBackendBuildsTheSameLattice)
{
    Scene scene;
    scene.noise.turbulence.amplitude = 0.01f;
    df_fire_spline record{};
    record.length = 0.9f;
    record.radius = 0.12f;
    std::vector<float> reference;
    df_fire_spline reference_record = record;
    append_turbulence_lattice(scene, 2.5, 7u, reference_record, reference, nullptr);
    ASSERT_TRUE(reference_record.flags & DF_FIRE_TURBULENCE);
    ASSERT_GT(reference_record.turb_heights, 64);  // more rows than one block of the OpenMP backend
    for (const std::string& name : available_backends()) {
        for (int threads : {1, 2, 3}) {
            BackendOptions options;
            options.threads = threads;
            const std::unique_ptr<Backend> backend = make_backend(name, options);
            std::vector<float> data;
            df_fire_spline built = record;
            append_turbulence_lattice(scene, 2.5, 7u, built, data, backend.get());
            ASSERT_EQ(data.size(), reference.size()) << name;
            EXPECT_EQ(std::memcmp(data.data(), reference.data(), data.size() * sizeof(float)), 0)
                << name << ", " << threads << " threads";
            EXPECT_EQ(built.turb_heights, reference_record.turb_heights);
            EXPECT_EQ(built.turb_angles, reference_record.turb_angles);
        }
    }
}

}  // namespace
