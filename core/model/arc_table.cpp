#include "core/model/arc_table.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace dragonfire::core {
namespace {

glm::vec3 initial_normal(const glm::vec3& tangent)
{
    const glm::vec3 ax = std::abs(tangent.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1);
    return glm::normalize(ax - glm::dot(ax, tangent) * tangent);
}

}  // namespace

float build_arc_table(const Spline& spline, float tension, int samples, ResampleScratch& scratch, float* out)
{
    constexpr int N = DF_TABLE_SIZE;
    const auto& pts = spline.points;
    spline_positions(spline, scratch.positions);
    CurveSamples& cs = scratch.samples;
    sample_curve(scratch.positions, tension, samples, cs);
    const float length = cs.arc_length.empty() ? 0.0f : cs.arc_length.back();

    // Positions and attributes at evenly spaced arc lengths.
    glm::vec3 pos[N];
    for (int e = 0; e < N; ++e) {
        float* row = out + e * DF_TABLE_STRIDE;
        glm::vec3 p = pts.empty() ? glm::vec3(0.0f) : pts[0].position;
        float temperature = pts.empty() ? 0.0f : pts[0].temperature;
        float age = pts.empty() ? 0.0f : pts[0].age;
        if (pts.size() >= 2 && length > 0.0f) {
            const ArcPoint q = arc_point(cs, length * float(e) / float(N - 1), pts.size() - 2);
            SplinePoint at;
            interpolate_attributes(pts[q.piece], pts[q.piece + 1], q.fraction, at);
            p = q.position;
            temperature = at.temperature;
            age = at.age;
        }
        pos[e] = p;
        row[DF_T_PX] = p.x;
        row[DF_T_PY] = p.y;
        row[DF_T_PZ] = p.z;
        row[DF_T_TEMPERATURE] = temperature;
        row[DF_T_AGE] = age;
        row[11] = 0.0f;
    }

    // Tangents by central differences; where neighbouring samples coincide the
    // previous tangent carries over (and the first valid one fills the start).
    glm::vec3 tangent[N];
    glm::vec3 last(0.0f, 1.0f, 0.0f);
    int first_valid = -1;
    for (int e = 0; e < N; ++e) {
        const glm::vec3 d = pos[std::min(e + 1, N - 1)] - pos[std::max(e - 1, 0)];
        const float len = glm::length(d);
        if (len > 1e-9f * std::max(1.0f, length)) {
            last = d / len;
            if (first_valid < 0) first_valid = e;
        }
        tangent[e] = last;
    }
    for (int e = 0; e < first_valid; ++e) tangent[e] = tangent[first_valid];

    // Double reflection (rotation-minimizing frame).
    glm::vec3 normal = initial_normal(tangent[0]);
    for (int e = 0; e < N; ++e) {
        if (e > 0) {
            const glm::vec3 v1 = pos[e] - pos[e - 1];
            const float c1 = glm::dot(v1, v1);
            glm::vec3 rl = normal, tl = tangent[e - 1];
            if (c1 > 0.0f) {
                rl = normal - (2.0f / c1) * glm::dot(v1, normal) * v1;
                tl = tangent[e - 1] - (2.0f / c1) * glm::dot(v1, tangent[e - 1]) * v1;
            }
            const glm::vec3 v2 = tangent[e] - tl;
            const float c2 = glm::dot(v2, v2);
            normal = c2 > 0.0f ? rl - (2.0f / c2) * glm::dot(v2, rl) * v2 : rl;
            // Re-orthonormalize against rounding drift.
            normal = normal - glm::dot(normal, tangent[e]) * tangent[e];
            const float nl = glm::length(normal);
            normal = nl > 1e-6f ? normal / nl : initial_normal(tangent[e]);
        }
        const glm::vec3 binormal = glm::cross(tangent[e], normal);
        float* row = out + e * DF_TABLE_STRIDE;
        row[DF_T_NX] = normal.x;
        row[DF_T_NY] = normal.y;
        row[DF_T_NZ] = normal.z;
        row[DF_T_BX] = binormal.x;
        row[DF_T_BY] = binormal.y;
        row[DF_T_BZ] = binormal.z;
    }
    return length;
}

}  // namespace dragonfire::core
