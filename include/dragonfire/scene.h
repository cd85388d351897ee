// A scene: every parameter of the model (docs/scene-format.md), read from a
// file or a JSON string (from Python: a dict), or the defaults, and edited.
#pragma once

#include "dragonfire/error.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dragonfire {

namespace detail {
struct SceneData;
}

class Scene {
public:
    // The defaults of docs/scene-format.md with one default emitter.
    Scene();
    ~Scene();
    Scene(const Scene& other);
    Scene& operator=(const Scene& other);
    Scene(Scene&&) noexcept;
    Scene& operator=(Scene&&) noexcept;

    // Read and validate; throw SceneError with every problem, each
    // `json.path: message (expected ...)` exactly as `dragonfire validate`
    // prints it (from_file also refuses unreadable, non-regular or oversized files).
    // An emitter's relative `profile_image` is read from the scene file's
    // folder (from_file) or from the working directory (from_json).
    static Scene from_file(const std::string& path);
    static Scene from_json(const std::string& json_text);

    // Every problem of the scene as it stands now; empty when it is valid.
    // The same rules and messages as a file, including the memory budget.
    std::vector<Problem> problems() const;
    // Throws SceneError when problems() is not empty.
    void validate() const;

    // Settings a pipeline sets per shot, like the CLI's --frames and --seed.
    // Setters do not validate: problems(), validate() or Simulation's
    // constructor hold the value to the same rule as the scene file's key.
    int frames() const;
    void set_frames(int frames);
    std::uint32_t seed() const;
    void set_seed(std::uint32_t seed);

    double fps() const;
    int particles_per_segment() const;
    int width() const;   // render resolution, pixels
    int height() const;

    // Internal representation; not part of the stable interface.
    const detail::SceneData& data() const { return *data_; }

private:
    std::unique_ptr<detail::SceneData> data_;
};

}  // namespace dragonfire
