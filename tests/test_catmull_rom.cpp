// Eq. 4.6 (Catmull-Rom with tension), eq. 4.7 (arc length), Algorithm 5.1.
#include "core/model/catmull_rom.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>
#include <vector>

namespace dragonfire::core {
namespace {

void expect_near(const glm::vec3& a, const glm::vec3& b, float tol)
{
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

TEST(CatmullRom, PassesThroughItsPointsForAnyTension)
{
    const glm::vec3 p0(-1, 0.2f, 3), p1(0.5f, 1, -2), p2(2, -1, 0.5f), p3(4, 4, 4);
    for (float tau : {0.0f, 0.5f, 1.0f, 2.0f}) {
        expect_near(catmull_rom(p0, p1, p2, p3, tau, 0.0f), p1, 1e-6f);
        expect_near(catmull_rom(p0, p1, p2, p3, tau, 1.0f), p2, 1e-6f);
    }
}

TEST(CatmullRom, MatchesHandComputedValue)
{
    // Weights at t = 0.5, tau = 0.5 from the matrix of eq. 4.6:
    // (-0.0625, 0.5625, 0.5625, -0.0625).
    const glm::vec3 p = catmull_rom({0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {3, 1, 0}, 0.5f, 0.5f);
    expect_near(p, {1.5f, 0.5f, 0.0f}, 1e-6f);
    // tau = 2, t = 0.25: weights (-0.28125, 0.9375, 0.4375, -0.09375).
    const glm::vec3 q = catmull_rom({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 2.0f, 0.25f);
    expect_near(q, {0.9375f + 0.4375f, 0.4375f - 0.09375f, 0.0f}, 1e-6f);
}

TEST(CatmullRom, TangentAtPointIsTensionTimesChord)
{
    // p'(0) = tau (p2 - p0): the defining property of the tension parameter.
    const glm::vec3 p0(0, 0, 0), p1(1, 1, 0), p2(3, 1, 1), p3(4, 0, 0);
    const float h = 1e-3f;
    for (float tau : {0.5f, 2.0f}) {
        // Central difference (the cubic extends past t = 0): O(h^2) error.
        const glm::vec3 d = (catmull_rom(p0, p1, p2, p3, tau, h) - catmull_rom(p0, p1, p2, p3, tau, -h)) / (2.0f * h);
        expect_near(d, tau * (p2 - p0), 2e-3f);
    }
}

TEST(CatmullRom, ArcLengthOfEvenlySpacedLineIsExact)
{
    std::vector<glm::vec3> pts;
    for (int i = 0; i < 6; ++i) pts.emplace_back(0.0f, 0.2f * i, 0.0f);
    float total = 0.0f;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) total += piece_length(curve_piece(pts, i), 0.5f, 100);
    EXPECT_NEAR(total, 1.0f, 1e-5f);
}

TEST(CatmullRom, ArcLengthOfCircleWithinOnePercent)
{
    std::vector<glm::vec3> pts;
    const int n = 24;
    for (int i = 0; i <= n; ++i) {
        const float a = 2.0f * std::numbers::pi_v<float> * float(i) / float(n);
        pts.emplace_back(std::cos(a), std::sin(a), 0.0f);
    }
    CurveSamples cs;
    sample_curve(pts, 0.5f, 100, cs);
    EXPECT_NEAR(cs.arc_length.back(), 2.0f * std::numbers::pi_v<float>, 0.01f * 2.0f * std::numbers::pi_v<float>);
    // Eq. 4.7 summed over pieces agrees with the dense samples.
    float sum = 0.0f;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) sum += piece_length(curve_piece(pts, i), 0.5f, 100);
    EXPECT_NEAR(sum, cs.arc_length.back(), 1e-4f);
}

TEST(CatmullRom, LocateArcLengthInterpolates)
{
    std::vector<glm::vec3> pts{{0, 0, 0}, {0, 1, 0}, {0, 2, 0}};
    CurveSamples cs;
    sample_curve(pts, 0.5f, 10, cs);
    const CurveLocation loc = locate_arc_length(cs, 1.25f);
    const glm::vec3 p = cs.position[loc.index] + (cs.position[loc.index + 1] - cs.position[loc.index]) * loc.fraction;
    EXPECT_NEAR(p.y, 1.25f, 1e-5f);
    EXPECT_EQ(locate_arc_length(cs, -1.0f).index, 0u);
    EXPECT_FLOAT_EQ(locate_arc_length(cs, 99.0f).fraction, 1.0f);
}

Spline bent_spline()
{
    // Two segments with 4 unevenly spaced control points each, along a bend.
    Spline s;
    const std::vector<float> params{0.0f, 0.05f, 0.1f, 0.3f, 0.35f, 0.5f, 0.52f, 0.6f, 0.9f, 0.95f, 1.0f};
    for (std::size_t i = 0; i < params.size(); ++i) {
        const float u = params[i];
        SplinePoint p;
        p.position = glm::vec3(0.3f * std::sin(2.5f * u), u, 0.1f * u * u);
        p.temperature = 1500.0f - 1000.0f * u;
        p.age = 0.1f + u;
        p.end_point = i == 0 || i == 5 || i == 10;
        p.id = static_cast<std::uint32_t>(i);
        s.points.push_back(p);
    }
    return s;
}

// The curve's samples in arrays (CurveSamples::sample_piece) are the ones
// catmull_rom() computes one by one, bit for bit, and sampled_length is the
// length sample_curve ends at: the skeleton pass's flame_length is a full run's.
TEST(CatmullRom, SampledLengthsAreThePointwiseOnesBitForBit)
{
    std::vector<glm::vec3> pts;
    for (int i = 0; i < 9; ++i) pts.push_back({0.03f * std::sin(1.7f * i), 0.05f * i + 0.01f * (i % 3), 0.02f * i * i});
    for (const float tension : {0.5f, 0.3f, 1.2f}) {
        for (const int samples : {2, 7, 100}) {
            CurveSamples cs;
            sample_curve(pts, tension, samples, cs);
            float length = 0.0f, by_pieces = 0.0f;
            glm::vec3 prev = pts[0];
            std::size_t j = 1;
            for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
                const CurvePiece c = curve_piece(pts, i);
                float piece = 0.0f;
                glm::vec3 from = c.p1;
                for (int k = 1; k < samples; ++k, ++j) {
                    const float t = float(k) / float(samples - 1);
                    const glm::vec3 p = catmull_rom(c.p0, c.p1, c.p2, c.p3, tension, t);
                    const glm::vec3 q = k == samples - 1 ? c.p2 : p;
                    length = length + glm::length(q - prev);
                    prev = q;
                    piece += glm::length(p - from);
                    from = p;
                    ASSERT_EQ(cs.position[j], q) << "tension " << tension << " samples " << samples;
                    ASSERT_EQ(cs.arc_length[j], length);
                }
                by_pieces += piece;
            }
            EXPECT_EQ(cs.arc_length.back(), length);
            EXPECT_EQ(sampled_length(pts, tension, samples, cs), length);
            Spline spline;
            for (const glm::vec3& p : pts) spline.points.push_back(SplinePoint{.position = p});
            ResampleScratch scratch;
            EXPECT_EQ(spline_length(spline, tension, samples, scratch), by_pieces);
        }
    }
}

TEST(Resample, KeepsEndPointsAndEvensSpacingWithinOnePercent)
{
    Spline s = bent_spline();
    const Spline before = s;
    ResampleScratch scratch;
    resample_spline(s, 0.5f, 100, scratch);
    ASSERT_EQ(s.points.size(), before.points.size());
    for (std::size_t i = 0; i < s.points.size(); ++i) {
        EXPECT_EQ(s.points[i].end_point, before.points[i].end_point);
        if (s.points[i].end_point) {
            EXPECT_EQ(s.points[i].position, before.points[i].position) << "end point " << i << " moved";
            EXPECT_EQ(s.points[i].temperature, before.points[i].temperature);
        }
    }
    // Spacing along the re-sampled curve: every piece of a segment has the same
    // arc length within 1 % (Algorithm 5.1 places them evenly on the old curve;
    // the new curve through them differs slightly).
    std::vector<glm::vec3> pts;
    for (const SplinePoint& p : s.points) pts.push_back(p.position);
    for (std::size_t seg_start : {std::size_t(0), std::size_t(5)}) {
        std::vector<float> lengths;
        for (std::size_t i = seg_start; i < seg_start + 5; ++i) lengths.push_back(piece_length(curve_piece(pts, i), 0.5f, 200));
        float mean = 0.0f;
        for (float l : lengths) mean += l / float(lengths.size());
        for (float l : lengths) EXPECT_NEAR(l, mean, 0.01f * mean) << "segment starting at " << seg_start;
    }
}

TEST(Resample, InterpolatesAttributesMonotonically)
{
    Spline s = bent_spline();
    ResampleScratch scratch;
    resample_spline(s, 0.5f, 100, scratch);
    for (std::size_t i = 1; i < s.points.size(); ++i) {
        EXPECT_LE(s.points[i].temperature, s.points[i - 1].temperature + 1e-3f);
        EXPECT_GE(s.points[i].age, s.points[i - 1].age - 1e-6f);
    }
}

TEST(Resample, IsAFixedPointOnEvenlySpacedLine)
{
    Spline s;
    for (int i = 0; i < 9; ++i) {
        SplinePoint p;
        p.position = glm::vec3(0.0f, 0.125f * i, 0.0f);
        p.end_point = i % 4 == 0;
        s.points.push_back(p);
    }
    const Spline before = s;
    ResampleScratch scratch;
    resample_spline(s, 0.5f, 100, scratch);
    for (std::size_t i = 0; i < s.points.size(); ++i) expect_near(s.points[i].position, before.points[i].position, 1e-5f);
}

TEST(Resample, SurvivesCoincidentPoints)
{
    Spline s;
    for (int i = 0; i < 5; ++i) {
        SplinePoint p;
        p.position = glm::vec3(1.0f, 2.0f, 3.0f);
        p.end_point = i == 0 || i == 4;
        s.points.push_back(p);
    }
    ResampleScratch scratch;
    resample_spline(s, 0.5f, 100, scratch);
    for (const SplinePoint& p : s.points) {
        EXPECT_TRUE(std::isfinite(p.position.x) && std::isfinite(p.position.y) && std::isfinite(p.position.z));
    }
    EXPECT_EQ(spline_length(s, 0.5f, 100, scratch), 0.0f);
}

}  // namespace
}  // namespace dragonfire::core
