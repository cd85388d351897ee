// What a compositor reads from a frame's EXR header besides the pixels (issue
// 9 item 6): the camera as OpenEXR's standard worldToCamera and worldToScreen
// matrices and RenderMan's worldToNDC, the frame rate, the frame number and where the frame came from.
// Pure data of the scene and the frame, so identical runs write identical
// headers.
#pragma once

#include "core/io/scene_hash.h"
#include "core/model/scene.h"
#include "core/render/camera.h"  // df_camera

#include <array>
#include <string>

namespace dragonfire::core {

struct ExrMetadata {
    // OpenEXR's M44f convention: row vectors, p' = p M, translation in the
    // last row. Camera space looks down -Z with +Y up, as Nuke and Blender
    // expect; screen space is x / -z and y / -z scaled so that the image
    // width spans [-0.5, 0.5] (the header's screenWindowWidth 1).
    std::array<float, 16> world_to_camera{};
    std::array<float, 16> world_to_screen{};
    // RenderMan's worldToNDC, which Nuke's and Houdini's camera-from-EXR
    // tools read: after the divide by w, x runs 0 to 1 left to right across
    // the image and y 0 to 1 top to bottom.
    std::array<float, 16> world_to_ndc{};
    int fps_numerator = 24;
    int fps_denominator = 1;
    int frame = 1;                  // 1-based, as in the file name
    std::string scene_hash;         // 16 hex digits (core/io/scene_hash.h)
};

// The header of frame `frame` seen through `camera` (make_camera at the
// frame's time).
ExrMetadata exr_metadata(const Scene& scene, const df_camera& camera, int frame);

}  // namespace dragonfire::core
