#include "core/model/jitter.h"

#include "kernels/df_integrate.h"
#include "kernels/df_rng.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace dragonfire::core {

float point_spacing(const std::vector<SplinePoint>& points, std::size_t i)
{
    const std::size_t n = points.size();
    if (n < 2) return std::numeric_limits<float>::infinity();
    float sum = 0.0f;
    int count = 0;
    if (i > 0) {
        sum += glm::length(points[i].position - points[i - 1].position);
        ++count;
    }
    if (i + 1 < n) {
        sum += glm::length(points[i + 1].position - points[i].position);
        ++count;
    }
    return sum / float(count);
}

float spacing_jitter_rms(float thesis_rms, float spacing, float fraction)
{
    return std::min(std::abs(thesis_rms), fraction * spacing);
}

glm::vec3 frame_jitter(std::uint32_t seed, std::uint32_t spline, std::uint32_t point, std::uint32_t step, float rms)
{
    float g0, g1, g2;
    df_gaussian3(df_mix(df_key(seed, DF_STREAM_JITTER, spline, point), step), &g0, &g1, &g2);
    return rms * glm::vec3(g0, g1, g2);
}

}  // namespace dragonfire::core
