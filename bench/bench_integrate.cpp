// Point integration (eq. 4.1): 100,000 points through the default two
// substeps with four wind fields, one of each type; the thesis' Euler, and
// the McCaffrey buoyancy and RK4 options.
#include "bench/bench_common.h"

#include "core/model/calibration.h"
#include "core/model/scene.h"
#include "core/model/wind.h"

#include <random>

namespace dragonfire::bench {
using namespace dragonfire::core;
namespace {

constexpr std::size_t kPoints = 100000;

struct Points {
    std::vector<float> x, y, z, temperature, age, vx, vy, vz;
    std::vector<std::uint32_t> spline_id, point_id;
};

// Spline points of a burning flame: within 0.1 m of its axis, 0-0.8 m high,
// hot and young at the base.
Points flame_points()
{
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> across(-0.1f, 0.1f), up(0.0f, 0.8f), vel(-0.05f, 0.05f);
    Points p;
    for (std::size_t i = 0; i < kPoints; ++i) {
        const float h = up(rng);
        p.x.push_back(across(rng));
        p.y.push_back(h);
        p.z.push_back(across(rng));
        p.temperature.push_back(1500.0f - 1000.0f * h);
        p.age.push_back(0.1f + h);
        p.vx.push_back(vel(rng));
        p.vy.push_back(vel(rng));
        p.vz.push_back(vel(rng));
        p.spline_id.push_back(std::uint32_t(i / 50));
        p.point_id.push_back(std::uint32_t(i % 50));
    }
    return p;
}

std::vector<df_wind> four_winds()
{
    std::vector<df_wind> winds;
    const WindType types[] = {WindType::uniform, WindType::source, WindType::sink, WindType::vortex};
    const float strengths[] = {0.3f, 0.05f, 0.08f, 0.4f};
    for (int k = 0; k < 4; ++k) {
        WindSettings w;
        w.type = types[k];
        w.strength = strengths[k];
        w.origin = glm::vec3(0.02f * float(k), 0.0f, -0.01f * float(k));
        winds.push_back(make_wind(w, 0.0));
    }
    return winds;
}

df_integrate_params scene_params(const Scene& s, int wind_count)
{
    const DynamicsSettings& d = s.dynamics;
    df_integrate_params p{};
    p.substeps = s.substeps;
    p.dt = float(1.0 / (s.fps * s.substeps));
    p.wind_weight = d.wind_weight.at(0.0);
    p.diffusion_weight = d.diffusion_weight.at(0.0);
    p.source_weight = d.source_weight.at(0.0);
    p.buoyancy_weight = d.buoyancy_weight.at(0.0);
    p.thermal_expansion = d.thermal_expansion.at(0.0);
    p.gravity = d.gravity.at(0.0);
    p.ambient_temperature = d.ambient_temperature.at(0.0);
    p.diffusion = d.diffusion.at(0.0);
    p.cooling = d.cooling.at(0.0);
    p.aging = d.aging.at(0.0);
    p.start_age = d.start_age.at(0.0);
    const PlumeRise rise = scene_plume(s, 0.0);
    p.plume_acceleration = rise.acceleration;
    p.plume_speed = rise.speed;
    p.plume_height = rise.plume_height;
    p.seed = s.seed;
    p.step = 10;
    p.wind_count = wind_count;
    return p;
}

}  // namespace

// The thesis' Euler + t^2 buoyancy (the default), and the options: McCaffrey's
// rise, RK4 (four wind samples per substep, so about 4x the work), and LF02's
// level-1 flow noise (noise.flow at its defaults) with Euler.
struct Variant {
    const char* name;
    df_i32 buoyancy_form;
    df_i32 integrator;
    float flow_amplitude;
};
constexpr Variant kVariants[] = {{"integrate", DF_BUOYANCY_THESIS, DF_INTEGRATOR_EULER, 0.0f},
                                 {"integrate-mccaffrey", DF_BUOYANCY_MCCAFFREY, DF_INTEGRATOR_EULER, 0.0f},
                                 {"integrate-rk4", DF_BUOYANCY_THESIS, DF_INTEGRATOR_RK4, 0.0f},
                                 {"integrate-flow", DF_BUOYANCY_THESIS, DF_INTEGRATOR_EULER, 0.3f}};

void register_integrate_benchmarks()
{
    for (const Variant& v : kVariants) {
        for (const NamedBackend& b : backends()) {
            const std::string name = std::string(v.name) + "/" + b.name + "/" + std::to_string(kPoints);
            benchmark::RegisterBenchmark(name.c_str(), [b, v](benchmark::State& state) {
                const Points start = flame_points();
                const std::vector<df_wind> winds = four_winds();
                df_integrate_params params = scene_params(Scene{}, int(winds.size()));
                params.buoyancy_form = v.buoyancy_form;
                params.integrator = v.integrator;
                const FlowNoiseSettings flow;
                params.time = 2.5f;
                params.flow_amplitude = v.flow_amplitude;
                params.flow_scale = flow.scale.at(0.0);
                params.flow_speed = flow.speed.at(0.0);
                Points p = start;
                const PointArrays view{p.x.data(),  p.y.data(),  p.z.data(),         p.temperature.data(),
                                       p.age.data(), p.vx.data(), p.vy.data(),        p.vz.data(),
                                       p.spline_id.data(),       p.point_id.data(), kPoints};
                for (auto _ : state) {
                    // Every iteration starts from the same state (outside the clock).
                    p.x = start.x, p.y = start.y, p.z = start.z, p.temperature = start.temperature, p.age = start.age;
                    state.SetIterationTime(timed([&] { b.backend->integrate(view, params, winds); }));
                }
                // Items: points. Bytes: position, temperature and age read and
                // written (5 x 4 B x 2) plus velocity and ids read (5 x 4 B) = 60 B.
                state.SetItemsProcessed(state.iterations() * std::int64_t(kPoints));
                state.SetBytesProcessed(state.iterations() * std::int64_t(kPoints) * 60);
            })->UseManualTime()->Unit(benchmark::kMicrosecond);
        }
    }
}

}  // namespace dragonfire::bench
