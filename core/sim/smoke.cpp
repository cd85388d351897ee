#include "core/sim/smoke.h"

#include "core/model/wind.h"
#include "core/sim/backend.h"
#include "kernels/df_integrate.h"
#include "kernels/df_noise.h"
#include "kernels/df_rng.h"

#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace dragonfire::core {
namespace {

float smoothstep01(float u)
{
    u = std::clamp(u, 0.0f, 1.0f);
    return u * u * (3.0f - 2.0f * u);
}

// What moves a puff, evaluated once per frame at its start.
struct Drift {
    float wind_weight = 1.0f;       // alpha of eq. 4.1: the smoke feels the wind as the flame does
    float rise = 0.0f, inv_decay = 0.0f;
    bool flow = false;
    df_flow_noise_params flow_params{};
    df_u32 flow_key = 0;
    bool eddies = false;  // the puffs' own turbulence
    df_flow_noise_params eddy_params{};
    df_u32 eddy_key = 0;
};

// Velocity (m/s) of the air at p at scene time t: the wind fields, the
// flame's flow noise (one air for both) and the puffs' own eddies.
glm::vec3 air_velocity(const Drift& d, std::span<const df_wind> winds, const glm::vec3& p, float t)
{
    glm::vec3 v(0.0f);
    for (const df_wind& w : winds) {
        float ux, uy, uz;
        df_wind_velocity(&w, p.x, p.y, p.z, &ux, &uy, &uz);
        v += glm::vec3(ux, uy, uz);
    }
    v *= d.wind_weight;
    if (d.flow) {
        float n[3];
        df_flow_noise(&d.flow_params, d.flow_key, p.x, p.y, p.z, t, n);
        v += glm::vec3(n[0], n[1], n[2]);
    }
    if (d.eddies) {
        float n[3];
        df_flow_noise(&d.eddy_params, d.eddy_key, p.x, p.y, p.z, t, n);
        v += glm::vec3(n[0], n[1], n[2]);
    }
    return v;
}

// A puff's own buoyant rise, rise e^(-age / decay): it slows as the soot mixes
// with cold air. Its speed at `age`, and its distance over [age, age + h]
// integrated exactly (so it does not depend on the substeps).
float rise_speed(const Drift& d, float age) { return d.rise * std::exp(-age * d.inv_decay); }

float rise_distance(const Drift& d, float age, float h)
{
    return d.rise / d.inv_decay * (std::exp(-age * d.inv_decay) - std::exp(-(age + h) * d.inv_decay));
}

Drift drift_at(const Scene& scene, double t)
{
    Drift d;
    d.wind_weight = scene.dynamics.wind_weight.at(t);
    d.rise = scene.smoke.rise_speed.at(t);
    d.inv_decay = 1.0f / scene.smoke.rise_decay.at(t);  // validation keeps it > 0
    const FlowNoiseSettings& flow = scene.noise.flow;
    d.flow_params.amplitude = flow.amplitude.at(t);
    d.flow_params.scale = flow.scale.at(t);
    d.flow_params.speed = flow.speed.at(t);
    d.flow = d.flow_params.amplitude > 0.0f;
    d.flow_key = df_key(scene.seed, DF_STREAM_FLOW_NOISE, 0u, 0u);  // the flame's field (df_flow_key)
    // Eddies a few puffs across whose pattern rises with the smoke. Their key's
    // frame number, 2^32 - 1, is one no frame has (scenes hold at most 100000).
    d.eddy_params.amplitude = scene.smoke.turbulence.at(t);
    d.eddy_params.scale = kSmokeEddyScale * scene.smoke.size.at(t);
    d.eddy_params.speed = d.rise;
    d.eddies = d.eddy_params.amplitude > 0.0f;
    d.eddy_key = df_key(scene.seed, DF_STREAM_SMOKE, 0xffffffffu, 0u);
    return d;
}

// Size and optical depth of puff i at its current age.
// Puff i's position and velocity.
void store_motion(SmokeParticles& p, std::size_t i, const glm::vec3& position, const glm::vec3& velocity)
{
    p.x[i] = position.x;
    p.y[i] = position.y;
    p.z[i] = position.z;
    p.vx[i] = velocity.x;
    p.vy[i] = velocity.y;
    p.vz[i] = velocity.z;
}

void update_look(SmokeParticles& p, std::size_t i, float growth)
{
    const float size = p.size0[i] + growth * p.age[i];
    const float spread = p.size0[i] / size;  // soot is conserved: depth falls with the area
    p.size[i] = size;
    p.density[i] = p.density0[i] * spread * spread * smoke_fade(p.age[i] / p.lifetime[i]);
}

}  // namespace

float smoke_fade(float life)
{
    return smoothstep01(life / kSmokeFadeIn) * smoothstep01((1.0f - life) / kSmokeFadeOut);
}

void SmokeSystem::step(const Scene& scene, int frame, std::span<const Spline> splines, std::size_t attached,
                       Backend& backend)
{
    const double t = frame / scene.fps;
    winds_.clear();
    for (const WindSettings& w : scene.wind) winds_.push_back(make_wind(w, t));
    advance(scene, t, backend);
    retire();
    emit(scene, frame, t, splines, attached);
}

// Explicit Euler in the air over the scene's substeps, the rise integrated
// exactly; the reported velocity is the frame's displacement over its length,
// so p + v dt is the next place.
void SmokeSystem::advance(const Scene& scene, double t, Backend& backend)
{
    SmokeParticles& p = particles_;
    const std::size_t n = p.count();
    if (n == 0) return;
    const Drift d = drift_at(scene, t);
    const float growth = scene.smoke.growth.at(t);
    const int substeps = std::max(scene.substeps, 1);
    const double dt = 1.0 / scene.fps;
    const float h = static_cast<float>(dt / substeps);
    const float inv_dt = static_cast<float>(scene.fps);
    backend.for_each_block(n, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            const glm::vec3 start(p.x[i], p.y[i], p.z[i]);
            glm::vec3 q = start;
            float age = p.age[i];
            for (int k = 0; k < substeps; ++k) {
                const float ts = static_cast<float>(t + k * double(h));
                const glm::vec3 up(p.spread_x[i], 1.0f, p.spread_z[i]);
                q += h * air_velocity(d, winds_, q, ts) + rise_distance(d, age, h) * up;
                age += h;
            }
            store_motion(p, i, q, (q - start) * inv_dt);
            p.age[i] = age;
            update_look(p, i, growth);
        }
    });
}

// Drops puffs past their life, keeping the others in order.
void SmokeSystem::retire()
{
    SmokeParticles& p = particles_;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < p.count(); ++i) {
        if (!(p.age[i] < p.lifetime[i])) continue;
        if (kept != i) {
            for (auto* column : p.columns()) (*column)[kept] = (*column)[i];
            p.id[kept] = p.id[i];
        }
        ++kept;
    }
    p.resize(kept);
}

// The same number of puffs leaves every source this frame (rate x frame,
// the fraction carried over), each from its own random numbers keyed by
// (seed, frame, spline id, index).
void SmokeSystem::emit(const Scene& scene, int frame, double t, std::span<const Spline> splines, std::size_t attached)
{
    const SmokeSettings& s = scene.smoke;
    const double dt = 1.0 / scene.fps;
    births_owed_ += double(s.rate.at(t)) * dt;
    const double whole = std::floor(births_owed_);
    births_owed_ -= whole;
    const std::uint32_t per_source = static_cast<std::uint32_t>(whole);
    if (per_source == 0) return;

    const Drift d = drift_at(scene, t);
    const float lifetime = s.lifetime.at(t), size = s.size.at(t), density = s.density.at(t);
    const float growth = s.growth.at(t);
    const float ambient = scene.dynamics.ambient_temperature.at(t);
    const float end = static_cast<float>(t + dt);
    SmokeParticles& p = particles_;
    for (std::size_t si = 0; si < splines.size(); ++si) {
        const Spline& spline = splines[si];
        const std::size_t points = spline.points.size();
        if (points < 2) continue;
        const df_u32 key = df_key(scene.seed, DF_STREAM_SMOKE, static_cast<df_u32>(frame), spline.id);
        for (std::uint32_t j = 0; j < per_source; ++j) {
            const df_u32 k = df_mix(key, j);
            // Where the gas has cooled: the top of an attached flame, or
            // anywhere along a plume (linear between its points).
            const float from = si < attached ? 1.0f - kSmokeTipFraction : 0.0f;
            const float u = (from + (1.0f - from) * df_uniform(df_mix(k, 0u))) * float(points - 1);
            const std::size_t a = std::min(static_cast<std::size_t>(u), points - 2);
            const float f = u - float(a);
            const glm::vec3 at =
                spline.points[a].position + f * (spline.points[a + 1].position - spline.points[a].position);
            float g[3], spread[3];
            df_gaussian3(df_mix(k, 1u), &g[0], &g[1], &g[2]);
            df_gaussian3(df_mix(k, 2u), &spread[0], &spread[1], &spread[2]);
            // Born at a random moment of the frame and moved on since, so
            // puffs do not leave in waves, one per frame.
            const float age = df_uniform(df_mix(k, 3u)) * static_cast<float>(dt);
            const std::size_t i = p.count();
            p.resize(i + 1);
            p.spread_x[i] = kSmokeSpread * spread[0];
            p.spread_z[i] = kSmokeSpread * spread[1];
            const glm::vec3 born = at + (0.25f * size) * glm::vec3(g[0], g[1], g[2]);
            const glm::vec3 up(p.spread_x[i], 1.0f, p.spread_z[i]);
            const glm::vec3 v = air_velocity(d, winds_, born, end - age) + rise_speed(d, 0.0f) * up;
            store_motion(p, i, born + age * v, v);
            p.temperature[i] = ambient;
            p.age[i] = age;
            p.lifetime[i] = lifetime * (0.75f + 0.5f * df_uniform(df_mix(k, 4u)));
            p.size0[i] = size;
            p.density0[i] = density;
            p.id[i] = kSmokeIdBit | born_++;
            update_look(p, i, growth);
        }
    }
}

// winds_ is per-step scratch; the puffs, the birth debt and the serial
// counter are the state.
void SmokeSystem::save_state(StateWriter& out) const
{
    SmokeParticles& p = const_cast<SmokeParticles&>(particles_);  // columns() is not const; only read here
    for (const std::vector<float>* column : p.columns()) out.vector(*column);
    out.vector(p.id);
    out.value(births_owed_);
    out.value(born_);
}

void SmokeSystem::restore_state(StateReader& in)
{
    SmokeParticles p;
    for (std::vector<float>* column : p.columns()) in.vector(*column);
    in.vector(p.id);
    for (const std::vector<float>* column : p.columns())
        if (column->size() != p.id.size()) throw StateError("smoke columns of different lengths");
    births_owed_ = in.value<double>();
    born_ = in.value<std::uint64_t>();
    particles_ = std::move(p);
}

}  // namespace dragonfire::core
