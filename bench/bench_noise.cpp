// LF02's noise levels (kernels/df_noise.h) on one core, per evaluation:
//   noise/flow                 level 1 at one control point;
//   noise/turbulence/<octaves> level 2 evaluated directly;
//   noise/lattice_build        one spline's level-2 lattice (per node);
//   noise/lattice_lookup       the bilinear lookup each fire particle pays;
//   noise/per_particle         build + lookups for the thesis' extreme case
//                              (one 0.8 m spline, 1.5 M particles), per particle.
// They register themselves (the BENCHMARK macro), beside the backend suites.
#include "kernels/df_noise.h"

#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

namespace {

// The thesis' spline (bench_common.h): 0.8 m long, 5 cm profile radius.
constexpr float kLength = 0.8f;
constexpr float kRadius = 0.05f;
// Eddies from a flame width (10 cm) down to 1 cm: 4 octaves, the proposed defaults.
constexpr df_turbulence_params kTurbulence = {0.01f, 0.1f, 0.01f, 1.0f};
constexpr df_flow_noise_params kFlow = {0.3f, 0.15f, 2.0f, 0.0f};

// Coordinates a flame's particles or control points might have.
struct Samples {
    std::vector<float> s, theta, x, y, z;
    explicit Samples(std::size_t n) : s(n), theta(n), x(n), y(n), z(n)
    {
        for (std::size_t i = 0; i < n; ++i) {
            const df_u32 key = df_key(1, 2, df_u32(i), 0);
            s[i] = kLength * df_uniform(df_mix(key, 0));
            theta[i] = DF_TWO_PI * df_uniform(df_mix(key, 1));
            x[i] = kRadius * (df_uniform(df_mix(key, 2)) - 0.5f);
            y[i] = s[i];
            z[i] = kRadius * (df_uniform(df_mix(key, 3)) - 0.5f);
        }
    }
};

// Builds one spline's lattice at time t, node by node.
struct Lattice {
    float spacing = df_turbulence_spacing(&kTurbulence);
    df_i32 heights = df_turbulence_heights(kLength, spacing);
    df_i32 angles = df_turbulence_angles(kRadius, spacing);
    std::vector<float> nodes = std::vector<float>(df_turbulence_lattice_floats(heights, angles));

    void build(const df_turbulence_params& p, float t)
    {
        for (df_i32 i = 0; i < heights; ++i)
            for (df_i32 j = 0; j <= angles; ++j)
                df_turbulence_node(&p, 7u, kRadius, spacing, angles, i, j, t,
                                   &nodes[3 * (std::size_t(i) * (angles + 1) + j)]);
    }
    void lookup(const Samples& in, std::vector<float>& out) const
    {
        const std::size_t n = in.s.size();
        for (std::size_t i = 0; i < n; ++i)
            df_turbulence_lookup(nodes.data(), heights, angles, spacing, in.s[i], in.theta[i], &out[3 * i]);
    }
};

void BM_FlowNoise(benchmark::State& state)
{
    const Samples in(4096);
    std::vector<float> out(3 * in.x.size());
    float t = 0.0f;
    for (auto _ : state) {
        for (std::size_t i = 0; i < in.x.size(); ++i) df_flow_noise(&kFlow, 3u, in.x[i], in.y[i], in.z[i], t, &out[3 * i]);
        benchmark::DoNotOptimize(out.data());
        t += 1.0f / 72.0f;
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(in.x.size()));
}
BENCHMARK(BM_FlowNoise)->Name("noise/flow");

void BM_TurbulenceDirect(benchmark::State& state)
{
    // range(0) octaves: the scale range is 2^(octaves - 1).
    df_turbulence_params p = kTurbulence;
    p.scale_min = p.scale_max / float(1 << (state.range(0) - 1));
    const Samples in(4096);
    std::vector<float> out(3 * in.s.size());
    float t = 0.0f;
    for (auto _ : state) {
        for (std::size_t i = 0; i < in.s.size(); ++i)
            df_turbulence(&p, 5u, kRadius, in.s[i], in.theta[i], t, &out[3 * i]);
        benchmark::DoNotOptimize(out.data());
        t += 1.0f / 72.0f;
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(in.s.size()));
}
BENCHMARK(BM_TurbulenceDirect)->Name("noise/turbulence")->Arg(1)->Arg(4)->Arg(10);

void BM_LatticeBuild(benchmark::State& state)
{
    Lattice lattice;
    float t = 0.0f;
    for (auto _ : state) {
        lattice.build(kTurbulence, t);
        benchmark::DoNotOptimize(lattice.nodes.data());
        t += 1.0f / 72.0f;
    }
    const std::int64_t nodes = std::int64_t(lattice.heights) * (lattice.angles + 1);
    state.SetItemsProcessed(state.iterations() * nodes);
    state.counters["nodes"] = double(nodes);
}
BENCHMARK(BM_LatticeBuild)->Name("noise/lattice_build")->Unit(benchmark::kMicrosecond);

void BM_LatticeLookup(benchmark::State& state)
{
    Lattice lattice;
    lattice.build(kTurbulence, 0.5f);
    const Samples in(std::size_t(state.range(0)));
    std::vector<float> out(3 * in.s.size());
    for (auto _ : state) {
        lattice.lookup(in, out);
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_LatticeLookup)->Name("noise/lattice_lookup")->Arg(100000)->Arg(1500000)->Unit(benchmark::kMicrosecond);

void BM_PerParticle(benchmark::State& state)
{
    // One frame of the thesis' extreme case: build the spline's lattice, then
    // every particle looks its displacement up.
    Lattice lattice;
    const Samples in(1500000);
    std::vector<float> out(3 * in.s.size());
    float t = 0.0f;
    for (auto _ : state) {
        lattice.build(kTurbulence, t);
        lattice.lookup(in, out);
        benchmark::DoNotOptimize(out.data());
        t += 1.0f / 72.0f;
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(in.s.size()));
}
BENCHMARK(BM_PerParticle)->Name("noise/per_particle")->Unit(benchmark::kMillisecond);

}  // namespace
