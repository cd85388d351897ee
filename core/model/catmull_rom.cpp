#include "core/model/catmull_rom.h"

#include <glm/geometric.hpp>

#include <algorithm>

namespace dragonfire::core {

glm::vec3 catmull_rom(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, const glm::vec3& p3,
                      float tension, float t)
{
    // (1, t, t^2, t^3) M (p0 p1 p2 p3)^T with the matrix of eq. 4.6, by columns.
    // The weights sum to 1, so evaluate relative to p1: exact at coincident
    // points and no loss of precision far from the origin.
    const float tau = tension;
    const float t2 = t * t, t3 = t2 * t;
    const float w0 = -tau * t + 2.0f * tau * t2 - tau * t3;
    const float w2 = tau * t + (3.0f - 2.0f * tau) * t2 + (tau - 2.0f) * t3;
    const float w3 = -tau * t2 + tau * t3;
    return p1 + w0 * (p0 - p1) + w2 * (p2 - p1) + w3 * (p3 - p1);
}

CurvePiece curve_piece(std::span<const glm::vec3> points, std::size_t i)
{
    const std::size_t n = points.size();
    const glm::vec3& p1 = points[i];
    const glm::vec3& p2 = points[i + 1];
    const glm::vec3 p0 = i > 0 ? points[i - 1] : 2.0f * p1 - p2;
    const glm::vec3 p3 = i + 2 < n ? points[i + 2] : 2.0f * p2 - p1;
    return {p0, p1, p2, p3};
}

float piece_length(const CurvePiece& c, float tension, int samples)
{
    float length = 0.0f;
    glm::vec3 prev = c.p1;
    for (int k = 1; k < samples; ++k) {
        const glm::vec3 p = catmull_rom(c.p0, c.p1, c.p2, c.p3, tension, float(k) / float(samples - 1));
        length += glm::length(p - prev);
        prev = p;
    }
    return length;
}

void sample_curve(std::span<const glm::vec3> points, float tension, int samples, CurveSamples& out,
                  std::size_t first, std::size_t last)
{
    out.clear();
    if (points.empty()) return;
    last = std::min(last, points.size() - 1);
    first = std::min(first, last);
    out.position.push_back(points[first]);
    out.arc_length.push_back(0.0f);
    out.piece_param.push_back(float(first));
    for (std::size_t i = first; i < last; ++i) {
        const CurvePiece c = curve_piece(points, i);
        for (int k = 1; k < samples; ++k) {
            const float t = float(k) / float(samples - 1);
            // The last sample of a piece is its end point exactly (p(1) = p2).
            const glm::vec3 p = k == samples - 1 ? c.p2 : catmull_rom(c.p0, c.p1, c.p2, c.p3, tension, t);
            out.arc_length.push_back(out.arc_length.back() + glm::length(p - out.position.back()));
            out.position.push_back(p);
            out.piece_param.push_back(float(i) + t);
        }
    }
}

CurveLocation locate_arc_length(const CurveSamples& samples, float s)
{
    const auto& a = samples.arc_length;
    if (a.size() < 2 || s <= 0.0f) return {0, 0.0f};
    if (s >= a.back()) return {a.size() - 2, 1.0f};
    const std::size_t hi = std::upper_bound(a.begin(), a.end(), s) - a.begin();
    const std::size_t i = hi - 1;
    const float span = a[hi] - a[i];
    return {i, span > 0.0f ? (s - a[i]) / span : 0.0f};
}

ArcPoint arc_point(const CurveSamples& samples, float s, std::size_t last_piece)
{
    const CurveLocation loc = locate_arc_length(samples, s);
    const std::size_t j = loc.index;
    const std::size_t j1 = std::min(j + 1, samples.position.size() - 1);
    const float param = samples.piece_param[j] + (samples.piece_param[j1] - samples.piece_param[j]) * loc.fraction;
    const std::size_t piece = std::min<std::size_t>(std::size_t(param), last_piece);
    return {samples.position[j] + (samples.position[j1] - samples.position[j]) * loc.fraction, piece,
            param - float(piece)};
}

void interpolate_attributes(const SplinePoint& a, const SplinePoint& b, float f, SplinePoint& out)
{
    out.temperature = a.temperature + (b.temperature - a.temperature) * f;
    out.age = a.age + (b.age - a.age) * f;
    out.velocity = a.velocity + (b.velocity - a.velocity) * f;
}

void spline_positions(const Spline& spline, std::vector<glm::vec3>& positions)
{
    positions.resize(spline.points.size());
    for (std::size_t i = 0; i < spline.points.size(); ++i) positions[i] = spline.points[i].position;
}

namespace {

void resample_pass(Spline& spline, float tension, int samples, ResampleScratch& scratch)
{
    auto& pts = spline.points;
    if (pts.size() < 3) return;
    spline_positions(spline, scratch.positions);
    scratch.old_points.assign(pts.begin(), pts.end());
    const std::span<const glm::vec3> all(scratch.positions);

    std::size_t start = 0;
    while (start + 1 < pts.size()) {
        std::size_t end = start + 1;
        while (end < pts.size() && !pts[end].end_point) ++end;
        if (end >= pts.size()) break;  // a trailing run without an end point is not a segment
        const std::size_t inner = end - start - 1;
        if (inner > 0) {
            // The segment's curve keeps its neighbours' tangents: sample the
            // pieces start..end of the whole polyline.
            CurveSamples& cs = scratch.samples;
            sample_curve(all, tension, samples, cs, start, end);
            const float length = cs.arc_length.back();
            for (std::size_t k = 1; k <= inner; ++k) {
                const float s = length * float(k) / float(inner + 1);
                const ArcPoint q = arc_point(cs, s, end - 1);
                SplinePoint& out = pts[start + k];
                out.position = q.position;
                interpolate_attributes(scratch.old_points[q.piece], scratch.old_points[q.piece + 1], q.fraction, out);
            }
        }
        start = end;
    }
}

}  // namespace

void resample_spline(Spline& spline, float tension, int samples, ResampleScratch& scratch)
{
    // The curve through the moved control points differs from the one they
    // were placed on; a second pass brings the spacing along the new curve
    // within 0.1 % (one pass leaves up to ~3 % on strongly uneven input).
    resample_pass(spline, tension, samples, scratch);
    resample_pass(spline, tension, samples, scratch);
}

float spline_length(const Spline& spline, float tension, int samples, ResampleScratch& scratch)
{
    float length = 0.0f;
    spline_positions(spline, scratch.positions);
    const std::span<const glm::vec3> all(scratch.positions);
    for (std::size_t i = 0; i + 1 < all.size(); ++i) length += piece_length(curve_piece(all, i), tension, samples);
    return length;
}

}  // namespace dragonfire::core
