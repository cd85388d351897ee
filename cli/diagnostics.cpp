#include "cli/diagnostics.h"

#include "core/util/text.h"

#include "cli/exit_status.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <iostream>
#include <system_error>
#include <vector>

namespace dragonfire::cli {
using namespace dragonfire::core;

namespace {

void print_prefixed(std::string_view kind, std::string_view message)
{
    std::cerr << program_name << ": " << kind << one_line(message) << '\n' << std::flush;
}

// Length of the well-formed UTF-8 sequence at text[i] (RFC 3629: no overlong
// forms, no surrogates, nothing above U+10FFFF), or 0 when there is none.
std::size_t utf8_sequence(std::string_view text, std::size_t i)
{
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned char lead = byte(i);
    if (lead < 0x80) return 1;
    std::size_t length = 0;
    unsigned char low = 0x80, high = 0xBF;  // the range of the second byte
    if (lead >= 0xC2 && lead <= 0xDF) {
        length = 2;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
        length = 3;
        if (lead == 0xE0) low = 0xA0;
        if (lead == 0xED) high = 0x9F;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
        length = 4;
        if (lead == 0xF0) low = 0x90;
        if (lead == 0xF4) high = 0x8F;
    } else {
        return 0;
    }
    if (i + length > text.size() || byte(i + 1) < low || byte(i + 1) > high) return 0;
    for (std::size_t k = 2; k < length; ++k)
        if ((byte(i + k) & 0xC0) != 0x80) return 0;
    return length;
}

bool is_line_break(char c) { return c == '\n' || c == '\r'; }
bool is_blank(char c) { return c == '\n' || c == '\r' || c == ' ' || c == '\t'; }

void append_escaped_byte(std::string& out, unsigned char c)
{
    char hex[8];
    std::snprintf(hex, sizeof hex, "\\x%02X", c);
    out += hex;
}

// The common body of one_line and echo_argument; join_lines turns each run of
// line breaks and the blanks around them into " | " instead of escaping them.
std::string escaped(std::string_view text, std::size_t max_bytes, bool join_lines)
{
    std::string out;
    std::size_t i = 0;
    while (i < text.size() && out.size() < max_bytes) {
        const char c = text[i];
        if (join_lines && is_line_break(c)) {
            while (!out.empty() && (out.back() == ' ' || out.back() == '\t')) out.pop_back();
            while (i < text.size() && is_blank(text[i])) ++i;
            if (!out.empty() && i < text.size()) out += " | ";
            continue;
        }
        const auto u = static_cast<unsigned char>(c);
        const std::size_t length = utf8_sequence(text, i);
        if (c == '\t' && join_lines) {
            out += ' ';
        } else if (length == 0 || u < 0x20 || u == 0x7F) {
            append_escaped_byte(out, u);
        } else {
            out.append(text.substr(i, length));
            i += length;
            continue;
        }
        ++i;
    }
    if (i < text.size()) out += "... (" + std::to_string(text.size() - i) + " more bytes)";
    return out;
}

// Names are compared without their dashes and case: "-Partciles" still finds "--particles".
std::string bare_name(std::string_view name)
{
    name.remove_prefix(std::min(name.find_first_not_of('-'), name.size()));
    std::string lowered(name);
    std::transform(lowered.begin(), lowered.end(), lowered.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return lowered;
}

// Edits a typo of a name this long may plausibly have: one in a short name,
// up to three in a long one.
std::size_t plausible_edits(std::size_t length) { return length <= 4 ? 1 : length <= 8 ? 2 : 3; }

// Longer input is no typo of any option or command name, and comparing it
// would only cost time.
constexpr std::size_t kLongestTypo = 64;

}  // namespace

void print_error(std::string_view message) { print_prefixed("error: ", message); }
void print_warning(std::string_view message) { print_prefixed("warning: ", message); }
void print_note(std::string_view message) { print_prefixed("", message); }

std::string one_line(std::string_view message, std::size_t max_bytes) { return escaped(message, max_bytes, true); }

std::string echo_argument(std::string_view text, std::size_t max_bytes) { return escaped(text, max_bytes, false); }

std::string nearest_name(std::string_view typed, std::span<const std::string> candidates)
{
    const std::string name = bare_name(typed.substr(0, typed.find('=')));  // --partciles=3 is still --partciles
    if (name.empty() || name.size() > kLongestTypo) return {};
    std::string best;
    std::size_t best_distance = 0;
    for (const std::string& candidate : candidates) {
        const std::string bare = bare_name(candidate);
        const std::size_t distance = edit_distance(name, bare);
        if (distance > plausible_edits(bare.size()) || distance >= bare.size()) continue;
        if (best.empty() || distance < best_distance) {
            best = candidate;
            best_distance = distance;
        }
    }
    return best;
}

long long parse_decimal(std::string_view option, std::string_view text, long long low, long long high,
                        std::string_view expected)
{
    const std::string where = std::string(option) + ": ";
    const std::string shown = text.empty() ? std::string("an empty value") : echo_argument(text);
    const std::string expectation = " (expected " + std::string(expected) + ")";
    const std::size_t digits_from = !text.empty() && text.front() == '-' ? 1 : 0;
    const bool decimal = text.size() > digits_from && text.find_first_not_of("0123456789", digits_from) == text.npos;
    long long value = 0;
    const auto [end, error] = decimal ? std::from_chars(text.data(), text.data() + text.size(), value, 10)
                                      : std::from_chars_result{text.data(), std::errc::invalid_argument};
    if (!decimal || (error != std::errc() && error != std::errc::result_out_of_range) ||
        end != text.data() + text.size())
        throw InvalidInput(where + shown + " is not a decimal integer" + expectation);
    if (error == std::errc::result_out_of_range || value < low || value > high)
        throw InvalidInput(where + shown + " is out of range" + expectation);
    return value;
}

}  // namespace dragonfire::cli
