// Separation and flicker (thesis 3.6, 4.6): when a flame reaches the
// intermittent region it is tested at the breakaway frequency; a test succeeds
// with probability D(h), and a success cuts the flame at a normally
// distributed height, the part above becoming a short-lived buoyant plume.
#pragma once

#include "core/model/catmull_rom.h"
#include "core/model/scene.h"
#include "core/model/spline.h"

#include <cstdint>

namespace dragonfire::core {

// Eq. 3.3 with its missing square restored: the normal CDF with mean |Vc|/f
// and sigma (H_i - H_p)/2, in closed form (erfc); 1 above H_max.
double breakaway_probability(double height, double mean_speed, double frequency, double persistent_height,
                             double intermittent_height, double max_height);

// The puffing rule's D(h) (docs/model.md deviation 10): the normal CDF of the
// cut height of eqs. 3.4-3.5, i.e. the chance that the pinch height drawn for
// a test lies below the flame's tip; 1 above H_max.
double puffing_probability(double height, double persistent_height, double intermittent_height, double max_height);

// Drysdale's breakaway rate for a circular source of radius r: 0.5 sqrt(g / 2r).
double breakaway_frequency(double gravity, double radius);

// Eqs. 3.4-3.5: the cut height's mean and standard deviation.
double cut_height_mean(double persistent_height, double intermittent_height);
double cut_height_sigma(double persistent_height, double intermittent_height);

// Standard normal number by Box-Muller (Algorithm 5.2 corrected: the root
// covers only -2 ln r1, with r1 in (0, 1]), from two uniform numbers.
double box_muller(double r1, double r2);

// The random numbers of one breakaway test, all drawn from the counter-based
// generator keyed by (seed, spline id, test index).
struct BreakawayDraws {
    double test;      // uniform [0,1): compared with D(h)
    double normal;    // standard normal: the cut height
    double lifetime;  // uniform [0,1]: i of the plume lifetime A i^3
};
BreakawayDraws breakaway_draws(std::uint32_t seed, std::uint32_t spline_id, std::uint32_t test_index);

// What one breakaway test sees: the flame's height (arc length) h, the
// region heights, |Vc| and the breakaway frequency f.
struct BreakawayTest {
    SeparationRule rule = SeparationRule::puffing;
    double height = 0.0;
    double persistent_height = 0.0;
    double intermittent_height = 0.0;
    double max_height = 0.0;
    double mean_speed = 0.0;  // |Vc|, m/s (thesis rule only)
    double frequency = 0.0;   // f, Hz (thesis rule only)
};

// Whether a due test is made at all: puffing once the flame reaches H_p (the
// intermittent region), thesis once it exceeds H_i (3.6).
bool breakaway_tested(const BreakawayTest& test);

// A due test: the arc length to cut at, or a negative value when the flame
// stays whole. The cut is the eq. 3.4-3.5 draw, clamped into [H_p, 0.98 h]
// (the plume is never empty) and to at most H_max (the flame's height limit).
double breakaway_cut(const BreakawayTest& test, const BreakawayDraws& draws);

// Cuts spline at arc length cut_length (0 < cut_length < its length). The lower
// part stays in `spline` ending in a new end point at the cut; the returned
// spline is the upper part starting with a copy of that point. Attributes at
// the cut are interpolated. The plume is not re-sampled (3.6). scratch is
// reused between calls.
Spline split_spline(Spline& spline, float cut_length, float tension, int samples, ResampleScratch& scratch);

// Shortens spline to arc length `length` (0 < length < its length) and drops
// the part above: that gas has burnt out, it makes no plume.
void trim_spline(Spline& spline, float length, float tension, int samples, ResampleScratch& scratch);

}  // namespace dragonfire::core
