// Blackbody emission colours (issue 9 item 1): Planck's law integrated against
// the CIE 1931 2-degree colour-matching functions -> XYZ -> linear Rec.709,
// optionally Bradford-adapted to the white of a chosen blackbody (the
// dark-adapted look of Nguyen, Fedkiw & Jensen 2002). make_render_params folds
// the result into df_render_params::blackbody, the table every backend's
// splat reads (kernels/df_splat.h), so all of them stay bit-exact.
#pragma once

#include <array>
#include <optional>

#include "kernels/df_render.h"

namespace dragonfire::core {

using Rgb = std::array<double, 3>;
using Xyz = std::array<double, 3>;

// XYZ of a blackbody at kelvin (relative: Planck radiance with c1 = 1, summed
// over 380-780 nm at 10 nm). 0 for kelvin <= 0 or non-finite.
Xyz blackbody_xyz(double kelvin);

// CIE 1931 xy chromaticity of an XYZ (0, 0 for black).
std::array<double, 2> chromaticity(const Xyz& xyz);

// Linear Rec.709 (D65 white) <-> XYZ.
Rgb xyz_to_rec709(const Xyz& xyz);
Xyz rec709_to_xyz(const Rgb& rgb);

// Linear Rec.709 of a blackbody at kelvin, same relative scale as
// blackbody_xyz; with white_kelvin set, Bradford-adapted so that the blackbody
// at white_kelvin maps to the D65 white (neutral grey). May hold negative
// components (outside the Rec.709 gamut, e.g. below ~1200 K).
Rgb blackbody_rec709(double kelvin, std::optional<double> white_kelvin);

// Fills p->blackbody for temperatures T0 + (Ti - T0) k / (DF_BLACKBODY_SIZE - 1):
// per node the colour divided by its largest component (negative ones clipped
// to 0) and -ln(intensity), intensity = that largest component relative to the
// node at Ti, times 2^stops, capped at 1 (one splat contribution never exceeds
// 1 per channel). planck_intensity false: every node has intensity
// min(2^stops, 1) (colour only, for render.darkening off).
void fill_blackbody_table(double ambient_kelvin, double start_kelvin, std::optional<double> white_kelvin,
                          double stops, bool planck_intensity, df_render_params* p);

}  // namespace dragonfire::core
