// Reading and validating scene files: JSON text to a Scene, with every problem
// collected as `json.path: what is wrong (expected ...)`. The key names, units
// and ranges here are the ones docs/scene-format.md documents.
#include "core/scene/scene_parse.h"

#include "core/util/text.h"

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <utility>

namespace dragonfire::core {
namespace {

// Insertion-ordered, so unknown keys are reported in file order.
using Json = nlohmann::ordered_json;
using Keys = std::span<const std::string_view>;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Echoes of input ----------------------------------------------------------------

// Longest string value (in bytes) a message quotes whole, and longest key a path shows.
constexpr std::size_t kValueEchoBytes = 40;
constexpr std::size_t kKeyEchoBytes = 64;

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
std::string format_number(double value, int digits = 17)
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

std::string join(Keys keys, std::string_view quote = "")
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

// Valid interval of a number, with its unit, rendered into "(expected ...)".
struct Range {
    double lo = -kInf;
    double hi = kInf;
    bool lo_open = false;
    bool hi_open = false;
    std::string_view unit;
    bool integer = false;

    bool contains(double v) const
    {
        return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    }
    std::string expected() const
    {
        const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
        std::string text = integer ? "an integer" : (has_lo || has_hi) ? "a number" : "a finite number";
        if (has_lo) text += (lo_open ? " > " : " >= ") + format_number(lo);
        if (has_lo && has_hi) text += " and";
        if (has_hi) text += (hi_open ? " < " : " <= ") + format_number(hi);
        if (!unit.empty()) text += ", " + std::string(unit);
        return text;
    }
};

constexpr Range closed(double lo, double hi, std::string_view unit = {}) { return {lo, hi, false, false, unit}; }
constexpr Range above(double lo, double hi, std::string_view unit = {}) { return {lo, hi, true, false, unit}; }
constexpr Range open(double lo, double hi, std::string_view unit = {}) { return {lo, hi, true, true, unit}; }
constexpr Range below(double lo, double hi, std::string_view unit = {}) { return {lo, hi, false, true, unit}; }
constexpr Range counted(double lo, double hi, std::string_view unit = {}) { return {lo, hi, false, false, unit, true}; }

// Bound of every vec3 component (metres, m/s, or unitless for directions and
// colours): far beyond any scene, yet the difference of two keyframes and a
// velocity derived from keyframed positions stay finite as floats.
constexpr double kMaxComponent = 1e6;

// What a vec3 must satisfy beyond "3 numbers".
struct Vec3Rule {
    enum class Kind { any, nonzero, direction, non_negative };
    Kind kind = Kind::any;
    std::string_view form;  // the "(expected ...)" text
    Range component;        // each of x, y, z
};

const Vec3Rule kPoint{Vec3Rule::Kind::any, "an array of exactly 3 numbers [x, y, z], each in [-1e6, 1e6], metres",
                      closed(-kMaxComponent, kMaxComponent, "metres")};
const Vec3Rule kVelocity{Vec3Rule::Kind::any, "an array of exactly 3 numbers [x, y, z], each in [-1e6, 1e6], m/s",
                         closed(-kMaxComponent, kMaxComponent, "m/s")};
const Vec3Rule kDirection{Vec3Rule::Kind::direction,
                          "a non-zero vector of 3 numbers [x, y, z], each in [-1e6, 1e6]; it is normalized",
                          closed(-kMaxComponent, kMaxComponent)};
const Vec3Rule kUp{Vec3Rule::Kind::nonzero, "a non-zero vector of 3 numbers [x, y, z], each in [-1e6, 1e6]",
                   closed(-kMaxComponent, kMaxComponent)};
const Vec3Rule kColor{Vec3Rule::Kind::non_negative, "an array of exactly 3 numbers [r, g, b], each in [0, 1e6]",
                      closed(0.0, kMaxComponent)};

// Keyframe times, seconds: far beyond the longest scene (100000 frames at 1
// fps), and the span between two keys stays finite.
constexpr Range kKeyTime = closed(-1e6, 1e6, "seconds");

// Below this length a direction is treated as zero (it could not be normalized reliably).
constexpr double kMinVectorLength = 1e-6;

// JSON text to a DOM ---------------------------------------------------------

// Paths of literals that overflowed a double, with the text the file has
// there (as messages show it).
using OverflowedLiterals = std::map<std::string, std::string>;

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


// Typed reading with problem collection --------------------------------------

class Checker {
public:
    Checker(SceneParseResult& result, const OverflowedLiterals& overflowed)
        : problems_(result.problems), unlisted_(result.unlisted), overflowed_(overflowed)
    {
    }

    // Beyond kMaxListedProblems a problem is only counted: a file with a
    // million bad values must not cost a million messages.
    void report(std::string path, std::string message)
    {
        ++reported_;
        if (problems_.size() < kMaxListedProblems) {
            problems_.push_back({std::move(path), std::move(message)});
        } else {
            ++unlisted_;
        }
    }

    // True once any problem is known, listed or not (duplicate keys included).
    bool any() const { return !problems_.empty() || unlisted_ > 0; }

    // True once problems are only counted, so a caller can skip composing the message.
    bool full() const { return problems_.size() >= kMaxListedProblems; }
    void count_unlisted()
    {
        ++reported_;
        ++unlisted_;
    }

    // Marks the end of reading: later problems (cross-field rules) do not make a value unclean.
    void finish_reading() { read_problems_ = problems_.size(); }

    // True when reading reported no problem at `path` or inside it. Once
    // problems go unlisted nothing counts as clean: the path may be among them.
    bool clean(const std::string& path) const
    {
        if (unlisted_ > 0) return false;
        const auto end = problems_.begin() + static_cast<std::ptrdiff_t>(std::min(read_problems_, problems_.size()));
        return std::none_of(problems_.begin(), end, [&](const SceneProblem& p) {
            return p.path == path || (p.path.starts_with(path) && p.path.size() > path.size() &&
                                      (p.path[path.size()] == '.' || p.path[path.size()] == '['));
        });
    }

    // A short rendering of a value for messages; never recursive and bounded.
    std::string describe(const Json& value, const std::string& path) const
    {
        if (auto it = overflowed_.find(path); it != overflowed_.end()) return it->second;
        if (value.is_string()) {
            return quoted(value.get_ref<const std::string&>(), kValueEchoBytes);
        }
        if (value.is_object()) return value.empty() ? "{}" : "an object";
        if (value.is_array()) {
            const bool flat = value.size() <= 8 && std::all_of(value.begin(), value.end(), [](const Json& e) {
                                  return e.is_primitive() && !e.is_string();
                              });
            if (!flat) return "an array of " + std::to_string(value.size()) + " elements";
            std::string text = "[";
            for (std::size_t i = 0; i < value.size(); ++i) {
                text += (i ? ", " : "") + describe(value[i], element(path, i));
            }
            return text + "]";
        }
        if (value.is_number_float()) return format_number(value.get<double>());
        return value.dump();
    }

    // "X is not <kind>", or "cannot be animated" for keyframes where none are allowed.
    std::string not_a(const Json& value, const std::string& path, std::string_view kind) const
    {
        if (value.is_object() && value.contains("keyframes")) return "cannot be animated";
        return describe(value, path) + " is not " + std::string(kind);
    }

    bool overflowed(const Json&, const std::string& path, std::string_view expected)
    {
        auto it = overflowed_.find(path);
        if (it == overflowed_.end()) return false;
        report(path, it->second + " is not a finite number (expected " + std::string(expected) + ")");
        return true;
    }

    // Scalars ----------------------------------------------------------------

    // A double, or with `single` a value that also fits (and is range-checked as) a float.
    std::optional<double> number(const Json& v, const std::string& path, const Range& range, bool single = true)
    {
        if (overflowed(v, path, range.expected())) return std::nullopt;
        if (!v.is_number()) {
            report(path, not_a(v, path, "a number") + " (expected " + range.expected() + ")");
            return std::nullopt;
        }
        double x = v.get<double>();
        if (!std::isfinite(x)) {
            report(path, describe(v, path) + " is not a finite number (expected " + range.expected() + ")");
            return std::nullopt;
        }
        if (single && std::fabs(x) <= FLT_MAX) x = static_cast<float>(x);
        if (!range.contains(x) || (single && std::fabs(x) > FLT_MAX)) {
            report(path, describe(v, path) + " is out of range (expected " + range.expected() + ")");
            return std::nullopt;
        }
        return x;
    }

    std::optional<std::int64_t> integer(const Json& v, const std::string& path, const Range& range)
    {
        if (overflowed(v, path, range.expected())) return std::nullopt;
        double x = 0.0;
        if (v.is_number_unsigned()) {
            x = static_cast<double>(v.get<std::uint64_t>());
        } else if (v.is_number_integer()) {
            x = static_cast<double>(v.get<std::int64_t>());
        } else if (v.is_number_float() && std::isfinite(v.get<double>()) && v.get<double>() == std::floor(v.get<double>())) {
            x = v.get<double>();  // 1e3 and 24.0 are integers written as floats
        } else {
            report(path, not_a(v, path, "an integer") + " (expected " + range.expected() + ")");
            return std::nullopt;
        }
        if (!range.contains(x)) {
            report(path, describe(v, path) + " is out of range (expected " + range.expected() + ")");
            return std::nullopt;
        }
        return static_cast<std::int64_t>(x);
    }

    std::optional<bool> boolean(const Json& v, const std::string& path)
    {
        if (overflowed(v, path, "true or false")) return std::nullopt;
        if (!v.is_boolean()) {
            report(path, not_a(v, path, "a boolean") + " (expected true or false)");
            return std::nullopt;
        }
        return v.get<bool>();
    }

    std::optional<std::string> string(const Json& v, const std::string& path, std::string_view expected)
    {
        if (overflowed(v, path, expected)) return std::nullopt;
        if (!v.is_string()) {
            report(path, not_a(v, path, "a string") + " (expected " + std::string(expected) + ")");
            return std::nullopt;
        }
        return v.get<std::string>();
    }

    std::optional<glm::vec3> vec3(const Json& v, const std::string& path, const Vec3Rule& rule)
    {
        if (overflowed(v, path, rule.form)) return std::nullopt;
        if (!v.is_array() || v.size() != 3) {
            report(path, not_a(v, path, "a vec3") + " (expected " + std::string(rule.form) + ")");
            return std::nullopt;
        }
        double c[3];
        bool ok = true;
        for (std::size_t i = 0; i < 3; ++i) {
            const std::optional<double> x = number(v[i], element(path, i), rule.component);
            ok = ok && x.has_value();
            c[i] = x.value_or(0.0);
        }
        if (!ok) return std::nullopt;
        const double length = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        const bool needs_length = rule.kind == Vec3Rule::Kind::direction || rule.kind == Vec3Rule::Kind::nonzero;
        if (needs_length && !(length > kMinVectorLength)) {
            report(path, describe(v, path) + " has zero length (expected " + std::string(rule.form) + ")");
            return std::nullopt;
        }
        if (rule.kind == Vec3Rule::Kind::direction) {
            for (double& x : c) x /= length;
        }
        return glm::vec3(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
    }

    // Objects and arrays -----------------------------------------------------

    // Checks that `v` is an object and that each key is one of `keys` (or
    // "comment"), suggesting the closest valid key for a typo.
    bool object(const Json& v, const std::string& path, Keys keys)
    {
        if (!v.is_object()) {
            const std::string what = path.empty() ? "the scene file holds " + describe(v, path) + ", which"
                                                  : describe(v, path);
            report(path, what + " is not an object (expected an object with keys " + join(keys) + ")");
            return false;
        }
        for (auto it = v.begin(); it != v.end(); ++it) {
            const std::string& key = it.key();
            if (key == "comment" || std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
            if (full()) {
                count_unlisted();
                continue;
            }
            report(child(path, key), "unknown key (expected " + std::string(keys.size() == 1 ? "only " : "one of ") +
                                         join(keys) + suggestion(key, keys) + ")");
        }
        return true;
    }

    // Checks that `v` is an array of `lo`..`hi` elements; `what` names one.
    bool array(const Json& v, const std::string& path, std::size_t lo, std::size_t hi, std::string_view what)
    {
        const std::string expected =
            "(expected an array of " + std::to_string(lo) + " to " + std::to_string(hi) + " " + std::string(what) + ")";
        if (overflowed(v, path, expected)) return false;
        if (!v.is_array()) {
            report(path, not_a(v, path, "an array") + " " + expected);
            return false;
        }
        if (v.size() < lo || v.size() > hi) {
            report(path, (v.empty() ? std::string("is empty")
                                       : "has " + std::to_string(v.size()) + (v.size() == 1 ? " element" : " elements")) + " " +
                             expected);
            return false;
        }
        return true;
    }

    // Keyframes ----------------------------------------------------------------

    // {"keyframes": [[t, value], ...]}: at least one key, t finite and strictly
    // increasing, each value read (and range-checked) by `read_value`.
    template <class T, class ReadValue>
    std::optional<Animated<T>> keyframes(const Json& v, const std::string& path, std::string_view value_form,
                                         ReadValue read_value)
    {
        static constexpr std::string_view kKeys[] = {"keyframes"};
        const std::string shape = "{\"keyframes\": [[t, value], ...]} with t in seconds and each value " +
                                  std::string(value_form);
        const std::size_t before = reported_;
        object(v, path, kKeys);
        const auto list = v.find("keyframes");
        if (list == v.end()) {
            report(path, "keyframe object without \"keyframes\" (expected " + shape + ")");
            return std::nullopt;
        }
        const std::string list_path = child(path, "keyframes");
        if (!list->is_array() || list->empty()) {
            report(list_path, (list->is_array() ? std::string("has no keys") : not_a(*list, list_path, "an array")) +
                                  " (expected at least one [t, value] key)");
            return std::nullopt;
        }
        std::vector<std::pair<double, T>> keys;
        std::optional<double> previous;
        for (std::size_t i = 0; i < list->size(); ++i) {
            const Json& key = (*list)[i];
            const std::string key_path = element(list_path, i);
            if (!key.is_array() || key.size() != 2) {
                report(key_path, not_a(key, key_path, "a [t, value] pair") +
                                     " (expected an array of exactly 2: time in seconds, then " +
                                     std::string(value_form) + ")");
                continue;
            }
            const std::string time_path = element(key_path, 0);
            const std::optional<double> t = number(key[0], time_path, kKeyTime, false);
            if (t && previous && *t <= *previous) {
                report(time_path, "time " + format_number(*t) + " is not after key " + std::to_string(i - 1) +
                                      "'s time " + format_number(*previous) + " (expected strictly increasing times)");
            }
            if (t) previous = t;
            std::optional<T> value = read_value(key[1], element(key_path, 1));
            if (t && value) keys.emplace_back(*t, *value);
        }
        if (reported_ != before) return std::nullopt;
        return Animated<T>(std::move(keys));
    }

    std::optional<AnimatedFloat> animated_float(const Json& v, const std::string& path, const Range& range)
    {
        auto read = [&](const Json& value, const std::string& p) -> std::optional<float> {
            const std::optional<double> x = number(value, p, range);
            return x ? std::optional<float>(static_cast<float>(*x)) : std::nullopt;
        };
        if (v.is_object()) return keyframes<float>(v, path, range.expected(), read);
        const std::optional<float> x = read(v, path);
        return x ? std::optional<AnimatedFloat>(*x) : std::nullopt;
    }

    std::optional<AnimatedVec3> animated_vec3(const Json& v, const std::string& path, const Vec3Rule& rule)
    {
        auto read = [&](const Json& value, const std::string& p) { return vec3(value, p, rule); };
        if (!v.is_object()) {
            const std::optional<glm::vec3> x = read(v, path);
            return x ? std::optional<AnimatedVec3>(*x) : std::nullopt;
        }
        std::optional<AnimatedVec3> animated = keyframes<glm::vec3>(v, path, rule.form, read);
        if (animated && rule.kind == Vec3Rule::Kind::direction) {
            // Linear interpolation between opposite unit vectors passes through zero.
            const auto& keys = animated->keys();
            for (std::size_t i = 1; i < keys.size(); ++i) {
                if (glm::dot(keys[i - 1].second, keys[i].second) <= -1.0f + 1e-6f) {
                    report(element(element(child(path, "keyframes"), i), 1),
                           "is opposite to key " + std::to_string(i - 1) +
                               "'s direction, so the interpolated direction passes through zero (expected "
                               "consecutive directions less than 180 degrees apart)");
                    return std::nullopt;
                }
            }
        }
        return animated;
    }

    // Optional fields: read `key` of `object` when present, assign on success --

    void set(const Json& obj, const std::string& path, std::string_view key, const Range& range, AnimatedFloat& out)
    {
        if (auto it = obj.find(key); it != obj.end()) {
            if (auto x = animated_float(*it, child(path, key), range)) out = std::move(*x);
        }
    }
    void set(const Json& obj, const std::string& path, std::string_view key, const Vec3Rule& rule, AnimatedVec3& out)
    {
        if (auto it = obj.find(key); it != obj.end()) {
            if (auto x = animated_vec3(*it, child(path, key), rule)) out = std::move(*x);
        }
    }
    void set(const Json& obj, const std::string& path, std::string_view key, const Vec3Rule& rule, glm::vec3& out)
    {
        if (auto it = obj.find(key); it != obj.end()) {
            if (auto x = vec3(*it, child(path, key), rule)) out = *x;
        }
    }
    template <class Int>
        requires std::is_integral_v<Int> && (!std::is_same_v<Int, bool>)
    void set(const Json& obj, const std::string& path, std::string_view key, const Range& range, Int& out)
    {
        if (auto it = obj.find(key); it != obj.end()) {
            if (auto x = integer(*it, child(path, key), range)) out = static_cast<Int>(*x);
        }
    }
    void set(const Json& obj, const std::string& path, std::string_view key, bool& out)
    {
        if (auto it = obj.find(key); it != obj.end()) {
            if (auto x = boolean(*it, child(path, key))) out = *x;
        }
    }

private:
    std::vector<SceneProblem>& problems_;
    std::size_t& unlisted_;
    std::size_t reported_ = 0;
    const OverflowedLiterals& overflowed_;
    std::size_t read_problems_ = std::numeric_limits<std::size_t>::max();
};

// The schema -------------------------------------------------------------------

constexpr Range kWeight = closed(-100.0, 100.0);
constexpr Range kTemperature = above(0.0, 10000.0, "kelvin");

void read_dynamics(Checker& c, const Json& v, DynamicsSettings& d)
{
    static constexpr std::string_view kKeys[] = {
        "wind_weight", "diffusion_weight", "source_weight", "buoyancy_weight", "thermal_expansion",
        "ambient_temperature", "gravity", "diffusion", "start_temperature", "start_age", "cooling",
        "aging", "max_age"};
    const std::string path = "dynamics";
    if (!c.object(v, path, kKeys)) return;
    c.set(v, path, "wind_weight", kWeight, d.wind_weight);
    c.set(v, path, "diffusion_weight", kWeight, d.diffusion_weight);
    c.set(v, path, "source_weight", kWeight, d.source_weight);
    c.set(v, path, "buoyancy_weight", kWeight, d.buoyancy_weight);
    c.set(v, path, "thermal_expansion", closed(0.0, 1.0, "1/K"), d.thermal_expansion);
    c.set(v, path, "ambient_temperature", kTemperature, d.ambient_temperature);
    c.set(v, path, "gravity", closed(0.0, 100.0, "m/s^2"), d.gravity);
    c.set(v, path, "diffusion", closed(0.0, 1.0, "m/(s^0.5 K)"), d.diffusion);
    c.set(v, path, "start_temperature", kTemperature, d.start_temperature);
    // Its upper bound is max_age, checked with the other cross-field rules.
    c.set(v, path, "start_age", below(0.0, 1000.0, "seconds"), d.start_age);
    c.set(v, path, "cooling", closed(0.0, 1e6, "K/s"), d.cooling);
    c.set(v, path, "aging", above(0.0, 100.0, "seconds of age per second"), d.aging);
    c.set(v, path, "max_age", above(0.0, 1000.0, "seconds"), d.max_age);
}

void read_spline(Checker& c, const Json& v, SplineSettings& s)
{
    static constexpr std::string_view kKeys[] = {"growth", "control_points", "tension", "sampling"};
    const std::string path = "spline";
    if (!c.object(v, path, kKeys)) return;
    c.set(v, path, "growth", counted(1, 1000, "frames between new segments"), s.growth);
    c.set(v, path, "control_points", counted(0, 64, "per segment"), s.control_points);
    c.set(v, path, "tension", above(0.0, 10.0), s.tension);
    c.set(v, path, "sampling", counted(2, 10000, "samples per curve piece"), s.sampling);
}

void read_separation(Checker& c, const Json& v, SeparationSettings& s)
{
    static constexpr std::string_view kKeys[] = {"enabled", "persistent_height", "intermittent_height",
                                                 "max_height", "plume_lifetime", "frequency"};
    const std::string path = "separation";
    if (!c.object(v, path, kKeys)) return;
    constexpr Range kHeight = closed(0.0, 1000.0, "metres");
    c.set(v, path, "enabled", s.enabled);
    c.set(v, path, "persistent_height", kHeight, s.persistent_height);
    c.set(v, path, "intermittent_height", kHeight, s.intermittent_height);
    c.set(v, path, "max_height", kHeight, s.max_height);
    c.set(v, path, "plume_lifetime", closed(0.0, 60.0, "seconds"), s.plume_lifetime);
    if (auto it = v.find("frequency"); it != v.end() && !it->is_null()) {
        if (auto f = c.animated_float(*it, child(path, "frequency"), above(0.0, 1000.0, "Hz, or null for automatic"))) {
            s.frequency = std::move(*f);
        }
    }
}

void read_fire(Checker& c, const Json& v, FireSettings& f)
{
    static constexpr std::string_view kKeys[] = {"particles_per_segment", "profile", "radius_scale"};
    const std::string path = "fire";
    if (!c.object(v, path, kKeys)) return;
    c.set(v, path, "particles_per_segment", counted(0, 10000000), f.particles_per_segment);
    if (auto it = v.find("profile"); it != v.end()) {
        const std::string profile_path = child(path, "profile");
        if (c.array(*it, profile_path, 2, 4096, "numbers in [0, 1], normalized radii from base to tip")) {
            std::vector<float> profile;
            for (std::size_t i = 0; i < it->size(); ++i) {
                if (auto r = c.number((*it)[i], element(profile_path, i), closed(0.0, 1.0, "normalized radius"))) {
                    profile.push_back(static_cast<float>(*r));
                }
            }
            if (profile.size() == it->size()) f.profile = std::move(profile);
        }
    }
    c.set(v, path, "radius_scale", above(0.0, 100.0, "multiples of the emitter radius"), f.radius_scale);
}

void read_emitter(Checker& c, const Json& v, const std::string& path, EmitterSettings& e)
{
    static constexpr std::string_view kKeys[] = {"name", "position", "velocity", "splines", "radius"};
    if (!c.object(v, path, kKeys)) return;
    if (auto it = v.find("name"); it != v.end()) {
        if (auto name = c.string(*it, child(path, "name"), "a string label")) e.name = std::move(*name);
    }
    c.set(v, path, "position", kPoint, e.position);
    if (auto it = v.find("velocity"); it != v.end() && !it->is_null()) {
        if (auto velocity = c.animated_vec3(*it, child(path, "velocity"), kVelocity)) e.velocity = std::move(*velocity);
    }
    c.set(v, path, "splines", counted(1, 1000), e.splines);
    c.set(v, path, "radius", above(0.0, 100.0, "metres"), e.radius);
}

constexpr std::string_view kWindTypes[] = {"uniform", "source", "sink", "vortex"};
constexpr std::string_view kWindKeys[] = {"type", "strength", "direction", "origin", "axis", "core_radius"};
constexpr std::string_view kUniformKeys[] = {"type", "strength", "direction"};
constexpr std::string_view kCircularKeys[] = {"type", "strength", "origin", "axis", "core_radius"};

void read_wind(Checker& c, const Json& v, const std::string& path, WindSettings& w)
{
    if (!c.object(v, path, kWindKeys)) return;
    const std::string type_path = child(path, "type");
    const std::string types = "one of " + join(kWindTypes, "\"");
    std::optional<WindType> type;
    std::string type_name;
    if (auto it = v.find("type"); it == v.end()) {
        c.report(type_path, "missing (expected " + types + ")");
    } else if (auto name = c.string(*it, type_path, types)) {
        const auto found = std::find(std::begin(kWindTypes), std::end(kWindTypes), *name);
        if (found == std::end(kWindTypes)) {
            c.report(type_path, c.describe(*it, type_path) + " is not a wind type (expected " + types +
                                    suggestion(*name, kWindTypes) + ")");
        } else {
            type = static_cast<WindType>(found - std::begin(kWindTypes));
            type_name = *name;
            w.type = *type;
        }
    }

    // With a known type, a key of the other kind of field is a mistake worth naming.
    const bool uniform = type == WindType::uniform;
    const Keys applicable = uniform ? Keys(kUniformKeys) : Keys(kCircularKeys);
    auto used = [&](std::string_view key) {
        if (!type || v.find(key) == v.end()) return true;
        if (std::find(applicable.begin(), applicable.end(), key) != applicable.end()) return true;
        c.report(child(path, key), "not used by a " + type_name + " field (expected only " + join(applicable) + ")");
        return false;
    };
    c.set(v, path, "strength", closed(-1e4, 1e4, "m/s for uniform, m^2/s for circular fields"), w.strength);
    if (used("direction")) c.set(v, path, "direction", kDirection, w.direction);
    if (used("origin")) c.set(v, path, "origin", kPoint, w.origin);
    if (used("axis")) c.set(v, path, "axis", kDirection, w.axis);
    // At least 1 mm: a field's speed at its core, strength / (2 pi core_radius), stays bounded.
    if (used("core_radius")) c.set(v, path, "core_radius", closed(1e-3, 1000.0, "metres"), w.core_radius);
}

void read_render(Checker& c, const Json& v, RenderSettings& r)
{
    static constexpr std::string_view kKeys[] = {"width", "height", "camera", "particle_size", "exposure",
                                                 "background", "darkening", "alpha_by_age", "png", "exr"};
    static constexpr std::string_view kCameraKeys[] = {"position", "look_at", "up", "fov"};
    const std::string path = "render";
    if (!c.object(v, path, kKeys)) return;
    c.set(v, path, "width", counted(1, 16384, "pixels"), r.width);
    c.set(v, path, "height", counted(1, 16384, "pixels"), r.height);
    if (auto it = v.find("camera"); it != v.end()) {
        const std::string camera_path = child(path, "camera");
        if (c.object(*it, camera_path, kCameraKeys)) {
            c.set(*it, camera_path, "position", kPoint, r.camera.position);
            c.set(*it, camera_path, "look_at", kPoint, r.camera.look_at);
            c.set(*it, camera_path, "up", kUp, r.camera.up);
            c.set(*it, camera_path, "fov", open(0.0, 180.0, "degrees, vertical"), r.camera.fov);
        }
    }
    c.set(v, path, "particle_size", above(0.0, 100.0, "metres"), r.particle_size);
    c.set(v, path, "exposure", closed(0.0, 1e6), r.exposure);
    if (v.contains("background")) {
        glm::vec3 colour(0.0f);
        c.set(v, path, "background", kColor, colour);
        r.background = colour;
    }
    c.set(v, path, "darkening", r.darkening);
    c.set(v, path, "alpha_by_age", r.alpha_by_age);
    c.set(v, path, "png", r.png);
    c.set(v, path, "exr", r.exr);
}

// Cross-field rules --------------------------------------------------------------

// Times at which two piecewise-linear values can first break a relation: t=0
// and every key time of either (between keys both are linear, so checking the
// ends of each piece is enough).
template <class A, class B>
std::vector<double> check_times(const Animated<A>& a, const Animated<B>& b)
{
    std::set<double> times{0.0};
    for (const auto& key : a.keys()) times.insert(key.first);
    for (const auto& key : b.keys()) times.insert(key.first);
    return {times.begin(), times.end()};
}

std::string at_time(double t) { return " at t=" + format_number(t) + " s"; }

// An animated value at increasing times, exactly as Animated::at gives it,
// in one pass over the keys: at() searches from the first key, so calling it
// at every key time of a long animation would cost quadratic time.
template <class T>
class IncreasingSampler {
public:
    explicit IncreasingSampler(const Animated<T>& value) : keys_(value.keys()) {}

    T at(double time)
    {
        if (keys_.size() == 1 || time <= keys_.front().first) return keys_.front().second;
        if (time >= keys_.back().first) return keys_.back().second;
        while (keys_[hi_].first < time) ++hi_;  // earlier times left hi_ at or before this one's key
        const auto& [t0, v0] = keys_[hi_ - 1];
        const auto& [t1, v1] = keys_[hi_];
        const float f = static_cast<float>((time - t0) / (t1 - t0));
        return v0 + (v1 - v0) * f;
    }

private:
    const std::vector<std::pair<double, T>>& keys_;
    std::size_t hi_ = 1;
};

// Reports `path_a` when `holds(a(t), b(t))` fails, once, at the first such time.
template <class Holds>
void require(Checker& c, const AnimatedFloat& a, const std::string& path_a, const AnimatedFloat& b,
             const std::string& path_b, Holds holds, std::string_view failure, std::string_view rule)
{
    if (!c.clean(path_a) || !c.clean(path_b)) return;  // already reported; the defaults would mislead
    IncreasingSampler<float> sample_a(a), sample_b(b);
    for (double t : check_times(a, b)) {
        const float va = sample_a.at(t), vb = sample_b.at(t);
        if (!holds(va, vb)) {
            c.report(path_a, format_float(va) + " is " + std::string(failure) + " " + path_b + " (" + format_float(vb) +
                                 ")" + at_time(t) + " (expected " + std::string(rule) + ")");
            return;
        }
    }
}

void check_camera(Checker& c, const CameraSettings& camera)
{
    const std::string path = "render.camera";
    if (!c.clean(path)) return;
    std::set<double> times{0.0};
    for (const AnimatedVec3* v : {&camera.position, &camera.look_at, &camera.up}) {
        for (const auto& key : v->keys()) times.insert(key.first);
    }
    bool look_reported = false, up_reported = false;
    IncreasingSampler<glm::vec3> look_at(camera.look_at), position(camera.position), up_at(camera.up);
    for (double t : times) {
        const glm::dvec3 view = glm::dvec3(look_at.at(t)) - glm::dvec3(position.at(t));
        const glm::dvec3 up(up_at.at(t));
        const double view_length = glm::length(view), up_length = glm::length(up);
        if (!(view_length > kMinVectorLength)) {
            if (!look_reported) {
                c.report(path + ".look_at", "equals render.camera.position" + at_time(t) +
                                                " (expected a point the camera looks at, away from its position)");
            }
            look_reported = true;
            continue;
        }
        // sin of the angle between up and the view direction; 1e-3 is about 0.06 degrees.
        if (!up_reported && !(glm::length(glm::cross(view / view_length, up / up_length)) > 1e-3)) {
            c.report(path + ".up", "is parallel to the view direction (look_at - position)" + at_time(t) +
                                       " (expected an up vector not parallel to the view direction)");
            up_reported = true;
        }
    }
}

void check_relations(Checker& c, const Scene& s)
{
    const DynamicsSettings& d = s.dynamics;
    require(c, d.start_temperature, "dynamics.start_temperature", d.ambient_temperature,
            "dynamics.ambient_temperature", [](float a, float b) { return a >= b; }, "below",
            "start_temperature >= ambient_temperature");
    require(c, d.start_age, "dynamics.start_age", d.max_age, "dynamics.max_age",
            [](float a, float b) { return a < b; }, "not below", "start_age < max_age");
    const SeparationSettings& p = s.separation;
    require(c, p.intermittent_height, "separation.intermittent_height", p.persistent_height,
            "separation.persistent_height", [](float a, float b) { return a > b; }, "not above",
            "intermittent_height > persistent_height");
    require(c, p.max_height, "separation.max_height", p.intermittent_height, "separation.intermittent_height",
            [](float a, float b) { return a >= b; }, "below", "max_height >= intermittent_height");
    check_camera(c, s.render.camera);
}

// Memory budget ------------------------------------------------------------------

constexpr std::uint64_t kU64Max = std::numeric_limits<std::uint64_t>::max();

std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) { return a > kU64Max - b ? kU64Max : a + b; }
std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b)
{
    return (a != 0 && b > kU64Max / a) ? kU64Max : a * b;
}

// Bytes of one spline point: x, y, z, temperature, age, vx, vy, vz (float)
// and spline and point ids (uint32), as in core/backend.h's PointArrays.
constexpr std::uint64_t kPointBytes = 8 * sizeof(float) + 2 * sizeof(std::uint32_t);
// One fire candidate: x, y, z, temperature, age written out, plus working space.
constexpr std::uint64_t kCandidateBytes = 5 * sizeof(float) + 8;
// One arc-length table per spline: 256 samples of 12 floats (kernels/df_types.h).
constexpr std::uint64_t kArcTableBytes = 256 * 12 * sizeof(float);
// Three RGBA float images: the frame, its accumulation and the output copy.
constexpr std::uint64_t kPixelBytes = 16 * 3;
constexpr std::uint64_t kMaxCandidates = 0xFFFFFFFFull;  // fire particle indices are 32-bit

// Everything in the estimate except the particles_per_segment term.
struct FrameBudget {
    std::uint64_t candidates_per_particle = 0;  // candidates per frame for each particles_per_segment
    std::uint64_t bytes_without_fire = 0;
};

float lowest(const AnimatedFloat& v)
{
    float m = v.keys().front().second;
    for (const auto& key : v.keys()) m = std::min(m, key.second);
    return m;
}

float highest(const AnimatedFloat& v)
{
    float m = v.keys().front().second;
    for (const auto& key : v.keys()) m = std::max(m, key.second);
    return m;
}

FrameBudget frame_budget(const Scene& scene)
{
    const DynamicsSettings& d = scene.dynamics;
    // Worst case over keyframes: the longest life in the slowest aging.
    const double life = std::max(0.0, static_cast<double>(highest(d.max_age)) - lowest(d.start_age));
    const double age_per_segment = static_cast<double>(lowest(d.aging)) * scene.spline.growth / scene.fps;
    double segments_real = 2.0;
    if (life > 0.0) segments_real = age_per_segment > 0.0 ? std::ceil(life / age_per_segment) + 2.0 : kInf;
    const std::uint64_t segments =
        std::isfinite(segments_real) && segments_real < 0x1p62 ? static_cast<std::uint64_t>(segments_real) : (1ull << 62);

    std::uint64_t splines = 0;
    for (const EmitterSettings& e : scene.emitters) splines = saturating_add(splines, static_cast<std::uint64_t>(std::max(e.splines, 0)));
    splines = saturating_mul(splines, 2);  // each attached spline may have a separated plume beside it

    const std::uint64_t points =
        saturating_add(saturating_mul(segments, static_cast<std::uint64_t>(std::max(scene.spline.control_points, 0)) + 1), 1);
    const std::uint64_t per_spline = saturating_add(saturating_mul(points, kPointBytes), kArcTableBytes);
    const std::uint64_t pixels = saturating_mul(static_cast<std::uint64_t>(std::max(scene.render.width, 0)),
                                                static_cast<std::uint64_t>(std::max(scene.render.height, 0)));
    return {saturating_mul(splines, segments),
            saturating_add(saturating_mul(splines, per_spline), saturating_mul(pixels, kPixelBytes))};
}

std::string gib(std::uint64_t bytes)
{
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.1f GiB", static_cast<double>(bytes) / (1024.0 * 1024.0 * 1024.0));
    return buffer;
}

// Memory limits ------------------------------------------------------------------

namespace fs = std::filesystem;

// The memory a frame may use, and which limit set it.
struct MemoryLimit {
    std::uint64_t bytes = 0;
    std::string reason;  // e.g. "80% of physical memory"; empty when no limit could be read
};

std::uint64_t page_bytes()
{
    const long size = sysconf(_SC_PAGE_SIZE);
    return size > 0 ? static_cast<std::uint64_t>(size) : 4096;
}

std::uint64_t physical_memory_bytes()
{
    const long pages = sysconf(_SC_PHYS_PAGES);
    return pages > 0 ? saturating_mul(static_cast<std::uint64_t>(pages), page_bytes()) : 0;
}

// A cgroup limit file: bytes, or nullopt for "max", no file or no limit.
std::optional<std::uint64_t> read_limit_file(const fs::path& file)
{
    std::ifstream in(file);
    std::string text;
    if (!(in >> text) || text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    errno = 0;
    const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
    // cgroup v1 writes "no limit" as the largest page-aligned signed 64-bit number.
    if (errno != 0 || value >= (1ull << 62)) return std::nullopt;
    return value;
}

struct CgroupMount {
    std::string root;  // the hierarchy's path that is mounted
    fs::path point;    // where it is mounted
};

// The cgroup v2 hierarchy, or the v1 hierarchy with the memory controller, from /proc/self/mountinfo.
std::optional<CgroupMount> cgroup_mount(bool v2)
{
    std::ifstream in("/proc/self/mountinfo");
    for (std::string line; std::getline(in, line);) {
        const std::size_t dash = line.find(" - ");
        if (dash == std::string::npos) continue;
        std::istringstream head(line.substr(0, dash)), tail(line.substr(dash + 3));
        std::string id, parent, device, root, point, type, source, options;
        head >> id >> parent >> device >> root >> point;
        tail >> type >> source >> options;
        const bool memory = ("," + options + ",").find(",memory,") != std::string::npos;
        if (v2 ? type == "cgroup2" : type == "cgroup" && memory) return CgroupMount{root, point};
    }
    return std::nullopt;
}

// This process's cgroup in the v2 hierarchy, or in the v1 memory hierarchy, from /proc/self/cgroup.
std::optional<std::string> own_cgroup(bool v2)
{
    std::ifstream in("/proc/self/cgroup");
    for (std::string line; std::getline(in, line);) {
        const std::size_t first = line.find(':'), second = line.find(':', first + 1);
        if (first == std::string::npos || second == std::string::npos) continue;
        const std::string controllers = line.substr(first + 1, second - first - 1);
        const bool memory = ("," + controllers + ",").find(",memory,") != std::string::npos;
        if (v2 ? line.compare(0, first, "0") == 0 && controllers.empty() : memory) return line.substr(second + 1);
    }
    return std::nullopt;
}

// The smallest `file_name` limit from the hierarchy's root down to this
// process's cgroup: a parent's limit binds its children too.
std::optional<std::uint64_t> cgroup_limit(bool v2, const char* file_name)
{
    const std::optional<CgroupMount> mount = cgroup_mount(v2);
    const std::optional<std::string> group = own_cgroup(v2);
    if (!mount || !group) return std::nullopt;
    // Without a cgroup namespace the path is absolute in the hierarchy, and a
    // container's mount shows only its own subtree.
    std::string relative = *group;
    if (mount->root != "/" && relative.starts_with(mount->root)) relative.erase(0, mount->root.size());
    std::optional<std::uint64_t> smallest;
    fs::path dir = mount->point;
    auto consider = [&] {
        if (const auto limit = read_limit_file(dir / file_name)) {
            smallest = std::min(smallest.value_or(kU64Max), *limit);
        }
    };
    consider();
    for (const fs::path& part : fs::path(relative).relative_path()) {
        if (part == "..") return smallest;
        dir /= part;
        consider();
    }
    return smallest;
}

// Address space this process has mapped now (code, libraries, heap).
std::uint64_t mapped_bytes()
{
    std::ifstream in("/proc/self/statm");
    std::uint64_t pages = 0;
    in >> pages;
    return saturating_mul(pages, page_bytes());
}

// RLIMIT_AS (ulimit -v) limits address space, not memory: what a frame may
// use is the limit less what is mapped now, less what starts after the scene
// is checked and reserves address space it barely touches: an OpenCL runtime
// (PoCL maps some hundreds of MiB of compiler and libraries) and thread
// stacks (8 MiB each by default; OpenMP and PoCL start one per hardware
// thread). glibc's per-thread malloc arenas (64 MiB reserved each, made only
// when threads allocate at the same time) are not counted: reserving them
// too would leave nothing under a tight limit on a many-core machine, and a
// run that still runs out fails cleanly with a runtime error.
std::optional<MemoryLimit> address_space_limit()
{
    rlimit limit{};
    if (getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return std::nullopt;
    const std::uint64_t threads = std::max(1u, std::thread::hardware_concurrency());
    const std::uint64_t reserved = saturating_add(mapped_bytes(), saturating_add(256ull << 20, threads * (8ull << 20)));
    const std::uint64_t total = limit.rlim_cur;
    return MemoryLimit{total - std::min(total, reserved),
                       "RLIMIT_AS, ulimit -v, of " + gib(total) + " less " + gib(reserved) +
                           " mapped now or kept for runtimes and thread stacks"};
}

// The smallest of physical memory, the cgroup's memory limit and RLIMIT_AS,
// each as the share of it a frame may use.
MemoryLimit memory_limit()
{
    std::vector<MemoryLimit> limits;
    if (const std::uint64_t physical = physical_memory_bytes(); physical > 0) {
        limits.push_back({physical / 5 * 4, "80% of physical memory"});
    }
    if (const auto v2 = cgroup_limit(true, "memory.max")) {
        limits.push_back({*v2 / 5 * 4, "80% of the cgroup memory limit, memory.max, of " + gib(*v2)});
    }
    if (const auto v1 = cgroup_limit(false, "memory.limit_in_bytes")) {
        limits.push_back({*v1 / 5 * 4, "80% of the cgroup memory limit, memory.limit_in_bytes, of " + gib(*v1)});
    }
    if (auto as = address_space_limit()) limits.push_back(std::move(*as));
    MemoryLimit smallest;  // no reason: no limit is known
    for (MemoryLimit& limit : limits) {
        if (smallest.reason.empty() || limit.bytes < smallest.bytes) smallest = std::move(limit);
    }
    return smallest;
}

// Refuses a scene whose frame would not fit in memory or in 32-bit indices,
// naming the largest particles_per_segment that would.
void check_budget(Checker& c, const Scene& scene)
{
    const FrameBudget budget = frame_budget(scene);
    const std::uint64_t pps = static_cast<std::uint64_t>(scene.fire.particles_per_segment);
    const std::uint64_t needed = estimate_frame_bytes(scene);
    const MemoryLimit memory = memory_limit();
    const bool known = !memory.reason.empty();
    const std::uint64_t limit = memory.bytes;
    const std::string path = "fire.particles_per_segment";
    const std::string limit_text = "the limit of " + gib(limit) + " (" + memory.reason + ")";

    const bool over_memory = known && needed > limit;
    if (over_memory && budget.bytes_without_fire > limit) {
        c.report("", "the scene needs about " + gib(budget.bytes_without_fire) +
                         " per frame even without fire particles, more than " + limit_text +
                         " (expected fewer emitter splines or control points, a faster aging or larger growth, "
                         "or a smaller image)");
        return;
    }
    const std::uint64_t per = std::max<std::uint64_t>(budget.candidates_per_particle, 1);
    std::uint64_t fits = kMaxCandidates / per;
    if (known) fits = std::min(fits, (limit - std::min(limit, budget.bytes_without_fire)) / saturating_mul(per, kCandidateBytes));
    const std::string advice = " (expected particles_per_segment <= " + std::to_string(fits) + " for this scene)";
    if (over_memory) {
        c.report(path, std::to_string(pps) + " needs about " + gib(needed) + " per frame, more than " + limit_text + advice);
        return;
    }
    const std::uint64_t candidates = saturating_mul(budget.candidates_per_particle, pps);
    if (candidates > kMaxCandidates) {
        c.report(path, std::to_string(pps) + " gives up to " + std::to_string(candidates) +
                           " fire candidates per frame, more than the 4294967295 that 32-bit indices address" + advice);
    }
}

// The whole scene ----------------------------------------------------------------

constexpr Range kSeedRange = counted(0, 4294967295.0);
constexpr Range kFramesRange = counted(1, 100000);
// At least 1 fps: dt = 1 / (fps * substeps) and the scene's length, frames / fps, stay small and finite.
constexpr Range kFpsRange = closed(1.0, 1000.0, "frames per second");

Scene read_scene(Checker& c, const Json& root)
{
    static constexpr std::string_view kKeys[] = {"seed",       "frames", "fps",     "substeps", "dynamics", "spline",
                                                 "separation", "fire",   "emitters", "wind",    "render"};
    Scene scene;
    if (!c.object(root, "", kKeys)) return scene;
    c.set(root, "", "seed", kSeedRange, scene.seed);
    c.set(root, "", "frames", kFramesRange, scene.frames);
    if (auto it = root.find("fps"); it != root.end()) {
        if (auto fps = c.number(*it, "fps", kFpsRange, false)) scene.fps = *fps;
    }
    c.set(root, "", "substeps", counted(1, 100, "Euler substeps per frame"), scene.substeps);
    if (auto it = root.find("dynamics"); it != root.end()) read_dynamics(c, *it, scene.dynamics);
    if (auto it = root.find("spline"); it != root.end()) read_spline(c, *it, scene.spline);
    if (auto it = root.find("separation"); it != root.end()) read_separation(c, *it, scene.separation);
    if (auto it = root.find("fire"); it != root.end()) read_fire(c, *it, scene.fire);

    if (auto it = root.find("emitters"); it == root.end()) {
        c.report("emitters", "missing (expected an array of 1 to 1000 emitter objects)");
    } else if (c.array(*it, "emitters", 1, 1000, "emitter objects")) {
        scene.emitters.resize(it->size());
        for (std::size_t i = 0; i < it->size(); ++i) read_emitter(c, (*it)[i], element("emitters", i), scene.emitters[i]);
    }
    if (auto it = root.find("wind"); it != root.end() && c.array(*it, "wind", 0, 64, "wind field objects")) {
        scene.wind.resize(it->size());
        for (std::size_t i = 0; i < it->size(); ++i) read_wind(c, (*it)[i], element("wind", i), scene.wind[i]);
    }
    if (auto it = root.find("render"); it != root.end()) read_render(c, *it, scene.render);
    return scene;
}

// The rules over the whole scene: the cross-field rules and, for an otherwise
// valid scene (only there the estimate means something), the memory budget.
void check_whole_scene(Checker& c, const Scene& scene)
{
    check_relations(c, scene);
    if (!c.any()) check_budget(c, scene);
}

// Scene files ----------------------------------------------------------------------

std::string file_kind(mode_t mode)
{
    if (S_ISDIR(mode)) return "is a directory";
    if (S_ISFIFO(mode)) return "is a FIFO (named pipe)";
    if (S_ISCHR(mode)) return "is a character device";
    if (S_ISBLK(mode)) return "is a block device";
    if (S_ISSOCK(mode)) return "is a socket";
    return "is not a regular file";
}

class FileDescriptor {
public:
    explicit FileDescriptor(int fd) : fd_(fd) {}
    ~FileDescriptor()
    {
        if (fd_ >= 0) ::close(fd_);
    }
    FileDescriptor(const FileDescriptor&) = delete;
    FileDescriptor& operator=(const FileDescriptor&) = delete;
    int get() const { return fd_; }

private:
    int fd_;
};

}  // namespace

SceneParseResult parse_scene_text(std::string_view json_text)
{
    SceneParseResult result;
    OverflowedLiterals overflowed;
    const std::optional<Json> root = read_json(json_text, result, overflowed);
    if (!root) return result;
    Checker checker(result, overflowed);
    Scene scene = read_scene(checker, *root);
    checker.finish_reading();
    check_whole_scene(checker, scene);
    if (!checker.any()) result.scene = std::move(scene);
    return result;
}

SceneParseResult parse_scene_file(const std::filesystem::path& file)
{
    const std::string mib = std::to_string(kMaxSceneFileBytes >> 20) + " MiB";
    const std::string limit = std::to_string(kMaxSceneFileBytes) + " bytes (" + mib + ")";
    auto refused = [&](const std::string& reason, const std::string& expected) {
        SceneParseResult result;
        result.problems.push_back({"", "cannot read scene file " + echo_text(file.string(), 4096) + ": " + reason +
                                           " (expected " + expected + ")"});
        return result;
    };
    const std::string readable = "a readable JSON scene file";
    const std::string regular = "a regular file holding a JSON scene";
    const std::string small = "a JSON scene file of at most " + mib;
    // Checked before opening: opening a FIFO for reading waits for a writer.
    struct stat info {};
    if (::stat(file.c_str(), &info) != 0) return refused(std::strerror(errno), readable);
    if (!S_ISREG(info.st_mode)) return refused(file_kind(info.st_mode), regular);
    // O_NONBLOCK: were the file swapped for a FIFO since, open would not wait, and fstat refuses it.
    const FileDescriptor fd(::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK));
    if (fd.get() < 0) return refused(std::strerror(errno), readable);
    if (::fstat(fd.get(), &info) != 0) return refused(std::strerror(errno), readable);
    if (!S_ISREG(info.st_mode)) return refused(file_kind(info.st_mode), regular);
    const auto size = static_cast<std::uintmax_t>(std::max<off_t>(info.st_size, 0));
    if (size > kMaxSceneFileBytes) {
        return refused("is " + std::to_string(size) + " bytes, more than the " + limit + " a scene may have", small);
    }
    std::string text;
    text.reserve(static_cast<std::size_t>(size));
    // The size is checked again while reading: the file may grow meanwhile.
    char buffer[65536];
    for (;;) {
        const ssize_t n = ::read(fd.get(), buffer, sizeof buffer);
        if (n == 0) break;
        if (n < 0) {
            if (errno == EINTR) continue;
            return refused(std::strerror(errno), readable);
        }
        if (text.size() + static_cast<std::size_t>(n) > kMaxSceneFileBytes) {
            return refused("grew past " + limit + " while being read", small);
        }
        text.append(buffer, static_cast<std::size_t>(n));
    }
    return parse_scene_text(text);
}

std::vector<SceneProblem> apply_overrides(Scene& scene, const TopLevelOverrides& overrides)
{
    SceneParseResult result;
    const OverflowedLiterals none;
    Checker checker(result, none);
    Scene changed = scene;
    if (overrides.frames) {
        if (auto frames = checker.integer(Json(*overrides.frames), "frames", kFramesRange)) {
            changed.frames = static_cast<int>(*frames);
        }
    }
    if (overrides.seed) {
        if (auto seed = checker.integer(Json(*overrides.seed), "seed", kSeedRange)) {
            changed.seed = static_cast<std::uint32_t>(*seed);
        }
    }
    checker.finish_reading();
    check_whole_scene(checker, changed);
    if (!checker.any()) scene = std::move(changed);
    return std::move(result.problems);
}

std::string echo_text(std::string_view text, std::size_t max_bytes) { return unquoted(text, max_bytes); }

std::uint64_t estimate_frame_bytes(const Scene& scene)
{
    const FrameBudget budget = frame_budget(scene);
    const std::uint64_t pps = static_cast<std::uint64_t>(std::max(scene.fire.particles_per_segment, 0));
    return saturating_add(budget.bytes_without_fire,
                          saturating_mul(saturating_mul(budget.candidates_per_particle, pps), kCandidateBytes));
}

}  // namespace dragonfire::core
