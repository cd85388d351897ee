// The whole simulation step (no rendering, no files) of the thesis' case: one
// emitter, one spline, ~15 segments alive, 100,000 candidates per segment;
// coherent fire particles (the default), the thesis' redrawn ones, and coherent
// ones with both of LF02's noise levels on (issue 8: >= 100 steps/s on OpenMP).
#include "bench/bench_common.h"

#include "core/model/scene.h"
#include "core/sim/simulation.h"

#include <map>
#include <string>

namespace dragonfire::bench {
using namespace dragonfire::core;
namespace {

enum class Variant { coherent, redraw, noise };

Scene thesis_scene(Variant variant)
{
    Scene s;
    s.fire.sampling = variant == Variant::redraw ? FireSampling::redraw : FireSampling::coherent;
    if (variant == Variant::noise) {
        s.noise.flow.amplitude = 0.3f;        // the values docs/model.md recommends
        s.noise.turbulence.amplitude = 0.01f;
    }
    s.fps = 24.0;
    s.substeps = 2;
    s.fire.particles_per_segment = 100000;
    // A segment is born every frame and its points die at max_age, so
    // (max_age - start_age) * fps = 15 frames keeps 15 segments alive; no
    // separation, so the count stays there.
    s.dynamics.start_age = 0.1f;
    s.dynamics.max_age = 0.1f + 15.0f / 24.0f;
    s.separation.enabled = false;
    EmitterSettings e;
    e.name = "thesis";
    e.radius = 0.05f;
    e.splines = 1;
    s.emitters.push_back(e);
    WindSettings breeze;
    breeze.type = WindType::uniform;
    breeze.strength = 0.15f;
    breeze.direction = glm::vec3(1.0f, 0.0f, 0.0f);
    s.wind.push_back(breeze);
    return s;
}

}  // namespace

void register_step_benchmarks()
{
    for (const NamedBackend& b : backends()) {
        for (Variant variant : {Variant::coherent, Variant::redraw, Variant::noise}) {
            const std::string name = "step/" + b.name +
                                     (variant == Variant::coherent ? "/thesis"
                                      : variant == Variant::redraw ? "/thesis_redraw"
                                                                   : "/thesis_noise");
            benchmark::RegisterBenchmark(name.c_str(), [b, variant](benchmark::State& state) {
                Simulation sim(thesis_scene(variant), *b.backend);
                for (int i = 0; i < 40; ++i) sim.step();  // grow to the steady 15 segments
                std::int64_t particles = 0, segments = 0;
                std::map<std::string, double> phase_ms;  // where a step's time goes
                for (auto _ : state) {
                    state.SetIterationTime(timed([&] { sim.step(); }));
                    particles += std::int64_t(sim.stats().fire_particles);
                    segments += sim.stats().segments;
                    for (const auto& [phase, ms] : sim.stats().timings_ms) phase_ms[phase] += ms;
                }
                for (const auto& [phase, ms] : phase_ms)
                    state.counters["ms_" + phase] = ms / double(state.iterations());
                // Items: steps. Bytes: the fire particles written (40 B each:
                // eight floats and the 64-bit id), the bulk of a step's output;
                // spline points are a few hundred.
                state.SetItemsProcessed(state.iterations());
                state.SetBytesProcessed(particles * 40);
                state.counters["segments"] = double(segments) / double(state.iterations());
                state.counters["fire_particles"] = double(particles) / double(state.iterations());
            })->UseManualTime()->Unit(benchmark::kMillisecond);
        }
    }
}

}  // namespace dragonfire::bench
