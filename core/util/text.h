// Text helpers shared by the scene reader and the command line: cutting
// input without splitting a UTF-8 character, and the distance that ranks
// "did you mean" suggestions.
#pragma once

#include <cstddef>
#include <string_view>

namespace dragonfire::core {

// The longest prefix of `text` of at most `max_bytes` that does not split a
// UTF-8 character: it ends before a byte that is not a continuation byte.
std::string_view utf8_prefix(std::string_view text, std::size_t max_bytes);

// Optimal string alignment distance: insertions, deletions, substitutions
// and swaps of two adjacent characters, each one edit.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace dragonfire::core
