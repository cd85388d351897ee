#include "core/model/catmull_rom.h"

#include <glm/geometric.hpp>

#include <algorithm>

namespace dragonfire::core {

CatmullRomWeights catmull_rom_weights(float tension, float t)
{
    // (1, t, t^2, t^3) M with the matrix of eq. 4.6, by columns. The weights
    // sum to 1, so points are taken relative to p1: exact at coincident points
    // and no loss of precision far from the origin.
    const float tau = tension;
    const float t2 = t * t, t3 = t2 * t;
    return {-tau * t + 2.0f * tau * t2 - tau * t3, tau * t + (3.0f - 2.0f * tau) * t2 + (tau - 2.0f) * t3,
            -tau * t2 + tau * t3};
}

glm::vec3 catmull_rom(const CurvePiece& c, const CatmullRomWeights& w)
{
    return c.p1 + w.w0 * (c.p0 - c.p1) + w.w2 * (c.p2 - c.p1) + w.w3 * (c.p3 - c.p1);
}

glm::vec3 catmull_rom(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, const glm::vec3& p3,
                      float tension, float t)
{
    return catmull_rom(CurvePiece{p0, p1, p2, p3}, catmull_rom_weights(tension, t));
}

void CurveSamples::use_parameters(float tension, int samples)
{
    const std::size_t n = static_cast<std::size_t>(samples);
    if (w0_.size() == n && tension_ == tension) return;
    for (auto* v : {&w0_, &w2_, &w3_, &piece_.x, &piece_.y, &piece_.z, &piece_.chord}) v->resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const CatmullRomWeights w = catmull_rom_weights(tension, float(k) / float(samples - 1));
        w0_[k] = w.w0, w2_[k] = w.w2, w3_[k] = w.w3;
    }
    tension_ = tension;
}

// Each coordinate as catmull_rom(c, w) computes it, p1 + w0 (p0 - p1) + w2
// (p2 - p1) + w3 (p3 - p1) in that order, and each chord as glm::length, so
// the bits are the same.
const CurveSamples::Piece& CurveSamples::sample_piece(const CurvePiece& c, bool end_at_p2)
{
    const std::size_t n = w0_.size();
    float* const x = piece_.x.data();
    float* const y = piece_.y.data();
    float* const z = piece_.z.data();
    float* const chord = piece_.chord.data();
    const float* const w0 = w0_.data();
    const float* const w2 = w2_.data();
    const float* const w3 = w3_.data();
    const float* const p0 = &c.p0.x;
    const float* const p1 = &c.p1.x;
    const float* const p2 = &c.p2.x;
    const float* const p3 = &c.p3.x;
    float* const out[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
        const float base = p1[a], d0 = p0[a] - p1[a], d2 = p2[a] - p1[a], d3 = p3[a] - p1[a];
        float* const o = out[a];
        for (std::size_t k = 1; k < n; ++k) o[k] = base + w0[k] * d0 + w2[k] * d2 + w3[k] * d3;
        o[0] = base;
        if (end_at_p2) o[n - 1] = p2[a];
    }
    for (std::size_t k = 1; k < n; ++k) {
        const float dx = x[k] - x[k - 1], dy = y[k] - y[k - 1], dz = z[k] - z[k - 1];
        chord[k] = std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    return piece_;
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

float CurveSamples::piece_length(const CurvePiece& c)
{
    const Piece& piece = sample_piece(c, false);
    float length = 0.0f;
    for (std::size_t k = 1; k < w0_.size(); ++k) length += piece.chord[k];
    return length;
}

float piece_length(const CurvePiece& c, float tension, int samples)
{
    CurveSamples scratch;
    scratch.use_parameters(tension, samples);
    return scratch.piece_length(c);
}

void sample_curve(std::span<const glm::vec3> points, float tension, int samples, CurveSamples& out,
                  std::size_t first, std::size_t last)
{
    out.clear();
    if (points.empty()) return;
    last = std::min(last, points.size() - 1);
    first = std::min(first, last);
    out.use_parameters(tension, samples);
    const std::size_t per_piece = static_cast<std::size_t>(samples - 1);
    const std::size_t count = (last - first) * per_piece + 1;
    out.position.resize(count);
    out.arc_length.resize(count);
    out.piece_param.resize(count);
    out.position[0] = points[first];
    out.arc_length[0] = 0.0f;
    out.piece_param[0] = float(first);
    float length = 0.0f;
    std::size_t j = 1;
    for (std::size_t i = first; i < last; ++i) {
        const CurveSamples::Piece& piece = out.sample_piece(curve_piece(points, i), true);
        for (std::size_t k = 1; k <= per_piece; ++k, ++j) {
            length = length + piece.chord[k];
            out.arc_length[j] = length;
            out.position[j] = glm::vec3(piece.x[k], piece.y[k], piece.z[k]);
            out.piece_param[j] = float(i) + float(k) / float(samples - 1);
        }
    }
}

float sampled_length(std::span<const glm::vec3> points, float tension, int samples, CurveSamples& scratch)
{
    if (points.empty()) return 0.0f;
    scratch.use_parameters(tension, samples);
    float length = 0.0f;
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        const CurveSamples::Piece& piece = scratch.sample_piece(curve_piece(points, i), true);
        for (int k = 1; k < samples; ++k) length = length + piece.chord[std::size_t(k)];
    }
    return length;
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
    scratch.samples.use_parameters(tension, samples);
    for (std::size_t i = 0; i + 1 < all.size(); ++i) length += scratch.samples.piece_length(curve_piece(all, i));
    return length;
}

}  // namespace dragonfire::core
