#include "cli/diagnostics.h"

#include <iostream>

namespace dragonfire::cli {

namespace {

void print_prefixed(std::string_view kind, std::string_view message)
{
    std::cerr << program_name << ": " << kind << message << '\n' << std::flush;
}

}  // namespace

void print_error(std::string_view message) { print_prefixed("error: ", message); }
void print_warning(std::string_view message) { print_prefixed("warning: ", message); }
void print_note(std::string_view message) { print_prefixed("", message); }

}  // namespace dragonfire::cli
