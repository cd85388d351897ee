// Catmull-Rom splines with tension (thesis eq. 4.6), their arc length (eq. 4.7)
// and the even re-spacing of control points (Algorithm 5.1).
#pragma once

#include "core/model/spline.h"

#include <glm/vec3.hpp>

#include <span>
#include <vector>

namespace dragonfire::core {

// Eq. 4.6: the point at parameter t in [0, 1] on the piece from p1 to p2; p0 and
// p3 only shape the tangents. tension 0.5 is the classic Catmull-Rom.
glm::vec3 catmull_rom(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, const glm::vec3& p3,
                      float tension, float t);

// The four points of piece i (from points[i] to points[i+1]) of a polyline
// treated as one curve; the missing neighbours at the ends are reflections
// (2 p0 - p1), so the curve still passes through its first and last point.
struct CurvePiece {
    glm::vec3 p0, p1, p2, p3;
};
CurvePiece curve_piece(std::span<const glm::vec3> points, std::size_t i);

// Eq. 4.6's weights of p0, p2 and p3 (relative to p1) at parameter t. They
// depend on t and the tension only, so curves sampled at the same parameters
// compute them once (CurveSamples::use_parameters) and give the same bits as
// catmull_rom().
struct CatmullRomWeights {
    float w0, w2, w3;
};
CatmullRomWeights catmull_rom_weights(float tension, float t);
glm::vec3 catmull_rom(const CurvePiece& piece, const CatmullRomWeights& w);

// Eq. 4.7 over one piece with `samples` evenly spaced parameter values
// (CurveSamples::piece_length with scratch of its own).
float piece_length(const CurvePiece& piece, float tension, int samples);

// Dense samples along a polyline's curve, pieces [first, last) (default: all):
// `samples` per piece, with the cumulative arc length at each sample (from
// points[first]) and the piece index + parameter it came from.
struct CurveSamples {
    std::vector<glm::vec3> position;
    std::vector<float> arc_length;  // back() is the curve length
    std::vector<float> piece_param; // piece index + t, so attributes can be interpolated
    void clear()
    {
        position.clear();
        arc_length.clear();
        piece_param.clear();
    }
    // Samples k / (samples - 1), k < samples, of each piece at this tension
    // for what follows; the weights are kept while both stay the same (every
    // curve of a frame).
    void use_parameters(float tension, int samples);

    // One piece's samples k = 1 .. samples - 1, by coordinate, and the chord
    // from each to the one before (k = 0 is p1): the loops of sample_curve
    // (whose last sample is p2 exactly, end_at_p2) and piece_length (the
    // formula's p(1)), in arrays the compiler can vectorize.
    struct Piece {
        std::vector<float> x, y, z, chord;
    };
    const Piece& sample_piece(const CurvePiece& c, bool end_at_p2);

    // Eq. 4.7 over one piece: the sum of its chords, the formula's p(1) last.
    float piece_length(const CurvePiece& c);

private:
    std::vector<float> w0_, w2_, w3_;  // catmull_rom_weights at each sample
    float tension_ = 0.0f;
    Piece piece_;
};
void sample_curve(std::span<const glm::vec3> points, float tension, int samples, CurveSamples& out,
                  std::size_t first = 0, std::size_t last = static_cast<std::size_t>(-1));

// The arc length sample_curve's samples end at, bit for bit, without storing
// them (scratch's weights and piece are used).
float sampled_length(std::span<const glm::vec3> points, float tension, int samples, CurveSamples& scratch);

// Locates arc length s on the samples: index i of the sample at or before s and
// the fraction towards sample i + 1.
struct CurveLocation {
    std::size_t index;
    float fraction;
};
CurveLocation locate_arc_length(const CurveSamples& samples, float s);

// The point at arc length s of sampled curve, and where it lies between the
// polyline's points: piece (clamped to last_piece) and the fraction within it.
struct ArcPoint {
    glm::vec3 position;
    std::size_t piece;
    float fraction;
};
ArcPoint arc_point(const CurveSamples& samples, float s, std::size_t last_piece);

// Temperature, age and inherited velocity at fraction f from a to b, into out
// (its position, end-point flag and id are left alone).
void interpolate_attributes(const SplinePoint& a, const SplinePoint& b, float f, SplinePoint& out);

// The positions of a spline's points, in order.
void spline_positions(const Spline& spline, std::vector<glm::vec3>& positions);

// Algorithm 5.1 on every segment of a spline: control points are moved to
// evenly spaced arc lengths of the segment's curve; end points stay. Their
// temperature, age and velocity are interpolated at the new places. Two
// passes, so the spacing is even along the resulting curve too.
// scratch is reused between calls to avoid allocation.
struct ResampleScratch {
    std::vector<glm::vec3> positions;
    std::vector<SplinePoint> old_points;
    CurveSamples samples;
};
void resample_spline(Spline& spline, float tension, int samples, ResampleScratch& scratch);

// Total arc length of a spline's curve.
float spline_length(const Spline& spline, float tension, int samples, ResampleScratch& scratch);

}  // namespace dragonfire::core
