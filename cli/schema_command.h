// `dragonfire schema`: the scene format from the tables the reader uses, as a
// JSON Schema (draft 2020-12) or as the Markdown tables of docs/scene-format.md.
#pragma once

#include <filesystem>

namespace dragonfire::cli {

struct SchemaOptions {
    bool markdown = false;                // print every generated table between its markers
    std::filesystem::path update_doc;     // rewrite this doc's generated tables in place
};

int run_schema(const SchemaOptions& options);

}  // namespace dragonfire::cli
