// The arc-length table and its rotation-minimizing frame (Algorithm 5.6, fixed).
#include "core/model/arc_table.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <vector>

namespace dragonfire::core {
namespace {

Spline polyline(const std::vector<glm::vec3>& positions)
{
    Spline s;
    for (std::size_t i = 0; i < positions.size(); ++i) {
        SplinePoint p;
        p.position = positions[i];
        p.temperature = 1500.0f - 100.0f * float(i);
        p.age = 0.1f * float(i);
        p.end_point = true;
        s.points.push_back(p);
    }
    return s;
}

glm::vec3 row_vec(const std::vector<float>& t, int e, int c)
{
    const float* r = t.data() + e * DF_TABLE_STRIDE;
    return {r[c], r[c + 1], r[c + 2]};
}

void expect_orthonormal_frames(const std::vector<float>& table)
{
    for (int e = 0; e < DF_TABLE_SIZE; ++e) {
        const glm::vec3 n = row_vec(table, e, DF_T_NX), b = row_vec(table, e, DF_T_BX);
        ASSERT_NEAR(glm::length(n), 1.0f, 1e-4f) << "entry " << e;
        ASSERT_NEAR(glm::length(b), 1.0f, 1e-4f) << "entry " << e;
        ASSERT_NEAR(glm::dot(n, b), 0.0f, 1e-4f) << "entry " << e;
    }
}

TEST(ArcTable, StraightSplineIsEvenlySpaced)
{
    const Spline s = polyline({{0, 0, 0}, {0, 0.3f, 0}, {0, 0.6f, 0}, {0, 0.9f, 0}});
    std::vector<float> table(DF_TABLE_SIZE * DF_TABLE_STRIDE);
    ResampleScratch scratch;
    const float length = build_arc_table(s, 0.5f, 100, scratch, table.data());
    EXPECT_NEAR(length, 0.9f, 1e-5f);
    for (int e = 0; e < DF_TABLE_SIZE; ++e) {
        EXPECT_NEAR(row_vec(table, e, DF_T_PX).y, 0.9f * float(e) / float(DF_TABLE_SIZE - 1), 1e-5f);
        // Tangent is +Y, so the frame spans the XZ plane.
        EXPECT_NEAR(row_vec(table, e, DF_T_NX).y, 0.0f, 1e-6f);
        EXPECT_NEAR(row_vec(table, e, DF_T_BX).y, 0.0f, 1e-6f);
    }
    expect_orthonormal_frames(table);
    // Temperature and age follow the points linearly: at the tip the last point's.
    const float* tip = table.data() + (DF_TABLE_SIZE - 1) * DF_TABLE_STRIDE;
    EXPECT_NEAR(tip[DF_T_TEMPERATURE], 1200.0f, 1e-3f);
    EXPECT_NEAR(tip[DF_T_AGE], 0.3f, 1e-6f);
    const float* mid = table.data() + (DF_TABLE_SIZE / 2) * DF_TABLE_STRIDE;
    EXPECT_NEAR(mid[DF_T_TEMPERATURE], 1500.0f - 300.0f * 0.9f * 128.0f / 255.0f / 0.9f, 0.5f);
}

TEST(ArcTable, PlanarCurveKeepsBinormalNormalToThePlane)
{
    // A quarter circle in the XY plane: a rotation-minimizing frame never
    // twists, so the vector that starts normal to the plane stays normal to it.
    std::vector<glm::vec3> pts;
    for (int i = 0; i <= 8; ++i) {
        const float a = 1.5707963f * float(i) / 8.0f;
        pts.emplace_back(1.0f - std::cos(a), std::sin(a), 0.0f);
    }
    std::vector<float> table(DF_TABLE_SIZE * DF_TABLE_STRIDE);
    ResampleScratch scratch;
    build_arc_table(polyline(pts), 0.5f, 100, scratch, table.data());
    expect_orthonormal_frames(table);
    for (int e = 0; e < DF_TABLE_SIZE; ++e) {
        EXPECT_NEAR(std::abs(row_vec(table, e, DF_T_BX).z), 1.0f, 1e-3f) << "entry " << e;
        EXPECT_NEAR(row_vec(table, e, DF_T_NX).z, 0.0f, 1e-3f) << "entry " << e;
    }
}

TEST(ArcTable, NoFlipAlongHelixAndAlongTheHelperAxis)
{
    // A helix, then a spline exactly along +X: where Algorithm 5.6's helper
    // axis (1,0,0) is parallel to the tangent. Frames must stay continuous.
    std::vector<glm::vec3> helix, along_x;
    for (int i = 0; i <= 30; ++i) {
        const float a = 0.4f * float(i);
        helix.emplace_back(0.2f * std::cos(a), 0.05f * float(i), 0.2f * std::sin(a));
        along_x.emplace_back(0.1f * float(i), 0.0f, 0.0f);
    }
    for (const auto* pts : {&helix, &along_x}) {
        std::vector<float> table(DF_TABLE_SIZE * DF_TABLE_STRIDE);
        ResampleScratch scratch;
        build_arc_table(polyline(*pts), 0.5f, 100, scratch, table.data());
        expect_orthonormal_frames(table);
        for (int e = 1; e < DF_TABLE_SIZE; ++e)
            EXPECT_GT(glm::dot(row_vec(table, e, DF_T_NX), row_vec(table, e - 1, DF_T_NX)), 0.98f) << "entry " << e;
    }
}

TEST(ArcTable, DegenerateSplinesGiveFiniteTables)
{
    for (const Spline& s : {polyline({{1, 2, 3}}), polyline({{1, 2, 3}, {1, 2, 3}, {1, 2, 3}}), Spline{}}) {
        std::vector<float> table(DF_TABLE_SIZE * DF_TABLE_STRIDE, -7.0f);
        ResampleScratch scratch;
        EXPECT_EQ(build_arc_table(s, 0.5f, 100, scratch, table.data()), 0.0f);
        for (float v : table) ASSERT_TRUE(std::isfinite(v));
        expect_orthonormal_frames(table);
    }
}

}  // namespace
}  // namespace dragonfire::core
