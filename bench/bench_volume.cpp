// Rasterizing particles into volume grids (docs/volumes.md) on every backend:
// the campfire's frame 24 (fire and smoke) at its 1 cm voxels, and ~1.5 M fire
// particles of the thesis' spline at 1 cm. Times Backend::rasterize alone
// (the lattice, volume_params, is computed once outside the clock); items are
// particles.
#include "bench/bench_common.h"

#include "backends/serial/serial_backend.h"
#include "core/model/scene.h"
#include "core/render/volume_grid.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace dragonfire::bench {
using namespace dragonfire::core;
namespace {

struct VolumeWorkload {
    FireParticles fire;
    SmokeParticles smoke;
    df_volume_params params{};
};

const VolumeWorkload& campfire()
{
    static const VolumeWorkload w = [] {
        VolumeWorkload v;
        const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
        if (!parsed.scene) throw std::runtime_error("scenes/campfire.json does not parse");
        const std::unique_ptr<Backend> serial = make_serial_backend();
        Simulation sim(*parsed.scene, *serial);
        for (int n = 0; n < 24; ++n) sim.step();
        v.fire = sim.fire();
        v.smoke = sim.smoke();
        v.params = volume_params(*parsed.scene, sim.time(), v.fire, v.smoke);
        return v;
    }();
    return w;
}

const VolumeWorkload& many_particles()
{
    static const VolumeWorkload w = [] {
        constexpr double kTarget = 1500000.0;
        VolumeWorkload v;
        const std::unique_ptr<Backend> serial = make_serial_backend();
        serial->generate_fire(thesis_fire(10000).request(), v.fire);
        const double accepted = double(v.fire.size()) / (10000.0 * kThesisSegments);
        serial->generate_fire(thesis_fire(std::uint32_t(kTarget / accepted / kThesisSegments) + 1).request(), v.fire);
        v.params = volume_params(0.01f, 300.0f, 1500.0f, v.fire, v.smoke);
        return v;
    }();
    return w;
}

void run(benchmark::State& state, const std::string& label, const VolumeWorkload& w)
{
    Backend* backend = find_backend(label);
    if (backend == nullptr) {
        state.SkipWithError(("backend " + label + " cannot start here").c_str());
        return;
    }
    VolumeGrid grid;
    backend->rasterize(w.fire, w.smoke, w.params, grid);  // warm: buffers reach their size
    for (auto _ : state) state.SetIterationTime(timed([&] { backend->rasterize(w.fire, w.smoke, w.params, grid); }));
    const std::int64_t particles = std::int64_t(w.fire.size() + w.smoke.count());
    state.SetItemsProcessed(state.iterations() * particles);
    state.counters["particles"] = double(particles);
    state.counters["voxels"] = double(grid.voxels());
}

// Registered at start-up by name (no backend is started before main).
const bool registered = [] {
    for (const std::string& label : backend_labels()) {
        benchmark::RegisterBenchmark(("volume/" + label + "/campfire").c_str(),
                                     [label](benchmark::State& s) { run(s, label, campfire()); })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("volume/" + label + "/1.5M").c_str(),
                                     [label](benchmark::State& s) { run(s, label, many_particles()); })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
    }
    return true;
}();

}  // namespace
}  // namespace dragonfire::bench
