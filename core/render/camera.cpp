#include "core/render/camera.h"

#include "core/render/blackbody.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>

namespace dragonfire::core {
namespace {

// Footprint radius clamp (px). Below 1 px a disc sampled at pixel centres can
// miss every centre and flicker; above 24 px a particle touching the lens
// would cost thousands of pixel updates.
constexpr float kMinRadiusPx = 1.0f;
constexpr float kMaxRadiusPx = 24.0f;
// Particles closer to the eye than this (along the view axis) are skipped.
constexpr float kNearPlane = 1.0e-3f;

constexpr double kMinFovDegrees = 1.0e-3;
constexpr double kMaxFovDegrees = 179.0;

// Validation rejects non-finite input; this only keeps NaN out if it slips by.
float finite_or(float value, float fallback) { return std::isfinite(value) ? value : fallback; }

glm::dvec3 finite_or(const glm::vec3& v, const glm::dvec3& fallback)
{
    if (std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)) return glm::dvec3(v);
    return fallback;
}

// The unit vector of v, or fallback when v is (nearly) zero.
glm::dvec3 normalized_or(const glm::dvec3& v, const glm::dvec3& fallback)
{
    const double length = glm::length(v);
    return length > 1e-12 && std::isfinite(length) ? v / length : fallback;
}

// The world axis least aligned with forward: never parallel to it.
glm::dvec3 least_aligned_axis(const glm::dvec3& forward)
{
    const glm::dvec3 a = glm::abs(forward);
    if (a.x <= a.y && a.x <= a.z) return {1.0, 0.0, 0.0};
    if (a.y <= a.z) return {0.0, 1.0, 0.0};
    return {0.0, 0.0, 1.0};
}

void store(float out[3], const glm::dvec3& v)
{
    out[0] = static_cast<float>(v.x);
    out[1] = static_cast<float>(v.y);
    out[2] = static_cast<float>(v.z);
}

}  // namespace

df_camera make_camera(const RenderSettings& render, double time)
{
    const glm::dvec3 position = finite_or(render.camera.position.at(time), glm::dvec3(0.0));
    const glm::dvec3 look_at = finite_or(render.camera.look_at.at(time), position + glm::dvec3(0.0, 0.0, -1.0));
    const glm::dvec3 up_hint = finite_or(render.camera.up.at(time), glm::dvec3(0.0, 1.0, 0.0));

    const glm::dvec3 forward = normalized_or(look_at - position, glm::dvec3(0.0, 0.0, -1.0));
    // Right-handed: right = forward x up, so the default camera looking down -Z
    // with +Y up has +X to the right. An up hint (nearly) parallel to forward
    // is replaced rather than allowed to produce a NaN basis.
    glm::dvec3 right = glm::cross(forward, normalized_or(up_hint, glm::dvec3(0.0, 1.0, 0.0)));
    if (glm::length(right) < 1e-6) right = glm::cross(forward, least_aligned_axis(forward));
    right = glm::normalize(right);
    const glm::dvec3 up = glm::normalize(glm::cross(right, forward));

    double fov = render.camera.fov.at(time);
    if (!std::isfinite(fov)) fov = 40.0;
    fov = std::clamp(fov, kMinFovDegrees, kMaxFovDegrees);
    const double half_fov = 0.5 * fov * (3.14159265358979323846 / 180.0);

    df_camera camera{};
    store(camera.position, position);
    store(camera.right, right);
    store(camera.up, up);
    store(camera.forward, forward);
    camera.width = std::max(render.width, 0);
    camera.height = std::max(render.height, 0);
    camera.focal_px = static_cast<float>(0.5 * camera.height / std::tan(half_fov));
    return camera;
}

df_render_params make_render_params(const Scene& scene, double time)
{
    df_render_params p{};
    p.camera = make_camera(scene.render, time);

    p.particle_size = std::max(finite_or(scene.render.particle_size.at(time), 0.0f), 0.0f);
    p.exposure = std::max(finite_or(scene.render.exposure.at(time), 1.0f), 0.0f);
    p.ambient_temperature = finite_or(scene.dynamics.ambient_temperature.at(time), 300.0f);
    p.start_temperature = finite_or(scene.dynamics.start_temperature.at(time), 1500.0f);
    p.max_age = finite_or(scene.dynamics.max_age.at(time), 0.0f);
    p.darkening = scene.render.darkening ? 1 : 0;
    p.alpha_by_age = scene.render.alpha_by_age ? 1 : 0;

    p.near_plane = kNearPlane;
    // The temperature fraction t = (T - T0) / (Ti - T0). With no span (Ti <= T0)
    // every particle counts as freshly emitted: t = 1.
    const double span = static_cast<double>(p.start_temperature) - p.ambient_temperature;
    const bool has_span = span > 1e-6 && std::isfinite(1.0 / span);
    p.inv_temperature_range = has_span ? static_cast<float>(1.0 / span) : 0.0f;
    p.temperature_bias = has_span ? 0.0f : 1.0f;
    p.inv_max_age = p.max_age > 0.0f && std::isfinite(1.0 / p.max_age) ? static_cast<float>(1.0 / p.max_age) : 0.0f;

    const double radius_scale = 0.5 * p.particle_size * static_cast<double>(p.camera.focal_px);
    p.radius_scale_px = static_cast<float>(std::min(radius_scale, 1.0e30));
    p.min_radius_px = kMinRadiusPx;
    p.max_radius_px = kMaxRadiusPx;
    p.inv_min_radius_px = 1.0f / kMinRadiusPx;

    const Shutter shutter = shutter_of(scene);
    p.shutter_open = shutter.open;
    p.shutter_close = shutter.close;

    p.color_mode = scene.render.color == ColorMode::blackbody ? DF_COLOR_BLACKBODY : DF_COLOR_RAMP;
    if (p.color_mode == DF_COLOR_BLACKBODY) {
        const std::optional<double> white = scene.render.white_temperature;
        fill_blackbody_table(p.ambient_temperature, p.start_temperature, white,
                             finite_or(scene.render.blackbody_exposure.at(time), 0.0f), scene.render.darkening, &p);
    }
    return p;
}

Shutter shutter_of(const Scene& scene)
{
    const MotionBlurSettings& blur = scene.render.motion_blur;
    Shutter shutter;
    if (blur.enabled && blur.shutter_close > blur.shutter_open && scene.fps > 0.0) {
        shutter.open = static_cast<float>(blur.shutter_open / scene.fps);
        shutter.close = static_cast<float>(blur.shutter_close / scene.fps);
    }
    return shutter;
}

}  // namespace dragonfire::core
