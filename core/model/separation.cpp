#include "core/model/separation.h"

#include "core/model/catmull_rom.h"
#include "kernels/df_rng.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dragonfire::core {

double breakaway_probability(double h, double mean_speed, double frequency, double hp, double hi, double hmax)
{
    if (h > hmax) return 1.0;
    const double sigma = (hi - hp) / 2.0;
    const double mean = mean_speed / frequency;
    return 0.5 * std::erfc(-(h - mean) / (sigma * std::numbers::sqrt2));
}

double puffing_probability(double h, double hp, double hi, double hmax)
{
    if (h > hmax) return 1.0;
    const double mu = cut_height_mean(hp, hi), sigma = cut_height_sigma(hp, hi);
    return 0.5 * std::erfc(-(h - mu) / (sigma * std::numbers::sqrt2));
}

double breakaway_frequency(double gravity, double radius) { return 0.5 * std::sqrt(gravity / (2.0 * radius)); }

double cut_height_mean(double hp, double hi) { return hp + (hi - hp) / 2.0; }
double cut_height_sigma(double hp, double hi) { return (hi - hp) / 4.0; }

double box_muller(double r1, double r2)
{
    return std::sqrt(-2.0 * std::log(r1)) * std::sin(2.0 * std::numbers::pi * r2);
}

BreakawayDraws breakaway_draws(std::uint32_t seed, std::uint32_t spline_id, std::uint32_t test_index)
{
    const df_u32 key = df_key(seed, DF_STREAM_SEPARATION, spline_id, test_index);
    BreakawayDraws d;
    d.test = df_uniform(df_mix(key, 0u));
    d.normal = box_muller(df_uniform_pos(df_mix(key, 1u)), df_uniform(df_mix(key, 2u)));
    d.lifetime = df_uniform_pos(df_mix(key, 3u));
    return d;
}

bool breakaway_tested(const BreakawayTest& t)
{
    const double threshold = t.rule == SeparationRule::thesis ? t.intermittent_height : t.persistent_height;
    return t.height > threshold;
}

double breakaway_cut(const BreakawayTest& t, const BreakawayDraws& d)
{
    const double hp = t.persistent_height, hi = t.intermittent_height, h = t.height;
    const double drawn = cut_height_mean(hp, hi) + cut_height_sigma(hp, hi) * d.normal;
    bool success = false;
    if (t.rule == SeparationRule::thesis) {
        success = d.test < breakaway_probability(h, t.mean_speed, t.frequency, hp, hi, t.max_height);
    } else {
        // One draw decides and places the cut: the flame pinches off where it
        // has grown past the drawn height, which happens with puffing_probability.
        success = h > t.max_height || drawn < h;
    }
    if (!success) return -1.0;
    const double upper = std::min(0.98 * h, t.max_height);
    return std::min(std::max(drawn, hp), upper);
}

Spline split_spline(Spline& spline, float cut_length, float tension, int samples, ResampleScratch& scratch)
{
    auto& pts = spline.points;
    spline_positions(spline, scratch.positions);
    sample_curve(scratch.positions, tension, samples, scratch.samples);
    const ArcPoint q = arc_point(scratch.samples, cut_length, pts.size() - 2);
    const std::size_t k = q.piece;
    const float f = std::clamp(q.fraction, 0.0f, 1.0f);

    SplinePoint cut;
    cut.position = q.position;
    interpolate_attributes(pts[k], pts[k + 1], f, cut);
    cut.end_point = true;

    Spline plume;
    plume.emitter = spline.emitter;
    plume.separated = true;
    // Points k+1.. go to the plume, after the cut point. A cut that lands on an
    // existing point reuses it rather than making a zero-length piece.
    const bool on_lower = f <= 1e-4f;
    const bool on_upper = f >= 1.0f - 1e-4f;
    std::size_t first_upper = k + 1;
    if (on_upper) first_upper = k + 2;
    SplinePoint head = on_upper ? pts[k + 1] : (on_lower ? pts[k] : cut);
    head.end_point = true;
    plume.points.push_back(head);
    for (std::size_t i = first_upper; i < pts.size(); ++i) plume.points.push_back(pts[i]);
    for (std::size_t i = 0; i < plume.points.size(); ++i) plume.points[i].id = static_cast<std::uint32_t>(i);
    plume.next_point_id = static_cast<std::uint32_t>(plume.points.size());
    plume.points.back().end_point = true;

    const std::size_t keep = on_upper ? k + 2 : k + 1;
    pts.resize(keep);
    if (!on_upper && !on_lower) {
        cut.id = spline.next_point_id++;
        pts.push_back(cut);
    }
    pts.back().end_point = true;
    return plume;
}

void trim_spline(Spline& spline, float length, float tension, int samples, ResampleScratch& scratch)
{
    (void)split_spline(spline, length, tension, samples, scratch);
}

}  // namespace dragonfire::core
