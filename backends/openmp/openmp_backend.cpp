#include "backends/openmp/openmp_backend.h"

#include "backends/splat_accumulate.h"

#include "kernels/df_fire.h"
#include "kernels/df_integrate.h"
#include "kernels/df_splat.h"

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

// Per-thread splat accumulators together may take this much; larger images
// use fewer threads rather than exhaust memory (a 4K image needs 133 MB each).
constexpr std::size_t kSplatAccumulatorBudget = std::size_t(512) << 20;

// Elements per `omp simd` block: small enough that a block's arrays stay in L1.
constexpr int kBlock = 256;

// Work is handed out dynamically in chunks of this many elements, so a thread
// that the OS deschedules on a shared machine holds up one chunk, not a fixed
// share of the whole loop.
constexpr int kPointBlocksPerChunk = 4;              // 1,024 points
constexpr std::uint32_t kFireChunk = 16 * kBlock;     // 4,096 candidates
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
                                                           const df_u32* key, df_u32 substep,
                                                           const df_integrate_params& params)
{
    df_integrate_params P = params;
    P.buoyancy_form = kForm;
#pragma omp simd
    for (int i = 0; i < n; ++i)
        df_integrate_terms(&x[i], &y[i], &z[i], &T[i], &a[i], wx[i], wy[i], wz[i], vx[i], vy[i], vz[i], key[i],
                           substep, &P);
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
    const df_u32 seed = P.seed;
#pragma omp simd
    for (int i = 0; i < n; ++i) key[i] = df_key(seed, DF_STREAM_DIFFUSION, sid[i], pid[i]);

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
        // The buoyancy form as a constant, so each loop carries only its own
        // lift arithmetic (as add_wind does with the field type).
        if (P.buoyancy_form == DF_BUOYANCY_MCCAFFREY)
            integrate_terms<DF_BUOYANCY_MCCAFFREY>(n, x, y, z, T, a, wx, wy, wz, vx, vy, vz, key, substep, P);
        else
            integrate_terms<DF_BUOYANCY_THESIS>(n, x, y, z, T, a, wx, wy, wz, vx, vy, vz, key, substep, P);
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

// A run of at most kFireChunk candidates of one spline, and where its
// accepted particles go: they are compacted to the chunk's own slot range of
// the stage (which starts at the chunk's first flat candidate index, so ranges
// never overlap), then copied to `offset` in the output once every chunk's
// count is known. Output order is therefore the serial one, whichever thread
// ran which chunk.
struct FireChunk {
    std::uint32_t spline;
    std::uint32_t first;  // candidate index within the spline
    std::uint32_t count;
    std::size_t stage;    // first slot in the stage
    std::size_t accepted;
    std::size_t offset;   // first particle in the output
};

// Struct-of-arrays staging buffers, one slot per candidate.
struct FireStage {
    std::vector<float> x, y, z, temperature, age, vx, vy, vz;
    std::vector<std::uint64_t> id;
    void reserve_for(std::size_t candidates)
    {
        for (auto* v : {&x, &y, &z, &temperature, &age, &vx, &vy, &vz}) grow(*v, candidates);
        grow(id, candidates);
    }
};

// Candidates [c0, c0 + n) of one spline, n <= kBlock: evaluated in one
// `omp simd` loop into block-local slots, then compacted branchlessly (every
// slot is stored, the write index advances by the accept flag) to stage slot
// m. Returns the new m. The spline's flags are fixed to kFlags, so each form
// compiles to a loop with only its arithmetic (as add_wind does with types).
// Velocities (three table lookups more) are computed afterwards for the
// accepted particles only, about a third of the candidates. Flattened, so the
// shared bodies are always inlined.
template <df_u32 kFlags>
__attribute__((flatten)) std::size_t fire_block(const float* tables, const float* profiles,
                                                const df_fire_spline& spline, df_u32 c0, int n, FireStage& st,
                                                std::size_t m)
{
    alignas(64) float bx[kBlock], by[kBlock], bz[kBlock], bt[kBlock], ba[kBlock], bvx[kBlock], bvy[kBlock],
        bvz[kBlock];
    alignas(64) df_u32 bid[kBlock];
    alignas(64) df_i32 ok[kBlock];
    df_fire_spline sp = spline;  // a local copy: its fields become loop invariants
    sp.flags = kFlags & ~DF_FIRE_VELOCITY;
    const std::size_t m0 = m;
#pragma omp simd
    for (int i = 0; i < n; ++i)
        ok[i] = df_fire_particle(tables, profiles, &sp, c0 + static_cast<df_u32>(i), &bx[i], &by[i], &bz[i], &bt[i],
                                 &ba[i], &bvx[i], &bvy[i], &bvz[i], &bid[i]);
    float* __restrict ox = st.x.data();
    float* __restrict oy = st.y.data();
    float* __restrict oz = st.z.data();
    float* __restrict ot = st.temperature.data();
    float* __restrict oa = st.age.data();
    float* __restrict ovx = st.vx.data();
    float* __restrict ovy = st.vy.data();
    float* __restrict ovz = st.vz.data();
    std::uint64_t* __restrict oid = st.id.data();
    const std::uint64_t high = fire_particle_id(sp.spline_id, 0);
    for (int i = 0; i < n; ++i) {
        ox[m] = bx[i];
        oy[m] = by[i];
        oz[m] = bz[i];
        ot[m] = bt[i];
        oa[m] = ba[i];
        ovx[m] = bvx[i];
        ovy[m] = bvy[i];
        ovz[m] = bvz[i];
        oid[m] = high | bid[i];
        m += static_cast<std::size_t>(ok[i]);
    }
    if constexpr ((kFlags & DF_FIRE_VELOCITY) != 0) {
        sp.flags = kFlags;
        const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(m - m0);
        float* __restrict vx = ovx + m0;
        float* __restrict vy = ovy + m0;
        float* __restrict vz = ovz + m0;
        const std::uint64_t* __restrict id = oid + m0;
#pragma omp simd
        for (std::ptrdiff_t j = 0; j < count; ++j)
            df_fire_particle_velocity(tables, &sp, static_cast<df_u32>(id[j]) - sp.first, &vx[j], &vy[j], &vz[j]);
    }
    return m;
}

// The block loop for the spline's form.
std::size_t fire_block_any(const float* tables, const float* profiles, const df_fire_spline& spline, df_u32 c0, int n,
                           FireStage& st, std::size_t m)
{
    switch (spline.flags & (DF_FIRE_COHERENT | DF_FIRE_VELOCITY)) {
    case DF_FIRE_COHERENT | DF_FIRE_VELOCITY:
        return fire_block<DF_FIRE_COHERENT | DF_FIRE_VELOCITY>(tables, profiles, spline, c0, n, st, m);
    case DF_FIRE_COHERENT: return fire_block<DF_FIRE_COHERENT>(tables, profiles, spline, c0, n, st, m);
    case DF_FIRE_VELOCITY: return fire_block<DF_FIRE_VELOCITY>(tables, profiles, spline, c0, n, st, m);
    default: return fire_block<0u>(tables, profiles, spline, c0, n, st, m);
    }
}

// Splatting -----------------------------------------------------------------------

// Splats particles [first, last) into one accumulator. Flattened, so the
// shared prepare and weight bodies are always inlined.
__attribute__((flatten)) void splat_range(const FireParticles& p, std::size_t first, std::size_t last,
                                          const df_render_params& P, df_u32* acc, df_i32 width)
{
    const float* x = p.x.data();
    const float* y = p.y.data();
    const float* z = p.z.data();
    const float* T = p.temperature.data();
    const float* a = p.age.data();
    for (std::size_t i = first; i < last; ++i) {
        df_splat_particle sp;
        if (df_splat_prepare(x[i], y[i], z[i], T[i], a[i], &P, &sp)) splat_accumulate(sp, acc, width);
    }
}

// One thread's fixed-point RGBA sums; all zero between calls (the merge clears
// what it reads), so no pass is spent clearing.
struct alignas(64) SplatAccumulator {
    std::vector<df_u32> counts;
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
            std::uint32_t first = 0;
            while (first < n) {
                const std::uint32_t count = std::min(kFireChunk, n - first);
                chunks_.push_back({static_cast<std::uint32_t>(s), first, count, total, 0, 0});
                first += count;
                total += count;
            }
        }
        stage_.reserve_for(total);

        const float* tables = request.tables.data();
        const float* profiles = request.profiles.data();
        const df_fire_spline* splines = request.splines.data();
        FireChunk* chunks = chunks_.data();
        const std::ptrdiff_t nc = static_cast<std::ptrdiff_t>(chunks_.size());
        std::size_t accepted = 0;
        // No exception may leave an OpenMP region (it would end the process):
        // a failure to size `out` is caught in the single, every thread skips
        // the copy, and it is rethrown once the team has joined.
        std::exception_ptr failure;
#pragma omp parallel num_threads(threads_) if (total >= kParallelCandidates)
        {
#pragma omp for schedule(dynamic, 1)
            for (std::ptrdiff_t c = 0; c < nc; ++c) {
                FireChunk& ch = chunks[c];
                std::size_t m = ch.stage;
                for (std::uint32_t done = 0; done < ch.count; done += kBlock) {
                    const int n = static_cast<int>(std::min<std::uint32_t>(kBlock, ch.count - done));
                    m = fire_block_any(tables, profiles, splines[ch.spline], ch.first + done, n, stage_, m);
                }
                ch.accepted = m - ch.stage;
            }  // implicit barrier: every count is known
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
            }  // implicit barrier: out is sized (or failure set) before anyone copies
            if (!failure) {  // the same for every thread, so all or none reach the loop
#pragma omp for schedule(dynamic, 4) nowait
                for (std::ptrdiff_t c = 0; c < nc; ++c) copy_chunk(chunks[c], stage_, out);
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
        const std::size_t n = std::min({particles.x.size(), particles.y.size(), particles.z.size(),
                                        particles.temperature.size(), particles.age.size()});
        const std::size_t buffer_bytes = std::max<std::size_t>(1, pixels * 4 * sizeof(df_u32));
        const int team = n < kParallelSplats
                             ? 1
                             : static_cast<int>(std::clamp<std::size_t>(kSplatAccumulatorBudget / buffer_bytes, 1,
                                                                        static_cast<std::size_t>(threads_)));
        if (accumulators_.size() < static_cast<std::size_t>(team)) accumulators_.resize(static_cast<std::size_t>(team));
        for (int i = 0; i < team; ++i) grow(accumulators_[static_cast<std::size_t>(i)].counts, pixels * 4);

        float* rgba = image.rgba.data();
        SplatAccumulator* accs = accumulators_.data();
        const std::ptrdiff_t particle_chunks = static_cast<std::ptrdiff_t>((n + kSplatChunk - 1) / kSplatChunk);
        const std::ptrdiff_t pixel_chunks = static_cast<std::ptrdiff_t>((pixels + kMergeChunk - 1) / kMergeChunk);
#pragma omp parallel num_threads(team) if (team > 1)
        {
            const int nt = omp_get_num_threads();
            df_u32* acc = accs[omp_get_thread_num()].counts.data();
            // Integer sums do not depend on which thread added what, so
            // particles can go to whichever thread is free.
#pragma omp for schedule(dynamic, 1)
            for (std::ptrdiff_t c = 0; c < particle_chunks; ++c) {
                const std::size_t first = static_cast<std::size_t>(c) * kSplatChunk;
                splat_range(particles, first, std::min(n, first + kSplatChunk), P, acc, width);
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
                std::fill(sum, sum + len, 0u);
            }
        }
    }

private:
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
        }
    }

    static void copy_chunk(const FireChunk& ch, const FireStage& st, FireParticles& out)
    {
        std::copy_n(st.x.data() + ch.stage, ch.accepted, out.x.data() + ch.offset);
        std::copy_n(st.y.data() + ch.stage, ch.accepted, out.y.data() + ch.offset);
        std::copy_n(st.z.data() + ch.stage, ch.accepted, out.z.data() + ch.offset);
        std::copy_n(st.temperature.data() + ch.stage, ch.accepted, out.temperature.data() + ch.offset);
        std::copy_n(st.age.data() + ch.stage, ch.accepted, out.age.data() + ch.offset);
        std::copy_n(st.vx.data() + ch.stage, ch.accepted, out.vx.data() + ch.offset);
        std::copy_n(st.vy.data() + ch.stage, ch.accepted, out.vy.data() + ch.offset);
        std::copy_n(st.vz.data() + ch.stage, ch.accepted, out.vz.data() + ch.offset);
        std::copy_n(st.id.data() + ch.stage, ch.accepted, out.id.data() + ch.offset);
    }

    int threads_;
    std::vector<FireChunk> chunks_;
    FireStage stage_;
    std::vector<SplatAccumulator> accumulators_;  // one per splatting thread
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
