// The shipped campfire (smoke, level-2 turbulence, separation, coherent
// particles) made small for end-to-end runs of the command: fewer frames and
// particles, a small image.
#pragma once

#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

namespace dragonfire::testing {

struct SmallCampfire {
    std::string file = "campfire.json";  // written into the test's folder
    int frames = 14;
    int width = 160, height = 120;
    bool exr = false;
    int seed_offset = 0;  // another seed than the shipped one when not 0
};

inline std::string write_small_campfire(const TempDir& dir, const SmallCampfire& c)
{
    nlohmann::json scene = nlohmann::json::parse(
        read_text(std::filesystem::path(DRAGONFIRE_SOURCE_DIR) / "scenes" / "campfire.json"));
    scene["frames"] = c.frames;
    scene["fire"]["particles_per_segment"] = 300;
    scene["render"]["width"] = c.width;
    scene["render"]["height"] = c.height;
    if (c.exr) scene["render"]["exr"] = true;
    if (c.seed_offset != 0) scene["seed"] = scene.value("seed", 1) + c.seed_offset;
    const std::filesystem::path file = dir / c.file;
    std::ofstream(file) << scene.dump(2);
    return file.string();
}

}  // namespace dragonfire::testing
