// The benchmark runner: suites register one benchmark per backend at run time,
// named operation/backend/size (e.g. fire/openmp/100000).
#include "bench/bench_common.h"

#include "backends/registry.h"
#include "core/model/arc_table.h"
#include "core/model/catmull_rom.h"
#include "core/model/scene.h"
#include "core/model/spline.h"
#include "kernels/df_rng.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <iostream>
#include <memory>

namespace dragonfire::bench {
using namespace dragonfire::core;

const std::vector<NamedBackend>& backends()
{
    static const std::vector<NamedBackend> list = [] {
        static std::vector<std::unique_ptr<Backend>> owned;
        std::vector<NamedBackend> named;
        const auto add = [&](const std::string& label, const std::string& name, const BackendOptions& options) {
            try {
                owned.push_back(make_backend(name, options));
                named.push_back({label, owned.back().get()});
                std::cerr << "benchmarking " << label << ": " << owned.back()->description() << "\n";
            } catch (const BackendError& e) {
                std::cerr << "skipping " << label << ": " << e.what() << "\n";
            }
        };
        for (const std::string& name : available_backends()) {
            add(name, name, {});
            if (name == "openmp") {
                BackendOptions one;
                one.threads = 1;
                add("openmp-1thread", name, one);
            }
        }
        return named;
    }();
    return list;
}

std::vector<std::string> backend_labels()
{
    std::vector<std::string> labels = available_backends();
    for (const std::string& name : available_backends())
        if (name == "openmp") labels.push_back("openmp-1thread");
    return labels;
}

Backend* find_backend(const std::string& label)
{
    for (const NamedBackend& b : backends())
        if (b.name == label) return b.backend;
    return nullptr;
}

FireWorkload thesis_fire(std::uint32_t candidates_per_segment)
{
    // End points every 0.8 / 15 m up a spline that leans and sways a little,
    // with the default two control points between them; hot at the base,
    // older towards the tip (as the simulation leaves it).
    Spline spline;
    const int points = kThesisSegments * 3 + 1;
    for (int i = 0; i < points; ++i) {
        const float u = float(i) / float(points - 1);
        SplinePoint p;
        p.position = {0.08f * u * u, 0.8f * u, 0.03f * std::sin(3.0f * u)};
        p.temperature = 1500.0f - 900.0f * u;
        p.age = 0.1f + 0.6f * u;
        p.end_point = i % 3 == 0;
        p.id = std::uint32_t(i);
        spline.points.push_back(p);
    }
    const Scene defaults;
    FireWorkload w;
    w.tables.resize(std::size_t(DF_TABLE_SIZE) * DF_TABLE_STRIDE);
    ResampleScratch scratch;
    build_arc_table(spline, defaults.spline.tension.at(0.0), defaults.spline.sampling, scratch, w.tables.data());
    w.profiles = defaults.fire.profile;
    df_fire_spline s{};
    s.key = df_key(defaults.seed, DF_STREAM_FIRE, 100u, 0u);
    s.candidates = candidates_per_segment * kThesisSegments;
    s.table_offset = 0;
    s.profile_offset = 0;
    s.profile_size = std::uint32_t(w.profiles.size());
    s.radius = 0.05f;  // the default emitter radius
    w.splines.push_back(s);
    return w;
}

}  // namespace dragonfire::bench

int main(int argc, char** argv)
{
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    dragonfire::bench::register_fire_benchmarks();
    dragonfire::bench::register_integrate_benchmarks();
    dragonfire::bench::register_splat_benchmarks();
    dragonfire::bench::register_step_benchmarks();
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
