// Calibration of a flame from its heat-release rate Q (kW) and burner diameter
// D = 2r (m), by the fire-plume correlations of docs/model.md "Calibration from
// a heat-release rate": Heskestad's mean flame height, McCaffrey's regions and
// centreline speed, Cetegen & Ahmed's puffing frequency.
#pragma once

#include "core/model/scene.h"

#include <set>
#include <string>

namespace dragonfire::core {

// Heskestad: L = 0.235 Q^(2/5) - 1.02 D, m.
double heskestad_flame_height(double q_kw, double diameter);
// McCaffrey's continuous / intermittent boundary, z = 0.08 Q^(2/5), m.
double mccaffrey_persistent_height(double q_kw);
// McCaffrey's intermittent / plume boundary, z = 0.2 Q^(2/5), m.
double mccaffrey_intermittent_height(double q_kw);
// McCaffrey's centreline gas speed at height z above the burner, m/s:
// u / Q^(1/5) = 6.84 (z/Q^(2/5))^(1/2), 1.93, 1.12 (z/Q^(2/5))^(-1/3).
double mccaffrey_centreline_speed(double height, double q_kw);
// Cetegen & Ahmed's puffing frequency f = 1.5 D^(-1/2), Hz.
double cetegen_ahmed_frequency(double diameter);

// The rise of the McCaffrey buoyancy form (df_mccaffrey_rise): acceleration a
// of the continuous region (u^2 = 2 a z, so a = 6.84^2 / 2, whatever Q), the
// intermittent speed u_i = 1.93 Q^(1/5) and the start of the plume region.
struct PlumeRise {
    float acceleration = 23.3928f;  // m/s^2
    float speed = 1.0f;             // m/s
    float plume_height = 1.0f;      // m
};
PlumeRise mccaffrey_plume(double q_kw);
// Height reached tau seconds after leaving the burner, and its inverse.
double plume_rise(const PlumeRise& plume, double tau);
double plume_rise_time(const PlumeRise& plume, double height);

// The mean height, seen at frame ends frame_time apart, of an attached flame
// that is cut once per period at clamp(N(mu, sigma), H_p, H_max) (eqs.
// 3.4-3.5) and regrows at `speed` up to `top`: the saw-tooth the separation
// rule makes, averaged over the cut draw.
double mean_attached_height(double top, double persistent_height, double intermittent_height, double max_height,
                            double speed, double period, double frame_time);

// Everything the calibration sets, for one emitter.
struct FlameCalibration {
    double flame_height = 0.0;         // Heskestad's L (clamped, see the doc), m
    double persistent_height = 0.0;    // H_p, m
    double intermittent_height = 0.0;  // H_i, m
    double max_height = 0.0;           // H_max = L, m
    double frequency = 0.0;            // f, Hz
    double top_height = 0.0;           // the uncut flame's length, m: mean_attached_height(top) = L
    double max_age = 0.0;              // t_max that lets the gas reach top_height, s
    PlumeRise plume;
};
// start_age and aging are the scene's dynamics.start_age and dynamics.aging,
// frame_time 1 / fps (flames are cut and seen at frame ends).
FlameCalibration calibrate_flame(double q_kw, double diameter, double start_age, double aging, double frame_time);

// The emitter that calibrates the scene: the first with a heat-release rate,
// or nullptr. (Heights, t_max and the rise are scene-wide.)
const EmitterSettings* calibrating_emitter(const Scene& scene);
// dynamics.buoyancy, or its default: mccaffrey when an emitter has a
// heat-release rate, thesis otherwise.
BuoyancyForm effective_buoyancy(const Scene& scene);
// The McCaffrey rise the integrator uses: from the calibrating emitter's Q,
// else from Q^(2/5) = H_i / 0.2 (H_i at time t), so the form also works
// without a heat-release rate.
PlumeRise scene_plume(const Scene& scene, double t);

// Sets separation.persistent_height, intermittent_height, max_height,
// frequency and dynamics.max_age from the calibrating emitter, except the keys
// named in explicit_keys (dotted scene paths, e.g. "dynamics.max_age") and a
// frequency that is already set. Does nothing without a heat-release rate.
void apply_calibration(Scene& scene, const std::set<std::string>& explicit_keys);

}  // namespace dragonfire::core
