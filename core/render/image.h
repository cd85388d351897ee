// A linear-light RGBA float image, row-major from the top-left pixel.
#pragma once

#include <cstddef>
#include <vector>

namespace dragonfire::core {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgba;  // width * height * 4

    void resize(int w, int h)
    {
        width = w;
        height = h;
        rgba.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4, 0.0f);
    }
    float* pixel(int x, int y) { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
    const float* pixel(int x, int y) const { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
};

}  // namespace dragonfire::core
