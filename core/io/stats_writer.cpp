#include "core/io/stats_writer.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace dragonfire::core {

namespace {

using Json = nlohmann::ordered_json;

// A float widened to the double with the same shortest decimal form, so 0.1f
// prints as 0.1 rather than 0.10000000149011612 and still reads back exactly.
// Non-finite values become null (JSON has no NaN or Inf).
Json shortest(float value)
{
    if (!std::isfinite(value)) return nullptr;
    char text[32];
    const auto printed = std::to_chars(text, text + sizeof text, value);
    double widened = 0.0;
    std::from_chars(text, printed.ptr, widened);
    return widened;
}

Json number(double value)
{
    if (!std::isfinite(value)) return nullptr;
    return value;
}

Json vec3(const glm::vec3& v) { return Json::array({shortest(v.x), shortest(v.y), shortest(v.z)}); }

}  // namespace

std::string format_stats_line(const FrameStats& stats, const StatsLineExtras& extras)
{
    Json timings = Json::object();
    for (const auto& [phase, ms] : stats.timings_ms) timings[phase] = number(ms);
    for (const auto& [phase, ms] : extras.timings_ms) timings[phase] = number(ms);

    Json line;
    line["frame"] = stats.frame + 1;
    line["time"] = number(stats.time);
    line["attached_splines"] = stats.attached_splines;
    line["separated_splines"] = stats.separated_splines;
    line["segments"] = stats.segments;
    line["control_points"] = stats.control_points;
    line["fire_particles"] = stats.fire_particles;
    line["smoke_particles"] = stats.smoke_particles;
    line["separations"] = stats.separations;
    line["flame_length"] = number(stats.flame_length);
    line["fire_centroid"] = vec3(stats.fire_centroid);
    line["fire_bbox"] = Json::array({vec3(stats.fire_bbox_min), vec3(stats.fire_bbox_max)});
    line["transfer_bytes"] = stats.transfer_bytes;
    line["backend"] = extras.backend;
    line["timings_ms"] = std::move(timings);
    return line.dump();
}

StatsLog::StatsLog(std::filesystem::path file) : file_(std::move(file))
{
    AtomicFile empty(file_);
    empty.commit();
    fd_ = empty.release_descriptor();
}

void StatsLog::append(std::string_view line)
{
    std::string whole(line);
    whole += '\n';
    std::size_t done = 0;
    int error = 0;
    while (done < whole.size() && error == 0) {
        const ssize_t written = ::write(fd_.get(), whole.data() + done, whole.size() - done);
        if (written > 0) {
            done += static_cast<std::size_t>(written);
        } else if (written == 0 || errno != EINTR) {
            error = written == 0 ? ENOSPC : errno;
        }
    }
    if (error == 0 && ::fsync(fd_.get()) != 0) error = errno;
    if (error != 0) {
        // No torn line is left behind; the write position follows the size.
        const off_t complete = static_cast<off_t>(size_);
        if (::ftruncate(fd_.get(), complete) == 0) ::lseek(fd_.get(), complete, SEEK_SET);
        ::fsync(fd_.get());
        throw std::runtime_error("cannot write " + file_.string() + ": " + std::strerror(error));
    }
    size_ += whole.size();
}

std::vector<std::string> complete_stats_lines(std::string_view text)
{
    std::vector<std::string> lines;
    for (std::size_t begin = 0, end; (end = text.find('\n', begin)) != std::string_view::npos; begin = end + 1) {
        lines.emplace_back(text.substr(begin, end - begin));
    }
    return lines;
}

}  // namespace dragonfire::core
