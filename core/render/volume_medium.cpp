#include "core/render/volume_medium.h"

#include "core/model/scene.h"
#include "core/render/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

namespace dragonfire::core {

namespace {

// The cut-off of early ray termination: beyond an optical depth of 12 (0.6 %
// of a percent is left), nothing behind can change an 8-bit or half pixel.
constexpr float kCutoffOpticalDepth = 12.0f;

// The spread of a particle over the fire voxels is capped at this many
// voxels each side (a particle far larger than a voxel calls for a larger
// volume.voxel_size).
constexpr int kMaxSpreadTaps = 8;

// Motion blur moves a voxel's light at most this many voxels from where it is
// at the frame's instant (the fire window's margin), in at most this many
// samples; a puff is laid down in at most kMaxSootTaps balls.
constexpr int kMaxBlurVoxels = 32;
constexpr int kMaxBlurTaps = 64;
constexpr int kMaxSootTaps = 32;

// The finite speed of a velocity, 0 for a non-finite one.
double finite_speed(double vx, double vy, double vz)
{
    const double speed = std::sqrt(vx * vx + vy * vy + vz * vz);
    return std::isfinite(speed) ? speed : 0.0;
}

void set_lattice(df_march_lattice& l, const float origin[3], double size, int nx, int ny, int nz)
{
    for (int a = 0; a < 3; ++a) l.origin[a] = origin[a];
    l.size = static_cast<float>(size);
    l.inv_size = size > 0.0 ? static_cast<float>(1.0 / size) : 0.0f;
    l.nx = std::max(nx, 0);
    l.ny = std::max(ny, 0);
    l.nz = std::max(nz, 0);
}

// Taps on each side of the spread kernel: the particles' disc radius in
// voxels, rounded down (each tap widens the fire the rays cross), at most
// kMaxSpreadTaps.
int spread_taps(const Scene& scene, double time, double h)
{
    const double radius = 0.5 * double(scene.render.particle_size.at(time)) / h;
    return std::clamp(int(radius), 0, kMaxSpreadTaps);
}

// Puff q's finite speed, m/s; 0 for a puff without velocity columns.
double puff_speed(const SmokeParticles& smoke, std::size_t q)
{
    if (q >= smoke.vx.size() || q >= smoke.vy.size() || q >= smoke.vz.size()) return 0.0;
    return finite_speed(smoke.vx[q], smoke.vy[q], smoke.vz[q]);
}

std::size_t lattice_voxels(const df_march_lattice& l) { return std::size_t(l.nx) * std::size_t(l.ny) * std::size_t(l.nz); }

std::size_t voxel_index(const df_march_lattice& l, int i, int j, int k)
{
    return std::size_t(i) + std::size_t(l.nx) * (std::size_t(j) + std::size_t(l.ny) * std::size_t(k));
}

}  // namespace

void begin_medium(const Scene& scene, double time, const VolumeGrid& grid, const SmokeParticles& smoke,
                  VolumeMedium& medium, std::int64_t max_voxels)
{
    df_march_params& p = medium.params;
    p = df_march_params{};
    const double h = grid.voxel_size;
    // The fire lattice is the grid's window of voxels with fire: the grid
    // also spans the smoke, which the renderer draws from the puffs.
    int lo_voxel[3] = {grid.nx, grid.ny, grid.nz}, hi_voxel[3] = {-1, -1, -1};
    const Shutter shutter = shutter_of(scene);
    medium.shutter_open = shutter.open;
    medium.shutter_close = shutter.close;
    const bool moving = shutter.is_open() && grid.has_velocity();
    // The farthest the shutter takes anything from its place at the frame's instant, per m/s.
    const double reach_time = std::max(std::abs(double(shutter.open)), std::abs(double(shutter.close)));
    double top_speed = 0.0;
    for (int k = 0; k < grid.nz; ++k)
        for (int j = 0; j < grid.ny; ++j) {
            // Most rows hold no fire (the grid spans the smoke): a test of
            // the whole row first, as one vectorizable OR over its bits
            // (a density is never negative, so > 0 is a non-zero bit
            // pattern other than -0).
            const float* row = grid.density.data() + grid.index(0, j, k);
            std::uint32_t any = 0;
            for (int i = 0; i < grid.nx; ++i) {
                std::uint32_t bits;
                std::memcpy(&bits, row + i, sizeof bits);
                any |= bits & 0x7fffffffu;
            }
            if (any == 0) continue;
            for (int i = 0; i < grid.nx; ++i) {
                const std::size_t g = grid.index(i, j, k);
                if (!(grid.density[g] > 0.0f)) continue;
                if (moving) top_speed = std::max(top_speed, finite_speed(grid.vel_x[g], grid.vel_y[g], grid.vel_z[g]));
                const int v[3] = {i, j, k};
                for (int a = 0; a < 3; ++a) {
                    lo_voxel[a] = std::min(lo_voxel[a], v[a]);
                    hi_voxel[a] = std::max(hi_voxel[a], v[a]);
                }
            }
        }
    const bool has_fire = hi_voxel[0] >= 0;
    // Widened by the particles' reach (spread_fire).
    medium.spread = has_fire ? spread_taps(scene, time, h) : 0;
    // And by how far the shutter takes it (blur_fire).
    medium.blur = has_fire && moving && top_speed > 0.0 && h > 0.0
                      ? int(std::min(std::ceil(top_speed * reach_time / h), double(kMaxBlurVoxels - 1))) + 1
                      : 0;
    const int margin = medium.spread + medium.blur;
    for (int a = 0; a < 3; ++a) medium.window[a] = has_fire ? lo_voxel[a] - margin : 0;
    float fire_origin[3];
    for (int a = 0; a < 3; ++a) fire_origin[a] = static_cast<float>((double(grid.lattice[a]) + medium.window[a]) * h);
    const int widen = 2 * margin + 1;
    set_lattice(p.fire, fire_origin, h, has_fire ? hi_voxel[0] - lo_voxel[0] + widen : 0,
                has_fire ? hi_voxel[1] - lo_voxel[1] + widen : 0, has_fire ? hi_voxel[2] - lo_voxel[2] + widen : 0);

    // The soot lattice: the fire's box and every puff's, on a world lattice
    // of DF_MARCH_SOOT_SCALE voxels.
    const double s = h * DF_MARCH_SOOT_SCALE;
    double lo[3], hi[3];
    bool any = has_fire;
    const int fire_count[3] = {p.fire.nx, p.fire.ny, p.fire.nz};
    for (int a = 0; a < 3; ++a) {
        lo[a] = has_fire ? p.fire.origin[a] : std::numeric_limits<double>::infinity();
        hi[a] = has_fire ? p.fire.origin[a] + h * fire_count[a] : -std::numeric_limits<double>::infinity();
    }
    bool smoky = false;
    if (scene.smoke.enabled && h > 0.0) {
        const std::size_t n = std::min({smoke.x.size(), smoke.y.size(), smoke.z.size(), smoke.size.size()});
        for (std::size_t q = 0; q < n; ++q) {
            const double c[3] = {smoke.x[q], smoke.y[q], smoke.z[q]};
            const double travel = shutter.is_open() ? puff_speed(smoke, q) * reach_time : 0.0;
            const double reach = std::max(0.5 * double(smoke.size[q]), s) + travel;
            if (!std::isfinite(c[0] + c[1] + c[2]) || !std::isfinite(reach)) continue;
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], c[a] - reach);
                hi[a] = std::max(hi[a], c[a] + reach);
            }
            smoky = any = true;
        }
    }
    if (smoky) {
        double origin[3], count[3];
        for (int a = 0; a < 3; ++a) {
            const double first = std::floor(lo[a] / s), last = std::ceil(hi[a] / s);
            origin[a] = first * s;
            count[a] = std::max(last - first, 1.0);
        }
        if (count[0] * count[1] * count[2] > double(max_voxels)) {
            throw VolumeTooLarge("volume.voxel_size: " + std::to_string(h) + " m makes soot voxels of " +
                                 std::to_string(s) + " m, and the frame's smoke needs " +
                                 std::to_string(std::int64_t(count[0] * count[1] * count[2])) +
                                 " of them, over the limit of " + std::to_string(max_voxels) +
                                 " (expected a larger voxel size, or smaller or shorter-lived puffs)");
        }
        const float o[3] = {float(origin[0]), float(origin[1]), float(origin[2])};
        set_lattice(p.soot, o, s, int(count[0]), int(count[1]), int(count[2]));
    }
    // The bricks cover the soot's box, which holds the fire's, or the fire's alone.
    const df_march_lattice& box = smoky ? p.soot : p.fire;
    const double b = h * DF_MARCH_BRICK;
    const double extent[3] = {box.size * double(box.nx), box.size * double(box.ny), box.size * double(box.nz)};
    if (any && h > 0.0) {
        set_lattice(p.bricks, box.origin, b, int(std::ceil(extent[0] / b)), int(std::ceil(extent[1] / b)),
                    int(std::ceil(extent[2] / b)));
    }

    const double step = double(scene.render.volume.step) * h;
    p.step = static_cast<float>(step);
    p.inv_step = step > 0.0 ? static_cast<float>(1.0 / step) : 0.0f;
    for (int c = 0; c < 3; ++c) p.smoke_color[c] = scene.smoke.enabled ? scene.smoke.color[c] : 0.0f;
    p.exposure = scene.render.exposure.at(time);
    p.seed = scene.seed;
    p.passes = scene.render.passes ? 1 : 0;
    p.skip_empty = 1;
    p.cutoff_optical_depth = kCutoffOpticalDepth;
    medium.fire.resize(lattice_voxels(p.fire) * DF_MARCH_CHANNELS);
    medium.soot.assign(lattice_voxels(p.soot), 0.0f);
}

void shade_medium(const Scene& scene, double time, const VolumeGrid& grid, const df_render_params& render,
                  VolumeMedium& medium, std::size_t first, std::size_t last)
{
    const double h = grid.voxel_size;
    const double size = scene.render.particle_size.at(time);
    // The splat's disc integrates to pi r^2 / 3 for r = size / 2.
    const float coverage_per_particle = static_cast<float>(3.14159265358979323846 * size * size / 12.0 / (h * h * h));
    const float density_absorption = scene.render.volume.density_absorption.at(time);
    const bool darkened_ramp = render.color_mode == DF_COLOR_RAMP && render.darkening;
    const df_march_lattice& l = medium.params.fire;
    const std::size_t row = std::size_t(l.nx), layer = row * std::size_t(l.ny);
    const bool motion = medium.params.passes && grid.has_velocity();
    const float frame_time = static_cast<float>(1.0 / scene.fps);
    for (std::size_t m = first; m < last; ++m) {
        float* out = medium.fire.data() + m * DF_MARCH_CHANNELS;
        const int i = int(m % row) + medium.window[0], j = int(m % layer / row) + medium.window[1],
                  k = int(m / layer) + medium.window[2];
        if (i < 0 || j < 0 || k < 0 || i >= grid.nx || j >= grid.ny || k >= grid.nz) {
            std::fill(out, out + DF_MARCH_CHANNELS, 0.0f);
            continue;
        }
        const std::size_t v = grid.index(i, j, k);
        const float density = grid.density[v];
        float r = 0.0f, g = 0.0f, b = 0.0f;
        if (density > 0.0f) df_splat_color(grid.temperature[v], &render, &r, &g, &b);
        const float coverage = density * coverage_per_particle;
        const float strength = (darkened_ramp ? grid.flame[v] : density) * coverage_per_particle;
        out[DF_MC_ABSORPTION] = density_absorption * coverage;
        out[DF_MC_LIGHT + 0] = r * strength;
        out[DF_MC_LIGHT + 1] = g * strength;
        out[DF_MC_LIGHT + 2] = b * strength;
        out[DF_MC_COVERAGE] = coverage;
        out[DF_MC_TEMPERATURE] = grid.temperature[v] * coverage;
        // The splatter's motion pass for a particle at the voxel's centre.
        float mx = 0.0f, my = 0.0f;
        if (motion && density > 0.0f) {
            const float c[3] = {grid.origin[0] + (float(i) + 0.5f) * float(h), grid.origin[1] + (float(j) + 0.5f) * float(h),
                                grid.origin[2] + (float(k) + 0.5f) * float(h)};
            float x0 = 0.0f, y0 = 0.0f, z0 = 0.0f, x1 = 0.0f, y1 = 0.0f, z1 = 0.0f;
            if (df_splat_project(c[0], c[1], c[2], &render, &x0, &y0, &z0) &&
                df_splat_project(c[0] + grid.vel_x[v] * frame_time, c[1] + grid.vel_y[v] * frame_time,
                                 c[2] + grid.vel_z[v] * frame_time, &render, &x1, &y1, &z1)) {
                mx = x1 - x0;
                my = y0 - y1;
            }
        }
        out[DF_MC_MOTION + 0] = mx * coverage;
        out[DF_MC_MOTION + 1] = my * coverage;
    }
}

void blur_fire(const VolumeGrid& grid, VolumeMedium& medium)
{
    if (medium.blur == 0 || !(medium.shutter_close > medium.shutter_open)) return;
    const df_march_lattice& l = medium.params.fire;
    const double h = l.size;
    const double t0 = medium.shutter_open, t1 = medium.shutter_close;
    const double reach_time = std::max(std::abs(t0), std::abs(t1));
    const double cap = double(medium.blur - 1);  // voxels: the window's margin for motion
    thread_local std::vector<float> moved;
    moved.assign(medium.fire.size(), 0.0f);
    // The motion channels hold zeros without passes: nothing to move.
    const int channels = medium.params.passes ? DF_MARCH_CHANNELS : DF_MC_MOTION;
    const int count[3] = {l.nx, l.ny, l.nz};
    for (int k = 0; k < l.nz; ++k)
        for (int j = 0; j < l.ny; ++j)
            for (int i = 0; i < l.nx; ++i) {
                const std::size_t m = voxel_index(l, i, j, k);
                const float* v = medium.fire.data() + m * DF_MARCH_CHANNELS;
                bool empty = true;
                for (int c = 0; c < channels; ++c) empty = empty && v[c] == 0.0f;
                if (empty) continue;
                // The grid's velocity here, in voxels per second (0 outside the grid).
                const int g[3] = {i + medium.window[0], j + medium.window[1], k + medium.window[2]};
                double d[3] = {0.0, 0.0, 0.0};
                if (g[0] >= 0 && g[1] >= 0 && g[2] >= 0 && g[0] < grid.nx && g[1] < grid.ny && g[2] < grid.nz) {
                    const std::size_t gv = grid.index(g[0], g[1], g[2]);
                    const double speed = finite_speed(grid.vel_x[gv], grid.vel_y[gv], grid.vel_z[gv]);
                    if (speed > 0.0) {
                        // Slowed where it would leave the margin.
                        const double scale = std::min(1.0, cap / (speed * reach_time / h)) / h;
                        d[0] = grid.vel_x[gv] * scale;
                        d[1] = grid.vel_y[gv] * scale;
                        d[2] = grid.vel_z[gv] * scale;
                    }
                }
                const double path = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * (t1 - t0);
                const int taps = std::clamp(int(std::ceil(path)) + 1, 1, kMaxBlurTaps);
                const double share = 1.0 / taps;
                for (int q = 0; q < taps; ++q) {
                    const double t = t0 + (q + 0.5) * share * (t1 - t0);
                    const double u[3] = {i + d[0] * t, j + d[1] * t, k + d[2] * t};
                    int base[3];
                    double f[3];
                    for (int a = 0; a < 3; ++a) {
                        base[a] = int(std::floor(u[a]));
                        f[a] = u[a] - base[a];
                    }
                    for (int corner = 0; corner < 8; ++corner) {
                        int c3[3];
                        double w = share;
                        for (int a = 0; a < 3; ++a) {
                            const int up = (corner >> a) & 1;
                            c3[a] = base[a] + up;
                            w *= up ? f[a] : 1.0 - f[a];
                        }
                        if (w == 0.0 || c3[0] < 0 || c3[1] < 0 || c3[2] < 0 || c3[0] >= count[0] ||
                            c3[1] >= count[1] || c3[2] >= count[2])
                            continue;
                        float* out = moved.data() + voxel_index(l, c3[0], c3[1], c3[2]) * DF_MARCH_CHANNELS;
                        const float wf = static_cast<float>(w);
                        for (int c = 0; c < channels; ++c) out[c] += wf * v[c];
                    }
                }
            }
    medium.fire.swap(moved);
}

std::size_t fire_lines(const VolumeMedium& medium, int axis)
{
    const df_march_lattice& l = medium.params.fire;
    const std::size_t n[3] = {std::size_t(l.nx), std::size_t(l.ny), std::size_t(l.nz)};
    return axis == 0 ? n[1] * n[2] : axis == 1 ? n[0] * n[2] : n[0] * n[1];
}

void spread_fire(VolumeMedium& medium, int axis, std::size_t first, std::size_t last)
{
    const int taps = medium.spread;
    if (taps == 0) return;
    const df_march_lattice& l = medium.params.fire;
    // The kernel: (1 - (k / (taps + 1/2))^2)^2, the splat disc's profile, summing to 1.
    const double reach = double(taps) + 0.5;
    double weights[2 * kMaxSpreadTaps + 1];
    double total = 0.0;
    for (int k = -taps; k <= taps; ++k) {
        const double f = 1.0 - double(k) * double(k) / (reach * reach);
        total += weights[k + taps] = f * f;
    }
    for (int k = 0; k <= 2 * taps; ++k) weights[k] /= total;

    const std::size_t n[3] = {std::size_t(l.nx), std::size_t(l.ny), std::size_t(l.nz)};
    const std::size_t stride[3] = {1, n[0], n[0] * n[1]};
    const int a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;  // the other two axes, a1 fastest
    const std::size_t length = n[axis];
    // The motion channels hold zeros without passes: nothing to spread.
    const int channels = medium.params.passes ? DF_MARCH_CHANNELS : DF_MC_MOTION;
    thread_local std::vector<float> line;
    line.resize(length * DF_MARCH_CHANNELS);
    for (std::size_t q = first; q < last; ++q) {
        const std::size_t start = (q % n[a1]) * stride[a1] + (q / n[a1]) * stride[a2];
        for (std::size_t x = 0; x < length; ++x) {
            const float* v = medium.fire.data() + (start + x * stride[axis]) * DF_MARCH_CHANNELS;
            std::copy(v, v + channels, line.data() + x * DF_MARCH_CHANNELS);
        }
        for (std::size_t x = 0; x < length; ++x) {
            float* out = medium.fire.data() + (start + x * stride[axis]) * DF_MARCH_CHANNELS;
            for (int c = 0; c < channels; ++c) {
                double sum = 0.0;
                for (int k = -taps; k <= taps; ++k) {
                    const std::ptrdiff_t y = std::ptrdiff_t(x) + k;
                    if (y >= 0 && y < std::ptrdiff_t(length)) sum += weights[k + taps] * line[std::size_t(y) * DF_MARCH_CHANNELS + c];
                }
                out[c] = static_cast<float>(sum);
            }
        }
    }
}

void add_soot(const Scene& scene, double time, const SmokeParticles& smoke, VolumeMedium& medium)
{
    const df_march_lattice& l = medium.params.soot;
    if (!scene.smoke.enabled || lattice_voxels(l) == 0) return;
    const double s = l.size;
    const double absorption = scene.render.volume.soot_absorption.at(time);
    const std::size_t n = std::min({smoke.x.size(), smoke.y.size(), smoke.z.size(), smoke.size.size(), smoke.density.size()});
    const int count[3] = {l.nx, l.ny, l.nz};
    const double t0 = medium.shutter_open, t1 = medium.shutter_close;
    const bool shutter_open = t1 > t0;
    for (std::size_t q = 0; q < n; ++q) {
        const double at[3] = {smoke.x[q], smoke.y[q], smoke.z[q]};
        const double radius = 0.5 * double(smoke.size[q]), density = smoke.density[q];
        if (!std::isfinite(at[0] + at[1] + at[2]) || !(radius > 0.0) || !std::isfinite(radius) ||
            !(density > 0.0) || !std::isfinite(density))
            continue;
        // A puff smaller than a soot voxel is drawn a voxel wide with the same total soot.
        const double reach = std::max(radius, s);
        // (1 - z^2/R^2)^2 integrates to 16 R / 15 along a diameter.
        double peak = absorption * density * 15.0 / 16.0 * radius * radius / (reach * reach * reach);
        // With the shutter open, balls at most half a reach apart along its path share its soot.
        double velocity[3] = {0.0, 0.0, 0.0};
        int taps = 1;
        const double speed = shutter_open ? puff_speed(smoke, q) : 0.0;
        if (speed > 0.0) {
            velocity[0] = smoke.vx[q];
            velocity[1] = smoke.vy[q];
            velocity[2] = smoke.vz[q];
            const double path = speed * (t1 - t0);
            taps = std::clamp(int(std::ceil(2.0 * path / reach)) + 1, 1, kMaxSootTaps);
            peak /= taps;
        }
        for (int tap = 0; tap < taps; ++tap) {
            const double t = shutter_open ? t0 + (tap + 0.5) / taps * (t1 - t0) : 0.0;
            const double centre[3] = {at[0] + velocity[0] * t, at[1] + velocity[1] * t, at[2] + velocity[2] * t};
            int lo[3], hi[3];
            for (int a = 0; a < 3; ++a) {
                const double u0 = (centre[a] - reach - l.origin[a]) / s - 0.5, u1 = (centre[a] + reach - l.origin[a]) / s - 0.5;
                lo[a] = int(std::max(std::ceil(std::max(u0, -1.0)), 0.0));
                hi[a] = int(std::min(std::floor(std::min(u1, double(count[a]))), double(count[a] - 1)));
            }
            for (int k = lo[2]; k <= hi[2]; ++k) {
                const double dz = l.origin[2] + (k + 0.5) * s - centre[2];
                for (int j = lo[1]; j <= hi[1]; ++j) {
                    const double dy = l.origin[1] + (j + 0.5) * s - centre[1];
                    for (int i = lo[0]; i <= hi[0]; ++i) {
                        const double dx = l.origin[0] + (i + 0.5) * s - centre[0];
                        const double f = 1.0 - (dx * dx + dy * dy + dz * dz) / (reach * reach);
                        if (f > 0.0) medium.soot[voxel_index(l, i, j, k)] += static_cast<float>(peak * f * f);
                    }
                }
            }
        }
    }
}

void mark_bricks(VolumeMedium& medium)
{
    const df_march_params& p = medium.params;
    const df_march_lattice& bl = p.bricks;
    medium.bricks.assign(lattice_voxels(bl), DF_BRICK_EMPTY);
    // Marks kind in the bricks a sample may read voxel (i, j, k) of l from:
    // the voxel widened by one voxel, more than its trilinear footprint's half.
    const auto mark = [&](const df_march_lattice& l, int i, int j, int k, unsigned char kind) {
        const int v[3] = {i, j, k}, count[3] = {bl.nx, bl.ny, bl.nz};
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            const double x0 = double(l.origin[a]) + (v[a] - 1) * double(l.size) - double(bl.origin[a]);
            const double x1 = double(l.origin[a]) + (v[a] + 2) * double(l.size) - double(bl.origin[a]);
            lo[a] = std::clamp(int(std::floor(x0 / double(bl.size))), 0, count[a] - 1);
            hi[a] = std::clamp(int(std::floor(x1 / double(bl.size))), 0, count[a] - 1);
        }
        for (int bk = lo[2]; bk <= hi[2]; ++bk)
            for (int bj = lo[1]; bj <= hi[1]; ++bj)
                for (int bi = lo[0]; bi <= hi[0]; ++bi) {
                    unsigned char& brick = medium.bricks[voxel_index(bl, bi, bj, bk)];
                    brick = static_cast<unsigned char>(brick | kind);
                }
    };
    for (int k = 0; k < p.soot.nz; ++k)
        for (int j = 0; j < p.soot.ny; ++j)
            for (int i = 0; i < p.soot.nx; ++i)
                if (medium.soot[voxel_index(p.soot, i, j, k)] != 0.0f) mark(p.soot, i, j, k, DF_BRICK_SMOKE);
    for (int k = 0; k < p.fire.nz; ++k)
        for (int j = 0; j < p.fire.ny; ++j)
            for (int i = 0; i < p.fire.nx; ++i) {
                const float* v = medium.fire.data() + voxel_index(p.fire, i, j, k) * DF_MARCH_CHANNELS;
                bool empty = true;
                for (int c = DF_MC_ABSORPTION; c <= DF_MC_COVERAGE; ++c) empty = empty && v[c] == 0.0f;
                if (!empty) mark(p.fire, i, j, k, DF_BRICK_FIRE);
            }
}

void begin_march_image(const df_render_params& render, const df_march_params& march, Image& image)
{
    image.resize(std::max(render.camera.width, 0), std::max(render.camera.height, 0));
    if (!march.passes) return;
    const std::size_t n = image.pixels();
    image.motion.assign(2 * n, 0.0f);
    image.depth.assign(n, Image::kEmptyDepth);
    image.temperature.assign(n, 0.0f);
    image.emission.assign(3 * n, 0.0f);
    image.smoke.assign(n, 0.0f);
}

void store_march_pixel(const df_march_pixel& pixel, const df_march_params& march, std::size_t index, Image& image)
{
    std::copy(pixel.rgba, pixel.rgba + 4, image.rgba.data() + index * 4);
    if (!march.passes) return;
    const std::size_t n = image.pixels();
    image.depth[index] = pixel.depth;
    image.temperature[index] = pixel.temperature;
    for (int c = 0; c < 3; ++c) image.emission[std::size_t(c) * n + index] = pixel.emission[c];
    image.smoke[index] = pixel.smoke;
    image.motion[index] = pixel.motion[0];
    image.motion[n + index] = pixel.motion[1];
}

}  // namespace dragonfire::core
