// Separation and flicker (3.6, 4.6): D(h), the breakaway frequency, the cut
// height distribution, Box-Muller and splitting a spline.
#include "core/model/catmull_rom.h"
#include "core/model/separation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace dragonfire::core {
namespace {

TEST(Separation, ProbabilityIsTheNormalCdf)
{
    // mean |Vc|/f = 0.4, sigma = (Hi - Hp)/2 = 0.1
    const double hp = 0.2, hi = 0.4, hmax = 5.0, speed = 2.0, f = 5.0;
    EXPECT_NEAR(breakaway_probability(0.4, speed, f, hp, hi, hmax), 0.5, 1e-12);
    EXPECT_NEAR(breakaway_probability(0.5, speed, f, hp, hi, hmax), 0.8413447460685429, 1e-9);
    EXPECT_NEAR(breakaway_probability(0.2, speed, f, hp, hi, hmax), 0.0227501319481792, 1e-9);
    double last = 0.0;
    for (double h = 0.0; h < 1.0; h += 0.01) {
        const double d = breakaway_probability(h, speed, f, hp, hi, hmax);
        EXPECT_GE(d, last);
        last = d;
    }
}

TEST(Separation, ClosedFormMatchesTheThesisNumericalIntegral)
{
    // Eq. 4.11 (a Riemann sum of the Gaussian density from far below): the
    // closed form must agree with it.
    const double hp = 0.3, hi = 0.7, speed = 1.0, f = 4.0, sigma = (hi - hp) / 2.0, mean = speed / f;
    for (double h : {0.1, 0.25, 0.5, 0.9}) {
        const double lo = mean - 12.0 * sigma;
        const int n = 200000;
        const double step = (h - lo) / n;
        double sum = 0.0;
        for (int i = 0; i < n; ++i) {
            const double x = lo + (i + 0.5) * step;
            sum += std::exp(-(x - mean) * (x - mean) / (2.0 * sigma * sigma)) * step;
        }
        sum /= std::sqrt(2.0 * std::numbers::pi) * sigma;
        EXPECT_NEAR(breakaway_probability(h, speed, f, hp, hi, 10.0), sum, 1e-6);
    }
}

TEST(Separation, CertainAboveMaxHeight)
{
    EXPECT_EQ(breakaway_probability(1.01, 0.0, 5.0, 0.2, 0.4, 1.0), 1.0);
    EXPECT_LT(breakaway_probability(0.99, 100.0, 5.0, 0.2, 0.4, 1.0), 1.0);
}

TEST(Separation, PuffingProbabilityIsTheCutHeightCdf)
{
    // mu = 0.4, sigma = 0.1 (eqs. 3.4-3.5): D(mu) = 1/2, D(H_i) = Phi(2).
    const double hp = 0.2, hi = 0.6, hmax = 0.9;
    EXPECT_NEAR(puffing_probability(0.4, hp, hi, hmax), 0.5, 1e-12);
    EXPECT_NEAR(puffing_probability(0.6, hp, hi, hmax), 0.9772498680518208, 1e-9);
    EXPECT_NEAR(puffing_probability(0.2, hp, hi, hmax), 0.0227501319481792, 1e-9);
    EXPECT_EQ(puffing_probability(0.91, hp, hi, hmax), 1.0);
    EXPECT_LT(puffing_probability(0.89, hp, hi, hmax), 1.0);
}

TEST(Separation, TestsStartAtHpForPuffingAndAtHiForTheThesis)
{
    BreakawayTest t;
    t.persistent_height = 0.2;
    t.intermittent_height = 0.5;
    t.max_height = 1.0;
    t.height = 0.3;
    EXPECT_TRUE(breakaway_tested(t));
    t.height = 0.2;
    EXPECT_FALSE(breakaway_tested(t));
    t.rule = SeparationRule::thesis;
    t.height = 0.45;
    EXPECT_FALSE(breakaway_tested(t));
    t.height = 0.51;
    EXPECT_TRUE(breakaway_tested(t));
}

// The share of many draws for which breakaway_cut cuts, and every cut checked
// to lie in [H_p, min(0.98 h, H_max)].
double cut_share(const BreakawayTest& t, int n)
{
    int cuts = 0;
    for (int i = 0; i < n; ++i) {
        const double cut = breakaway_cut(t, breakaway_draws(5, 1, static_cast<std::uint32_t>(i)));
        if (cut < 0.0) continue;
        ++cuts;
        EXPECT_GE(cut, std::min(t.persistent_height, 0.98 * t.height));
        EXPECT_LE(cut, std::min(0.98 * t.height, t.max_height));
    }
    return double(cuts) / n;
}

TEST(Separation, CutsHappenWithTheRulesProbability)
{
    BreakawayTest t;
    t.persistent_height = 0.2;
    t.intermittent_height = 0.6;
    t.max_height = 0.9;
    t.mean_speed = 2.0;
    t.frequency = 5.0;  // thesis centre |Vc|/f = 0.4
    const int n = 40000;
    for (double h : {0.25, 0.4, 0.5, 0.7, 0.95}) {
        t.height = h;
        t.rule = SeparationRule::puffing;
        EXPECT_NEAR(cut_share(t, n), puffing_probability(h, 0.2, 0.6, 0.9), 0.01) << "puffing, h = " << h;
        t.rule = SeparationRule::thesis;
        EXPECT_NEAR(cut_share(t, n), breakaway_probability(h, 2.0, 5.0, 0.2, 0.6, 0.9), 0.01) << "thesis, h = " << h;
    }
}

TEST(Separation, APuffingCutIsTheDrawThatDecidedIt)
{
    // Below H_max the cut is the drawn pinch height itself (under the tip), so
    // its distribution is N(mu, sigma) restricted to below h; only the clamps
    // into [H_p, 0.98 h] move it.
    BreakawayTest t;
    t.persistent_height = 0.2;
    t.intermittent_height = 0.6;
    t.max_height = 5.0;
    t.height = 0.45;
    for (std::uint32_t i = 0; i < 5000; ++i) {
        const BreakawayDraws d = breakaway_draws(11, 2, i);
        const double drawn = 0.4 + 0.1 * d.normal;
        const double cut = breakaway_cut(t, d);
        if (drawn >= 0.45) {
            EXPECT_LT(cut, 0.0);
        } else {
            EXPECT_DOUBLE_EQ(cut, std::clamp(drawn, 0.2, 0.98 * 0.45));
        }
    }
}

TEST(Separation, BreakawayFrequencyIsDrysdales)
{
    EXPECT_NEAR(breakaway_frequency(9.81, 0.05), 0.5 * std::sqrt(9.81 / 0.1), 1e-12);
    EXPECT_NEAR(breakaway_frequency(9.81, 0.5), 1.5660460, 1e-6);  // 0.5 sqrt(9.81)
}

TEST(Separation, CutHeightFollowsEquations34And35)
{
    EXPECT_DOUBLE_EQ(cut_height_mean(0.2, 0.6), 0.4);
    EXPECT_DOUBLE_EQ(cut_height_sigma(0.2, 0.6), 0.1);
}

TEST(Separation, BoxMullerIsStandardNormal)
{
    double sum = 0, sum2 = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const BreakawayDraws d = breakaway_draws(9, 3, static_cast<std::uint32_t>(i));
        ASSERT_TRUE(std::isfinite(d.normal));
        ASSERT_GE(d.test, 0.0);
        ASSERT_LT(d.test, 1.0);
        ASSERT_GT(d.lifetime, 0.0);
        ASSERT_LE(d.lifetime, 1.0);
        sum += d.normal;
        sum2 += d.normal * d.normal;
    }
    EXPECT_NEAR(sum / n, 0.0, 0.01);
    EXPECT_NEAR(sum2 / n, 1.0, 0.015);
    EXPECT_TRUE(std::isfinite(box_muller(5.9604644775390625e-8, 0.25)));
    EXPECT_EQ(box_muller(1.0, 0.3), 0.0);
}

Spline straight(int segments, int control_points)
{
    Spline s;
    const int n = segments * (control_points + 1) + 1;
    for (int i = 0; i < n; ++i) {
        SplinePoint p;
        p.position = glm::vec3(0.0f, 0.1f * float(i), 0.0f);
        p.temperature = 1500.0f - 10.0f * float(i);
        p.age = 0.01f * float(i);
        p.end_point = i % (control_points + 1) == 0;
        p.id = static_cast<std::uint32_t>(i);
        s.points.push_back(p);
    }
    s.next_point_id = static_cast<std::uint32_t>(n);
    return s;
}

TEST(Separation, SplitCutsAtTheRequestedArcLength)
{
    Spline s = straight(4, 3);  // 17 points, 1.6 m
    ResampleScratch scratch;
    const float total = spline_length(s, 0.5f, 100, scratch);
    const Spline plume = split_spline(s, 0.73f, 0.5f, 100, scratch);
    EXPECT_NEAR(spline_length(s, 0.5f, 100, scratch), 0.73f, 1e-4f);
    EXPECT_NEAR(spline_length(plume, 0.5f, 100, scratch), total - 0.73f, 1e-4f);
    EXPECT_TRUE(plume.separated);
    EXPECT_TRUE(s.points.back().end_point);
    EXPECT_TRUE(plume.points.front().end_point);
    EXPECT_TRUE(plume.points.back().end_point);
    EXPECT_EQ(s.points.back().position, plume.points.front().position);
    EXPECT_NEAR(plume.points.front().temperature, 1500.0f - 73.0f, 1e-2f);
    // The cut fell inside a segment: both parts have a partial segment.
    EXPECT_EQ(s.segment_count() + plume.segment_count(), 4 + 1);
}

TEST(Separation, SplitOnAnExistingPointAddsNoZeroLengthPiece)
{
    Spline s = straight(4, 3);
    const std::size_t before = s.points.size();
    ResampleScratch scratch;
    const Spline plume = split_spline(s, 0.8f, 0.5f, 100, scratch);  // exactly point 8
    EXPECT_EQ(s.points.size() + plume.points.size(), before + 1);
    for (std::size_t i = 1; i < plume.points.size(); ++i) EXPECT_NE(plume.points[i].position, plume.points[i - 1].position);
}

}  // namespace
}  // namespace dragonfire::core
