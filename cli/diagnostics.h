// Messages on stderr, each prefixed with the program name so they stay
// attributable inside pipeline logs.
#pragma once

#include <string_view>

namespace dragonfire::cli {

inline constexpr std::string_view program_name = "dragonfire";

// "dragonfire: error: <message>"
void print_error(std::string_view message);
// "dragonfire: warning: <message>"
void print_warning(std::string_view message);
// "dragonfire: <message>"
void print_note(std::string_view message);

}  // namespace dragonfire::cli
