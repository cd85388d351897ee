// State checkpoints (issue 10 item 2, docs/checkpoints.md): the whole
// simulation state after a frame in one versioned little-endian file with a
// checksum, written whole or not at all. Reading refuses, naming the file and
// the reason, a file that is not a checkpoint, is cut short or damaged, has
// another format or dragonfire version, or was written for another scene or
// seed.
#pragma once

#include "core/io/atomic_file.h"
#include "core/io/output_layout.h"
#include "core/model/scene.h"
#include "core/sim/simulation.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace dragonfire::core {

inline constexpr std::uint32_t kCheckpointFormatVersion = 1;
// The first 8 bytes of every checkpoint.
inline constexpr char kCheckpointMagic[8] = {'D', 'F', 'S', 'T', 'A', 'T', 'E', '\0'};

struct CheckpointError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct CheckpointHeader {
    std::uint32_t format_version = kCheckpointFormatVersion;
    std::string dragonfire_version;  // DRAGONFIRE_VERSION of the writer
    std::uint64_t scene_hash = 0;    // checkpoint_scene_hash
    std::uint32_t seed = 0;
    std::int32_t frame = 0;          // frames simulated: the state after frame `frame` (1-based)
};

struct Checkpoint {
    CheckpointHeader header;
    std::vector<std::byte> payload;  // Simulation::save_state
};

// scene_hash_value (core/io/scene_hash.h): the scene as dragonfire writes it,
// with `frames` left out (it changes no frame's state, and --frames /
// --frame-range set it).
std::uint64_t checkpoint_scene_hash(const Scene& scene);

// The header this build writes for the scene after `frame` frames.
CheckpointHeader checkpoint_header(const Scene& scene, int frame);

// The file's bytes, and back. decode_checkpoint throws CheckpointError (without
// a file name) for bad magic, a short or long file, a checksum mismatch and
// another format version.
std::vector<std::byte> encode_checkpoint(const CheckpointHeader& header, std::span<const std::byte> payload);
Checkpoint decode_checkpoint(std::span<const std::byte> bytes);

// Throws CheckpointError when `found` is of another dragonfire version, seed or
// scene than `expected`.
void check_checkpoint_matches(const CheckpointHeader& found, const CheckpointHeader& expected);

// The simulation's state as a checkpoint file's bytes, and back: checks them
// against the simulation's scene and restores them, or throws CheckpointError
// (without a file name) and leaves the simulation unchanged. Returns the frame.
std::vector<std::byte> checkpoint_bytes(const Simulation& simulation);
int restore_checkpoint_bytes(std::span<const std::byte> bytes, Simulation& simulation);

// The simulation's state to `file`, atomically (core/io/atomic_file.h).
// Durability::at_end leaves its fsync to a later sync_file_system (the
// skeleton pass).
void write_checkpoint(const std::filesystem::path& file, const Simulation& simulation,
                      Durability durability = Durability::each_file);

// Reads `file`, checks it against the simulation's scene and restores it.
// Every refusal is a CheckpointError "checkpoint FILE: what is wrong"; the
// simulation is unchanged then. Returns the frame restored.
int restore_checkpoint(const std::filesystem::path& file, Simulation& simulation);

// Frame `frame` of a skeleton cache (simulate --skeleton-only into `layout`):
// Simulation::restore_frame from skeleton.(frame - 1) and skeleton.frame, each
// checked as restore_checkpoint checks a checkpoint. The simulation then holds
// that frame's fire particles and stats as a full run made them. Throws
// CheckpointError "checkpoint FILE: ..." (nothing changed).
void restore_skeleton_frame(const OutputLayout& layout, int frame, Simulation& simulation);

// The frames of OUT's checkpoints (checkpoints/state.NNNN.dfstate), ascending.
std::vector<int> checkpoint_frames(const OutputLayout& layout);

// The newest of them at or before `frame`, if any.
std::optional<int> newest_checkpoint_at_or_before(const OutputLayout& layout, int frame);

}  // namespace dragonfire::core
