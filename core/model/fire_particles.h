// Fire particles of one frame, struct of arrays. Owned by the simulation and
// reused every frame: resize() keeps capacity, so steady state allocates nothing.
#pragma once

#include <cstddef>
#include <vector>

namespace dragonfire::core {

struct FireParticles {
    std::vector<float> x, y, z, temperature, age;

    std::size_t size() const { return x.size(); }
    void resize(std::size_t n)
    {
        for (auto* v : {&x, &y, &z, &temperature, &age}) v->resize(n);
    }
};

}  // namespace dragonfire::core
