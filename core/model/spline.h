// Base splines (thesis 4.3): an ordered run of points from the base (index 0,
// newest) to the tip (oldest). End points separate segments; the points between
// two end points are that segment's control points.
#pragma once

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace dragonfire::core {

struct SplinePoint {
    glm::vec3 position{0.0f};
    glm::vec3 velocity{0.0f};  // inherited source velocity, -V of the emitter at birth
    float temperature = 0.0f;
    float age = 0.0f;
    bool end_point = false;
    std::uint32_t id = 0;      // unique per spline; keys the point's random numbers
};

struct Spline {
    std::uint32_t id = 0;      // unique in the simulation; keys random numbers
    // The spline whose coherent fire particles this one carries: its own id for
    // a base spline; a plume keeps its parent's, so a breakaway hands the
    // particles above the cut on unchanged (docs/model.md "Coherent fire particles").
    std::uint32_t particle_family = 0;
    int emitter = 0;
    bool separated = false;    // a buoyant plume cut off by separation (3.6)
    float plume_time_left = 0.0f;  // s, separated splines only (A i^3)
    std::uint32_t next_point_id = 0;
    std::vector<SplinePoint> points;

    int segment_count() const
    {
        int ends = 0;
        for (const SplinePoint& p : points) ends += p.end_point ? 1 : 0;
        return ends > 1 ? ends - 1 : 0;
    }
};

}  // namespace dragonfire::core
