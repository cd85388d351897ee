// A running simulation of one scene on one backend.
//
// Thread safety: a Simulation is used by one thread at a time (no call may
// overlap another on the same object). Different Simulations are independent
// and may run on different threads at once; each gives the same bits as it
// would alone. Views returned by fire() and the buffers filled by render()
// stay valid until the next step() or the Simulation's destruction.
#pragma once

#include "dragonfire/error.h"
#include "dragonfire/scene.h"
#include "dragonfire/view.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dragonfire {

using Vec3 = std::array<float, 3>;

struct SimulationOptions {
    std::string backend = "auto";  // "serial", "openmp", "opencl" or "auto"
    int threads = 0;               // OpenMP threads; 0: every hardware thread
    std::string device;            // OpenCL device: index or name substring; empty: first GPU, else first device
    bool relaxed_math = false;     // OpenCL: -cl-fast-relaxed-math (results no longer match serial)
};

// Fire particles of the current frame, struct of arrays (all the same size).
struct FireView {
    View<float> x, y, z;      // m
    View<float> temperature;  // K
    View<float> age;          // s
    View<float> vx, vy, vz;   // m/s: the motion of the particle's gas over the coming frame
    // Spline id << 32 | particle index: unique within a frame; a coherent
    // particle (the default fire.sampling) keeps its id from frame to frame.
    View<std::uint64_t> id;
    std::size_t size() const { return x.size(); }
};

// Soot puffs of the current frame (docs/model.md "Smoke"), struct of arrays
// (all the same size); empty unless the scene sets smoke.enabled.
struct SmokeView {
    View<float> x, y, z;      // m, puff centre
    View<float> vx, vy, vz;   // m/s: its motion over the frame just simulated
    View<float> temperature;  // K: the ambient temperature at its birth
    View<float> age;          // s since it left the flame
    View<float> size;         // m, current diameter
    View<float> density;      // current optical depth through its centre
    // Unique and kept from frame to frame; the top bit is set, so it never
    // equals a fire particle's id.
    View<std::uint64_t> id;
    std::size_t count() const { return x.size(); }  // puffs (`size` is their diameters)
};

// One point of the skeleton (thesis 4.3): a spline's end point or control point.
struct SkeletonPoint {
    Vec3 position{};         // m
    Vec3 velocity{};         // inherited source velocity, m/s
    float temperature = 0;   // K
    float age = 0;           // s
    bool end_point = false;  // end points separate segments
    std::uint32_t id = 0;    // unique within its spline
};

// One base spline or separated plume, points from the base (newest) to the tip.
struct SkeletonSpline {
    std::uint32_t id = 0;
    int emitter = 0;
    bool separated = false;
    std::vector<SkeletonPoint> points;
};

// What one frame's stats.jsonl line holds, less timings.
struct FrameStats {
    int frame = 0;  // 1-based
    double time = 0.0;
    int attached_splines = 0;
    int separated_splines = 0;
    int segments = 0;
    int control_points = 0;
    std::size_t fire_particles = 0;
    std::size_t smoke_particles = 0;  // soot puffs alive
    int separations = 0;
    double flame_length = 0.0;
    Vec3 fire_centroid{};
    Vec3 fire_bbox_min{};
    Vec3 fire_bbox_max{};
};

// What write_frame() writes besides the frame's stats.jsonl line, into the
// same layout as `dragonfire simulate`.
struct FrameOutputs {
    bool images = true;      // frames/frame.NNNN.png (and .exr) as the scene's render settings ask
    bool particles = false;  // particles/particles.NNNN.ply
    bool volumes = false;    // volumes/fire.NNNN.vdb (docs/volumes.md)
};

namespace detail {
struct SimulationData;
}

class Simulation {
public:
    // Validates the scene (throws SceneError) and starts the backend (throws
    // Error of kind backend). The scene is copied.
    explicit Simulation(const Scene& scene, const SimulationOptions& options = {});
    ~Simulation();
    Simulation(Simulation&&) noexcept;
    Simulation& operator=(Simulation&&) noexcept;
    Simulation(const Simulation&) = delete;
    Simulation& operator=(const Simulation&) = delete;

    // Simulates the next frame.
    void step();
    // Frames simulated so far: the 1-based number of the current frame, 0 before the first step.
    int frame() const;
    // Time at the end of the current frame, s.
    double time() const;
    // The backend that runs it ("serial", "openmp" or "opencl").
    std::string backend() const;

    FireView fire() const;
    SmokeView smoke() const;
    // A copy of the current skeleton (small: a few kB per frame).
    std::vector<SkeletonSpline> skeleton() const;
    FrameStats stats() const;

    int width() const;   // the scene's render resolution
    int height() const;
    // Renders the current frame into rgba: width() * height() * 4 floats,
    // row-major from the top-left pixel, premultiplied linear RGBA. Throws
    // Error when floats is not exactly width() * height() * 4.
    void render(float* rgba, std::size_t floats);

    // Writes the current frame's outputs into out_dir with the same writers
    // and names as the CLI: the first call for a folder starts its
    // stats.jsonl anew (and locks the folder against other writers while this
    // Simulation lives), each call appends the frame's line. Throws Error of
    // kind io when a file cannot be written.
    void write_frame(const std::string& out_dir, const FrameOutputs& outputs = {});

    // Checkpoints (docs/checkpoints.md): the whole state after the current
    // frame as the bytes of a .dfstate file, and back. A Simulation of the
    // same scene and seed that restores them continues bit for bit as this one
    // would (fire() is empty until its next step()). restore_state throws Error
    // of kind io, and changes nothing, for damaged bytes or a state of another
    // dragonfire version, scene or seed.
    std::vector<std::uint8_t> save_state() const;
    void restore_state(const std::vector<std::uint8_t>& state);

    // Off: the next steps make no fire particles (fire() stays empty), most
    // of a step's cost; the skeleton, the smoke, save_state() and the stats
    // other than fire_particles are as with them (`simulate --skeleton-only`,
    // a farm's skeleton pass). On by default.
    void set_fire_particles(bool on);

private:
    std::unique_ptr<detail::SimulationData> data_;
};

}  // namespace dragonfire
