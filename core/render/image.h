// A scene-linear RGBA float image, row-major from the top-left pixel, with
// the optional passes the EXR carries (docs/rendering.md "Passes").
#pragma once

#include <cstddef>
#include <vector>

namespace dragonfire::core {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgba;  // width * height * 4, premultiplied, linear light (colour may exceed 1)

    // Passes; each empty when not rendered, else one plane per channel of
    // width * height floats. The splatter fills depth, temperature and motion
    // when df_render_params::passes asks for them (render.passes); the
    // simulation's render adds emission and smoke.
    std::vector<float> depth;        // Z: coverage-weighted depth along the view axis, m; kEmptyDepth where no fire
    std::vector<float> temperature;  // coverage-weighted mean temperature, K; 0 where no fire
    std::vector<float> motion;       // 2 planes: x then y, pixels per frame to the next frame, +x right, +y up
    std::vector<float> emission;     // 3 planes: r, g, b, the fire's linear light before smoke
    std::vector<float> smoke;        // 1 plane: smoke coverage 1 - exp(-tau)

    // What the caller asks the splatter for besides rgba (resize keeps it).
    struct Request {
        bool passes = false;      // depth, temperature and motion (render.passes)
        float frame_time = 0.0f;  // s, 1 / fps: motion is a particle's move over one frame
    };
    Request request;

    // Depth of a pixel no fire covers: far, as Blender writes the sky's Z.
    static constexpr float kEmptyDepth = 1.0e10f;

    void resize(int w, int h)
    {
        width = w;
        height = h;
        rgba.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4, 0.0f);
        clear_passes();
    }
    void clear_passes()
    {
        depth.clear();
        temperature.clear();
        motion.clear();
        emission.clear();
        smoke.clear();
    }
    std::size_t pixels() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
    float* pixel(int x, int y) { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
    const float* pixel(int x, int y) const { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
};

}  // namespace dragonfire::core
