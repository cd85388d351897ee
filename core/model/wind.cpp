#include "core/model/wind.h"

#include <glm/geometric.hpp>

#include <cmath>

namespace dragonfire::core {

void orthonormal_basis(const glm::vec3& axis, glm::vec3& u, glm::vec3& v)
{
    // Start from the world axis least aligned with `axis`: never degenerate.
    const glm::vec3 a = std::abs(axis.x) < 0.57f ? glm::vec3(1, 0, 0)
                        : std::abs(axis.y) < 0.57f ? glm::vec3(0, 1, 0)
                                                   : glm::vec3(0, 0, 1);
    u = glm::normalize(a - glm::dot(a, axis) * axis);
    v = glm::cross(axis, u);
}

df_wind make_wind(const WindSettings& w, double time)
{
    df_wind out{};
    out.strength = w.strength.at(time);
    out.core_radius = w.core_radius.at(time);
    const auto put = [](float* dst, const glm::vec3& x) {
        dst[0] = x.x;
        dst[1] = x.y;
        dst[2] = x.z;
    };
    switch (w.type) {
    case WindType::uniform: out.type = DF_WIND_UNIFORM; break;
    case WindType::source: out.type = DF_WIND_SOURCE; break;
    case WindType::sink: out.type = DF_WIND_SINK; break;
    case WindType::vortex: out.type = DF_WIND_VORTEX; break;
    }
    // Keyframed directions interpolate linearly, so renormalize; validation
    // rejects zero vectors, and a keyframe pair through zero keeps the last axis.
    const glm::vec3 raw = w.type == WindType::uniform ? w.direction.at(time) : w.axis.at(time);
    const float len = glm::length(raw);
    const glm::vec3 axis = len > 1e-12f ? raw / len : glm::vec3(0, 1, 0);
    glm::vec3 u, v;
    orthonormal_basis(axis, u, v);
    put(out.origin, w.origin.at(time));
    put(out.axis, axis);
    put(out.u, u);
    put(out.v, v);
    return out;
}

}  // namespace dragonfire::core
