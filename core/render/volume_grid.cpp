#include "core/render/volume_grid.h"

#include "core/model/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace dragonfire::core {

namespace {

struct Box {
    double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity()};
    double hi[3] = {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                    -std::numeric_limits<double>::infinity()};
    bool empty() const { return !(lo[0] <= hi[0]); }
};

// Grows box by the finite points of three columns (min and max are exact,
// so the box does not depend on the order).
void include_points(Box& box, const std::vector<float>& x, const std::vector<float>& y, const std::vector<float>& z)
{
    const std::size_t n = std::min({x.size(), y.size(), z.size()});
    float lo[3] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
                   std::numeric_limits<float>::infinity()};
    float hi[3] = {-lo[0], -lo[0], -lo[0]};
    for (std::size_t i = 0; i < n; ++i) {
        const float p[3] = {x[i], y[i], z[i]};
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], p[a]);
            hi[a] = std::max(hi[a], p[a]);
        }
    }
    for (int a = 0; a < 3; ++a) {
        box.lo[a] = std::min(box.lo[a], double(lo[a]));
        box.hi[a] = std::max(box.hi[a], double(hi[a]));
    }
}

std::string format_number(double v)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", v);
    return text;
}

[[noreturn]] void refuse(double h, const double count[3], const Box& box, std::int64_t max_voxels)
{
    const double total = count[0] * count[1] * count[2];
    // The voxel size that would fit, rounded up to two significant digits.
    const double needed = h * std::cbrt(total / double(max_voxels));
    const double magnitude = std::pow(10.0, std::floor(std::log10(needed)) - 1.0);
    const double suggestion = std::ceil(needed / magnitude) * magnitude;
    throw VolumeTooLarge("volume.voxel_size: " + format_number(h) + " m needs " + format_number(count[0]) + " x " +
                         format_number(count[1]) + " x " + format_number(count[2]) + " = " + format_number(total) +
                         " voxels for this frame's fire and smoke (a " + format_number(box.hi[0] - box.lo[0]) +
                         " x " + format_number(box.hi[1] - box.lo[1]) + " x " + format_number(box.hi[2] - box.lo[2]) +
                         " m box), over the limit of " + std::to_string(max_voxels) +
                         " (expected a voxel size of at least " + format_number(suggestion) + " m)");
}

}  // namespace

df_volume_params volume_params(float voxel_size, float ambient_temperature, float start_temperature,
                               const FireParticles& fire, const SmokeParticles& smoke, std::int64_t max_voxels)
{
    if (!(voxel_size > 0.0f) || !std::isfinite(voxel_size))
        throw VolumeTooLarge("volume.voxel_size: " + format_number(voxel_size) + " is not a positive size (expected a "
                             "number of metres > 0)");
    df_volume_params p{};
    const double h = voxel_size;
    p.voxel_size = voxel_size;
    p.inv_voxel_size = static_cast<float>(1.0 / h);
    p.ambient_temperature = ambient_temperature;
    const double span = double(start_temperature) - double(ambient_temperature);
    const bool has_span = span > 1e-6 && std::isfinite(1.0 / span);
    p.inv_temperature_range = has_span ? static_cast<float>(1.0 / span) : 0.0f;
    p.temperature_bias = has_span ? 0.0f : 1.0f;

    Box box;
    include_points(box, fire.x, fire.y, fire.z);
    include_points(box, smoke.x, smoke.y, smoke.z);
    if (box.empty()) return p;  // no voxels

    double first[3];
    double count[3];
    for (int a = 0; a < 3; ++a) {
        // One voxel beyond the outermost particles' cells: the trilinear
        // kernel reaches the neighbouring voxel centre.
        first[a] = std::floor(box.lo[a] / h) - 1.0;
        count[a] = std::floor(box.hi[a] / h) + 1.0 - first[a] + 1.0;
    }
    const double total = count[0] * count[1] * count[2];
    if (!(total <= double(max_voxels))) refuse(h, count, box, max_voxels);
    for (int a = 0; a < 3; ++a) p.origin[a] = static_cast<float>(first[a] * h);
    p.nx = static_cast<df_i32>(count[0]);
    p.ny = static_cast<df_i32>(count[1]);
    p.nz = static_cast<df_i32>(count[2]);
    return p;
}

df_volume_params volume_params(const Scene& scene, double time, const FireParticles& fire,
                               const SmokeParticles& smoke, std::int64_t max_voxels)
{
    auto finite_or = [](float v, float fallback) { return std::isfinite(v) ? v : fallback; };
    return volume_params(scene.volume.voxel_size, finite_or(scene.dynamics.ambient_temperature.at(time), 300.0f),
                         finite_or(scene.dynamics.start_temperature.at(time), 1500.0f), fire, smoke, max_voxels);
}

void volume_lattice_of(const df_volume_params& params, std::int64_t lattice[3])
{
    for (int a = 0; a < 3; ++a) {
        lattice[a] = params.voxel_size > 0.0f
                         ? std::llround(double(params.origin[a]) / double(params.voxel_size))
                         : 0;
    }
}

void VolumeGrid::reshape(const df_volume_params& params)
{
    for (int a = 0; a < 3; ++a) origin[a] = params.origin[a];
    voxel_size = params.voxel_size;
    ambient_temperature = params.ambient_temperature;
    volume_lattice_of(params, lattice);
    nx = std::max(params.nx, 0);
    ny = std::max(params.ny, 0);
    nz = std::max(params.nz, 0);
    const std::size_t n = voxels();
    for (auto* channel : {&density, &temperature, &flame, &vel_x, &vel_y, &vel_z, &soot}) channel->resize(n);
}

void finish_volume(const df_i64* sums, const df_volume_params& params, VolumeGrid& grid, std::size_t first,
                   std::size_t last)
{
    for (std::size_t v = first; v < last; ++v) {
        df_volume_finish(sums + v * DF_VOLUME_SUMS, &params, &grid.density[v], &grid.temperature[v], &grid.flame[v],
                         &grid.vel_x[v], &grid.vel_y[v], &grid.vel_z[v], &grid.soot[v]);
    }
}

}  // namespace dragonfire::core
