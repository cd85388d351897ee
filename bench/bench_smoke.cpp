// Smoke (core/sim/smoke.cpp, core/render/smoke_composite.cpp), per frame at
// steady state:
//   smoke/step/<backend>/<rate>  advance, retire and emit the puffs of ten
//                                flames (the campfire's), <rate> puffs/s each,
//                                2.5 s lives; the advance runs on the
//                                backend's host threads (for_each_block);
//   smoke/render/<rate>          their optical depth splatted and composited
//                                over a 640 x 480 image, on one core.
// Items are the puffs alive. With smoke off neither runs (Simulation::step).
#include "bench/bench_common.h"

#include "backends/serial/serial_backend.h"
#include "core/render/camera.h"
#include "core/render/smoke_composite.h"
#include "core/sim/smoke.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dragonfire::bench {
using namespace dragonfire::core;
namespace {

// The campfire's smoke and camera, with flow noise on so every term is paid.
Scene smoke_scene(float rate)
{
    Scene s;
    s.smoke.enabled = true;
    s.smoke.rate = AnimatedFloat{rate};
    s.noise.flow.amplitude = AnimatedFloat{0.3f};
    s.render.camera.position = AnimatedVec3{glm::vec3(0.0f, 0.55f, 2.8f)};
    s.render.camera.look_at = AnimatedVec3{glm::vec3(0.0f, 0.5f, 0.0f)};
    return s;
}

// Ten still flames 0.9 m tall on a 15 cm burner, 31 points each.
std::vector<Spline> flames()
{
    std::vector<Spline> splines(10);
    for (std::size_t j = 0; j < splines.size(); ++j) {
        const float phi = 2.39996323f * float(j), rho = 0.12f * std::sqrt((float(j) + 0.5f) / 10.0f);
        splines[j].id = std::uint32_t(j);
        for (int k = 0; k <= 30; ++k) {
            SplinePoint p;
            p.position = {rho * std::cos(phi), 0.03f * float(k), rho * std::sin(phi)};
            p.end_point = k % 4 == 0 || k == 30;
            p.id = std::uint32_t(k);
            splines[j].points.push_back(p);
        }
    }
    return splines;
}

// The system after 4 s of scene time: past the longest life, at steady state.
SmokeSystem warm(const Scene& scene, const std::vector<Spline>& splines, Backend& backend, int& frame)
{
    SmokeSystem smoke;
    for (frame = 0; frame < 96; ++frame) smoke.step(scene, frame, splines, splines.size(), backend);
    return smoke;
}

void step(benchmark::State& state, const std::string& label, float rate)
{
    Backend* backend = find_backend(label);
    if (backend == nullptr) {
        state.SkipWithError(("backend " + label + " cannot start here").c_str());
        return;
    }
    const Scene scene = smoke_scene(rate);
    const std::vector<Spline> splines = flames();
    int frame = 0;
    SmokeSystem smoke = warm(scene, splines, *backend, frame);
    for (auto _ : state) {
        smoke.step(scene, frame++, splines, splines.size(), *backend);
        benchmark::DoNotOptimize(smoke.particles().x.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(smoke.particles().count()));
    state.counters["puffs"] = double(smoke.particles().count());
}

// Registered at start-up by name (no backend is started before main).
const bool registered = [] {
    for (const std::string& label : backend_labels())
        for (const int rate : {60, 600})
            benchmark::RegisterBenchmark(("smoke/step/" + label + "/" + std::to_string(rate)).c_str(),
                                         [label, rate](benchmark::State& s) { step(s, label, float(rate)); })
                ->Unit(benchmark::kMillisecond);
    return true;
}();

void BM_SmokeRender(benchmark::State& state)
{
    const Scene scene = smoke_scene(float(state.range(0)));
    const std::vector<Spline> splines = flames();
    int frame = 0;
    const std::unique_ptr<Backend> serial = make_serial_backend();
    const SmokeSystem smoke = warm(scene, splines, *serial, frame);
    const df_render_params params = make_render_params(scene, frame / scene.fps);
    Image image;
    image.resize(scene.render.width, scene.render.height);
    std::vector<float> depth;
    for (auto _ : state) {
        accumulate_smoke_depth(smoke.particles(), params, depth);
        composite_smoke(depth, scene.smoke.color, image);
        benchmark::DoNotOptimize(image.rgba.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(smoke.particles().count()));
    state.counters["puffs"] = double(smoke.particles().count());
}
BENCHMARK(BM_SmokeRender)->Name("smoke/render")->Arg(60)->Arg(600)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dragonfire::bench
