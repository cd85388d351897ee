// The memory budget of one frame and the memory limits it must fit (rules.h).
#include "core/model/fire_particles.h"
#include "core/model/smoke_particles.h"
#include "core/scene/rules.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

namespace dragonfire::core::scene_detail {
namespace {

// Memory budget ------------------------------------------------------------------

constexpr std::uint64_t kU64Max = std::numeric_limits<std::uint64_t>::max();

std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) { return a > kU64Max - b ? kU64Max : a + b; }
std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b)
{
    return (a != 0 && b > kU64Max / a) ? kU64Max : a * b;
}

// Bytes of one spline point: one element of each PointArrays array.
constexpr std::uint64_t kPointBytes = kPointFloatArrays * sizeof(float) + kPointIdArrays * sizeof(std::uint32_t);
// Bytes of one element of each of the given arrays of FireParticles.
template <auto... Arrays>
constexpr std::uint64_t element_bytes()
{
    return (sizeof(typename std::remove_reference_t<decltype(FireParticles{}.*Arrays)>::value_type) + ...);
}
// One fire candidate: one element of each FireParticles array written out,
// plus working space.
constexpr std::uint64_t kCandidateWorkBytes = 8;
constexpr std::uint64_t kCandidateBytes =
    element_bytes<&FireParticles::x, &FireParticles::y, &FireParticles::z, &FireParticles::temperature,
                  &FireParticles::age, &FireParticles::vx, &FireParticles::vy, &FireParticles::vz,
                  &FireParticles::id>() +
    kCandidateWorkBytes;
// Fails when FireParticles gains an array the list above does not count.
static_assert(sizeof(FireParticles) == 9 * sizeof(std::vector<float>), "count every FireParticles array above");
// One arc-length table per spline.
constexpr std::uint64_t kArcTableBytes = kArcTableSamples * kArcTableStride * sizeof(float);
// Three RGBA float images: the frame, its accumulation and the output copy.
constexpr std::uint64_t kPixelBytes = 16 * 3;
constexpr std::uint64_t kMaxCandidates = 0xFFFFFFFFull;  // fire particle indices are 32-bit
// One soot puff: one element of every SmokeParticles array.
constexpr std::uint64_t kPuffBytes = 15 * sizeof(float) + sizeof(std::uint64_t);
static_assert(sizeof(SmokeParticles) == 16 * sizeof(std::vector<float>), "count every SmokeParticles array above");
// With smoke on, one more float per pixel: the optical depth.
constexpr std::uint64_t kSmokePixelBytes = sizeof(float);

// Everything in the estimate except the particles_per_segment term.
struct FrameBudget {
    std::uint64_t candidates_per_particle = 0;  // candidates per frame for each particles_per_segment
    std::uint64_t bytes_without_fire = 0;       // smoke included
    std::uint64_t smoke_puffs = 0;              // most soot puffs alive at once
    std::uint64_t smoke_bytes = 0;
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
    std::uint64_t per_spline = saturating_add(saturating_mul(points, kPointBytes), kArcTableBytes);
    // Level 2: a lattice per spline for this frame and the previous one.
    if (highest(scene.noise.turbulence.amplitude) > 0.0f)
        per_spline = saturating_add(per_spline, 2 * kMaxTurbulenceLatticeNodes * 3 * sizeof(float));
    const std::uint64_t pixels = saturating_mul(static_cast<std::uint64_t>(std::max(scene.render.width, 0)),
                                                static_cast<std::uint64_t>(std::max(scene.render.height, 0)));
    FrameBudget budget{saturating_mul(splines, segments),
                       saturating_add(saturating_mul(splines, per_spline), saturating_mul(pixels, kPixelBytes))};
    const SmokeSettings& smoke = scene.smoke;
    if (smoke.enabled) {
        // Every source (attached flame or plume) emits rate/s, and a puff lives
        // at most 1.25 lifetimes; one frame's births more, rounded up.
        const double per_source =
            std::ceil(double(highest(smoke.rate)) * (1.25 * double(highest(smoke.lifetime)) + 1.0 / scene.fps)) + 1.0;
        const std::uint64_t per = per_source < 0x1p62 ? static_cast<std::uint64_t>(per_source) : (1ull << 62);
        budget.smoke_puffs = saturating_mul(splines, per);
        budget.smoke_bytes = saturating_add(saturating_mul(budget.smoke_puffs, kPuffBytes),
                                            saturating_mul(pixels, kSmokePixelBytes));
        budget.bytes_without_fire = saturating_add(budget.bytes_without_fire, budget.smoke_bytes);
    }
    return budget;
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

}  // namespace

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
    if (over_memory && budget.smoke_bytes > limit - std::min(limit, budget.bytes_without_fire - budget.smoke_bytes)) {
        c.report("smoke.rate", format_float(highest(scene.smoke.rate)) + " puffs per second gives up to " +
                                   std::to_string(budget.smoke_puffs) + " soot puffs alive, about " +
                                   gib(budget.smoke_bytes) + " per frame, more than " + limit_text +
                                   " (expected a smaller smoke.rate or smoke.lifetime)");
        return;
    }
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
}  // namespace dragonfire::core::scene_detail

namespace dragonfire::core {

std::uint64_t estimate_frame_bytes(const Scene& scene)
{
    using namespace scene_detail;
    const FrameBudget budget = frame_budget(scene);
    const std::uint64_t pps = static_cast<std::uint64_t>(std::max(scene.fire.particles_per_segment, 0));
    return saturating_add(budget.bytes_without_fire,
                          saturating_mul(saturating_mul(budget.candidates_per_particle, pps), kCandidateBytes));
}

}  // namespace dragonfire::core
