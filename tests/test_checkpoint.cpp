// State checkpoints (issue 10 item 2, docs/checkpoints.md): the file format
// reads back what was written and refuses every kind of bad file with a
// message naming it, and a simulation restored from a checkpoint continues bit
// for bit as one that never stopped, on the serial and the openmp backend.
#include "backends/registry.h"
#include "core/io/checkpoint.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"
#include "dragonfire/dragonfire.h"

#include "tests/temp_dir.h"
#include "tests/text_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

namespace fs = std::filesystem;
using dragonfire::testing::TempDir;

Scene shipped(const std::string& name)
{
    const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/" + name);
    EXPECT_TRUE(parsed.scene) << name << " does not parse";
    Scene scene = parsed.scene.value_or(Scene{});
    scene.fire.particles_per_segment = std::min(scene.fire.particles_per_segment, 300);  // fast, same mechanics
    return scene;
}

std::vector<std::byte> bytes_of(const std::string& text)
{
    std::vector<std::byte> bytes(text.size());
    std::memcpy(bytes.data(), text.data(), text.size());
    return bytes;
}

void write_bytes(const fs::path& file, const std::vector<std::byte>& bytes)
{
    std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                static_cast<std::streamsize>(bytes.size()));
}

// The message of the CheckpointError that decode_checkpoint throws, or "" when
// it reads the bytes.
std::string decode_error(const std::vector<std::byte>& bytes)
{
    try {
        decode_checkpoint(bytes);
    } catch (const CheckpointError& error) {
        return error.what();
    }
    return "";
}

CheckpointHeader sample_header()
{
    CheckpointHeader header;
    header.dragonfire_version = DRAGONFIRE_VERSION;
    header.scene_hash = 0x0123456789abcdefull;
    header.seed = 42;
    header.frame = 17;
    return header;
}

// Format ----------------------------------------------------------------------------

TEST(CheckpointFormat, RoundTripKeepsEveryHeaderFieldAndThePayload)
{
    const std::vector<std::byte> payload = bytes_of("state bytes \x01\x02\xff");
    const std::vector<std::byte> file = encode_checkpoint(sample_header(), payload);
    EXPECT_EQ(std::memcmp(file.data(), kCheckpointMagic, 8), 0);
    const Checkpoint back = decode_checkpoint(file);
    EXPECT_EQ(back.header.format_version, kCheckpointFormatVersion);
    EXPECT_EQ(back.header.dragonfire_version, DRAGONFIRE_VERSION);
    EXPECT_EQ(back.header.scene_hash, 0x0123456789abcdefull);
    EXPECT_EQ(back.header.seed, 42u);
    EXPECT_EQ(back.header.frame, 17);
    EXPECT_EQ(back.payload, payload);
}

TEST(CheckpointFormat, FieldsAreLittleEndianAtTheDocumentedOffsets)
{
    const std::vector<std::byte> file = encode_checkpoint(sample_header(), bytes_of("xy"));
    const auto u8 = [&](std::size_t at) { return std::to_integer<unsigned>(file.at(at)); };
    const std::size_t v = std::string(DRAGONFIRE_VERSION).size();
    EXPECT_EQ(u8(8), kCheckpointFormatVersion);  // format version, u32 LE
    EXPECT_EQ(u8(9) | u8(10) | u8(11), 0u);
    EXPECT_EQ(u8(12), v);                        // version length
    EXPECT_EQ(u8(16 + v), 0xefu);                // scene hash, lowest byte first
    EXPECT_EQ(u8(16 + v + 7), 0x01u);
    EXPECT_EQ(u8(24 + v), 42u);                  // seed
    EXPECT_EQ(u8(28 + v), 17u);                  // frame
    EXPECT_EQ(u8(32 + v), 2u);                   // payload size, u64
    EXPECT_EQ(file.size(), 40 + v + 2 + 8);      // header, payload, checksum
}

TEST(CheckpointFormat, EveryShorterFileIsRefusedAsTruncated)
{
    const std::vector<std::byte> file = encode_checkpoint(sample_header(), bytes_of("some payload"));
    for (std::size_t size = 8; size < file.size(); ++size) {
        const std::vector<std::byte> cut(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(size));
        EXPECT_NE(decode_error(cut).find("truncated"), std::string::npos) << size << " bytes: " << decode_error(cut);
    }
    EXPECT_NE(decode_error({}).find("bad magic"), std::string::npos);
}

TEST(CheckpointFormat, EveryFlippedByteIsRefused)
{
    const std::vector<std::byte> file = encode_checkpoint(sample_header(), bytes_of("some payload"));
    for (std::size_t at = 0; at < file.size(); ++at) {
        std::vector<std::byte> damaged = file;
        damaged[at] ^= std::byte{0x10};
        const std::string why = decode_error(damaged);
        EXPECT_NE(why, "") << "byte " << at << " flipped is read";
        if (at >= 16 && at + 8 < file.size()) {  // past magic and format version, before the checksum
            const bool named = why.find("checksum mismatch") != std::string::npos ||
                               why.find("truncated") != std::string::npos ||  // a size field grew
                               why.find("damaged") != std::string::npos;
            EXPECT_TRUE(named) << "byte " << at << ": " << why;
        }
    }
    std::vector<std::byte> tail = file;
    tail.back() ^= std::byte{1};
    EXPECT_NE(decode_error(tail).find("checksum mismatch"), std::string::npos) << decode_error(tail);
    std::vector<std::byte> magic = file;
    magic[0] = std::byte{'X'};
    EXPECT_NE(decode_error(magic).find("bad magic"), std::string::npos);
}

TEST(CheckpointFormat, AnotherFormatVersionIsRefusedNamingBoth)
{
    CheckpointHeader header = sample_header();
    header.format_version = kCheckpointFormatVersion + 1;
    const std::string why = decode_error(encode_checkpoint(header, bytes_of("p")));
    EXPECT_NE(why.find("format version " + std::to_string(kCheckpointFormatVersion + 1)), std::string::npos) << why;
    EXPECT_NE(why.find("reads version " + std::to_string(kCheckpointFormatVersion)), std::string::npos) << why;
}

TEST(CheckpointFormat, AnotherVersionSeedOrSceneIsRefused)
{
    const CheckpointHeader expected = sample_header();
    const auto refusal = [&](const CheckpointHeader& found) -> std::string {
        try {
            check_checkpoint_matches(found, expected);
        } catch (const CheckpointError& error) {
            return error.what();
        }
        return "";
    };
    EXPECT_EQ(refusal(expected), "");
    CheckpointHeader other = expected;
    other.dragonfire_version = "0.0.1";
    EXPECT_NE(refusal(other).find("written by dragonfire 0.0.1"), std::string::npos) << refusal(other);
    other = expected;
    other.seed = 7;
    EXPECT_NE(refusal(other).find("seed 7"), std::string::npos) << refusal(other);
    other = expected;
    other.scene_hash ^= 1;
    EXPECT_NE(refusal(other).find("another scene"), std::string::npos) << refusal(other);
}

TEST(CheckpointFormat, SceneHashIgnoresTheFrameCountOnly)
{
    Scene scene = shipped("campfire.json");
    const std::uint64_t hash = checkpoint_scene_hash(scene);
    scene.frames = 3;
    EXPECT_EQ(checkpoint_scene_hash(scene), hash) << "--frames and --frame-range set frames; no state depends on it";
    scene.seed += 1;
    EXPECT_NE(checkpoint_scene_hash(scene), hash);
    scene.seed -= 1;
    scene.fire.particles_per_segment += 1;
    EXPECT_NE(checkpoint_scene_hash(scene), hash);
}

// Files ---------------------------------------------------------------------------------

TEST(CheckpointFile, RefusalsNameTheFileAndLeaveTheSimulationAsItWas)
{
    const TempDir dir;
    const Scene scene = shipped("campfire.json");
    const auto backend = make_backend("serial");
    Simulation source(scene, *backend);
    for (int i = 0; i < 3; ++i) source.step();
    const fs::path good = dir / "state.0003.dfstate";
    write_checkpoint(good, source);
    const std::string bytes = read_text(good);

    Simulation target(scene, *backend);
    target.step();
    std::vector<std::byte> before;
    target.save_state(before);
    const auto refusal = [&](const fs::path& file, Simulation& simulation) -> std::string {
        try {
            restore_checkpoint(file, simulation);
        } catch (const CheckpointError& error) {
            return error.what();
        }
        return "";
    };
    const auto expect_refused = [&](const std::string& name, const std::string& content, const std::string& why) {
        const fs::path file = dir / name;
        std::ofstream(file, std::ios::binary) << content;
        const std::string message = refusal(file, target);
        EXPECT_EQ(message.rfind("checkpoint " + file.string() + ": ", 0), 0u) << message;
        EXPECT_NE(message.find(why), std::string::npos) << message;
        std::vector<std::byte> after;
        target.save_state(after);
        EXPECT_EQ(after, before) << name << ": a refused checkpoint changes nothing";
    };
    expect_refused("cut.dfstate", bytes.substr(0, bytes.size() / 2), "truncated");
    std::string flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x20;
    expect_refused("flipped.dfstate", flipped, "checksum mismatch");
    expect_refused("magic.dfstate", "PNG" + bytes.substr(3), "bad magic");
    expect_refused("state.0004.dfstate", bytes, "not the frame of its name");
    EXPECT_NE(refusal(dir / "missing.dfstate", target).find("cannot be read"), std::string::npos);

    Scene reseeded = scene;
    reseeded.seed += 1;
    Simulation other_seed(reseeded, *backend);
    EXPECT_NE(refusal(good, other_seed).find("seed"), std::string::npos);
    Scene changed = scene;
    changed.fire.particles_per_segment += 1;
    Simulation other_scene(changed, *backend);
    EXPECT_NE(refusal(good, other_scene).find("another scene"), std::string::npos);

    EXPECT_EQ(restore_checkpoint(good, target), 3);
    EXPECT_EQ(target.frames_done(), 3);
}

TEST(CheckpointFile, FramesAreFoundByTheirPaddedNamesOnly)
{
    const TempDir dir;
    const OutputLayout layout(dir.path());
    EXPECT_TRUE(checkpoint_frames(layout).empty()) << "no folder: no checkpoints";
    fs::create_directories(layout.checkpoints_dir());
    for (const char* name : {"state.0002.dfstate", "state.0010.dfstate", "state.12345.dfstate", "state.7.dfstate",
                             "state.0003.dfstate.tmp", "other.0004.dfstate", ".state.0005.tmp-abcdefabcdef.dfstate"})
        std::ofstream(layout.checkpoints_dir() / name) << "x";
    EXPECT_EQ(checkpoint_frames(layout), (std::vector<int>{2, 10, 12345}));
    EXPECT_EQ(newest_checkpoint_at_or_before(layout, 9), 2);
    EXPECT_EQ(newest_checkpoint_at_or_before(layout, 10), 10);
    EXPECT_EQ(newest_checkpoint_at_or_before(layout, 1), std::nullopt);
    EXPECT_EQ(layout.checkpoint_file(10), layout.checkpoints_dir() / "state.0010.dfstate");
}

// Continuing -----------------------------------------------------------------------------

std::unique_ptr<Backend> backend_named(const std::string& name, int threads)
{
    BackendOptions options;
    options.threads = threads;
    return make_backend(name, options);
}

bool has_backend(const std::string& name)
{
    const std::vector<std::string> names = available_backends();
    return std::find(names.begin(), names.end(), name) != names.end();
}

template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b)
{
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Every float of this frame's fire and smoke particles, as bits.
void expect_same_particles(const Simulation& a, const Simulation& b, int frame)
{
    const FireParticles &fa = a.fire(), &fb = b.fire();
    EXPECT_TRUE(same_bits(fa.x, fb.x) && same_bits(fa.y, fb.y) && same_bits(fa.z, fb.z) &&
                same_bits(fa.temperature, fb.temperature) && same_bits(fa.age, fb.age) && same_bits(fa.vx, fb.vx) &&
                same_bits(fa.vy, fb.vy) && same_bits(fa.vz, fb.vz) && same_bits(fa.id, fb.id))
        << "fire particles differ at frame " << frame << " (" << fa.size() << " vs " << fb.size() << ")";
    const SmokeParticles &sa = a.smoke(), &sb = b.smoke();
    EXPECT_TRUE(same_bits(sa.x, sb.x) && same_bits(sa.y, sb.y) && same_bits(sa.z, sb.z) &&
                same_bits(sa.size, sb.size) && same_bits(sa.density, sb.density) && same_bits(sa.id, sb.id))
        << "smoke particles differ at frame " << frame;
    Image ia, ib;
    const_cast<Simulation&>(a).render(ia);
    const_cast<Simulation&>(b).render(ib);
    EXPECT_TRUE(same_bits(ia.rgba, ib.rgba)) << "images differ at frame " << frame;
}

struct ContinueCase {
    const char* scene;
    const char* backend;
    int threads;
};

class CheckpointContinue : public ::testing::TestWithParam<ContinueCase> {};

// The uninterrupted run and one restored from a checkpoint file after frame k
// (k just after the first breakaway, so plumes and their fire records are in
// the state) agree in every state byte, particle and pixel for the rest.
TEST_P(CheckpointContinue, RestoredRunIsBitIdenticalToOneThatNeverStopped)
{
    const ContinueCase c = GetParam();
    if (!has_backend(c.backend)) GTEST_SKIP() << c.backend << " is not compiled in";
    Scene scene = shipped(c.scene);
    scene.render.width = 96;
    scene.render.height = 72;
    constexpr int kFrames = 30;
    const auto backend_a = backend_named(c.backend, c.threads);
    Simulation uninterrupted(scene, *backend_a);
    int k = 0;
    std::vector<std::vector<std::byte>> states;
    for (int f = 1; f <= kFrames; ++f) {
        uninterrupted.step();
        states.emplace_back();
        uninterrupted.save_state(states.back());
        if (k == 0 && uninterrupted.stats().separations > 0) k = f + 1;
    }
    if (scene.separation.enabled) ASSERT_GT(k, 0) << "no breakaway in " << kFrames << " frames";
    if (k == 0) k = kFrames / 2;
    ASSERT_LT(k, kFrames);

    const TempDir dir;
    const fs::path file = dir / "state.dfstate";
    {
        const auto backend = backend_named(c.backend, c.threads);
        Simulation first_part(scene, *backend);
        for (int f = 1; f <= k; ++f) first_part.step();
        write_checkpoint(file, first_part);
    }
    const auto backend_b = backend_named(c.backend, c.threads);
    Simulation restored(scene, *backend_b);
    ASSERT_EQ(restore_checkpoint(file, restored), k);
    std::vector<std::byte> state;
    restored.save_state(state);
    EXPECT_TRUE(state == states[static_cast<std::size_t>(k - 1)]) << "restore then save gives the bytes saved";

    Simulation reference(scene, *backend_a);
    for (int f = 1; f <= k; ++f) reference.step();
    for (int f = k + 1; f <= kFrames; ++f) {
        reference.step();
        restored.step();
        state.clear();
        restored.save_state(state);
        EXPECT_TRUE(state == states[static_cast<std::size_t>(f - 1)]) << "state differs after frame " << f;
        expect_same_particles(reference, restored, f);
        EXPECT_EQ(reference.stats().flame_length, restored.stats().flame_length);
        EXPECT_EQ(reference.stats().separations, restored.stats().separations);
        if (::testing::Test::HasFailure()) break;
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, CheckpointContinue,
                         ::testing::Values(ContinueCase{"campfire.json", "serial", 1},  // smoke, turbulence, separation
                                           ContinueCase{"campfire.json", "openmp", 2},
                                           ContinueCase{"separation_on.json", "serial", 1},
                                           ContinueCase{"separation_on.json", "openmp", 2},
                                           ContinueCase{"torch.json", "serial", 1},  // a moving emitter
                                           ContinueCase{"torch.json", "openmp", 2}),
                         [](const ::testing::TestParamInfo<ContinueCase>& info) {
                             std::string name = std::string(info.param.scene) + "_" + info.param.backend;
                             std::replace(name.begin(), name.end(), '.', '_');
                             return name;
                         });

TEST(CheckpointState, ARestoredStateOfAnotherEmitterLayoutIsRefused)
{
    Scene scene = shipped("campfire.json");
    const auto backend = make_backend("serial");
    Simulation source(scene, *backend);
    source.step();
    std::vector<std::byte> state;
    source.save_state(state);
    Scene other = scene;
    other.emitters[0].splines += 1;
    Simulation target(other, *backend);
    EXPECT_THROW(target.restore_state(state), StateError);
    state.pop_back();
    Simulation same(scene, *backend);
    EXPECT_THROW(same.restore_state(state), StateError) << "a state cut short";
}

// The skeleton cache (simulate --skeleton-only): a pass without fire
// particles saves the same states as a full run, and any frame restored from
// it (with the frame before) has the full run's fire particles, smoke, image
// and stats, on serial and openmp.
TEST(SkeletonCache, FramesRestoredFromTheSkeletonAreThoseOfAFullRun)
{
    Scene scene = shipped("campfire.json");
    scene.render.width = 96;
    scene.render.height = 72;
    constexpr int kFrames = 14;
    const TempDir dir;
    const OutputLayout layout(dir.path());
    fs::create_directories(layout.skeleton_dir());
    for (const char* name : {"serial", "openmp"}) {
        if (!has_backend(name)) continue;
        SCOPED_TRACE(name);
        const auto backend = backend_named(name, 2);
        Simulation skeleton(scene, *backend);
        skeleton.set_fire_particles(false);
        Simulation full(scene, *backend);
        bool separated = false;
        for (int f = 1; f <= kFrames; ++f) {
            skeleton.step();
            full.step();
            EXPECT_EQ(skeleton.fire().size(), 0u);
            std::vector<std::byte> a, b;
            skeleton.save_state(a);
            full.save_state(b);
            EXPECT_TRUE(a == b) << "the skeleton pass's state differs at frame " << f;
            write_checkpoint(layout.skeleton_file(f), skeleton);
            separated = separated || full.stats().separations > 0;

            Simulation restored(scene, *backend);
            restore_skeleton_frame(layout, f, restored);
            EXPECT_EQ(restored.frames_done(), f);
            expect_same_particles(full, restored, f);
            const FrameStats &want = full.stats(), &got = restored.stats();
            EXPECT_EQ(got.frame, want.frame);
            EXPECT_EQ(got.time, want.time);
            EXPECT_EQ(got.attached_splines, want.attached_splines);
            EXPECT_EQ(got.separated_splines, want.separated_splines);
            EXPECT_EQ(got.segments, want.segments);
            EXPECT_EQ(got.control_points, want.control_points);
            EXPECT_EQ(got.fire_particles, want.fire_particles);
            EXPECT_EQ(got.smoke_particles, want.smoke_particles);
            EXPECT_EQ(got.separations, want.separations);
            EXPECT_EQ(got.flame_length, want.flame_length);
            EXPECT_TRUE(got.fire_centroid == want.fire_centroid && got.fire_bbox_min == want.fire_bbox_min &&
                        got.fire_bbox_max == want.fire_bbox_max)
                << "frame " << f;
            if (::testing::Test::HasFailure()) return;
        }
        EXPECT_TRUE(separated) << "the frames cover a breakaway";
    }
    Simulation restored(scene, *make_backend("serial"));
    fs::remove(layout.skeleton_file(4));
    try {
        restore_skeleton_frame(layout, 5, restored);
        ADD_FAILURE() << "frame 5 restored without frame 4's skeleton";
    } catch (const CheckpointError& error) {
        EXPECT_NE(std::string(error.what()).find(layout.skeleton_file(4).string()), std::string::npos) << error.what();
    }
}

// The public interface's save_state / restore_state: the same bytes as a
// checkpoint file, the same bit-for-bit continuation and the same refusals.
TEST(CheckpointPublicApi, SaveAndRestoreStateContinueBitForBitAndRefuseAnotherSeed)
{
    ::dragonfire::Scene scene =
        ::dragonfire::Scene::from_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/separation_on.json");
    ::dragonfire::SimulationOptions options;
    options.backend = "serial";
    ::dragonfire::Simulation a(scene, options);
    for (int f = 0; f < 5; ++f) a.step();
    const std::vector<std::uint8_t> state = a.save_state();
    EXPECT_EQ(std::memcmp(state.data(), kCheckpointMagic, 8), 0);

    ::dragonfire::Simulation b(scene, options);
    b.restore_state(state);
    EXPECT_EQ(b.frame(), 5);
    for (int f = 0; f < 3; ++f) {
        a.step();
        b.step();
    }
    const ::dragonfire::FireView fa = a.fire(), fb = b.fire();
    ASSERT_EQ(fa.size(), fb.size());
    ASSERT_GT(fa.size(), 0u);
    EXPECT_EQ(std::memcmp(fa.x.data(), fb.x.data(), fa.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(fa.id.data(), fb.id.data(), fa.size() * sizeof(std::uint64_t)), 0);
    EXPECT_EQ(a.save_state(), b.save_state());

    ::dragonfire::Scene reseeded = scene;
    reseeded.set_seed(scene.seed() + 1);
    ::dragonfire::Simulation c(reseeded, options);
    try {
        c.restore_state(state);
        ADD_FAILURE() << "a state of another seed was restored";
    } catch (const ::dragonfire::Error& error) {
        EXPECT_EQ(error.kind(), ::dragonfire::Error::Kind::io);
        EXPECT_NE(std::string(error.what()).find("seed"), std::string::npos) << error.what();
    }
    std::vector<std::uint8_t> damaged = state;
    damaged[damaged.size() / 2] ^= 1u;
    EXPECT_THROW(b.restore_state(damaged), ::dragonfire::Error);
    EXPECT_EQ(b.frame(), 8) << "a refused state changes nothing";
}

}  // namespace
}  // namespace dragonfire::core

// The farm's skeleton pass: without fire particles the states are the same.
TEST(CheckpointPublicApi, StatesWithoutFireParticlesAreThoseWithThem)
{
    const ::dragonfire::Scene scene =
        ::dragonfire::Scene::from_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
    ::dragonfire::SimulationOptions options;
    options.backend = "serial";
    ::dragonfire::Simulation full(scene, options), skeleton(scene, options);
    skeleton.set_fire_particles(false);
    for (int f = 1; f <= 12; ++f) {
        full.step();
        skeleton.step();
        EXPECT_EQ(skeleton.fire().size(), 0u) << f;
        EXPECT_TRUE(full.save_state() == skeleton.save_state()) << "frame " << f;
    }
    ASSERT_GT(full.fire().size(), 0u);
    // Restored from the skeleton pass, the next frame is the full run's.
    ::dragonfire::Simulation chunk(scene, options);
    chunk.restore_state(skeleton.save_state());
    full.step();
    chunk.step();
    ASSERT_EQ(chunk.fire().size(), full.fire().size());
    EXPECT_EQ(std::memcmp(chunk.fire().x.data(), full.fire().x.data(), full.fire().size() * sizeof(float)), 0);
}
