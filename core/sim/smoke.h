// The soot particle system (docs/model.md "Smoke"): puffs leave the cooling
// flame (the tips of attached flames and the separated plumes), drift with the
// scene's wind fields and flow noise, rise ever slower, grow and fade in and
// out. Host code in one fixed order, so every backend and thread count gives
// the same bits; a pure function of (scene, seed, frame history).
#pragma once

#include "core/model/scene.h"
#include "core/model/smoke_particles.h"
#include "core/model/spline.h"
#include "core/sim/state_bytes.h"
#include "kernels/df_types.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace dragonfire::core {

class Backend;

// Lateral spread of a puff's rise (the plume widens like a free plume, whose
// spreading rate is about 0.1-0.15): RMS of each horizontal component of its
// spread direction per unit of rise.
inline constexpr float kSmokeSpread = 0.12f;
// Size of the puffs' own eddies (smoke.turbulence), in puff diameters at birth.
inline constexpr float kSmokeEddyScale = 4.0f;
// Attached flames shed puffs from this top fraction of their points (the
// cooled gas near the tip), plumes from anywhere along them.
inline constexpr float kSmokeTipFraction = 0.1f;
// Fractions of a puff's life over which it fades in and out (smoothstep).
inline constexpr float kSmokeFadeIn = 0.15f;
inline constexpr float kSmokeFadeOut = 0.5f;

// Opacity envelope of a puff at fraction `life` of its life: 0 at birth and
// death, 1 in between.
float smoke_fade(float life);

class SmokeSystem {
public:
    // Frame number `frame` (0-based) has just been simulated: advances the puffs
    // alive over it (from scene time frame / fps by 1 / fps), retires those past
    // their life, then emits this frame's puffs from `splines` (the skeleton at
    // the frame's end). splines[0, attached) are attached flames, whose puffs
    // leave their tips; the rest are separated plumes, whose puffs leave
    // anywhere along them. The puffs advance on the backend's host threads
    // (Backend::for_each_block).
    void step(const Scene& scene, int frame, std::span<const Spline> splines, std::size_t attached, Backend& backend);

    const SmokeParticles& particles() const { return particles_; }

    // Every member the next step reads (checkpoints); restore_state throws
    // StateError on a malformed state.
    void save_state(StateWriter& out) const;
    void restore_state(StateReader& in);

private:
    void advance(const Scene& scene, double t, Backend& backend);
    void retire();
    void emit(const Scene& scene, int frame, double t, std::span<const Spline> splines, std::size_t attached);

    SmokeParticles particles_;
    std::vector<df_wind> winds_;
    double births_owed_ = 0.0;  // fractional births carried to the next frame
    std::uint64_t born_ = 0;    // puffs born so far: the next one's serial number
};

}  // namespace dragonfire::core
