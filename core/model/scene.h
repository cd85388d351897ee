// The scene: every parameter of the model with its default. The JSON names,
// units and valid ranges are documented in docs/scene-format.md; scene_parse.h
// turns a file into this struct and reports every problem it finds.
#pragma once

#include "core/model/animated.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dragonfire::core {

// Buoyancy (docs/model.md deviation 2): thesis, eq. 3.2's beta_t g (T - T0) t^2
// used as a velocity (it grows without bound); mccaffrey, the rise along
// McCaffrey's centreline laws (accelerates, then saturates, then slows).
enum class BuoyancyForm { thesis, mccaffrey };

// The frame of a new point's inherited -V (thesis 3.4). thesis: applied in the
// world, so a moving torch trails at 2 V age. emitter: -V relative to the
// emitter, i.e. the gas is left at rest in the air (trails at V age).
enum class SourceFrame { thesis, emitter };

// Integrator of eq. 4.1 per substep (thesis 3.5 step 2).
enum class Integrator { euler, rk2, rk4 };

// Brownian jitter of control points (docs/model.md deviation 20). thesis: each
// substep's Wiener increment at full amplitude. spacing: one increment per
// frame, at most `jitter_fraction` of the point's spacing to its neighbours,
// so closely spaced points cannot kink the spine into bands.
enum class JitterForm { thesis, spacing };

// Equation 4.1 and amortization (tables 5.1 and 5.2).
struct DynamicsSettings {
    std::optional<BuoyancyForm> buoyancy;   // unset: mccaffrey when an emitter has a heat-release rate, else thesis
    SourceFrame source_frame = SourceFrame::emitter;
    Integrator integrator = Integrator::euler;
    JitterForm jitter = JitterForm::spacing;
    AnimatedFloat jitter_fraction{0.02f};   // spacing form: per-frame jitter at most this x spacing
    AnimatedFloat wind_weight{1.0f};        // alpha
    AnimatedFloat diffusion_weight{1.0f};   // beta
    AnimatedFloat source_weight{1.0f};      // gamma
    AnimatedFloat buoyancy_weight{1.0f};    // delta
    AnimatedFloat thermal_expansion{3.4e-3f};  // beta_t, 1/K
    AnimatedFloat ambient_temperature{300.0f}; // T0, K
    AnimatedFloat gravity{9.81f};           // |g|, m/s^2 (acts along -Y; buoyancy along +Y)
    AnimatedFloat diffusion{1.0e-5f};       // Brownian amplitude, m/(s^0.5 K)
    AnimatedFloat start_temperature{1500.0f};  // K
    AnimatedFloat start_age{0.1f};          // s
    AnimatedFloat cooling{1000.0f};          // c, K/s
    AnimatedFloat aging{1.0f};              // a, s/s
    AnimatedFloat max_age{0.5f};            // t_max, s
};

// Base splines (section 4.3, table 5.2).
struct SplineSettings {
    int growth = 1;           // frame steps between new segments
    int control_points = 3;   // CP_count: control points per new segment
    AnimatedFloat tension{0.5f};  // tau of eq. 4.6
    int sampling = 100;       // S_sampling: samples per curve piece for eq. 4.7
};

// When a breakaway test succeeds (docs/model.md deviation 10). puffing: tests
// from H_p on, success when the flame has grown past a pinch height drawn from
// eqs. 3.4-3.5, so flames break away about once per period 1/f. thesis: tests
// from H_i on against eq. 3.3, whose centre |Vc|/f may lie out of reach.
enum class SeparationRule { puffing, thesis };

// Separation and flicker (sections 3.6, 4.6).
struct SeparationSettings {
    bool enabled = true;
    SeparationRule rule = SeparationRule::puffing;
    AnimatedFloat persistent_height{0.25f};    // H_p, m
    AnimatedFloat intermittent_height{0.55f};  // H_i, m
    AnimatedFloat max_height{0.9f};            // H_max, m
    AnimatedFloat plume_lifetime{0.25f};       // A, s
    std::optional<AnimatedFloat> frequency;    // Hz; unset: 0.5 sqrt(g / 2r) per emitter
};

// Fire particles (sections 3.7, 4.7).
// coherent: persistent particles born at the base that rise with the gas
// (docs/model.md "Coherent fire particles"); redraw: the thesis' rejection
// sampling afresh every frame (deviation 14).
enum class FireSampling { coherent, redraw };

struct FireSettings {
    FireSampling sampling = FireSampling::coherent;
    int particles_per_segment = 2000;   // candidates tested per segment (fire density)
    std::vector<float> profile{0.55f, 0.8f, 0.9f, 0.85f, 0.75f, 0.6f, 0.45f, 0.3f, 0.15f, 0.0f};
    AnimatedFloat radius_scale{1.0f};   // the profile's unit radius, as a multiple of the emitter radius
    AnimatedFloat spread_rate{0.0f};    // jets: radius added per metre of arc (a free jet spreads at ~0.1)
};

struct EmitterSettings {
    std::string name;                   // optional label, for messages and stats
    AnimatedVec3 position{glm::vec3(0.0f)};   // O, m
    std::optional<AnimatedVec3> velocity;     // v, m/s; unset: derived from the position keyframes
    int splines = 1;                    // n: base splines emitted
    AnimatedFloat radius{0.05f};        // r, m
    std::optional<float> heat_release_rate;  // Q, kW; set: calibrates heights, speed, f (core/model/calibration.h)
    std::optional<std::vector<float>> profile;  // 3.7, normalized radii base to tip; unset: fire.profile
    // A flame silhouette image (3.7: drawn or photographed); loaders resolve it
    // into `profile` and clear it (core/io/profile_image.h). The sim ignores it.
    std::optional<std::string> profile_image;
};

enum class WindType { uniform, source, sink, vortex };

struct WindSettings {
    WindType type = WindType::uniform;
    AnimatedFloat strength{1.0f};       // m/s (uniform) or m^2/s (circular)
    AnimatedVec3 direction{glm::vec3(1.0f, 0.0f, 0.0f)};  // uniform only; normalized
    AnimatedVec3 origin{glm::vec3(0.0f)};                 // circular only
    AnimatedVec3 axis{glm::vec3(0.0f, 1.0f, 0.0f)};       // circular only; normalized
    AnimatedFloat core_radius{0.05f};   // m, circular only: bounds the 1/r law near the axis
};

struct CameraSettings {
    AnimatedVec3 position{glm::vec3(0.0f, 0.45f, 2.2f)};
    AnimatedVec3 look_at{glm::vec3(0.0f, 0.4f, 0.0f)};
    AnimatedVec3 up{glm::vec3(0.0f, 1.0f, 0.0f)};
    AnimatedFloat fov{40.0f};           // vertical field of view, degrees
};

// How a fire particle's temperature becomes colour (docs/rendering.md "Colour").
enum class ColorMode { ramp, blackbody };

// render.mode: splat the fire particles (thesis 4.8), or ray-march the
// frame's volume grid (docs/rendering.md "Volume rendering").
enum class RenderMode { splat, volume };

// The ray marcher of render.mode "volume" (kernels/df_march.h).
struct VolumeRenderSettings {
    float step = 1.0f;                           // voxels between samples along a ray
    AnimatedFloat density_absorption{0.1f};      // the fire's absorption per unit of its coverage
    AnimatedFloat soot_absorption{1.0f};         // a puff's optical depth through its centre per unit of its density
};

// render.motion_blur (docs/rendering.md "Motion blur"): both renderers draw
// what moves where it goes while the shutter is open.
struct MotionBlurSettings {
    bool enabled = false;
    float shutter_open = -0.25f;  // frames from the frame's instant (a 180-degree shutter, centred)
    float shutter_close = 0.25f;
};

struct RenderSettings {
    int width = 640;
    int height = 480;
    CameraSettings camera;
    AnimatedFloat particle_size{0.012f};  // billboard diameter, m
    AnimatedFloat exposure{1.0f};
    std::optional<glm::vec3> background;  // unset: transparent PNG; set: opaque PNG, fire over this colour
    bool darkening = true;              // sh_dark: colder particles render darker
    bool alpha_by_age = true;           // sh_alpha: older particles more transparent
    ColorMode color = ColorMode::ramp;  // ramp: the thesis-style hue ramp; blackbody: Planck + CIE 1931
    std::optional<float> white_temperature;  // K; set: blackbody colours adapted to this white (Bradford)
    AnimatedFloat blackbody_exposure{0.0f};  // stops: blackbody emission of a particle at T_i is 2^stops, capped at 1
    bool png = true;
    bool exr = false;
    bool passes = false;  // EXR passes: Z, temperature, motion, emission, smoke (docs/rendering.md "Passes")
    RenderMode mode = RenderMode::splat;
    VolumeRenderSettings volume;
    MotionBlurSettings motion_blur;
};

// LF02's level-1 flow noise (docs/model.md "Noise levels"): a divergence-free
// velocity added to eq. 4.1, whose pattern rises with the gas. Amplitude 0
// (the default for now, see there) gives the thesis' dynamics bit for bit.
struct FlowNoiseSettings {
    AnimatedFloat amplitude{0.0f};  // A, m/s: RMS of each velocity component; 0.3 suits a campfire
    AnimatedFloat scale{0.15f};     // L, m: size of the swirls
    AnimatedFloat speed{2.0f};      // U, m/s: rise speed of the pattern
};

// LF02's level 2 (docs/model.md "Noise levels"): Kolmogorov turbulence in the
// flame's parametric space that displaces coherent fire particles. Amplitude 0
// (the default) leaves every particle where the spline puts it, bit for bit.
struct TurbulenceSettings {
    AnimatedFloat amplitude{0.0f};  // A, m: RMS of each displacement component; 0.01 suits a campfire
    AnimatedFloat scale_max{0.1f};  // l_max, m: largest eddy
    AnimatedFloat scale_min{0.02f}; // l_min, m: smallest eddy (sets the lattice spacing l_min / 2)
    AnimatedFloat speed{0.1f};      // U, m/s: speed of the largest eddies; they turn over in l_max / U
};

struct NoiseSettings {
    FlowNoiseSettings flow;
    TurbulenceSettings turbulence;
};

// Smoke (docs/model.md "Smoke"): soot particles that leave the cooling flame
// (attached tips and separated plumes), drift with the wind and the flow noise,
// rise ever slower, grow and fade; rendered as absorbing over the fire. Off by
// default, so scenes without it keep their bits and their speed.
struct SmokeSettings {
    bool enabled = false;
    AnimatedFloat rate{60.0f};        // particles/s from each attached flame's tip and each plume
    AnimatedFloat lifetime{2.5f};     // s, mean life (each particle's is 0.75-1.25x this)
    AnimatedFloat density{0.15f};     // optical depth through the centre of a puff at birth size
    AnimatedFloat size{0.08f};        // m, puff diameter at birth
    AnimatedFloat growth{0.15f};      // m/s, diameter growth (spreading) with age
    AnimatedFloat rise_speed{0.8f};   // m/s, buoyant rise at birth
    AnimatedFloat rise_decay{1.5f};   // s, e-folding time of the rise
    AnimatedFloat turbulence{0.15f};  // m/s, RMS of the puffs' own curl-noise eddies (4 x size across)
    glm::vec3 color{0.05f, 0.05f, 0.05f};  // linear RGB a fully opaque puff shows (soot is dark)
};

// Volume grids (docs/volumes.md): the particles rasterized each frame for
// `simulate --volumes`; the lattice follows the fire.
struct VolumeSettings {
    float voxel_size = 0.01f;  // m, edge of a voxel
    bool half = false;         // store the VDB's float grids as 16-bit halves
};

struct Scene {
    std::uint32_t seed = 1;
    int frames = 48;
    double fps = 24.0;
    int substeps = 2;                   // Euler substeps per frame; dt = 1 / (fps * substeps)
    DynamicsSettings dynamics;
    SplineSettings spline;
    SeparationSettings separation;
    FireSettings fire;
    NoiseSettings noise;
    SmokeSettings smoke;
    std::vector<EmitterSettings> emitters;
    std::vector<WindSettings> wind;
    RenderSettings render;
    VolumeSettings volume;
};

}  // namespace dragonfire::core
