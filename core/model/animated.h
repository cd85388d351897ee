// A scene value that is either constant or keyframed: {"keyframes": [[t, v], ...]}
// with strictly increasing t (seconds), interpolated linearly and held constant
// before the first and after the last key.
#pragma once

#include <glm/vec3.hpp>

#include <utility>
#include <vector>

namespace dragonfire::core {

template <class T>
class Animated {
public:
    Animated() = default;
    Animated(T constant) : keys_{{0.0, constant}} {}  // NOLINT: implicit by design
    explicit Animated(std::vector<std::pair<double, T>> keys) : keys_(std::move(keys)) {}

    T at(double time) const
    {
        if (keys_.size() == 1 || time <= keys_.front().first) return keys_.front().second;
        if (time >= keys_.back().first) return keys_.back().second;
        std::size_t hi = 1;
        while (keys_[hi].first < time) ++hi;
        const auto& [t0, v0] = keys_[hi - 1];
        const auto& [t1, v1] = keys_[hi];
        const float f = static_cast<float>((time - t0) / (t1 - t0));
        return v0 + (v1 - v0) * f;
    }

    bool is_animated() const { return keys_.size() > 1; }
    const std::vector<std::pair<double, T>>& keys() const { return keys_; }

private:
    std::vector<std::pair<double, T>> keys_{{0.0, T{}}};
};

using AnimatedFloat = Animated<float>;
using AnimatedVec3 = Animated<glm::vec3>;

}  // namespace dragonfire::core
