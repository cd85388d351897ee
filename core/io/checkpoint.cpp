#include "core/io/checkpoint.h"

#include "core/io/atomic_file.h"
#include "core/io/scene_hash.h"
#include "core/scene/descriptors.h"
#include "core/sim/state_bytes.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>

namespace dragonfire::core {
namespace {

// Longest dragonfire version string a header may hold.
constexpr std::size_t kMaxVersionBytes = 64;
// magic, format version, version length; then the version; then scene hash,
// seed, frame, payload size; the checksum follows the payload.
constexpr std::size_t kFixedBytes = 8 + 4 + 4;
constexpr std::size_t kTailHeaderBytes = 8 + 4 + 4 + 8;
constexpr std::size_t kChecksumBytes = 8;


std::string hex(std::uint64_t value)
{
    static const char digits[] = "0123456789abcdef";
    std::string text(16, '0');
    for (int i = 15; i >= 0; --i, value >>= 4) text[static_cast<std::size_t>(i)] = digits[value & 0xfu];
    return text;
}

std::vector<std::byte> read_bytes(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in) throw CheckpointError("cannot be read: " + std::string(std::strerror(errno)));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw CheckpointError("cannot be read");
    std::vector<std::byte> bytes(text.size());
    std::memcpy(bytes.data(), text.data(), text.size());
    return bytes;
}

// "state.0012.dfstate" -> 12; anything else -> nullopt.
std::optional<int> checkpoint_name_frame(std::string_view name)
{
    constexpr std::string_view prefix = "state.", suffix = ".dfstate";
    if (!name.starts_with(prefix) || !name.ends_with(suffix)) return std::nullopt;
    const std::string_view digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.size() < 4 || digits.size() > 9 || digits.find_first_not_of("0123456789") != digits.npos)
        return std::nullopt;
    const int frame = std::stoi(std::string(digits));
    if (frame < 1 || OutputLayout::padded(frame) != digits) return std::nullopt;
    return frame;
}

}  // namespace

std::uint64_t checkpoint_scene_hash(const Scene& scene) { return scene_hash_value(scene); }

CheckpointHeader checkpoint_header(const Scene& scene, int frame)
{
    CheckpointHeader header;
    header.dragonfire_version = DRAGONFIRE_VERSION;
    header.scene_hash = checkpoint_scene_hash(scene);
    header.seed = scene.seed;
    header.frame = frame;
    return header;
}

std::vector<std::byte> encode_checkpoint(const CheckpointHeader& header, std::span<const std::byte> payload)
{
    std::vector<std::byte> bytes;
    bytes.reserve(kFixedBytes + header.dragonfire_version.size() + kTailHeaderBytes + payload.size() + kChecksumBytes);
    for (const char c : kCheckpointMagic) bytes.push_back(static_cast<std::byte>(c));
    StateWriter out(bytes);
    out.value(header.format_version);
    const std::size_t version_bytes = std::min(header.dragonfire_version.size(), kMaxVersionBytes);
    out.value(static_cast<std::uint32_t>(version_bytes));
    for (std::size_t i = 0; i < version_bytes; ++i) out.value(static_cast<std::uint8_t>(header.dragonfire_version[i]));
    out.value(header.scene_hash);
    out.value(header.seed);
    out.value(header.frame);
    out.value(static_cast<std::uint64_t>(payload.size()));
    bytes.insert(bytes.end(), payload.begin(), payload.end());
    out.value(fnv1a64(bytes));
    return bytes;
}

Checkpoint decode_checkpoint(std::span<const std::byte> bytes)
{
    if (bytes.size() < sizeof kCheckpointMagic ||
        std::memcmp(bytes.data(), kCheckpointMagic, sizeof kCheckpointMagic) != 0)
        throw CheckpointError("not a dragonfire checkpoint (bad magic: expected \"DFSTATE\\0\")");
    const auto truncated = [&] {
        return CheckpointError("truncated (" + std::to_string(bytes.size()) +
                               " bytes; the file ends before its header, payload and checksum do)");
    };
    if (bytes.size() < kFixedBytes) throw truncated();
    Checkpoint checkpoint;
    CheckpointHeader& h = checkpoint.header;
    StateReader in(bytes.subspan(sizeof kCheckpointMagic));
    h.format_version = in.value<std::uint32_t>();
    if (h.format_version != kCheckpointFormatVersion)
        throw CheckpointError("checkpoint format version " + std::to_string(h.format_version) +
                              ", this dragonfire reads version " + std::to_string(kCheckpointFormatVersion));
    const std::uint32_t version_bytes = in.value<std::uint32_t>();
    if (version_bytes > kMaxVersionBytes) throw CheckpointError("damaged header (a version string too long)");
    const std::size_t header_bytes = kFixedBytes + version_bytes + kTailHeaderBytes;
    if (bytes.size() < header_bytes + kChecksumBytes) throw truncated();
    for (std::uint32_t i = 0; i < version_bytes; ++i) h.dragonfire_version += static_cast<char>(in.value<std::uint8_t>());
    h.scene_hash = in.value<std::uint64_t>();
    h.seed = in.value<std::uint32_t>();
    h.frame = in.value<std::int32_t>();
    const std::uint64_t payload_bytes = in.value<std::uint64_t>();
    const std::size_t room = bytes.size() - header_bytes - kChecksumBytes;
    if (payload_bytes > room) throw truncated();
    if (payload_bytes < room)
        throw CheckpointError("damaged (" + std::to_string(room - payload_bytes) + " bytes after the checksum)");
    const std::size_t checked = header_bytes + static_cast<std::size_t>(payload_bytes);
    StateReader tail(bytes.subspan(checked));
    const std::uint64_t stored = tail.value<std::uint64_t>();
    const std::uint64_t computed = fnv1a64(bytes.first(checked));
    if (stored != computed)
        throw CheckpointError("checksum mismatch (stored " + hex(stored) + ", computed " + hex(computed) +
                              "): the file is damaged");
    if (h.frame < 0) throw CheckpointError("damaged header (a negative frame)");
    const std::span<const std::byte> payload = bytes.subspan(header_bytes, static_cast<std::size_t>(payload_bytes));
    checkpoint.payload.assign(payload.begin(), payload.end());
    return checkpoint;
}

void check_checkpoint_matches(const CheckpointHeader& found, const CheckpointHeader& expected)
{
    if (found.dragonfire_version != expected.dragonfire_version)
        throw CheckpointError("written by dragonfire " + found.dragonfire_version + ", this is dragonfire " +
                              expected.dragonfire_version + " (simulate again without it)");
    if (found.seed != expected.seed)
        throw CheckpointError("written with seed " + std::to_string(found.seed) + ", this run's seed is " +
                              std::to_string(expected.seed));
    if (found.scene_hash != expected.scene_hash)
        throw CheckpointError("written for another scene (scene hash " + hex(found.scene_hash) + ", this scene's " +
                              hex(expected.scene_hash) + ")");
}

namespace {

// Throws StateError, the simulation unchanged, for a malformed payload.
void restore_payload(const Checkpoint& checkpoint, Simulation& simulation)
{
    StateReader first(checkpoint.payload);
    if (first.value<std::int32_t>() != checkpoint.header.frame)
        throw StateError("a state of another frame than its header's");
    simulation.restore_state(checkpoint.payload);
}

}  // namespace

std::vector<std::byte> checkpoint_bytes(const Simulation& simulation)
{
    std::vector<std::byte> payload;
    simulation.save_state(payload);
    return encode_checkpoint(checkpoint_header(simulation.scene(), simulation.frames_done()), payload);
}

int restore_checkpoint_bytes(std::span<const std::byte> bytes, Simulation& simulation)
{
    try {
        const Checkpoint checkpoint = decode_checkpoint(bytes);
        check_checkpoint_matches(checkpoint.header, checkpoint_header(simulation.scene(), checkpoint.header.frame));
        restore_payload(checkpoint, simulation);
        return checkpoint.header.frame;
    } catch (const StateError& error) {
        throw CheckpointError(std::string("damaged payload (") + error.what() + ")");
    }
}

void write_checkpoint(const std::filesystem::path& file, const Simulation& simulation, Durability durability)
{
    const std::vector<std::byte> bytes = checkpoint_bytes(simulation);
    write_atomically(file, [&](AtomicFile& out) { out.write(bytes.data(), bytes.size()); }, durability);
}

namespace {

// A file's checkpoint, checked against the scene and its name's frame.
Checkpoint read_checked_checkpoint(const std::filesystem::path& file, const Scene& scene)
{
    try {
        Checkpoint checkpoint = decode_checkpoint(read_bytes(file));
        check_checkpoint_matches(checkpoint.header, checkpoint_header(scene, checkpoint.header.frame));
        const std::string name = file.filename().string();
        const std::optional<int> named =
            name.starts_with("skeleton.") ? checkpoint_name_frame("state." + name.substr(9)) : checkpoint_name_frame(name);
        if (named && *named != checkpoint.header.frame)
            throw CheckpointError("holds frame " + std::to_string(checkpoint.header.frame) + ", not the frame of its name");
        return checkpoint;
    } catch (const CheckpointError& error) {
        throw CheckpointError("checkpoint " + file.string() + ": " + error.what());
    }
}

}  // namespace

int restore_checkpoint(const std::filesystem::path& file, Simulation& simulation)
{
    const Checkpoint checkpoint = read_checked_checkpoint(file, simulation.scene());
    try {
        restore_payload(checkpoint, simulation);
        return checkpoint.header.frame;
    } catch (const StateError& error) {
        throw CheckpointError("checkpoint " + file.string() + ": damaged payload (" + error.what() + ")");
    }
}

void restore_skeleton_frame(const OutputLayout& layout, int frame, Simulation& simulation)
{
    const std::filesystem::path file = layout.skeleton_file(frame);
    const Checkpoint current = read_checked_checkpoint(file, simulation.scene());
    Checkpoint previous;
    if (frame > 1) previous = read_checked_checkpoint(layout.skeleton_file(frame - 1), simulation.scene());
    try {
        if (current.header.frame != frame) throw StateError("a state of frame " + std::to_string(current.header.frame));
        simulation.restore_frame(previous.payload, current.payload);
    } catch (const StateError& error) {
        throw CheckpointError("checkpoint " + file.string() + ": damaged payload (" + error.what() + ")");
    }
}

std::vector<int> checkpoint_frames(const OutputLayout& layout)
{
    std::vector<int> frames;
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator(layout.checkpoints_dir(), error)) {
        if (!entry.is_regular_file(error)) continue;
        if (const auto frame = checkpoint_name_frame(entry.path().filename().string())) frames.push_back(*frame);
    }
    std::sort(frames.begin(), frames.end());
    return frames;
}

std::optional<int> newest_checkpoint_at_or_before(const OutputLayout& layout, int frame)
{
    std::optional<int> newest;
    for (const int f : checkpoint_frames(layout))
        if (f <= frame) newest = f;
    return newest;
}

}  // namespace dragonfire::core
