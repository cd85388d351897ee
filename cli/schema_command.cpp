#include "cli/schema_command.h"

#include "cli/diagnostics.h"
#include "cli/exit_status.h"
#include "core/scene/scene_parse.h"
#include "core/scene/scene_schema.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace dragonfire::cli {
namespace {

std::string shown(const std::filesystem::path& file) { return core::echo_text(file.string(), 4096); }

// Rewrites the generated tables of `doc`; the file is replaced whole (a
// temporary next to it, renamed) and left alone when nothing changed.
int update_doc(const std::filesystem::path& doc)
{
    std::ifstream in(doc, std::ios::binary);
    if (!in) {
        print_error("cannot read " + shown(doc) + " (expected the scene format doc, docs/scene-format.md)");
        return exit_runtime_failure;
    }
    std::stringstream text;
    text << in.rdbuf();
    const std::string before = text.str();
    std::string after;
    try {
        after = core::regenerate_scene_tables(before);
    } catch (const std::invalid_argument& error) {
        print_error(shown(doc) + ": " + error.what());
        return exit_invalid_input;
    }
    if (after == before) {
        std::cout << shown(doc) << ": up to date\n";
        return exit_success;
    }
    std::filesystem::path temporary = doc;
    temporary += ".tmp";
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        out << after;
        out.close();
        if (!out) {
            print_error("cannot write " + shown(temporary));
            return exit_runtime_failure;
        }
    }
    std::error_code error;
    std::filesystem::rename(temporary, doc, error);
    if (error) {
        print_error("cannot replace " + shown(doc) + ": " + error.message());
        return exit_runtime_failure;
    }
    std::cout << shown(doc) << ": tables regenerated\n";
    return exit_success;
}

}  // namespace

int run_schema(const SchemaOptions& options)
{
    if (!options.update_doc.empty()) return update_doc(options.update_doc);
    if (options.markdown) {
        for (const std::string& name : core::scene_table_names()) {
            std::cout << "<!-- BEGIN generated: " << name << " -->\n"
                      << core::scene_markdown_table(name) << "<!-- END generated -->\n\n";
        }
        return exit_success;
    }
    std::cout << core::scene_json_schema();
    return exit_success;
}

}  // namespace dragonfire::cli
