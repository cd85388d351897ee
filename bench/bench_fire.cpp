// Fire-particle candidates of the thesis' case: one spline, 15 segments,
// 1,000 / 10,000 / 100,000 candidates per segment.
#include "bench/bench_common.h"

namespace dragonfire::bench {
using namespace dragonfire::core;

void register_fire_benchmarks()
{
    for (const NamedBackend& b : backends()) {
        for (std::uint32_t per_segment : {1000u, 10000u, 100000u}) {
            const std::string name = "fire/" + b.name + "/" + std::to_string(per_segment);
            benchmark::RegisterBenchmark(name.c_str(), [b, per_segment](benchmark::State& state) {
                const FireWorkload work = thesis_fire(per_segment);
                const FireRequest request = work.request();
                FireParticles out;
                b.backend->generate_fire(request, out);  // warm: buffers reach their size
                for (auto _ : state) state.SetIterationTime(timed([&] { b.backend->generate_fire(request, out); }));
                const std::int64_t candidates = std::int64_t(per_segment) * kThesisSegments;
                // Items: candidates tested. Bytes: each accepted particle is
                // written once as 5 floats (20 B); the 12 KB arc table and the
                // profile stay in L1 and are not counted.
                state.SetItemsProcessed(state.iterations() * candidates);
                state.SetBytesProcessed(state.iterations() * std::int64_t(out.size()) * 20);
                state.counters["accepted"] = double(out.size()) / double(candidates);
            })->UseManualTime()->Unit(benchmark::kMicrosecond);
        }
    }
}

}  // namespace dragonfire::bench
