// Typed reading with problem collection: a value's JSON type, range and
// vec3 rule, each problem as `path: what (expected ...)`; and ParamReader,
// which reads an object key by key and reports the keys nobody read.
// Internal to core/scene.
#pragma once

#include "core/model/animated.h"
#include "core/scene/json_dom.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dragonfire::core::scene_detail {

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

inline constexpr Range closed(double lo, double hi, std::string_view unit = {}) { return {lo, hi, false, false, unit}; }
inline constexpr Range above(double lo, double hi, std::string_view unit = {}) { return {lo, hi, true, false, unit}; }
inline constexpr Range open(double lo, double hi, std::string_view unit = {}) { return {lo, hi, true, true, unit}; }
inline constexpr Range below(double lo, double hi, std::string_view unit = {}) { return {lo, hi, false, true, unit}; }
inline constexpr Range counted(double lo, double hi, std::string_view unit = {}) { return {lo, hi, false, false, unit, true}; }

// Bound of every vec3 component (metres, m/s, or unitless for directions and
// colours): far beyond any scene, yet the difference of two keyframes and a
// velocity derived from keyframed positions stay finite as floats.
inline constexpr double kMaxComponent = 1e6;

// What a vec3 must satisfy beyond "3 numbers".
struct Vec3Rule {
    enum class Kind { any, nonzero, direction, non_negative };
    Kind kind = Kind::any;
    std::string_view form;  // the "(expected ...)" text
    Range component;        // each of x, y, z
    std::string_view doc;   // the "Valid" column of docs/scene-format.md
};

inline const Vec3Rule kPoint{Vec3Rule::Kind::any, "an array of exactly 3 numbers [x, y, z], each in [-1e6, 1e6], metres",
                      closed(-kMaxComponent, kMaxComponent, "metres"), "vec3"};
inline const Vec3Rule kVelocity{Vec3Rule::Kind::any, "an array of exactly 3 numbers [x, y, z], each in [-1e6, 1e6], m/s",
                         closed(-kMaxComponent, kMaxComponent, "m/s"), "vec3"};
inline const Vec3Rule kDirection{Vec3Rule::Kind::direction,
                          "a non-zero vector of 3 numbers [x, y, z], each in [-1e6, 1e6]; it is normalized",
                          closed(-kMaxComponent, kMaxComponent), "non-zero vec3, normalized"};
inline const Vec3Rule kUp{Vec3Rule::Kind::nonzero, "a non-zero vector of 3 numbers [x, y, z], each in [-1e6, 1e6]",
                   closed(-kMaxComponent, kMaxComponent), "non-zero vec3"};
inline const Vec3Rule kColor{Vec3Rule::Kind::non_negative, "an array of exactly 3 numbers [r, g, b], each in [0, 1e6]",
                      closed(0.0, kMaxComponent), "[r, g, b], each in [0, 1e6]"};

// Keyframe times, seconds: far beyond the longest scene (100000 frames at 1
// fps), and the span between two keys stays finite.
inline constexpr Range kKeyTime = closed(-1e6, 1e6, "seconds");

// Below this length a direction is treated as zero (it could not be normalized reliably).
inline constexpr double kMinVectorLength = 1e-6;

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

    // Checks that `v` is an object; `keys` are the ones it may hold, named when it is not.
    bool object(const Json& v, const std::string& path, Keys keys)
    {
        if (v.is_object()) return true;
        const std::string what = path.empty() ? "the scene file holds " + describe(v, path) + ", which"
                                              : describe(v, path);
        report(path, what + " is not an object (expected an object with keys " + join(keys) + ")");
        return false;
    }

    // Where the next problem will be listed, for report_at.
    std::size_t mark() const { return problems_.size(); }

    // Lists `message` at `path` before the problems reported since `at`
    // (mark()), keeping problems in the order of the file; past
    // kMaxListedProblems the last listed one becomes only counted.
    void report_at(std::size_t at, std::string path, std::string message)
    {
        ++reported_;
        if (at >= kMaxListedProblems) {
            ++unlisted_;
            return;
        }
        problems_.insert(problems_.begin() + static_cast<std::ptrdiff_t>(at), {std::move(path), std::move(message)});
        if (problems_.size() > kMaxListedProblems) {
            problems_.pop_back();
            ++unlisted_;
        }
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
        const std::string shape = "{\"keyframes\": [[t, value], ...]} with t in seconds and each value " +
                                  std::string(value_form);
        const std::size_t before = reported_;
        const Json* list = read_only_key(v, path, "keyframes");
        if (list == nullptr) {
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

    // Reads object `v`'s one key `key` (keyframe objects): every other key is unknown.
    const Json* read_only_key(const Json& v, const std::string& path, std::string_view key);

private:
    std::vector<SceneProblem>& problems_;
    std::size_t& unlisted_;
    std::size_t reported_ = 0;
    const OverflowedLiterals& overflowed_;
    std::size_t read_problems_ = std::numeric_limits<std::size_t>::max();
};

// Reads one JSON object the way pbrt-v4 reads its parameters: each find()
// records the key as read, and finish() reports every key present but never
// read (except "comment") as unknown, at the place in the problem list where
// the object began, so messages keep the file's order. The valid keys named
// in those messages are the ones read, in the order they were read.
class ParamReader {
public:
    // `keys` are named when `v` is not an object (then ok() is false).
    ParamReader(Checker& c, const Json& v, std::string path, Keys keys)
        : c_(c), v_(v), path_(std::move(path)), mark_(c.mark()), ok_(c.object(v, path_, keys))
    {
        if (ok_) mark_ = c.mark();
    }

    bool ok() const { return ok_; }
    const std::string& path() const { return path_; }

    // The value of `key`, or nullptr when absent; either way `key` counts as read.
    const Json* find(std::string_view key)
    {
        if (std::find(read_.begin(), read_.end(), key) == read_.end()) read_.push_back(key);
        if (!ok_) return nullptr;
        const auto it = v_.find(key);
        return it == v_.end() ? nullptr : &*it;
    }

    // Reports the keys not read. Call once, after the last find().
    void finish();

private:
    Checker& c_;
    const Json& v_;
    std::string path_;
    std::size_t mark_;
    bool ok_;
    std::vector<std::string_view> read_;
};

}  // namespace dragonfire::core::scene_detail
