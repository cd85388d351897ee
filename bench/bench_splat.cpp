// Splatting ~1.5 M fire particles into a 1280x720 image. The particles are the
// fire generator's output for the thesis' spline, so their distribution on
// screen is a real flame's.
#include "bench/bench_common.h"

#include "backends/serial/serial_backend.h"
#include "core/render/camera.h"
#include "core/render/image.h"
#include "core/model/scene.h"

namespace dragonfire::bench {
using namespace dragonfire::core;
namespace {

constexpr std::size_t kTargetParticles = 1500000;

FireParticles flame_particles()
{
    // Measure the acceptance rate, then ask for enough candidates.
    const std::unique_ptr<Backend> serial = make_serial_backend();
    FireParticles p;
    serial->generate_fire(thesis_fire(10000).request(), p);
    const double accepted = double(p.size()) / (10000.0 * kThesisSegments);
    const auto per_segment = std::uint32_t(double(kTargetParticles) / accepted / kThesisSegments) + 1;
    serial->generate_fire(thesis_fire(per_segment).request(), p);
    return p;
}

}  // namespace

void register_splat_benchmarks()
{
    // "passes": with render.passes' depth, temperature and motion sums too.
    for (const NamedBackend& b : backends()) {
        for (const bool passes : {false, true}) {
            const std::string name = "splat/" + b.name + "/1280x720" + (passes ? "/passes" : "");
            benchmark::RegisterBenchmark(name.c_str(), [b, passes](benchmark::State& state) {
                static const FireParticles particles = flame_particles();
                Scene scene;
                scene.render.width = 1280;
                scene.render.height = 720;
                const df_render_params params = make_render_params(scene, 0.0);
                Image image;
                image.request.passes = passes;
                image.request.frame_time = 1.0f / 24.0f;
                b.backend->splat(particles, params, image);  // warm: buffers reach their size
                for (auto _ : state) state.SetIterationTime(timed([&] { b.backend->splat(particles, params, image); }));
                // Items: particles. Bytes: each particle read once (5 floats,
                // 20 B) plus the float RGBA image written once (16 B per pixel);
                // accumulator traffic is the backend's own business.
                const std::int64_t pixels = std::int64_t(params.camera.width) * params.camera.height;
                state.SetItemsProcessed(state.iterations() * std::int64_t(particles.size()));
                state.SetBytesProcessed(state.iterations() * (std::int64_t(particles.size()) * 20 + pixels * 16));
                state.counters["particles"] = double(particles.size());
            })->UseManualTime()->Unit(benchmark::kMillisecond);
        }
    }
}

}  // namespace dragonfire::bench
