// The reference rasterization: fire, then smoke, particles in order, 64-bit
// integer sums, then the floats per voxel. Other backends must reproduce it
// bit for bit.
#include "backends/serial/serial_backend.h"

#include "backends/volume_accumulate.h"
#include "kernels/df_volume.h"

#include <algorithm>
#include <vector>

namespace dragonfire::core {

DF_SCALAR_DEPOSIT void rasterize_serial(const FireParticles& fire, const SmokeParticles& smoke,
                                        const df_volume_params& params, VolumeGrid& grid)
{
    grid.reshape(params);
    // Kept per thread across frames so steady state does not allocate.
    thread_local std::vector<df_i64> sums;
    sums.assign(grid.voxels() * DF_VOLUME_SUMS, 0);
    const df_i32 layers = params.nz - 1;

    const std::size_t n = std::min({fire.x.size(), fire.y.size(), fire.z.size(), fire.temperature.size(),
                                    fire.vx.size(), fire.vy.size(), fire.vz.size()});
    for (std::size_t i = 0; i < n; ++i) {
        df_volume_particle s;
        if (df_volume_prepare_fire(fire.x[i], fire.y[i], fire.z[i], fire.temperature[i], fire.vx[i], fire.vy[i],
                                   fire.vz[i], &params, &s))
            volume_deposit_fire(s, params, sums.data(), 0, layers);
    }
    const std::size_t m = std::min({smoke.x.size(), smoke.y.size(), smoke.z.size(), smoke.density.size()});
    for (std::size_t i = 0; i < m; ++i) {
        df_volume_particle s;
        if (df_volume_prepare_soot(smoke.x[i], smoke.y[i], smoke.z[i], smoke.density[i], &params, &s))
            volume_deposit_soot(s, params, sums.data(), 0, layers);
    }
    finish_volume(sums.data(), params, grid, 0, grid.voxels());
}

}  // namespace dragonfire::core
