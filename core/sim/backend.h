// The Backend interface: the bulk arithmetic of a step over flat arrays. The
// core owns topology and hands backends plain views, so every backend is
// checkable against the serial reference operation by operation.
#pragma once

#include "core/model/fire_particles.h"
#include "core/model/smoke_particles.h"
#include "core/render/image.h"
#include "core/render/volume_grid.h"
#include "core/render/volume_medium.h"
#include "kernels/df_render.h"
#include "kernels/df_types.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace dragonfire::core {

// Spline points, struct of arrays: positions, temperature and age are updated
// in place; the inherited source velocity and the ids that key the random
// numbers are read only.
struct PointArrays {
    float* x = nullptr;
    float* y = nullptr;
    float* z = nullptr;
    float* temperature = nullptr;
    float* age = nullptr;
    const float* vx = nullptr;
    const float* vy = nullptr;
    const float* vz = nullptr;
    const std::uint32_t* spline_id = nullptr;
    const std::uint32_t* point_id = nullptr;
    std::size_t count = 0;
};

// Fire-particle work of one frame: per spline its table and candidate count.
struct FireRequest {
    std::span<const df_fire_spline> splines;
    // DF_TABLE_SIZE * DF_TABLE_STRIDE floats per table; with DF_FIRE_VELOCITY or
    // DF_FIRE_COHERENT also the age maps and the previous frame's tables the
    // records point at (see append_fire_frame).
    std::span<const float> tables;
    std::span<const float> profiles;  // all emitters' profiles, back to back
};

struct Scene;
struct Spline;
struct ResampleScratch;

// Floats of one fire record's data: its arc table, its age map, then its
// coherent particles' frames.
inline constexpr std::size_t kFireRecordFloats =
    std::size_t(DF_TABLE_SIZE) * (DF_TABLE_STRIDE + DF_FRAME_STRIDE) + DF_AGE_MAP_SIZE;

// Appends frame `frame`'s fire records (one per spline with a segment, in
// order) and their data for `splines`, the skeleton at the end of that frame,
// to records/data, and returns the index of the first new one. Each links to
// the record of the same spline id at frame - 1 already in records, if any,
// for velocities. A frame's particles are therefore a pure function of the
// scene, the frame and the two skeletons (docs/model.md "Coherent fire
// particles"). lengths, if given, receives each spline's arc length by index.
// host, if given, builds the level-2 lattices on its threads (for_each_block;
// the same bits either way). Implemented in core/sim/simulation.cpp.
class Backend;
std::size_t append_fire_frame(const Scene& scene, int frame, std::span<const Spline> splines,
                              std::vector<df_fire_spline>& records, std::vector<float>& data,
                              ResampleScratch& scratch, float* lengths = nullptr, Backend* host = nullptr);

// Removes the first `count` records and their data (each record's data is
// kFireRecordFloats, in record order) and shifts the others' offsets.
void drop_fire_records(std::vector<df_fire_spline>& records, std::vector<float>& data, std::size_t count);

// Thrown for every backend failure a user can act on (no device, a kernel that
// does not build, an allocation that failed); the message says what to do.
struct BackendError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class Backend {
public:
    virtual ~Backend() = default;

    virtual std::string name() const = 0;
    // One line for `dragonfire devices` and --verbose: threads, device, ...
    virtual std::string description() const = 0;

    // Advances every point through params.substeps Euler substeps of eq. 4.1.
    virtual void integrate(const PointArrays& points, const df_integrate_params& params,
                           std::span<const df_wind> winds) = 0;

    // Rejection-samples every spline's candidates and maps the accepted ones
    // into spline space. Output order is fixed: spline by spline, candidate
    // by candidate, exactly as the serial reference writes them.
    virtual void generate_fire(const FireRequest& request, FireParticles& out) = 0;

    // Splats particles as soft billboards into image (resized to the camera's
    // resolution, cleared to transparent black first).
    virtual void splat(const FireParticles& particles, const df_render_params& params, Image& image) = 0;

    // Rasterizes the fire particles (density, temperature, flame, velocity)
    // and the smoke particles (soot) into grid, reshaped to params' lattice
    // (kernels/df_volume.h, docs/volumes.md); bit-identical on every backend.
    // A backend without it says so.
    virtual void rasterize(const FireParticles& fire, const SmokeParticles& smoke, const df_volume_params& params,
                           VolumeGrid& grid)
    {
        (void)fire, (void)smoke, (void)params, (void)grid;
        throw BackendError("the " + name() + " backend cannot rasterize volumes (use serial, openmp or opencl)");
    }

    // Ray-marches the shaded medium (render.mode "volume", kernels/df_march.h)
    // into image: resized to the camera's resolution, every pixel and, with
    // medium.params.passes, every pass written; bit-identical on every backend.
    virtual void march(const VolumeMedium& medium, const df_render_params& params, Image& image)
    {
        (void)medium, (void)params, (void)image;
        throw BackendError("the " + name() + " backend cannot ray-march volumes (use serial, openmp or opencl)");
    }

    // Host work on independent items [0, n) (smoke puffs): body(begin, end) on
    // blocks of them that together cover [0, n) once. The serial reference
    // runs one block; OpenMP and OpenCL hand blocks of kHostBlockItems to
    // whichever host thread is free. No item may read another's result, so
    // every split gives the same bits.
    static constexpr std::size_t kHostBlockItems = 64;  // about 20 us of smoke advection each
    virtual void for_each_block(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body)
    {
        if (n > 0) body(0, n);
    }

    // Host<->device bytes moved since the last call (0 for host backends).
    virtual std::uint64_t take_transfer_bytes() { return 0; }
};

// Backend selection options; each backend reads what applies to it.
struct BackendOptions {
    int threads = 0;             // 0: all hardware threads (OpenMP)
    std::string device;          // OpenCL: index or name substring; empty: first GPU, else first device
    bool relaxed_math = false;   // OpenCL: opt in to -cl-fast-relaxed-math (breaks equivalence with serial)
};

}  // namespace dragonfire::core
