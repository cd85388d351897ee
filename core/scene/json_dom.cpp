// JSON text to a DOM with paths, and the message pieces (json_dom.h).
#include "core/scene/json_dom.h"

#include "core/util/text.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unordered_map>
#include <utility>
#include <vector>

namespace dragonfire::core::scene_detail {

// `text` as a JSON string literal that is valid UTF-8 and one line: invalid
// bytes become U+FFFD and control characters are escaped. Text over
// `max_bytes` keeps as many whole characters as fit before a closing "…".
std::string quoted(std::string_view text, std::size_t max_bytes)
{
    constexpr std::string_view kEllipsis = "…";
    const std::size_t room = text.size() <= max_bytes ? max_bytes : max_bytes - std::min(max_bytes, kEllipsis.size());
    std::string shown(utf8_prefix(text, room));
    if (shown.size() < text.size()) shown += kEllipsis;
    std::string literal = Json(std::move(shown)).dump(-1, ' ', false, Json::error_handler_t::replace);
    // JSON leaves DEL (0x7F) unescaped, but it is a control character too.
    for (std::size_t at = literal.find('\x7f'); at != std::string::npos; at = literal.find('\x7f', at)) {
        literal.replace(at, 1, "\\u007f");
    }
    return literal;
}

std::string unquoted(std::string_view text, std::size_t max_bytes)
{
    const std::string literal = quoted(text, max_bytes);
    return literal.substr(1, literal.size() - 2);
}

// A key as a path shows it: most keys are plain ASCII and shown as they are.
std::string shown_key(std::string_view key)
{
    const bool plain = key.size() <= kKeyEchoBytes && std::all_of(key.begin(), key.end(), [](char c) {
                           const auto byte = static_cast<unsigned char>(c);
                           return byte >= 0x20 && byte < 0x7F && c != '"' && c != '\\';
                       });
    return plain ? std::string(key) : unquoted(key, kKeyEchoBytes);
}

// Paths and message pieces -----------------------------------------------------

std::string child(const std::string& path, std::string_view key)
{
    return path.empty() ? shown_key(key) : path + "." + shown_key(key);
}

std::string element(const std::string& path, std::size_t index)
{
    return path + "[" + std::to_string(index) + "]";
}

// Readable form: integers without a fraction, others in the fewest digits
// (up to `digits`) that read back as the same double, with a compact exponent
// ("1e-06" -> "1e-6").
std::string format_number(double value, int digits)
{
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    if (value == std::floor(value) && std::fabs(value) < 1e15) {
        return std::to_string(static_cast<long long>(value));
    }
    char buffer[64];
    for (int precision = 1; precision <= digits; ++precision) {
        std::snprintf(buffer, sizeof buffer, "%.*g", precision, value);
        if (std::strtod(buffer, nullptr) == value) break;
    }
    std::string text = buffer;
    const std::size_t e = text.find('e');
    if (e != std::string::npos) {
        std::size_t digit = e + 1;
        if (text[digit] == '+') text.erase(digit, 1);
        else if (text[digit] == '-') ++digit;
        while (digit + 1 < text.size() && text[digit] == '0') text.erase(digit, 1);
    }
    return text;
}

// A stored float, in the fewest digits that read back as the same float (0.55f reads "0.55").
std::string format_float(float value)
{
    char buffer[32];
    for (int precision = 1; precision < 9; ++precision) {
        std::snprintf(buffer, sizeof buffer, "%.*g", precision, static_cast<double>(value));
        if (std::strtof(buffer, nullptr) == value) return format_number(std::strtod(buffer, nullptr));
    }
    return format_number(value);
}

std::string join(Keys keys, std::string_view quote)
{
    std::string text;
    for (std::size_t i = 0; i < keys.size(); ++i) {
        if (i > 0) text += ", ";
        text += quote;
        text += keys[i];
        text += quote;
    }
    return text;
}

// Text longer than this is no typo of a key or wind type (all are far
// shorter); the bound also keeps the edit-distance table small.
constexpr std::size_t kMaxSuggestionInput = 64;

// `; did you mean "x"?` for the closest candidate within 2 edits, else "".
std::string suggestion(std::string_view typed, Keys candidates)
{
    if (typed.size() > kMaxSuggestionInput) return {};
    std::string lowered(typed);
    std::transform(lowered.begin(), lowered.end(), lowered.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    std::size_t best = 3;
    std::string_view best_key;
    for (std::string_view candidate : candidates) {
        const std::size_t distance = edit_distance(lowered, candidate);
        // A candidate that shares nothing with a short typo is no suggestion.
        if (distance < best && distance < candidate.size()) {
            best = distance;
            best_key = candidate;
        }
    }
    return best_key.empty() ? std::string() : "; did you mean \"" + std::string(best_key) + "\"?";
}

// JSON text to a DOM ---------------------------------------------------------

namespace {

// A number literal too large for a double, by its place among the file's
// number literals.
struct Overflow {
    std::size_t ordinal = 0;
    std::string literal;  // as messages show it
};

// True when `t` is a whole JSON number: -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)?
bool is_json_number(std::string_view t)
{
    std::size_t i = 0;
    auto digit = [&] { return i < t.size() && t[i] >= '0' && t[i] <= '9'; };
    auto digits = [&] {
        const std::size_t start = i;
        while (digit()) ++i;
        return i > start;
    };
    if (i < t.size() && t[i] == '-') ++i;
    if (i < t.size() && t[i] == '0') ++i;
    else if (!digits()) return false;
    if (i < t.size() && t[i] == '.' && (++i, !digits())) return false;
    if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
        ++i;
        if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
        if (!digits()) return false;
    }
    return i == t.size();
}

// nlohmann stops at the first literal beyond double range (1e999), without its
// path. So, before parsing, every such literal is replaced by a same-length 0
// (byte offsets, and so error positions, are kept) and returned by its place
// among the number literals, for DomBuilder to record under its path: the rest
// of the file is still checked and the schema check reports the literal with
// the field's expected range. Outside strings, a run of number characters is
// one literal in any document that parses, so the places match nlohmann's.
std::vector<Overflow> replace_overflowing_literals(std::string& text)
{
    constexpr std::string_view kNumberChars = "0123456789+-.eE";
    std::vector<Overflow> found;
    std::size_t ordinal = 0;
    for (std::size_t i = 0; i < text.size();) {
        const char c = text[i];
        if (c == '"') {
            for (++i; i < text.size() && text[i] != '"'; ++i) i += text[i] == '\\' ? 1 : 0;
            ++i;
            continue;
        }
        if (c != '-' && (c < '0' || c > '9')) {
            ++i;
            continue;
        }
        std::size_t end = i;
        while (end < text.size() && kNumberChars.find(text[end]) != std::string_view::npos) ++end;
        const std::string token = text.substr(i, end - i);
        if (is_json_number(token) && std::isinf(std::strtod(token.c_str(), nullptr))) {
            found.push_back({ordinal, unquoted(token, kValueEchoBytes)});
            text.replace(i, token.size(), "0" + std::string(token.size() - 1, ' '));
        }
        ++ordinal;
        i = end;
    }
    return found;
}

// Builds the document through nlohmann's SAX interface so that it can track
// the JSON path of every value: nlohmann's own DOM parser silently keeps the
// last of duplicate keys and reports overflowing numbers without a path. It
// also bounds the nesting depth, so that no later step (a message, a copy,
// the destructor) can recurse without bound.
class DomBuilder {
public:
    explicit DomBuilder(std::span<const Overflow> overflows) : overflows_(overflows) {}

    Json root;
    std::vector<SceneProblem> duplicates;
    std::size_t unlisted_duplicates = 0;
    OverflowedLiterals overflowed;
    std::optional<SceneProblem> fatal;  // too deep, or a literal out of range that was not replaced
    std::optional<SceneProblem> syntax_error;
    std::size_t error_offset = 0;

    bool null() { return add(Json(nullptr)); }
    bool boolean(bool value) { return add(Json(value)); }
    bool number_integer(Json::number_integer_t value) { return number(Json(value)); }
    bool number_unsigned(Json::number_unsigned_t value) { return number(Json(value)); }
    bool number_float(Json::number_float_t value, const Json::string_t&) { return number(Json(value)); }
    bool string(Json::string_t& value) { return add(Json(std::move(value))); }
    bool binary(Json::binary_t& value) { return add(Json::binary(std::move(value))); }

    bool start_object(std::size_t) { return open(Json::object()); }
    bool start_array(std::size_t) { return open(Json::array()); }
    bool end_object() { return close(); }
    bool end_array() { return close(); }

    // Duplicates are found through a hash of the open object's keys: a linear
    // search per key would make an object with many keys cost quadratic time.
    bool key(Json::string_t& name)
    {
        Frame& top = stack_.back();
        const auto [slot, added] = top.index.try_emplace(name, top.node->size());
        top.duplicate_of = added ? kNoSlot : slot->second;
        top.key = std::move(name);
        if (added) return true;
        if (duplicates.size() < kMaxDuplicates) {
            duplicates.push_back({value_path(), "duplicate key (expected each key at most once in an object)"});
        } else {
            ++unlisted_duplicates;
        }
        return true;
    }

    bool parse_error(std::size_t position, const std::string& last_token, const Json::exception& error)
    {
        if (error.id == 406) {  // a literal beyond double range that replace_overflowing_literals missed
            fatal = SceneProblem{value_path(), unquoted(last_token, kValueEchoBytes) +
                                                   " is not a finite number (expected a finite number)"};
        } else {
            error_offset = position;
            syntax_error = SceneProblem{"", describe_syntax_error(error.what())};
        }
        return false;
    }

private:
    // Enough to show the pattern; the rest are counted.
    static constexpr std::size_t kMaxDuplicates = 100;
    static constexpr std::size_t kNoSlot = std::numeric_limits<std::size_t>::max();

    // One open object or array. Paths are built from the stack only when a
    // problem needs one.
    struct Frame {
        Json* node;
        std::string key;        // objects: the key of the open or next value
        std::size_t count = 0;  // arrays: values added so far
        std::unordered_map<std::string, std::size_t> index{};  // objects: key -> member slot
        std::size_t duplicate_of = kNoSlot;                     // objects: the next value's earlier slot
    };
    std::vector<Frame> stack_;
    Json* last_ = nullptr;  // the value added last
    std::span<const Overflow> overflows_;
    std::size_t next_overflow_ = 0;
    std::size_t numbers_ = 0;  // number literals seen so far

    // The path of the value about to be added to the innermost container.
    std::string value_path() const
    {
        std::string path;
        for (std::size_t i = 0; i < stack_.size(); ++i) {
            const Frame& f = stack_[i];
            const bool innermost = i + 1 == stack_.size();
            // An outer array's open value is the last one added.
            path = f.node->is_object() ? child(path, f.key) : element(path, innermost ? f.count : f.count - 1);
        }
        return path;
    }

    bool number(Json value)
    {
        if (next_overflow_ < overflows_.size() && overflows_[next_overflow_].ordinal == numbers_) {
            overflowed.emplace(value_path(), overflows_[next_overflow_].literal);
            ++next_overflow_;
        }
        ++numbers_;
        return add(std::move(value));
    }

    bool add(Json value)
    {
        if (stack_.empty()) {
            root = std::move(value);
            last_ = &root;
            return true;
        }
        Frame& top = stack_.back();
        if (top.node->is_object()) {
            // The member vector itself: ordered_json's operator[] would search the keys again.
            auto& members = static_cast<Json::object_t::Container&>(top.node->get_ref<Json::object_t&>());
            if (top.duplicate_of != kNoSlot) {
                last_ = &members[top.duplicate_of].second;  // the last of duplicates wins, as in nlohmann
                *last_ = std::move(value);
            } else {
                last_ = &members.emplace_back(top.key, std::move(value)).second;
            }
            return true;
        }
        top.node->push_back(std::move(value));
        ++top.count;
        last_ = &top.node->back();
        return true;
    }

    bool open(Json container)
    {
        if (stack_.size() >= kMaxNestingDepth) {
            const std::string depth = std::to_string(kMaxNestingDepth);
            fatal = SceneProblem{value_path(), "is nested more than " + depth + " levels deep (expected at most " +
                                                   depth + " levels of nested objects and arrays)"};
            return false;
        }
        add(std::move(container));
        stack_.push_back({last_, {}, 0});
        return true;
    }

    bool close()
    {
        stack_.pop_back();
        return true;
    }

    // nlohmann: "[json.exception.parse_error.101] parse error at line 1, column 8:
    // syntax error while parsing object - unexpected '}'; expected string literal".
    // Keeps "unexpected '}'" and the expectation; drops nlohmann's own position
    // (its column is off by one after a newline) and the raw "last read" echo.
    static std::string describe_syntax_error(std::string_view what)
    {
        std::string_view detail = what;
        if (const std::size_t dash = detail.find(" - "); dash != std::string_view::npos) {
            detail.remove_prefix(dash + 3);
        } else if (const std::size_t colon = detail.find(": "); colon != std::string_view::npos) {
            detail.remove_prefix(colon + 2);
        }
        // "last read: '...'" echoes raw input (which may hold "; " itself, or
        // invalid UTF-8) and always comes last: drop it before splitting.
        if (const std::size_t echo = detail.find("last read:"); echo != std::string_view::npos) {
            detail = detail.substr(0, echo);
            while (detail.ends_with(' ') || detail.ends_with(';')) detail.remove_suffix(1);
        }
        std::string reason, expected;
        while (!detail.empty()) {
            const std::size_t cut = detail.find("; ");
            const std::string_view part = detail.substr(0, cut);
            if (part.starts_with("expected ")) expected = part.substr(9);
            else if (!part.starts_with("last read:")) reason += (reason.empty() ? "" : "; ") + std::string(part);
            if (cut == std::string_view::npos) break;
            detail.remove_prefix(cut + 2);
        }
        if (reason.empty()) reason = "syntax error";
        return unquoted(reason, 512) + " (expected " +
               (expected.empty() ? std::string("valid JSON") : unquoted(expected, 512)) + ")";
    }
};

// Line and column (1-based, in UTF-8 characters) of the byte nlohmann stopped at.
std::pair<std::size_t, std::size_t> line_and_column(std::string_view text, std::size_t offset)
{
    // nlohmann reports the count of bytes read, so the offending byte is the last of them.
    std::size_t index = offset > 0 ? offset - 1 : 0;
    index = std::min(index, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < index; ++i) {
        const auto byte = static_cast<unsigned char>(text[i]);
        if (byte == '\n') {
            ++line;
            column = 1;
        } else if ((byte & 0xC0) != 0x80) {  // not a UTF-8 continuation byte
            ++column;
        }
    }
    return {line, column};
}

}  // namespace

// Parses `text`. A syntax error or too deep a nesting is the one problem
// reported; otherwise the problems are the duplicate keys, and literals beyond
// double range are recorded in `overflowed` for the schema check.
std::optional<Json> read_json(std::string_view text, SceneParseResult& result, OverflowedLiterals& overflowed)
{
    // nlohmann takes a NUL byte for the end of the input, which would let
    // "{...}\0anything" pass; JSON text has no place for one.
    if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos) {
        const auto [line, column] = line_and_column(text, nul + 1);
        result.problems.assign(1, SceneProblem{"", "malformed JSON at line " + std::to_string(line) + ", column " +
                                                       std::to_string(column) +
                                                       ": a NUL byte (expected JSON text, which has none)"});
        return std::nullopt;
    }
    std::string work(text);
    const std::vector<Overflow> overflows = replace_overflowing_literals(work);
    DomBuilder dom(overflows);
    if (Json::sax_parse(work, &dom)) {
        result.problems = std::move(dom.duplicates);
        result.unlisted += dom.unlisted_duplicates;
        overflowed = std::move(dom.overflowed);
        return std::move(dom.root);
    }
    if (dom.fatal) {
        result.problems.assign(1, std::move(*dom.fatal));
        return std::nullopt;
    }
    const auto [line, column] = line_and_column(work, dom.error_offset);
    std::string message = "malformed JSON at line " + std::to_string(line) + ", column " + std::to_string(column) +
                          ": " + (dom.syntax_error ? dom.syntax_error->message : "syntax error (expected valid JSON)");
    result.problems.assign(1, SceneProblem{"", std::move(message)});
    return std::nullopt;
}


}  // namespace dragonfire::core::scene_detail
