#include "core/sim/volume_render.h"

#include "core/model/scene.h"
#include "core/render/camera.h"

namespace dragonfire::core {

void render_volume(const Scene& scene, double time, const VolumeGrid& grid, const SmokeParticles& smoke,
                   Backend& backend, VolumeMedium& medium, Image& image)
{
    const df_render_params params = make_render_params(scene, time);
    begin_medium(scene, time, grid, smoke, medium);
    backend.for_each_block(medium.fire_voxels(), [&](std::size_t first, std::size_t last) {
        shade_medium(scene, time, grid, params, medium, first, last);
    });
    blur_fire(grid, medium);
    for (int axis = 0; axis < 3; ++axis) {
        backend.for_each_block(fire_lines(medium, axis), [&](std::size_t first, std::size_t last) {
            spread_fire(medium, axis, first, last);
        });
    }
    add_soot(scene, time, smoke, medium);
    mark_bricks(medium);
    backend.march(medium, params, image);
}

}  // namespace dragonfire::core
