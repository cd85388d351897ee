// Orchestration of one frame step (docs/model.md "One frame step"):
// integrate (backend), emit, resample, separate and retire, fire particles
// (backend). Rendering is a separate call so --no-render skips it.
#pragma once

#include "core/sim/backend.h"
#include "core/model/catmull_rom.h"
#include "core/model/fire_particles.h"
#include "core/render/image.h"
#include "core/render/volume_grid.h"
#include "core/render/volume_medium.h"
#include "core/model/scene.h"
#include "core/model/spline.h"
#include "core/sim/smoke.h"
#include "core/sim/state_bytes.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace dragonfire::core {

struct FrameStats {
    int frame = 0;             // 0-based index of the frame just simulated
    double time = 0.0;         // s, at the end of the frame
    int attached_splines = 0;
    int separated_splines = 0;
    int segments = 0;
    int control_points = 0;
    std::size_t fire_particles = 0;
    std::size_t smoke_particles = 0;  // soot puffs alive (0 with smoke off)
    int separations = 0;       // breakaways during this frame
    double flame_length = 0.0; // longest attached spline's arc length, m
    glm::vec3 fire_centroid{0.0f};
    glm::vec3 fire_bbox_min{0.0f};
    glm::vec3 fire_bbox_max{0.0f};
    std::vector<std::pair<std::string, double>> timings_ms;  // phase -> ms, in phase order
    std::uint64_t transfer_bytes = 0;  // host<->device bytes this frame
};

class Simulation {
public:
    // The scene must have passed validation. The backend outlives the simulation.
    Simulation(const Scene& scene, Backend& backend);

    // Simulates the next frame.
    void step();
    // Renders the current frame by render.mode: splats the fire particles, or
    // ray-marches volume() (render timing is added to stats()).
    void render(Image& image);
    // The current frame's fire and smoke rasterized into voxels
    // (docs/volumes.md), made on first use after each step or restore and
    // kept for the frame (rasterize timing is added to stats()). Throws
    // VolumeTooLarge where the frame's box needs too many voxels.
    const VolumeGrid& volume();

    int frames_done() const { return frames_done_; }
    double time() const;
    const Scene& scene() const { return scene_; }
    const FireParticles& fire() const { return fire_; }
    const SmokeParticles& smoke() const { return smoke_.particles(); }
    const FrameStats& stats() const { return stats_; }
    const std::vector<Spline>& splines() const { return splines_; }

    // The whole state the next step() reads, as little-endian bytes
    // (docs/checkpoints.md "Payload"); appended to out. A simulation of the
    // same scene that restores it continues bit for bit as this one would.
    // restore_state throws StateError (nothing changed) on a malformed state
    // or one of another emitter layout. fire() stays empty until the next step.
    void save_state(std::vector<std::byte>& out) const;
    void restore_state(std::span<const std::byte> state);

    // Skeleton only (simulate --skeleton-only): steps make no fire particles,
    // so fire() stays empty; skeleton, smoke and saved state are as with them.
    void set_fire_particles(bool on) { fire_particles_ = on; }
    // Frame N from the skeleton cache (dragonfire render --skeleton): restores
    // `current`, the state after frame N, and makes frame N's fire particles
    // and stats as step() made them, linking to `previous`, the state after
    // frame N - 1 (empty for frame 1). Throws StateError as restore_state, or
    // when the two are not of consecutive frames.
    void restore_frame(std::span<const std::byte> previous, std::span<const std::byte> current);

private:
    double frame_dt() const;
    glm::vec3 emitter_velocity(const EmitterSettings& emitter, double t) const;
    void emit(double t);
    void integrate(double t);
    void resample(double t);
    void separate_and_retire(double t);
    void generate_fire(double t);
    void skeleton_lengths(double t);
    void collect_stats(double t);
    void render_volume(Image& image);

    Scene scene_;
    Backend& backend_;
    int frames_done_ = 0;
    std::uint32_t next_spline_id_ = 0;
    // Attached splines come first (fixed, emitter by emitter), plumes after.
    std::vector<Spline> splines_;
    std::size_t attached_count_ = 0;
    std::vector<int> emitter_slot_;  // per attached spline: its index within its emitter
    // Per attached spline: time since the last breakaway test, tests so far
    // (keys their random numbers) and mean control-point speed |Vc|.
    std::vector<double> separation_clock_;
    std::vector<std::uint32_t> separation_tests_;
    std::vector<float> mean_speed_;
    std::vector<float> lengths_;  // per spline, arc length from this frame's table
    int separations_this_frame_ = 0;
    bool fire_particles_ = true;
    ResampleScratch scratch_;

    // Flat buffers reused every frame (no per-step allocation once warm).
    std::vector<float> px_, py_, pz_, pt_, pa_, pvx_, pvy_, pvz_;
    std::vector<float> jitter_rms_;  // spacing-scaled jitter per point, this frame
    std::vector<std::uint32_t> pspline_, ppoint_;
    std::vector<df_wind> winds_;
    std::vector<float> tables_;
    std::vector<float> profiles_;
    std::vector<df_fire_spline> fire_splines_;
    FireParticles fire_;
    SmokeSystem smoke_;              // idle unless scene.smoke.enabled
    std::vector<float> smoke_depth_;  // per pixel, reused by render()
    VolumeGrid volume_;               // volume(), valid for this frame when volume_valid_
    bool volume_valid_ = false;
    VolumeMedium medium_;             // render.mode "volume": volume_ shaded, reused
    FrameStats stats_;
};

}  // namespace dragonfire::core
