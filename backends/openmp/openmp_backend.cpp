#include "backends/openmp/openmp_backend.h"

#include "backends/openmp/fire_chunks.h"

#include "backends/march_rows.h"
#include "backends/splat_accumulate.h"
#include "backends/volume_accumulate.h"

#include "kernels/df_integrate.h"
#include "kernels/df_splat.h"
#include "kernels/df_volume.h"

#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include <sched.h>

namespace dragonfire::core {
namespace {

// Work below these sizes runs on the calling thread: waking a team costs a few
// microseconds, more than the work itself.
constexpr std::size_t kParallelPoints = 4096;
constexpr std::size_t kParallelCandidates = 16384;
constexpr std::size_t kParallelSplats = 4096;
constexpr std::size_t kParallelVolume = 4096;  // particles

// Per-thread splat accumulators together may take this much; larger images
// use fewer threads rather than exhaust memory (a 4K image needs 133 MB each).
constexpr std::size_t kSplatAccumulatorBudget = std::size_t(512) << 20;

// Elements per `omp simd` block: small enough that a block's arrays stay in L1.
constexpr int kBlock = 256;

// Work is handed out dynamically in chunks of this many elements, so a thread
// that the OS deschedules on a shared machine holds up one chunk, not a fixed
// share of the whole loop.
constexpr int kPointBlocksPerChunk = 4;              // 1,024 points
constexpr std::size_t kSplatChunk = 4096;            // particles

// Pixels per merge chunk of the splat (16 KB of counts per accumulator).
constexpr std::size_t kMergeChunk = 1024;

// Grows a scratch vector geometrically, so steady state never reallocates.
template <class T>
void grow(std::vector<T>& v, std::size_t n)
{
    if (v.size() >= n) return;
    if (v.capacity() < n) v.reserve(std::max(n, 2 * v.capacity()));
    v.resize(n);
}

// Integration ------------------------------------------------------------------

// Adds one wind field's displacement of every point of a block. The field is
// copied with its type as a constant, so each case compiles to a loop with only
// that field's arithmetic (df_wind_displacement evaluates every type and
// selects; a constant type lets GCC drop the others).
template <df_i32 kType>
__attribute__((always_inline)) inline void add_wind(const df_wind& field, int n, const float* x, const float* y,
                                                    const float* z, float dt, float* wx, float* wy, float* wz)
{
    df_wind w = field;
    w.type = kType;
#pragma omp simd
    for (int i = 0; i < n; ++i) {
        float dx, dy, dz;
        df_wind_displacement(&w, x[i], y[i], z[i], dt, &dx, &dy, &dz);
        wx[i] += dx;
        wy[i] += dy;
        wz[i] += dz;
    }
}

// The non-wind terms of one Euler substep over a block, kForm the buoyancy form.
template <df_i32 kForm>
__attribute__((always_inline)) inline void integrate_terms(int n, float* x, float* y, float* z, float* T, float* a,
                                                           const float* wx, const float* wy, const float* wz,
                                                           const float* vx, const float* vy, const float* vz,
                                                           const float* nx, const float* ny, const float* nz,
                                                           const df_u32* key, df_u32 substep,
                                                           const df_integrate_params& params)
{
    df_integrate_params P = params;
    P.buoyancy_form = kForm;
#pragma omp simd
    for (int i = 0; i < n; ++i)
        df_integrate_terms(&x[i], &y[i], &z[i], &T[i], &a[i], wx[i], wy[i], wz[i], vx[i], vy[i], vz[i], nx[i], ny[i],
                           nz[i], key[i], substep, &P);
}

// LF02's flow-noise velocity of every point of a block at the substep's start,
// in a loop of its own (as add_wind) so each loop stays vectorized.
__attribute__((always_inline)) inline void flow_velocities(int n, const float* x, const float* y, const float* z,
                                                           df_u32 substep, const df_integrate_params& P, float* nx,
                                                           float* ny, float* nz)
{
    // The uniform parts hoisted: a load from P inside the loop blocks vectorizing.
    const float ts = df_substep_time(&P, substep);
    const df_flow_noise_params fp = df_flow_params(&P);
    const df_u32 key = df_flow_key(&P);
#pragma omp simd
    for (int i = 0; i < n; ++i) {
        float v[3];
        df_flow_noise(&fp, key, x[i], y[i], z[i], ts, v);
        nx[i] = v[0];
        ny[i] = v[1];
        nz[i] = v[2];
    }
}

// Every substep of one block of at most kBlock points, in place. Flattened:
// the shared bodies are only `static inline` on the host, and a body GCC
// declines to inline cannot be vectorized.
__attribute__((flatten)) void integrate_block(const PointArrays& p, std::size_t first, int n, const df_integrate_params& P,
                     const df_wind* winds)
{
    float* x = p.x + first;
    float* y = p.y + first;
    float* z = p.z + first;
    float* T = p.temperature + first;
    float* a = p.age + first;
    const float* vx = p.vx + first;
    const float* vy = p.vy + first;
    const float* vz = p.vz + first;
    const std::uint32_t* sid = p.spline_id + first;
    const std::uint32_t* pid = p.point_id + first;

    alignas(64) df_u32 key[kBlock];
    alignas(64) float wx[kBlock], wy[kBlock], wz[kBlock];
    alignas(64) float nx[kBlock], ny[kBlock], nz[kBlock];  // flow noise, m/s
    const df_u32 seed = P.seed;
    const bool flow = df_flow_on(&P);
#pragma omp simd
    for (int i = 0; i < n; ++i) {
        key[i] = df_key(seed, DF_STREAM_DIFFUSION, sid[i], pid[i]);
        nx[i] = ny[i] = nz[i] = 0.0f;
    }

    const float dt = P.dt;
    for (df_i32 s = 0; s < P.substeps; ++s) {
#pragma omp simd
        for (int i = 0; i < n; ++i) wx[i] = wy[i] = wz[i] = 0.0f;
        for (df_i32 k = 0; k < P.wind_count; ++k) {
            switch (winds[k].type) {
            case DF_WIND_UNIFORM: add_wind<DF_WIND_UNIFORM>(winds[k], n, x, y, z, dt, wx, wy, wz); break;
            case DF_WIND_SOURCE: add_wind<DF_WIND_SOURCE>(winds[k], n, x, y, z, dt, wx, wy, wz); break;
            case DF_WIND_SINK: add_wind<DF_WIND_SINK>(winds[k], n, x, y, z, dt, wx, wy, wz); break;
            default: add_wind<DF_WIND_VORTEX>(winds[k], n, x, y, z, dt, wx, wy, wz); break;
            }
        }
        const df_u32 substep = static_cast<df_u32>(s);
        if (flow) flow_velocities(n, x, y, z, substep, P, nx, ny, nz);
        // The buoyancy form as a constant, so each loop carries only its own
        // lift arithmetic (as add_wind does with the field type).
        if (P.buoyancy_form == DF_BUOYANCY_MCCAFFREY)
            integrate_terms<DF_BUOYANCY_MCCAFFREY>(n, x, y, z, T, a, wx, wy, wz, vx, vy, vz, nx, ny, nz, key, substep,
                                                   P);
        else
            integrate_terms<DF_BUOYANCY_THESIS>(n, x, y, z, T, a, wx, wy, wz, vx, vy, vz, nx, ny, nz, key, substep, P);
    }
}

// Runge-Kutta substeps of one block: every stage samples every wind field, so
// the whole substep runs per point (df_integrate_substep), the form and
// integrator as constants.
template <df_i32 kForm, df_i32 kIntegrator>
__attribute__((flatten)) void integrate_block_rk(const PointArrays& p, std::size_t first, int n,
                                                 const df_integrate_params& params, const df_wind* winds)
{
    df_integrate_params P = params;
    P.buoyancy_form = kForm;
    P.integrator = kIntegrator;
    const df_u32 seed = P.seed;
    for (df_i32 s = 0; s < P.substeps; ++s) {
#pragma omp simd
        for (int j = 0; j < n; ++j) {
            const std::size_t i = first + static_cast<std::size_t>(j);
            const df_u32 key = df_key(seed, DF_STREAM_DIFFUSION, p.spline_id[i], p.point_id[i]);
            df_integrate_substep(&p.x[i], &p.y[i], &p.z[i], &p.temperature[i], &p.age[i], p.vx[i], p.vy[i], p.vz[i],
                                 key, static_cast<df_u32>(s), &P, winds);
        }
    }
}

void integrate_block_any(const PointArrays& p, std::size_t first, int n, const df_integrate_params& P,
                         const df_wind* winds)
{
    const bool mccaffrey = P.buoyancy_form == DF_BUOYANCY_MCCAFFREY;
    if (P.integrator == DF_INTEGRATOR_RK2) {
        if (mccaffrey) integrate_block_rk<DF_BUOYANCY_MCCAFFREY, DF_INTEGRATOR_RK2>(p, first, n, P, winds);
        else integrate_block_rk<DF_BUOYANCY_THESIS, DF_INTEGRATOR_RK2>(p, first, n, P, winds);
    } else if (P.integrator == DF_INTEGRATOR_RK4) {
        if (mccaffrey) integrate_block_rk<DF_BUOYANCY_MCCAFFREY, DF_INTEGRATOR_RK4>(p, first, n, P, winds);
        else integrate_block_rk<DF_BUOYANCY_THESIS, DF_INTEGRATOR_RK4>(p, first, n, P, winds);
    } else {
        integrate_block(p, first, n, P, winds);
    }
}

// Fire particles -----------------------------------------------------------------

// Splatting -----------------------------------------------------------------------

// Splats particles [first, last) into one accumulator; kMoving: streaked
// along their velocity over the shutter (motion blur), which needs the
// velocity columns. Flattened, so the shared prepare and weight bodies are
// always inlined.
template <bool kMoving>
__attribute__((flatten)) void splat_range(const FireParticles& p, std::size_t first, std::size_t last,
                                          const df_render_params& P, df_u32* acc, df_i32 width)
{
    const float* x = p.x.data();
    const float* y = p.y.data();
    const float* z = p.z.data();
    const float* T = p.temperature.data();
    const float* a = p.age.data();
    if constexpr (!kMoving) {
        // Still discs: prepared a block at a time in a loop the compiler
        // vectorizes across particles, then added one by one.
        constexpr std::size_t kBlock = 64;
        df_splat_particle prepared[kBlock];
        df_i32 visible[kBlock];
        for (std::size_t b = first; b < last; b += kBlock) {
            const std::size_t count = std::min(kBlock, last - b);
#pragma omp simd
            for (std::size_t k = 0; k < count; ++k)
                visible[k] = df_splat_prepare(x[b + k], y[b + k], z[b + k], T[b + k], a[b + k], &P, &prepared[k]);
            for (std::size_t k = 0; k < count; ++k)
                if (visible[k]) splat_accumulate(prepared[k], acc, width);
        }
        return;
    }
    for (std::size_t i = first; i < last; ++i) {
        df_splat_particle sp;
        if (df_splat_prepare_moving(x[i], y[i], z[i], T[i], a[i], p.vx[i], p.vy[i], p.vz[i], &P, &sp))
            splat_accumulate(sp, acc, width);
    }
}

// The same with the pass sums (render.passes); a separate loop, so the plain
// splat above keeps its speed.
__attribute__((flatten)) void splat_range_passes(const FireParticles& p, std::size_t first, std::size_t last,
                                                 const df_render_params& P, float frame_time, df_u32* acc,
                                                 df_splat_u64* pass_acc, df_i32 width)
{
    const std::size_t n = p.x.size();
    const float* vx = velocity_column(p.vx, n);
    const float* vy = velocity_column(p.vy, n);
    const float* vz = velocity_column(p.vz, n);
    const bool moving = vx && vy && vz;
    for (std::size_t i = first; i < last; ++i) {
        const float v[3] = {moving ? vx[i] : 0.0f, moving ? vy[i] : 0.0f, moving ? vz[i] : 0.0f};
        df_splat_particle sp;
        if (!df_splat_prepare_moving(p.x[i], p.y[i], p.z[i], p.temperature[i], p.age[i], v[0], v[1], v[2], &P, &sp))
            continue;
        df_splat_pass q;
        df_splat_prepare_pass(p.x[i], p.y[i], p.z[i], p.temperature[i], v[0], v[1], v[2], frame_time, &P, &q);
        splat_accumulate_passes(sp, q, acc, pass_acc, width);
    }
}

// One thread's fixed-point RGBA (and pass) sums; all zero between calls (the
// merge clears what it reads), so no pass is spent clearing.
struct alignas(64) SplatAccumulator {
    std::vector<df_u32> counts;
    std::vector<df_splat_u64> pass_counts;  // DF_PASS_CHANNELS per pixel, only with passes
};

// Backend ---------------------------------------------------------------------------

class OpenMPBackend final : public Backend {
public:
    explicit OpenMPBackend(int threads) : threads_(threads) {}

    std::string name() const override { return "openmp"; }
    std::string description() const override
    {
        return "OpenMP, " + std::to_string(threads_) + (threads_ == 1 ? " thread" : " threads") + " (of " +
               std::to_string(omp_get_num_procs()) + " hardware threads)";
    }

    void for_each_block(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body) override
    {
        constexpr std::size_t kItems = kHostBlockItems;
        const std::ptrdiff_t blocks = static_cast<std::ptrdiff_t>((n + kItems - 1) / kItems);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (blocks > 1)
        for (std::ptrdiff_t b = 0; b < blocks; ++b) {
            const std::size_t first = static_cast<std::size_t>(b) * kItems;
            body(first, std::min(n, first + kItems));
        }
    }

    // Ray march: rows in blocks of four, handed to whichever thread is free
    // (rays through the fire cost far more than rays past it).
    void march(const VolumeMedium& medium, const df_render_params& params, Image& image) override
    {
        begin_march_image(params, medium.params, image);
        constexpr int kRows = 4;
        const int blocks = (image.height + kRows - 1) / kRows;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (blocks > 1)
        for (int b = 0; b < blocks; ++b) march_rows(medium, params, image, b * kRows, std::min(image.height, (b + 1) * kRows));
    }

    void integrate(const PointArrays& p, const df_integrate_params& params, std::span<const df_wind> winds) override
    {
        if (params.wind_count < 0 || static_cast<std::size_t>(params.wind_count) > winds.size())
            throw BackendError("openmp integrate: params.wind_count is " + std::to_string(params.wind_count) +
                               " but " + std::to_string(winds.size()) + " wind fields were given");
        const df_integrate_params P = params;
        const df_wind* w = winds.data();
        const std::size_t blocks = (p.count + kBlock - 1) / kBlock;
        const std::ptrdiff_t nb = static_cast<std::ptrdiff_t>(blocks);
#pragma omp parallel for schedule(dynamic, kPointBlocksPerChunk) num_threads(threads_) if (p.count >= kParallelPoints)
        for (std::ptrdiff_t b = 0; b < nb; ++b) {
            const std::size_t first = static_cast<std::size_t>(b) * kBlock;
            const int n = static_cast<int>(std::min<std::size_t>(kBlock, p.count - first));
            integrate_block_any(p, first, n, P, w);
        }
    }

    void generate_fire(const FireRequest& request, FireParticles& out) override
    {
        check_fire_request(request);
        chunks_.clear();  // keeps its capacity
        std::size_t total = 0;
        for (std::size_t s = 0; s < request.splines.size(); ++s) {
            const std::uint32_t n = request.splines[s].candidates;
            for (std::uint32_t first = 0; first < n;) {
                const std::uint32_t count = std::min(kFireChunk, n - first);
                chunks_.push_back({static_cast<std::uint32_t>(s), first, count, total, 0, 0});
                first += count;
                total += count;
            }
        }

        grow(accepted_, total);
        std::uint8_t* flags = accepted_.data();
        const float* tables = request.tables.data();
        const std::size_t table_floats = request.tables.size();
        const float* profiles = request.profiles.data();
        const df_fire_spline* splines = request.splines.data();
        FireChunk* chunks = chunks_.data();
        const std::ptrdiff_t nc = static_cast<std::ptrdiff_t>(chunks_.size());
        std::size_t accepted = 0;
        // No exception may leave an OpenMP region (it would end the process):
        // a failure to size `out` is caught in the single, every thread skips
        // the second pass, and it is rethrown once the team has joined.
        std::exception_ptr failure;
#pragma omp parallel num_threads(threads_) if (total >= kParallelCandidates)
        {
#pragma omp for schedule(dynamic, 1)
            for (std::ptrdiff_t c = 0; c < nc; ++c)
                chunks[c].accepted =
                    fire_chunk(tables, table_floats, profiles, splines[chunks[c].spline], chunks[c], flags, false, out);
            // implicit barrier: every count is known
#pragma omp single
            {
                for (std::ptrdiff_t c = 0; c < nc; ++c) {
                    chunks[c].offset = accepted;
                    accepted += chunks[c].accepted;
                }
                try {
                    out.resize(accepted);
                } catch (...) {
                    failure = std::current_exception();
                }
            }  // implicit barrier: out is sized (or failure set) before anyone writes
            if (!failure) {  // the same for every thread, so all or none reach the loop
#pragma omp for schedule(dynamic, 1) nowait
                for (std::ptrdiff_t c = 0; c < nc; ++c)
                    fire_chunk(tables, table_floats, profiles, splines[chunks[c].spline], chunks[c], flags, true, out);
            }
        }
        if (failure) std::rethrow_exception(failure);
    }

    void splat(const FireParticles& particles, const df_render_params& params, Image& image) override
    {
        const df_render_params P = params;
        const int width = std::max(0, P.camera.width), height = std::max(0, P.camera.height);
        const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
        // Every pixel is written by the merge below, so a same-sized image
        // needs no clearing pass first.
        if (image.width != width || image.height != height || image.rgba.size() != pixels * 4)
            image.resize(width, height);
        const bool passes = image.request.passes;
        const float frame_time = image.request.frame_time;
        if (passes)
            allocate_splat_passes(image);
        else
            image.clear_passes();
        const std::size_t n = std::min({particles.x.size(), particles.y.size(), particles.z.size(),
                                        particles.temperature.size(), particles.age.size()});
        const bool streaked = P.shutter_close > P.shutter_open && velocity_column(particles.vx, n) &&
                              velocity_column(particles.vy, n) && velocity_column(particles.vz, n);
        const std::size_t buffer_bytes = std::max<std::size_t>(
            1, pixels * (4 * sizeof(df_u32) + (passes ? DF_PASS_CHANNELS * sizeof(df_splat_u64) : 0)));
        const int team = n < kParallelSplats
                             ? 1
                             : static_cast<int>(std::clamp<std::size_t>(kSplatAccumulatorBudget / buffer_bytes, 1,
                                                                        static_cast<std::size_t>(threads_)));
        if (accumulators_.size() < static_cast<std::size_t>(team)) accumulators_.resize(static_cast<std::size_t>(team));
        for (int i = 0; i < team; ++i) {
            grow(accumulators_[static_cast<std::size_t>(i)].counts, pixels * 4);
            if (passes) grow(accumulators_[static_cast<std::size_t>(i)].pass_counts, pixels * DF_PASS_CHANNELS);
        }

        float* rgba = image.rgba.data();
        SplatAccumulator* accs = accumulators_.data();
        const std::ptrdiff_t particle_chunks = static_cast<std::ptrdiff_t>((n + kSplatChunk - 1) / kSplatChunk);
        const std::ptrdiff_t pixel_chunks = static_cast<std::ptrdiff_t>((pixels + kMergeChunk - 1) / kMergeChunk);
#pragma omp parallel num_threads(team) if (team > 1)
        {
            const int nt = omp_get_num_threads();
            df_u32* acc = accs[omp_get_thread_num()].counts.data();
            df_splat_u64* pass_acc = passes ? accs[omp_get_thread_num()].pass_counts.data() : nullptr;
            // Integer sums do not depend on which thread added what, so
            // particles can go to whichever thread is free.
#pragma omp for schedule(dynamic, 1)
            for (std::ptrdiff_t c = 0; c < particle_chunks; ++c) {
                const std::size_t first = static_cast<std::size_t>(c) * kSplatChunk;
                const std::size_t last = std::min(n, first + kSplatChunk);
                if (passes)
                    splat_range_passes(particles, first, last, P, frame_time, acc, pass_acc, width);
                else if (streaked)
                    splat_range<true>(particles, first, last, P, acc, width);
                else
                    splat_range<false>(particles, first, last, P, acc, width);
            }  // implicit barrier: every particle is in some accumulator
            // Merge chunk by chunk (each stays in L1): add every accumulator
            // into the first, clearing what was read, then the tone curve.
            df_u32* total = accs[0].counts.data();
#pragma omp for schedule(dynamic, 8) nowait
            for (std::ptrdiff_t c = 0; c < pixel_chunks; ++c) {
                const std::size_t c0 = static_cast<std::size_t>(c) * kMergeChunk;
                const std::size_t c1 = std::min(pixels, c0 + kMergeChunk);
                df_u32* sum = total + c0 * 4;
                const std::ptrdiff_t len = static_cast<std::ptrdiff_t>((c1 - c0) * 4);
                for (int k = 1; k < nt; ++k) {
                    df_u32* other = accs[k].counts.data() + c0 * 4;
#pragma omp simd
                    for (std::ptrdiff_t j = 0; j < len; ++j) {
                        sum[j] += other[j];
                        other[j] = 0u;
                    }
                }
                float* out = rgba + c0 * 4;
                const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(c1 - c0);
#pragma omp simd
                for (std::ptrdiff_t i = 0; i < count; ++i)
                    df_splat_finish(sum[4 * i], sum[4 * i + 1], sum[4 * i + 2], sum[4 * i + 3], &P, out + 4 * i);
                if (passes) merge_and_finish_passes(accs, nt, total, c0, c1, image);
                std::fill(sum, sum + len, 0u);
            }
        }
    }

    // Rasterization: the grid is cut into slabs of layers (along y or z,
    // whichever has more) with about equal particle counts, a few per thread;
    // whichever thread is free zeroes, fills and finishes a whole slab,
    // adding the corners in its layers of every particle that reaches them.
    // A particle straddling two slabs is deposited by each into its own
    // layers, so no voxel has two writers, and integer sums make the result
    // independent of who did what.
    void rasterize(const FireParticles& fire, const SmokeParticles& smoke, const df_volume_params& params,
                   VolumeGrid& grid) override
    {
        const df_volume_params P = params;
        grid.reshape(P);
        const std::size_t voxels = grid.voxels();
        const std::size_t n = std::min({fire.x.size(), fire.y.size(), fire.z.size(), fire.temperature.size(),
                                        fire.vx.size(), fire.vy.size(), fire.vz.size()});
        const std::size_t m = std::min({smoke.x.size(), smoke.y.size(), smoke.z.size(), smoke.density.size()});
        if (voxels == 0) return;
        if (threads_ > 1 && n + m >= kParallelVolume && voxels * kParticlesPerPrivateVoxel <= n + m &&
            voxels * DF_VOLUME_SUMS * sizeof(df_i64) * std::size_t(threads_) <= kSplatAccumulatorBudget) {
            rasterize_into_copies(fire, smoke, n, m, P, grid);
            return;
        }
        const int axis = P.ny >= P.nz ? 1 : 2;
        const df_i32 layers = axis == 1 ? P.ny : P.nz;
        const int team = n + m < kParallelVolume ? 1 : std::clamp(threads_, 1, layers);
        const int slabs = team == 1 ? 1 : std::min(layers, team * kSlabsPerThread);
        grow(volume_sums_, voxels * DF_VOLUME_SUMS);
        grow(volume_layer_, n + m);
        grow(volume_histogram_, std::size_t(team) * std::size_t(layers));

        df_i64* sums = volume_sums_.data();
        df_i32* layer = volume_layer_.data();
        std::uint32_t* histogram = volume_histogram_.data();
        const std::ptrdiff_t total = static_cast<std::ptrdiff_t>(n + m);
#pragma omp parallel num_threads(team) if (team > 1)
        {
            std::uint32_t* mine = histogram + std::size_t(omp_get_thread_num()) * std::size_t(layers);
            std::fill(mine, mine + layers, 0u);
#pragma omp for schedule(static)
            for (std::ptrdiff_t i = 0; i < total; ++i) {
                const std::size_t u = std::size_t(i);
                layer[i] = axis == 1 ? df_volume_base_j(u < n ? fire.y[u] : smoke.y[u - n], &P)
                                     : df_volume_base_k(u < n ? fire.z[u] : smoke.z[u - n], &P);
                ++mine[df_clampi(layer[i], 0, layers - 1)];
            }  // implicit barrier: every histogram is complete
#pragma omp single
            split_layers(histogram, omp_get_num_threads(), layers, std::size_t(n + m), slabs);
            // implicit barrier: the slabs are known
#pragma omp for schedule(dynamic, 1)
            for (int k = 0; k < slabs; ++k) {
                if (axis == 1)
                    fill_slab<1>(fire, smoke, n, m, P, k, sums, grid);
                else
                    fill_slab<2>(fire, smoke, n, m, P, k, sums, grid);
            }
        }
    }

private:
    // Slabs per thread: more than one, so a thread the OS deschedules holds up one slab, not a share.
    static constexpr int kSlabsPerThread = 2;
    // A grid with at most one voxel per this many particles is small beside
    // them: each thread then adds its share of the particles into its own
    // copy of the sums, and the copies are added up (rasterize_into_copies).
    // Slabs would have every thread read every particle.
    static constexpr std::size_t kParticlesPerPrivateVoxel = 8;

    // Dense grids: thread t deposits particles [t n / T, (t + 1) n / T) (and
    // the same share of the smoke) into copy t of the sums; then each block
    // of voxels sums its copies and is finished. Integer sums: the same bits
    // as the serial reference for any split.
    // Fire particles [f0, f1) and smoke [s0, s1) into one copy of the sums.
    // Its own function, not the parallel region's body: the region is
    // outlined without the attribute.
    static DF_SCALAR_DEPOSIT void deposit_share(const FireParticles& fire, const SmokeParticles& smoke, std::size_t f0,
                                                std::size_t f1, std::size_t s0, std::size_t s1,
                                                const df_volume_params& P, df_i32 layers, df_i64* sums)
    {
        for (std::size_t i = f0; i < f1; ++i) {
            df_volume_particle s;
            if (df_volume_prepare_fire(fire.x[i], fire.y[i], fire.z[i], fire.temperature[i], fire.vx[i], fire.vy[i],
                                       fire.vz[i], &P, &s))
                volume_deposit_fire(s, P, sums, 0, layers);
        }
        for (std::size_t i = s0; i < s1; ++i) {
            df_volume_particle s;
            if (df_volume_prepare_soot(smoke.x[i], smoke.y[i], smoke.z[i], smoke.density[i], &P, &s))
                volume_deposit_soot(s, P, sums, 0, layers);
        }
    }

    void rasterize_into_copies(const FireParticles& fire, const SmokeParticles& smoke, std::size_t n, std::size_t m,
                               const df_volume_params& P, VolumeGrid& grid)
    {
        const std::size_t voxels = grid.voxels();
        const int team = threads_;
        const std::size_t length = voxels * DF_VOLUME_SUMS;
        grow(volume_sums_, length * std::size_t(team));
        df_i64* copies = volume_sums_.data();
        const df_i32 layers = P.nz - 1;
        const std::ptrdiff_t blocks = static_cast<std::ptrdiff_t>((voxels + kMergeChunk - 1) / kMergeChunk);
#pragma omp parallel num_threads(team)
        {
            const std::size_t t = std::size_t(omp_get_thread_num()), nt = std::size_t(omp_get_num_threads());
            df_i64* mine = copies + t * length;
            std::fill(mine, mine + length, df_i64(0));
            deposit_share(fire, smoke, n * t / nt, n * (t + 1) / nt, m * t / nt, m * (t + 1) / nt, P, layers, mine);
#pragma omp barrier
#pragma omp for schedule(static)
            for (std::ptrdiff_t b = 0; b < blocks; ++b) {
                const std::size_t v0 = std::size_t(b) * kMergeChunk, v1 = std::min(voxels, v0 + kMergeChunk);
                df_i64* total = copies + v0 * DF_VOLUME_SUMS;
                for (std::size_t c = 1; c < nt; ++c) {
                    const df_i64* other = copies + c * length + v0 * DF_VOLUME_SUMS;
                    // Unsigned adds: wrapping is defined and order-free, as in the deposit.
#pragma omp simd
                    for (std::size_t k = 0; k < (v1 - v0) * DF_VOLUME_SUMS; ++k)
                        total[k] = df_i64(df_u64(total[k]) + df_u64(other[k]));
                }
                finish_volume(copies, P, grid, v0, v1);
            }
        }
    }

    // Slab k (layers volume_first_layer_[k] .. [k + 1] - 1): zeroed, every
    // particle's corners in it added, its voxels finished.
    template <int axis>
    DF_SCALAR_DEPOSIT void fill_slab(const FireParticles& fire, const SmokeParticles& smoke, std::size_t n, std::size_t m,
                   const df_volume_params& P, int k, df_i64* sums, VolumeGrid& grid) const
    {
        const df_i32 lo = volume_first_layer_[std::size_t(k)], hi = volume_first_layer_[std::size_t(k) + 1] - 1;
        if (lo > hi) return;
        // The slab's voxels: one contiguous run (z layers), or one per z plane (y layers).
        const std::size_t row = std::size_t(P.nx), plane = row * std::size_t(P.ny);
        const std::size_t runs = axis == 1 ? std::size_t(P.nz) : 1;
        const std::size_t run_first = axis == 1 ? std::size_t(lo) * row : std::size_t(lo) * plane;
        const std::size_t run_length = (axis == 1 ? row : plane) * std::size_t(hi + 1 - lo);
        for (std::size_t r = 0; r < runs; ++r) {
            df_i64* at = sums + (r * plane + run_first) * DF_VOLUME_SUMS;
            std::fill(at, at + run_length * DF_VOLUME_SUMS, df_i64(0));
        }
        const df_i32* layer = volume_layer_.data();
        for (std::size_t i = 0; i < n; ++i) {
            if (layer[i] < lo - 1 || layer[i] > hi) continue;  // neither of its layers is ours
            df_volume_particle s;
            if (df_volume_prepare_fire(fire.x[i], fire.y[i], fire.z[i], fire.temperature[i], fire.vx[i], fire.vy[i],
                                       fire.vz[i], &P, &s))
                volume_deposit_fire<axis>(s, P, sums, lo, hi);
        }
        for (std::size_t i = 0; i < m; ++i) {
            if (layer[n + i] < lo - 1 || layer[n + i] > hi) continue;
            df_volume_particle s;
            if (df_volume_prepare_soot(smoke.x[i], smoke.y[i], smoke.z[i], smoke.density[i], &P, &s))
                volume_deposit_soot<axis>(s, P, sums, lo, hi);
        }
        for (std::size_t r = 0; r < runs; ++r)
            finish_volume(sums, P, grid, r * plane + run_first, r * plane + run_first + run_length);
    }

    // Cuts layers 0..nz-1 into `slabs` contiguous slabs of about equal
    // particle counts (summing the nt histograms of nz layers each), at least
    // one layer each: slab k is layers volume_first_layer_[k] .. [k + 1] - 1.
    // Only the speed depends on the cut.
    void split_layers(const std::uint32_t* histogram, int nt, df_i32 nz, std::size_t total, int slabs)
    {
        grow(volume_first_layer_, std::size_t(slabs) + 1);
        df_i32* cut = volume_first_layer_.data();
        cut[0] = 0;
        std::size_t seen = 0;
        int next = 1;
        for (df_i32 k = 0; k < nz; ++k) {
            for (int t = 0; t < nt; ++t) seen += histogram[std::size_t(t) * std::size_t(nz) + std::size_t(k)];
            while (next < slabs && (seen * std::size_t(slabs) >= total * std::size_t(next) ||
                                    nz - (k + 1) <= slabs - next) && k + 1 > cut[next - 1])
                cut[next++] = k + 1;
        }
        while (next <= slabs) cut[next++] = nz;
    }

    // Pass sums of pixels [c0, c1): every accumulator's into the first
    // (clearing what was read), then the means from the merged alpha counts.
    static void merge_and_finish_passes(SplatAccumulator* accs, int nt, const df_u32* counts, std::size_t c0,
                                        std::size_t c1, Image& image)
    {
        df_splat_u64* sum = accs[0].pass_counts.data() + c0 * DF_PASS_CHANNELS;
        const std::ptrdiff_t len = static_cast<std::ptrdiff_t>((c1 - c0) * DF_PASS_CHANNELS);
        for (int k = 1; k < nt; ++k) {
            df_splat_u64* other = accs[k].pass_counts.data() + c0 * DF_PASS_CHANNELS;
#pragma omp simd
            for (std::ptrdiff_t j = 0; j < len; ++j) {
                sum[j] += other[j];
                other[j] = 0u;
            }
        }
        splat_finish_passes(counts, accs[0].pass_counts.data(), c0, c1, image);
        std::fill(sum, sum + len, df_splat_u64(0));
    }

    static void check_fire_request(const FireRequest& request)
    {
        const std::size_t table_floats = static_cast<std::size_t>(DF_TABLE_SIZE) * DF_TABLE_STRIDE;
        for (std::size_t s = 0; s < request.splines.size(); ++s) {
            const df_fire_spline& sp = request.splines[s];
            const std::string where = "openmp generate_fire: splines[" + std::to_string(s) + "]";
            if (std::size_t(sp.table_offset) + table_floats > request.tables.size())
                throw BackendError(where + ".table_offset " + std::to_string(sp.table_offset) +
                                   " leaves no room for a table in " + std::to_string(request.tables.size()) +
                                   " floats (expected offset + " + std::to_string(table_floats) + " <= size)");
            if (sp.profile_size < 2 || std::size_t(sp.profile_offset) + sp.profile_size > request.profiles.size())
                throw BackendError(where + ": profile of " + std::to_string(sp.profile_size) + " samples at " +
                                   std::to_string(sp.profile_offset) + " does not fit " +
                                   std::to_string(request.profiles.size()) +
                                   " profile floats (expected >= 2 samples inside the profiles)");
            if (!(sp.flags & (DF_FIRE_COHERENT | DF_FIRE_VELOCITY))) continue;
            const std::size_t map_floats = DF_AGE_MAP_SIZE;
            const std::size_t frame_floats = std::size_t(DF_TABLE_SIZE) * DF_FRAME_STRIDE;
            if (std::size_t(sp.prev_table_offset) + table_floats > request.tables.size() ||
                std::size_t(sp.map_offset) + map_floats > request.tables.size() ||
                std::size_t(sp.prev_map_offset) + map_floats > request.tables.size() ||
                ((sp.flags & DF_FIRE_COHERENT) &&
                 (std::size_t(sp.frame_offset) + frame_floats > request.tables.size() ||
                  std::size_t(sp.prev_frame_offset) + frame_floats > request.tables.size())))
                throw BackendError(where + ": its previous table, an age map or a frame table lies outside the " +
                                   std::to_string(request.tables.size()) +
                                   " table floats (expected offset + size <= size)");
            if (!(sp.flags & DF_FIRE_COHERENT) || !(sp.flags & DF_FIRE_TURBULENCE)) continue;
            // Level 2's lattices: their cells are read without further checks.
            const auto lattice_fits = [&](df_u32 offset, df_i32 heights, df_i32 angles) {
                return heights >= 2 && angles >= 1 &&
                       std::size_t(offset) + 3 * std::size_t(heights) * (std::size_t(angles) + 1) <=
                           request.tables.size();
            };
            if (!lattice_fits(sp.turb_offset, sp.turb_heights, sp.turb_angles) ||
                !lattice_fits(sp.prev_turb_offset, sp.prev_turb_heights, sp.prev_turb_angles))
                throw BackendError(where + ": a level-2 lattice (turb_* or prev_turb_*) has fewer than 2 heights or "
                                   "1 angle, or lies outside the " + std::to_string(request.tables.size()) +
                                   " table floats (expected heights >= 2, angles >= 1, offset + 3 heights (angles + "
                                   "1) <= size)");
        }
    }

    int threads_;
    std::vector<FireChunk> chunks_;
    std::vector<std::uint8_t> accepted_;  // one accept flag per candidate
    std::vector<SplatAccumulator> accumulators_;  // one per splatting thread
    // Rasterization scratch: per-voxel sums, per-particle base layers,
    // per-thread layer histograms, the slabs' first layers.
    std::vector<df_i64> volume_sums_;
    std::vector<df_i32> volume_layer_;
    std::vector<std::uint32_t> volume_histogram_;
    std::vector<df_i32> volume_first_layer_;
};

}  // namespace

namespace {

// The CPUs this process may run on, as omp_get_num_procs() counts them, but
// without starting the OpenMP runtime: checking --threads for a serial run must
// not initialize it (LLVM's libomp, for one, registers itself in /dev/shm).
int usable_cpus()
{
    cpu_set_t cpus;
    CPU_ZERO(&cpus);
    if (sched_getaffinity(0, sizeof cpus, &cpus) == 0 && CPU_COUNT(&cpus) > 0) return CPU_COUNT(&cpus);
    return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 1024u));
}

}  // namespace

int openmp_max_threads() { return std::min(1024, 4 * usable_cpus()); }

std::unique_ptr<Backend> make_openmp_backend(const BackendOptions& options)
{
    const int limit = openmp_max_threads();
    if (options.threads < 0 || options.threads > limit)
        throw BackendError("openmp: --threads " + std::to_string(options.threads) +
                           " is out of range (expected 0 for all hardware threads, or a count up to " +
                           std::to_string(limit) + ")");
    const int threads = options.threads == 0 ? omp_get_num_procs() : options.threads;
    return std::make_unique<OpenMPBackend>(threads);
}

}  // namespace dragonfire::core
