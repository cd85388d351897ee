// ParamReader: unknown keys are the keys of an object that were never read.
#include "core/scene/param_reader.h"

namespace dragonfire::core::scene_detail {

void ParamReader::finish()
{
    if (!ok_) return;
    const Keys read(read_);
    const std::string expected = std::string(read.size() == 1 ? "only " : "one of ") + join(read);
    std::size_t at = mark_;
    for (auto it = v_.begin(); it != v_.end(); ++it) {
        const std::string& key = it.key();
        if (key == "comment" || std::find(read.begin(), read.end(), key) != read.end()) continue;
        if (at >= kMaxListedProblems) {
            c_.report_at(at, {}, {});  // only counted: no message is composed
            continue;
        }
        c_.report_at(at++, child(path_, key), "unknown key (expected " + expected + suggestion(key, read) + ")");
    }
}

const Json* Checker::read_only_key(const Json& v, const std::string& path, std::string_view key)
{
    const std::string_view keys[] = {key};
    ParamReader reader(*this, v, path, keys);
    const Json* value = reader.find(key);
    reader.finish();
    return value;
}

}  // namespace dragonfire::core::scene_detail
