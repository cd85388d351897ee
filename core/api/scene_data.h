// What a public dragonfire::Scene holds: a scene that passed the reader, and
// the per-shot settings set on it since, checked when it is validated.
#pragma once

#include "core/model/scene.h"
#include "core/scene/scene_parse.h"
#include "dragonfire/error.h"

#include <vector>

namespace dragonfire::detail {

struct SceneData {
    core::Scene scene;
    core::TopLevelOverrides overrides;
};

std::vector<Problem> to_public(const std::vector<core::SceneProblem>& problems, std::size_t unlisted = 0);

// The scene with its overrides applied; throws SceneError with every problem.
core::Scene checked_scene(const SceneData& data);

}  // namespace dragonfire::detail
