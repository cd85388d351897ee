// The display transform (docs/rendering.md "Display transform"): what turns
// the scene-linear image into the PNG's colours. The splatter's old tone
// curve, 1 - exp(-x) per colour channel, applied only on the way to a
// display-referred file; the sRGB encoding and 8-bit rounding follow in
// core/io/image_io.cpp.
#pragma once

namespace dragonfire::core {

// 1 - exp(-linear) with the splatter's portable exp (kernels/df_splat.h), so
// a PNG holds the same bits it held when the splat finished with this curve.
// NaN and negative light give 0; the result lies in [0, 1].
float display_tone(float linear);

}  // namespace dragonfire::core
