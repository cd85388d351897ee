#include "core/io/stats_writer.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include <fcntl.h>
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

StatsLog::StatsLog(std::filesystem::path file, KeepCompleteLines) : file_(std::move(file))
{
    // Never through a symlink, as a fresh log; no file yet is a fresh log.
    UniqueFd fd(::open(file_.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC));
    if (!fd && errno == ENOENT) {
        *this = StatsLog(file_);
        return;
    }
    if (!fd) throw std::runtime_error("cannot open " + file_.string() + ": " + std::strerror(errno));
    std::string text;
    char buffer[65536];
    for (;;) {
        const ssize_t got = ::read(fd.get(), buffer, sizeof buffer);
        if (got > 0) {
            text.append(buffer, static_cast<std::size_t>(got));
        } else if (got == 0) {
            break;
        } else if (errno != EINTR) {
            throw std::runtime_error("cannot read " + file_.string() + ": " + std::strerror(errno));
        }
    }
    const std::size_t complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
    if (complete != text.size()) {  // a torn last line: cut it
        if (::ftruncate(fd.get(), static_cast<off_t>(complete)) != 0 || ::fsync(fd.get()) != 0)
            throw std::runtime_error("cannot cut the torn last line of " + file_.string() + ": " + std::strerror(errno));
    }
    if (::lseek(fd.get(), static_cast<off_t>(complete), SEEK_SET) < 0)
        throw std::runtime_error("cannot seek in " + file_.string() + ": " + std::strerror(errno));
    kept_ = complete_stats_lines(std::string_view(text).substr(0, complete));
    size_ = complete;
    fd_ = std::move(fd);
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
    if (error == 0 && !deferred_ && ::fsync(fd_.get()) != 0) error = errno;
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

std::optional<int> last_stats_frame(const std::vector<std::string>& lines, const std::filesystem::path& file)
{
    if (lines.empty()) return std::nullopt;
    const nlohmann::json line = nlohmann::json::parse(lines.back(), nullptr, false);
    if (line.is_object() && line.contains("frame") && line["frame"].is_number_integer()) {
        const auto frame = line["frame"].get<long long>();
        if (frame >= 1 && frame <= std::numeric_limits<int>::max()) return static_cast<int>(frame);
    }
    throw std::runtime_error(file.string() + ": its last line is not a frame's stats line (line " +
                             std::to_string(lines.size()) + ")");
}

}  // namespace dragonfire::core
