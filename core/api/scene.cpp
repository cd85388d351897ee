#include "dragonfire/scene.h"

#include "core/api/scene_data.h"
#include "core/io/profile_image.h"

#include <filesystem>

#include <string>
#include <utility>

namespace dragonfire {

namespace detail {

std::vector<Problem> to_public(const std::vector<core::SceneProblem>& problems, std::size_t unlisted)
{
    std::vector<Problem> result;
    result.reserve(problems.size() + (unlisted > 0 ? 1 : 0));
    for (const core::SceneProblem& problem : problems) result.push_back({problem.path, problem.message});
    if (unlisted > 0) result.push_back({"", "... and " + std::to_string(unlisted) + " more problems"});
    return result;
}

namespace {

// The overrides are held to their keys' rules, then the whole scene is
// validated as a file would be: a scene may have been changed since it was read.
std::vector<core::SceneProblem> problems_of(const SceneData& data, core::Scene& scene, std::size_t& unlisted)
{
    scene = data.scene;
    unlisted = 0;
    std::vector<core::SceneProblem> problems = core::apply_overrides(scene, data.overrides);
    if (!problems.empty()) return problems;
    return core::validate_scene(scene, &unlisted);
}

}  // namespace

core::Scene checked_scene(const SceneData& data)
{
    core::Scene scene;
    std::size_t unlisted = 0;
    const std::vector<core::SceneProblem> problems = problems_of(data, scene, unlisted);
    if (!problems.empty()) throw SceneError(to_public(problems, unlisted));
    return scene;
}

}  // namespace detail

namespace {

core::Scene accepted(core::SceneParseResult result)
{
    if (!result.problems.empty() || !result.scene) {
        throw SceneError(detail::to_public(result.problems, result.unlisted));
    }
    return std::move(*result.scene);
}

// Emitters' profile images become their profiles (the scene reader opens no
// file); relative paths are taken from `folder`.
core::Scene with_profile_images(core::Scene scene, const std::filesystem::path& folder)
{
    const std::vector<core::SceneProblem> problems = core::resolve_profile_images(scene, folder);
    if (!problems.empty()) throw SceneError(detail::to_public(problems));
    return scene;
}

}  // namespace

Scene::Scene() : data_(std::make_unique<detail::SceneData>())
{
    data_->scene.emitters.emplace_back();
}
Scene::~Scene() = default;
Scene::Scene(const Scene& other) : data_(std::make_unique<detail::SceneData>(*other.data_)) {}
Scene& Scene::operator=(const Scene& other)
{
    if (this != &other) *data_ = *other.data_;
    return *this;
}
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

Scene Scene::from_file(const std::string& path)
{
    Scene scene;
    scene.data_->scene =
        with_profile_images(accepted(core::parse_scene_file(path)), std::filesystem::path(path).parent_path());
    return scene;
}

Scene Scene::from_json(const std::string& json_text)
{
    Scene scene;
    // A scene given as text has no folder: relative image paths are taken from the working directory.
    scene.data_->scene = with_profile_images(accepted(core::parse_scene_text(json_text)), {});
    return scene;
}

std::vector<Problem> Scene::problems() const
{
    core::Scene scene;
    std::size_t unlisted = 0;
    const std::vector<core::SceneProblem> problems = detail::problems_of(*data_, scene, unlisted);
    return detail::to_public(problems, unlisted);
}

void Scene::validate() const { detail::checked_scene(*data_); }

int Scene::frames() const
{
    return data_->overrides.frames ? static_cast<int>(*data_->overrides.frames) : data_->scene.frames;
}
void Scene::set_frames(int frames) { data_->overrides.frames = frames; }
std::uint32_t Scene::seed() const
{
    return data_->overrides.seed ? static_cast<std::uint32_t>(*data_->overrides.seed) : data_->scene.seed;
}
void Scene::set_seed(std::uint32_t seed) { data_->overrides.seed = seed; }
double Scene::fps() const { return data_->scene.fps; }
int Scene::particles_per_segment() const { return data_->scene.fire.particles_per_segment; }
int Scene::width() const { return data_->scene.render.width; }
int Scene::height() const { return data_->scene.render.height; }

}  // namespace dragonfire
