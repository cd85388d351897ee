// Reading and validating scene files: JSON text to a Scene, with every problem
// collected as `json.path: what is wrong (expected ...)`. The pieces:
// json_dom (text to a DOM with paths), param_reader (typed reading, unknown
// keys), descriptors (one table per object: what every key is), rules
// (cross-field rules) and budget (memory of one frame).
#include "core/scene/scene_parse.h"

#include "core/model/calibration.h"

#include "core/scene/descriptors.h"
#include "core/scene/json_dom.h"
#include "core/scene/param_reader.h"
#include "core/scene/rules.h"
#include "core/util/posix_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <set>
#include <string>
#include <utility>

namespace dragonfire::core {
namespace {

// The keys a heat-release calibration sets that the file gives itself (they override it).
std::set<std::string> explicit_calibrated_keys(const scene_detail::Json& root)
{
    std::set<std::string> keys;
    for (const std::string_view object : {"separation", "dynamics"}) {
        const auto it = root.find(object);
        if (it == root.end() || !it->is_object()) continue;
        for (const auto& [key, value] : it->items()) {
            if (!value.is_null()) keys.insert(std::string(object) + "." + key);
        }
    }
    return keys;
}

}  // namespace

using namespace scene_detail;

SceneParseResult parse_scene_text(std::string_view json_text)
{
    SceneParseResult result;
    OverflowedLiterals overflowed;
    const std::optional<Json> root = read_json(json_text, result, overflowed);
    if (!root) return result;
    Checker checker(result, overflowed);
    Scene scene = read_scene(checker, *root);
    checker.finish_reading();
    if (!checker.any()) apply_calibration(scene, explicit_calibrated_keys(*root));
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
    // Each value is held to its key's own rule: the row of the descriptor table.
    const Table& top = scene_table();
    if (overrides.frames) {
        if (auto frames = checker.integer(Json(*overrides.frames), "frames", top.field("frames")->range)) {
            changed.frames = static_cast<int>(*frames);
        }
    }
    if (overrides.seed) {
        if (auto seed = checker.integer(Json(*overrides.seed), "seed", top.field("seed")->range)) {
            changed.seed = static_cast<std::uint32_t>(*seed);
        }
    }
    checker.finish_reading();
    check_whole_scene(checker, changed);
    if (!checker.any()) scene = std::move(changed);
    return std::move(result.problems);
}

// The scene is written as a file would hold it and read back by the same
// reader, so every key is held to exactly the rule (and the message) it has
// in a file; the whole-scene rules then run on the scene itself.
std::vector<SceneProblem> validate_scene(const Scene& scene, std::size_t* unlisted)
{
    SceneParseResult result;
    const OverflowedLiterals none;
    Checker checker(result, none);
    (void)read_scene(checker, write_scene(scene));
    checker.finish_reading();
    check_whole_scene(checker, scene);
    if (unlisted != nullptr) *unlisted = result.unlisted;
    return std::move(result.problems);
}

std::string echo_text(std::string_view text, std::size_t max_bytes) { return unquoted(text, max_bytes); }

}  // namespace dragonfire::core
