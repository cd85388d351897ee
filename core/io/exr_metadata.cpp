#include "core/io/exr_metadata.h"

#include <cmath>
#include <cstdint>
#include <cstdio>

namespace dragonfire::core {
namespace {

// Frames per second as a rational: integral rates exactly, NTSC-style rates
// (23.976 = 24000/1001) as OpenEXR's framesPerSecond expects them.
void fps_rational(double fps, int& numerator, int& denominator)
{
    if (std::abs(fps - std::round(fps)) < 1e-9) {
        numerator = static_cast<int>(std::round(fps));
        denominator = 1;
    } else if (const double ntsc = fps * 1001.0 / 1000.0; std::abs(ntsc - std::round(ntsc)) < 1e-3) {
        numerator = static_cast<int>(std::round(ntsc)) * 1000;
        denominator = 1001;
    } else {
        numerator = static_cast<int>(std::round(fps * 1000.0));
        denominator = 1000;
    }
}

}  // namespace

ExrMetadata exr_metadata(const Scene& scene, const df_camera& camera, int frame)
{
    ExrMetadata m;
    const float* r = camera.right;
    const float* u = camera.up;
    const float* f = camera.forward;
    const float* p = camera.position;
    auto dot = [&](const float* a) { return a[0] * p[0] + a[1] * p[1] + a[2] * p[2]; };
    // Columns: camera x = right, y = up, z = -forward; last row the translation.
    m.world_to_camera = {r[0], u[0], -f[0], 0.0f,  //
                         r[1], u[1], -f[1], 0.0f,  //
                         r[2], u[2], -f[2], 0.0f,  //
                         -dot(r), -dot(u), dot(f), 1.0f};
    // Screen: (s x, s y, z, -z) with s = focal / width, so x / w spans the
    // image width as [-0.5, 0.5], the screen window of the header's default
    // screenWindowWidth 1 about centre 0.
    const float s = camera.width > 0 ? camera.focal_px / float(camera.width) : 1.0f;
    const float t = camera.height > 0 ? camera.focal_px / float(camera.height) : 1.0f;
    const std::array<float, 16>& c = m.world_to_camera;
    for (int row = 0; row < 4; ++row) {
        const float x = c[row * 4 + 0], y = c[row * 4 + 1], z = c[row * 4 + 2];
        m.world_to_screen[row * 4 + 0] = s * x;
        m.world_to_screen[row * 4 + 1] = s * y;
        m.world_to_screen[row * 4 + 2] = z;
        m.world_to_screen[row * 4 + 3] = -z;
        // NDC: x / w = screen x + 1/2, y / w = 1/2 - (focal / height) y / -z.
        m.world_to_ndc[row * 4 + 0] = s * x - 0.5f * z;
        m.world_to_ndc[row * 4 + 1] = -t * y - 0.5f * z;
        m.world_to_ndc[row * 4 + 2] = z;
        m.world_to_ndc[row * 4 + 3] = -z;
    }
    fps_rational(scene.fps, m.fps_numerator, m.fps_denominator);
    m.frame = frame;
    m.scene_hash = scene_hash(scene);
    return m;
}

}  // namespace dragonfire::core
