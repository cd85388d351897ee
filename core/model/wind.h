// Wind fields of the scene (thesis 4.5), evaluated at a time into the flat
// df_wind blocks the backends integrate with.
#pragma once

#include "core/model/scene.h"
#include "kernels/df_types.h"

#include <glm/vec3.hpp>

namespace dragonfire::core {

df_wind make_wind(const WindSettings& wind, double time);

// Two unit vectors completing axis (unit) to a right-handed orthonormal basis.
void orthonormal_basis(const glm::vec3& axis, glm::vec3& u, glm::vec3& v);

}  // namespace dragonfire::core
