// The OpenCL backend's alternative code paths, each against the serial
// reference bit for bit on whatever device is here: fire particles by a loop
// per candidate group (CPU devices) or a work-item per candidate (GPUs), and
// kernels working on the host's arrays in place (shared-memory devices) or on
// device copies. BackendEquivalence checks only the device's default paths.
#include "core/sim/backend.h"

#ifdef DRAGONFIRE_WITH_OPENCL
#include "backends/opencl/opencl_backend.h"
#include "backends/serial/serial_backend.h"
#include "core/model/scene.h"
#include "core/render/camera.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"
#include "kernels/df_types.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

// A copy of one frame's fire request.
struct RecordedFire {
    std::vector<df_fire_spline> splines;
    std::vector<float> tables, profiles;
    FireRequest request() const { return {splines, tables, profiles}; }
};

// The serial backend, keeping a copy of the last fire request it was given:
// real requests (several splines, age maps, previous frames) from a run.
class RecordingBackend final : public Backend {
public:
    std::string name() const override { return "recording serial"; }
    std::string description() const override { return "serial, recording fire requests"; }
    void integrate(const PointArrays& points, const df_integrate_params& params,
                   std::span<const df_wind> winds) override
    {
        serial_->integrate(points, params, winds);
    }
    void generate_fire(const FireRequest& request, FireParticles& out) override
    {
        last.splines.assign(request.splines.begin(), request.splines.end());
        last.tables.assign(request.tables.begin(), request.tables.end());
        last.profiles.assign(request.profiles.begin(), request.profiles.end());
        serial_->generate_fire(request, out);
    }
    void splat(const FireParticles& particles, const df_render_params& params, Image& image) override
    {
        serial_->splat(particles, params, image);
    }

    RecordedFire last;

private:
    std::unique_ptr<Backend> serial_ = make_serial_backend();
};

// Frame `frames` of the shipped campfire (several emitters, plumes after
// breakaways), coherent or redrawn particles.
RecordedFire campfire_request(FireSampling sampling, int frames)
{
    const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
    if (!parsed.scene) return {};
    Scene scene = *parsed.scene;
    scene.fire.sampling = sampling;
    RecordingBackend recorder;
    Simulation sim(scene, recorder);
    for (int f = 0; f < frames; ++f) sim.step();
    return recorder.last;
}

// Both forms in one request: the redrawn splines' data appended after the
// coherent ones', their offsets shifted (both scenes share the profiles).
RecordedFire mixed_request()
{
    RecordedFire mixed = campfire_request(FireSampling::coherent, 12);
    const RecordedFire redraw = campfire_request(FireSampling::redraw, 12);
    const auto shift = static_cast<df_u32>(mixed.tables.size());
    mixed.tables.insert(mixed.tables.end(), redraw.tables.begin(), redraw.tables.end());
    for (df_fire_spline s : redraw.splines) {
        for (df_u32* offset : {&s.table_offset, &s.map_offset, &s.prev_table_offset, &s.prev_map_offset,
                               &s.frame_offset, &s.prev_frame_offset})
            *offset += shift;
        mixed.splines.push_back(s);
    }
    return mixed;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b)
{
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

::testing::AssertionResult fire_identical(const FireParticles& got, const FireParticles& expected)
{
    if (got.size() != expected.size())
        return ::testing::AssertionFailure() << got.size() << " particles, expected " << expected.size();
    const std::pair<const char*, const std::vector<float>*> columns[] = {
        {"x", &got.x},   {"y", &got.y},   {"z", &got.z},   {"temperature", &got.temperature},
        {"age", &got.age}, {"vx", &got.vx}, {"vy", &got.vy}, {"vz", &got.vz}};
    const std::vector<float>* reference[] = {&expected.x,  &expected.y,   &expected.z,  &expected.temperature,
                                             &expected.age, &expected.vx, &expected.vy, &expected.vz};
    for (int i = 0; i < 8; ++i)
        if (!same_bits(*columns[i].second, *reference[i]))
            return ::testing::AssertionFailure() << "column " << columns[i].first << " differs from serial";
    if (got.id != expected.id) return ::testing::AssertionFailure() << "ids differ from serial";
    return ::testing::AssertionSuccess();
}

struct Paths {
    bool loops, views;
    std::string name() const
    {
        return std::string(loops ? "loops" : "work-items") + (views ? ", host views" : ", device copies");
    }
};
constexpr Paths kPaths[] = {{true, true}, {true, false}, {false, true}, {false, false}};

std::unique_ptr<Backend> start_opencl(std::string& skip_reason)
{
    try {
        return make_opencl_backend({});
    } catch (const BackendError& e) {
        skip_reason = std::string("no usable OpenCL device: ") + e.what();
        return nullptr;
    }
}

TEST(OpenCLPaths, EveryFirePathMatchesSerialExactly)
{
    std::string skip;
    std::unique_ptr<Backend> backend = start_opencl(skip);
    if (!backend) GTEST_SKIP() << skip;
    OpenCLBackend& cl = dynamic_cast<OpenCLBackend&>(*backend);
    const RecordedFire coherent = campfire_request(FireSampling::coherent, 20);
    const RecordedFire redraw = campfire_request(FireSampling::redraw, 20);
    const RecordedFire mixed = mixed_request();
    ASSERT_GT(coherent.splines.size(), 1u) << "the campfire should have several splines";
    std::unique_ptr<Backend> serial = make_serial_backend();
    for (const auto& [what, recorded] : {std::pair{"coherent", &coherent}, std::pair{"redraw", &redraw},
                                         std::pair{"mixed forms", &mixed}}) {
        FireParticles expected;
        serial->generate_fire(recorded->request(), expected);
        ASSERT_GT(expected.size(), 1000u) << what;
        for (const Paths& paths : kPaths) {
            SCOPED_TRACE(std::string(what) + ", " + paths.name());
            cl.set_fire_by_loops(paths.loops);
            cl.set_host_views(paths.views);
            // A stale, larger output must be resized, not kept.
            FireParticles got;
            got.resize(expected.size() + 1234);
            backend->generate_fire(recorded->request(), got);
            EXPECT_TRUE(fire_identical(got, expected));
        }
    }
}

// With host views the particles are written in place: only the inputs and
// the count cross, far fewer bytes than the 40 per particle a copy moves.
TEST(OpenCLPaths, HostViewsMoveNoParticleBytes)
{
    std::string skip;
    std::unique_ptr<Backend> backend = start_opencl(skip);
    if (!backend) GTEST_SKIP() << skip;
    OpenCLBackend& cl = dynamic_cast<OpenCLBackend&>(*backend);
    cl.set_host_views(true);
    if (!cl.host_views()) GTEST_SKIP() << "this device does not share host memory";
    const RecordedFire coherent = campfire_request(FireSampling::coherent, 20);
    const FireRequest request = coherent.request();
    const std::uint64_t inputs = request.splines.size_bytes() + request.tables.size_bytes() +
                                 request.profiles.size_bytes();
    FireParticles out;
    backend->take_transfer_bytes();
    backend->generate_fire(request, out);
    ASSERT_GT(out.size(), 1000u);
    EXPECT_LT(backend->take_transfer_bytes(), inputs + 64u * 1024u);
    // Copies instead: every particle's 40 bytes come back.
    cl.set_host_views(false);
    backend->generate_fire(request, out);
    EXPECT_GE(backend->take_transfer_bytes(), out.size() * 40u);
}

TEST(OpenCLPaths, SplatWithAndWithoutHostViewsMatchesSerialExactly)
{
    std::string skip;
    std::unique_ptr<Backend> backend = start_opencl(skip);
    if (!backend) GTEST_SKIP() << skip;
    OpenCLBackend& cl = dynamic_cast<OpenCLBackend&>(*backend);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> across(-0.4f, 0.4f), up(-0.2f, 1.0f), temp(250.0f, 1600.0f), age(0.0f, 1.2f);
    FireParticles particles;
    for (int i = 0; i < 30000; ++i) {
        particles.x.push_back(across(rng));
        particles.y.push_back(up(rng));
        particles.z.push_back(across(rng));
        particles.temperature.push_back(temp(rng));
        particles.age.push_back(age(rng));
    }
    const std::vector<float> before = particles.x;
    Scene scene;
    scene.render.width = 150;
    scene.render.height = 90;
    const df_render_params params = make_render_params(scene, 0.0);
    Image expected;
    splat_serial(particles, params, expected);
    for (bool views : {true, false}) {
        for (bool tiles : {true, false}) {
            SCOPED_TRACE(std::string(views ? "host views" : "device copies") + (tiles ? ", tiles" : ", atomics"));
            cl.set_host_views(views);
            cl.set_splat_by_tiles(tiles);
            Image got;
            backend->splat(particles, params, got);
            ASSERT_EQ(got.rgba.size(), expected.rgba.size());
            EXPECT_TRUE(same_bits(got.rgba, expected.rgba)) << "the image differs from the serial splat";
        }
    }
    EXPECT_TRUE(same_bits(particles.x, before)) << "splatting must not change its input";
}

}  // namespace
}  // namespace dragonfire::core

#endif  // DRAGONFIRE_WITH_OPENCL
