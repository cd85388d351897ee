// JSON text to a DOM that knows every value's path, and the pieces every
// message is made of: paths, echoes of input, numbers in their shortest form.
// Internal to core/scene: it exposes nlohmann types.
#pragma once

#include "core/scene/scene_parse.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace dragonfire::core::scene_detail {

// Insertion-ordered, so unknown keys are reported in file order.
using Json = nlohmann::ordered_json;
using Keys = std::span<const std::string_view>;

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Longest string value (in bytes) a message quotes whole, and longest key a path shows.
inline constexpr std::size_t kValueEchoBytes = 40;
inline constexpr std::size_t kKeyEchoBytes = 64;

// `text` as a JSON string literal that is valid UTF-8 and one line: invalid
// bytes become U+FFFD and control characters are escaped. Text over
// `max_bytes` keeps as many whole characters as fit before a closing "…".
std::string quoted(std::string_view text, std::size_t max_bytes);
std::string unquoted(std::string_view text, std::size_t max_bytes);
// A key as a path shows it: most keys are plain ASCII and shown as they are.
std::string shown_key(std::string_view key);

std::string child(const std::string& path, std::string_view key);
std::string element(const std::string& path, std::size_t index);

// Readable form: integers without a fraction, others in the fewest digits
// (up to `digits`) that read back as the same double, with a compact exponent
// ("1e-06" -> "1e-6").
std::string format_number(double value, int digits = 17);
// A stored float, in the fewest digits that read back as the same float (0.55f reads "0.55").
std::string format_float(float value);

std::string join(Keys keys, std::string_view quote = "");
// `; did you mean "x"?` for the closest candidate within 2 edits, else "".
std::string suggestion(std::string_view typed, Keys candidates);

// Paths of literals that overflowed a double, with the text the file has
// there (as messages show it).
using OverflowedLiterals = std::map<std::string, std::string>;

// Parses `text`. A syntax error or too deep a nesting is the one problem
// reported; otherwise the problems are the duplicate keys, and literals beyond
// double range are recorded in `overflowed` for the schema check.
std::optional<Json> read_json(std::string_view text, SceneParseResult& result, OverflowedLiterals& overflowed);

}  // namespace dragonfire::core::scene_detail
