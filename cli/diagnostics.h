// Messages on stderr, each prefixed with the program name so they stay
// attributable inside pipeline logs, and the checks of command-line text that
// produce them.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace dragonfire::cli {

inline constexpr std::string_view program_name = "dragonfire";

// "dragonfire: error: <message>", always one line (see one_line).
void print_error(std::string_view message);
// "dragonfire: warning: <message>", one line.
void print_warning(std::string_view message);
// "dragonfire: <message>", one line.
void print_note(std::string_view message);

// The message as one line of at most about max_bytes: a line break (and the
// indentation after it) becomes " | ", other control characters and bytes
// that are not UTF-8 become \xNN, and a longer text is cut on a character
// boundary with a count of what was left out.
std::string one_line(std::string_view message, std::size_t max_bytes = 4096);

// A user-supplied argument as a message echoes it: escaped like one_line and
// cut to max_bytes (a 100 kB argument is not repeated whole).
std::string echo_argument(std::string_view text, std::size_t max_bytes = 64);

// The candidate a mistyped name most likely meant: the nearest by optimal
// string alignment distance (edits plus adjacent transpositions), compared
// case-insensitively and without leading dashes, when that distance is small
// for the name's length; "" when nothing is that close.
std::string nearest_name(std::string_view typed, std::span<const std::string> candidates);

// A command-line integer: decimal digits only, leading zeros allowed (pipelines
// pass zero-padded frame numbers) and an optional '-' (so -1 is reported as out
// of range, not as garbage); no '+', hex, octal, spaces or suffix. Throws
// InvalidInput "OPTION: TEXT is not a decimal integer (expected EXPECTED)" or
// "OPTION: TEXT is out of range (expected EXPECTED)" outside [low, high].
long long parse_decimal(std::string_view option, std::string_view text, long long low, long long high,
                        std::string_view expected);

}  // namespace dragonfire::cli
