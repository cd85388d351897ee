// Fire particles on the serial reference: rejection sampling against the
// rotated profile and mapping into spline space (4.4 step 4, 4.7, Alg. 5.6).
#include "backends/serial/serial_backend.h"
#include "core/model/arc_table.h"
#include "kernels/df_fire.h"
#include "kernels/df_rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace dragonfire::core {
namespace {

// A straight vertical spline from the origin, `length` long.
std::vector<float> vertical_table(float length, float t_base, float t_tip)
{
    Spline s;
    for (int i = 0; i <= 4; ++i) {
        SplinePoint p;
        p.position = glm::vec3(0.0f, length * float(i) / 4.0f, 0.0f);
        p.temperature = t_base + (t_tip - t_base) * float(i) / 4.0f;
        p.age = 0.1f + 0.2f * float(i);
        p.end_point = true;
        s.points.push_back(p);
    }
    std::vector<float> table(DF_TABLE_SIZE * DF_TABLE_STRIDE);
    ResampleScratch scratch;
    build_arc_table(s, 0.5f, 100, scratch, table.data());
    return table;
}

struct FireRun {
    std::vector<float> table;
    std::vector<float> profile;
    std::vector<df_fire_spline> splines;
    FireParticles out;
    void run()
    {
        auto backend = make_serial_backend();
        FireRequest request{splines, table, profile};
        backend->generate_fire(request, out);
    }
};

FireRun one_spline(std::vector<float> profile, df_u32 candidates, float radius = 0.1f)
{
    FireRun r;
    r.table = vertical_table(1.0f, 1500.0f, 700.0f);
    r.profile = std::move(profile);
    df_fire_spline s{};
    s.key = df_key(1, DF_STREAM_FIRE, 0, 0);
    s.candidates = candidates;
    s.profile_size = static_cast<df_u32>(r.profile.size());
    s.radius = radius;
    r.splines.push_back(s);
    return r;
}

TEST(Fire, AcceptanceMatchesProfileVolume)
{
    // Cylinder profile: accepted fraction pi/4 of the cube; cone: pi/12.
    FireRun cylinder = one_spline({1.0f, 1.0f}, 200000);
    cylinder.run();
    EXPECT_NEAR(double(cylinder.out.size()) / 200000.0, std::numbers::pi / 4.0, 0.005);
    FireRun cone = one_spline({1.0f, 0.0f}, 200000);
    cone.run();
    EXPECT_NEAR(double(cone.out.size()) / 200000.0, std::numbers::pi / 12.0, 0.005);
}

TEST(Fire, ParticlesLieInsideTheRotatedProfile)
{
    const float radius = 0.1f;
    FireRun r = one_spline({0.5f, 1.0f, 0.6f, 0.0f}, 50000, radius);
    r.run();
    ASSERT_GT(r.out.size(), 0u);
    for (std::size_t i = 0; i < r.out.size(); ++i) {
        const float h = r.out.y[i];
        ASSERT_GE(h, -1e-6f);
        ASSERT_LE(h, 1.0f + 1e-6f);
        // Profile radius at this height (linear between the 4 samples).
        const float t = std::min(h, 1.0f) * 3.0f;
        const int k = std::min(int(t), 2);
        const float pr = r.profile[k] + (r.profile[k + 1] - r.profile[k]) * (t - float(k));
        const float d = std::sqrt(r.out.x[i] * r.out.x[i] + r.out.z[i] * r.out.z[i]);
        ASSERT_LE(d, radius * pr + 2e-3f) << "particle " << i << " at height " << h;
    }
}

TEST(Fire, InheritsTemperatureAndAgeAtItsHeight)
{
    FireRun r = one_spline({1.0f, 1.0f}, 20000);
    r.run();
    for (std::size_t i = 0; i < r.out.size(); ++i) {
        const float h = r.out.y[i];
        EXPECT_NEAR(r.out.temperature[i], 1500.0f - 800.0f * h, 0.5f);
        EXPECT_NEAR(r.out.age[i], 0.1f + 0.8f * h, 1e-3f);
    }
}

TEST(Fire, OutputIsOrderedDeterministicAndKeyed)
{
    FireRun a = one_spline({0.8f, 0.4f}, 10007), b = one_spline({0.8f, 0.4f}, 10007);
    a.run();
    b.run();
    EXPECT_EQ(a.out.x, b.out.x);
    EXPECT_EQ(a.out.temperature, b.out.temperature);
    // The first accepted particle is the first accepted candidate.
    float cx, cy, cz;
    df_u32 first = 0;
    for (;; ++first) {
        df_fire_candidate_point(a.splines[0].key, first, &cx, &cy, &cz);
        if (df_fire_accept(a.profile.data(), 2, cx, cy, cz)) break;
    }
    EXPECT_NEAR(a.out.y[0], cy, 1e-5f);
    FireRun c = one_spline({0.8f, 0.4f}, 10007);
    c.splines[0].key = df_key(2, DF_STREAM_FIRE, 0, 0);
    c.run();
    EXPECT_NE(a.out.x, c.out.x);
}

TEST(Fire, SeveralSplinesConcatenateInOrderAndZeroCandidatesGiveNothing)
{
    FireRun r = one_spline({1.0f, 1.0f}, 0);
    r.run();
    EXPECT_EQ(r.out.size(), 0u);
    // Second spline shifted by +5 in x with its own table.
    std::vector<float> shifted = r.table;
    for (int e = 0; e < DF_TABLE_SIZE; ++e) shifted[e * DF_TABLE_STRIDE + DF_T_PX] += 5.0f;
    r.table.insert(r.table.end(), shifted.begin(), shifted.end());
    r.splines[0].candidates = 1000;
    df_fire_spline second = r.splines[0];
    second.key = df_key(1, DF_STREAM_FIRE, 0, 1);
    second.table_offset = DF_TABLE_SIZE * DF_TABLE_STRIDE;
    r.splines.push_back(second);
    r.run();
    std::size_t switched = 0;
    for (std::size_t i = 1; i < r.out.size(); ++i) {
        ASSERT_FALSE(r.out.x[i - 1] > 2.5f && r.out.x[i] < 2.5f) << "second spline's particles came before the first's";
        switched += (r.out.x[i - 1] < 2.5f && r.out.x[i] > 2.5f) ? 1 : 0;
    }
    EXPECT_EQ(switched, 1u);
}

}  // namespace
}  // namespace dragonfire::core
