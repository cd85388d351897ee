// Shared set-up of the benchmark suites: the backends to measure and the
// thesis' workload (one emitter, one spline, 15 segments), built in code.
#pragma once

#include "core/sim/backend.h"
#include "core/model/fire_particles.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace dragonfire::bench {
using namespace dragonfire::core;

// A backend under a benchmark name: every compiled-in backend that starts
// here, plus "openmp-1thread" so the OpenMP scaling can be read off one run.
struct NamedBackend {
    std::string name;
    Backend* backend;
};
const std::vector<NamedBackend>& backends();

// Those names without starting any backend (for registering benchmarks
// before main), and the started backend of one (null: it cannot start here).
std::vector<std::string> backend_labels();
Backend* find_backend(const std::string& label);

// The thesis' extreme case: one gently curved vertical spline of ~0.8 m with
// 15 segments, its arc table built by the core, the default flame profile.
struct FireWorkload {
    std::vector<df_fire_spline> splines;
    std::vector<float> tables;
    std::vector<float> profiles;
    FireRequest request() const { return {splines, tables, profiles}; }
};
constexpr int kThesisSegments = 15;
FireWorkload thesis_fire(std::uint32_t candidates_per_segment);

// Seconds spent in f(). Host backends return when their output is in host
// memory; ClobberMemory keeps the compiler from moving work across the clock.
template <class F>
double timed(F&& f)
{
    const auto start = std::chrono::steady_clock::now();
    f();
    benchmark::ClobberMemory();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void register_fire_benchmarks();
void register_integrate_benchmarks();
void register_splat_benchmarks();
void register_step_benchmarks();

}  // namespace dragonfire::bench
