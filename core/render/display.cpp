#include "core/render/display.h"

#include "kernels/df_splat.h"

namespace dragonfire::core {

float display_tone(float linear) { return df_splat_tone(linear); }

}  // namespace dragonfire::core
