// The scene format described from the descriptor tables the reader uses: a
// JSON Schema (draft 2020-12) for editors, and the key tables of
// docs/scene-format.md.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace dragonfire::core {

// The JSON Schema of a scene file, as indented JSON text.
std::string scene_json_schema();

// Names of the generated tables: "scene", "dynamics", ..., "render.camera".
std::vector<std::string> scene_table_names();

// One table as Markdown (header, separator, one line per key, each ending in
// "\n"). Throws std::out_of_range for an unknown name.
std::string scene_markdown_table(std::string_view name);

// `doc` with the text between each "<!-- BEGIN generated: NAME -->" line and
// the next "<!-- END generated -->" line replaced by table NAME. Throws
// std::invalid_argument for an unknown name or a section without its end.
std::string regenerate_scene_tables(std::string_view doc);

}  // namespace dragonfire::core
