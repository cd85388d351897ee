// Volume rendering (render.mode "volume", kernels/df_march.h) on every
// backend: the campfire's frame 48 (fire and smoke) from its grid at 1 cm
// voxels, at 640 x 360 and 1280 x 720. Times render_volume: the shading of the
// medium from the grid and the puffs, and the march (not the rasterization,
// bench_volume.cpp's); items are pixels.
#include "bench/bench_common.h"

#include "backends/serial/serial_backend.h"
#include "core/model/scene.h"
#include "core/render/volume_medium.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"
#include "core/sim/volume_render.h"

#include <memory>
#include <stdexcept>
#include <string>

namespace dragonfire::bench {
using namespace dragonfire::core;
namespace {

struct MarchWorkload {
    Scene scene;
    double time = 0.0;
    VolumeGrid grid;
    SmokeParticles smoke;
};

// The campfire's frame 48 at width x height.
const MarchWorkload& campfire(int width, int height)
{
    static MarchWorkload w = [] {
        const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
        if (!parsed.scene) throw std::runtime_error("scenes/campfire.json does not parse");
        MarchWorkload v;
        v.scene = *parsed.scene;
        v.scene.render.mode = RenderMode::volume;
        const std::unique_ptr<Backend> serial = make_serial_backend();
        Simulation sim(v.scene, *serial);
        for (int n = 0; n < 48; ++n) sim.step();
        v.time = sim.time();
        v.grid = sim.volume();
        v.smoke = sim.smoke();
        return v;
    }();
    w.scene.render.width = width;
    w.scene.render.height = height;
    return w;
}

void run(benchmark::State& state, const std::string& label, int width, int height)
{
    const MarchWorkload& w = campfire(width, height);
    Backend* backend = find_backend(label);
    if (backend == nullptr) {
        state.SkipWithError(("backend " + label + " cannot start here").c_str());
        return;
    }
    VolumeMedium medium;
    Image image;
    // warm: buffers reach their size, kernels build
    render_volume(w.scene, w.time, w.grid, w.smoke, *backend, medium, image);
    for (auto _ : state)
        state.SetIterationTime(timed([&] { render_volume(w.scene, w.time, w.grid, w.smoke, *backend, medium, image); }));
    state.SetItemsProcessed(state.iterations() * std::int64_t(image.pixels()));
    state.counters["grid_voxels"] = double(w.grid.voxels());
    state.counters["fire_voxels"] = double(medium.fire_voxels());
    state.counters["soot_voxels"] = double(medium.soot.size());
}

// Registered at start-up by name (no backend is started before main).
const bool registered = [] {
    for (const std::string& label : backend_labels()) {
        for (const auto [width, height] : {std::pair{640, 360}, std::pair{1280, 720}}) {
            benchmark::RegisterBenchmark(
                ("march/" + label + "/" + std::to_string(width) + "x" + std::to_string(height)).c_str(),
                [label, width, height](benchmark::State& s) { run(s, label, width, height); })
                ->UseManualTime()
                ->Unit(benchmark::kMillisecond);
        }
    }
    return true;
}();

}  // namespace
}  // namespace dragonfire::bench
