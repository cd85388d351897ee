// OpenCL-specific behaviour: device listing and selection, transfer counting,
// persistent buffers, and build logs in kernel build errors. Cross-backend
// results are checked in test_backend_equivalence.cpp.
#include "core/sim/backend.h"

#ifdef DRAGONFIRE_WITH_OPENCL
#include "backends/opencl/opencl_backend.h"
#include "backends/serial/serial_backend.h"
#include "core/render/camera.h"
#include "core/model/scene.h"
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

// The first device as `dragonfire devices` lists it, or the reason there is none.
struct DeviceProbe {
    std::unique_ptr<Backend> backend;
    std::string skip_reason;
};

DeviceProbe start_backend(const BackendOptions& options = {})
{
    DeviceProbe probe;
    try {
        probe.backend = make_opencl_backend(options);
    } catch (const BackendError& e) {
        probe.skip_reason = std::string("no usable OpenCL device: ") + e.what();
    }
    return probe;
}

OpenCLBackend& as_opencl(Backend& backend) { return dynamic_cast<OpenCLBackend&>(backend); }

// A small point set with every array the integrator reads.
struct PointSet {
    std::vector<float> x, y, z, temperature, age, vx, vy, vz;
    std::vector<std::uint32_t> spline_id, point_id;

    explicit PointSet(std::size_t n)
        : x(n), y(n), z(n), temperature(n, 1500.0f), age(n, 0.1f), vx(n), vy(n, 0.5f), vz(n), spline_id(n),
          point_id(n)
    {
        for (std::size_t i = 0; i < n; ++i) {
            x[i] = 0.01f * static_cast<float>(i % 17);
            y[i] = 0.02f * static_cast<float>(i % 13);
            z[i] = -0.01f * static_cast<float>(i % 7);
            spline_id[i] = static_cast<std::uint32_t>(i / 8);
            point_id[i] = static_cast<std::uint32_t>(i % 8);
        }
    }
    PointArrays arrays()
    {
        PointArrays p;
        p.x = x.data();
        p.y = y.data();
        p.z = z.data();
        p.temperature = temperature.data();
        p.age = age.data();
        p.vx = vx.data();
        p.vy = vy.data();
        p.vz = vz.data();
        p.spline_id = spline_id.data();
        p.point_id = point_id.data();
        p.count = x.size();
        return p;
    }
};

df_integrate_params step_params()
{
    df_integrate_params p{};
    p.dt = 1.0f / 72.0f;
    p.wind_weight = 1.0f;
    p.diffusion_weight = 1.0f;
    p.source_weight = 1.0f;
    p.buoyancy_weight = 1.0f;
    p.thermal_expansion = 1.0f / 300.0f;
    p.gravity = 9.81f;
    p.ambient_temperature = 300.0f;
    p.diffusion = 1e-5f;
    p.cooling = 100.0f;
    p.aging = 1.0f;
    p.seed = 7;
    p.step = 3;
    p.substeps = 3;
    p.wind_count = 1;
    return p;
}

std::vector<df_wind> one_uniform_wind()
{
    df_wind w{};
    w.type = DF_WIND_UNIFORM;
    w.strength = 0.5f;
    w.axis[0] = 1.0f;
    return {w};
}

TEST(OpenCL, DeviceListingNamesEveryDevice)
{
    const std::vector<std::string> lines = opencl_describe_devices();
    ASSERT_FALSE(lines.empty());
    DeviceProbe probe = start_backend();
    if (!probe.backend) GTEST_SKIP() << probe.skip_reason;
    // With a device there is a platform line and an indexed device line with
    // its type, compute units, memory and OpenCL C version.
    bool platform = false, device = false;
    for (const std::string& line : lines) {
        platform = platform || line.find("opencl platform:") != std::string::npos;
        device = device || (line.find("[0] ") != std::string::npos && line.find("compute units") != std::string::npos &&
                            line.find("GiB") != std::string::npos && line.find("OpenCL C") != std::string::npos);
    }
    EXPECT_TRUE(platform);
    EXPECT_TRUE(device);
}

TEST(OpenCL, SelectsDeviceByIndexAndByName)
{
    DeviceProbe first = start_backend({0, "0", false});
    if (!first.backend) GTEST_SKIP() << first.skip_reason;
    const std::string description = first.backend->description();
    // The device's own name, in other case, selects it too.
    const std::string name = description.substr(0, description.find(" ("));
    std::string upper = name;
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    DeviceProbe by_name = start_backend({0, upper, false});
    ASSERT_TRUE(by_name.backend) << by_name.skip_reason;
    EXPECT_EQ(by_name.backend->description(), description);
}

TEST(OpenCL, BadDeviceIndexIsAnErrorListingDevices)
{
    DeviceProbe probe = start_backend();
    if (!probe.backend) GTEST_SKIP() << probe.skip_reason;
    try {
        make_opencl_backend({0, "999", false});
        FAIL() << "device index 999 was accepted";
    } catch (const BackendError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("out of range"), std::string::npos) << message;
        EXPECT_NE(message.find("[0] "), std::string::npos) << message;
        EXPECT_NE(message.find("--backend openmp or --backend serial"), std::string::npos) << message;
    }
}

TEST(OpenCL, UnknownDeviceNameIsAnErrorListingDevices)
{
    DeviceProbe probe = start_backend();
    if (!probe.backend) GTEST_SKIP() << probe.skip_reason;
    try {
        make_opencl_backend({0, "no-such-device-xyz", false});
        FAIL() << "an unknown device name was accepted";
    } catch (const BackendError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("no-such-device-xyz"), std::string::npos) << message;
        EXPECT_NE(message.find("[0] "), std::string::npos) << message;
        EXPECT_NE(message.find("--backend openmp or --backend serial"), std::string::npos) << message;
    }
}

TEST(OpenCL, TransferBytesAreCountedPerStep)
{
    DeviceProbe probe = start_backend();
    if (!probe.backend) GTEST_SKIP() << probe.skip_reason;
    Backend& backend = *probe.backend;
    backend.take_transfer_bytes();
    PointSet points(1000);
    const std::vector<df_wind> winds = one_uniform_wind();
    backend.integrate(points.arrays(), step_params(), winds);
    // Ten arrays in, five out, plus the wind field.
    EXPECT_EQ(backend.take_transfer_bytes(), 15u * 1000u * sizeof(float) + sizeof(df_wind));
    EXPECT_EQ(backend.take_transfer_bytes(), 0u) << "take_transfer_bytes must reset the count";
}

TEST(OpenCL, RepeatedCallsDoNotGrowBuffers)
{
    DeviceProbe probe = start_backend();
    if (!probe.backend) GTEST_SKIP() << probe.skip_reason;
    OpenCLBackend& backend = as_opencl(*probe.backend);
    PointSet points(5000);
    const std::vector<df_wind> winds = one_uniform_wind();
    backend.integrate(points.arrays(), step_params(), winds);
    const std::uint64_t allocations = backend.buffer_allocations();
    const std::uint64_t bytes = backend.buffer_bytes();
    EXPECT_GT(allocations, 0u);
    for (int i = 0; i < 5; ++i) backend.integrate(points.arrays(), step_params(), winds);
    // Fewer points fit in the same buffers as well.
    PointSet fewer(3000);
    backend.integrate(fewer.arrays(), step_params(), winds);
    EXPECT_EQ(backend.buffer_allocations(), allocations);
    EXPECT_EQ(backend.buffer_bytes(), bytes);
    // More points grow them (geometrically: one more allocation per array).
    PointSet more(50000);
    backend.integrate(more.arrays(), step_params(), winds);
    EXPECT_GT(backend.buffer_bytes(), bytes);
}

TEST(OpenCL, KernelBuildFailureCarriesTheBuildLog)
{
    DeviceProbe probe = start_backend();
    if (!probe.backend) GTEST_SKIP() << probe.skip_reason;
    const std::string broken =
        "__kernel void broken(__global float* x)\n"
        "{\n"
        "    x[get_global_id(0)] = undeclared_identifier_in_test;\n"
        "}\n";
    try {
        as_opencl(*probe.backend).build_source("broken_test.cl", broken);
        FAIL() << "a broken kernel built";
    } catch (const BackendError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("broken_test.cl"), std::string::npos) << message;
        EXPECT_NE(message.find("build log"), std::string::npos) << message;
        // The device compiler's own diagnostic, naming the offending identifier.
        EXPECT_NE(message.find("undeclared_identifier_in_test"), std::string::npos) << message;
        EXPECT_NE(message.find("--backend openmp or --backend serial"), std::string::npos) << message;
    }
}

TEST(OpenCL, FireWithoutCandidatesGivesNoParticles)
{
    DeviceProbe probe = start_backend();
    if (!probe.backend) GTEST_SKIP() << probe.skip_reason;
    FireParticles out;
    out.resize(10);
    probe.backend->generate_fire({}, out);
    EXPECT_EQ(out.size(), 0u);
}

// Both ways of splatting (tiles with plain adds, global atomics) must give the
// serial image bit for bit, whatever the device would pick by default.
TEST(OpenCL, BothSplatMethodsMatchSerialExactly)
{
    DeviceProbe probe = start_backend();
    if (!probe.backend) GTEST_SKIP() << probe.skip_reason;
    OpenCLBackend& backend = as_opencl(*probe.backend);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> across(-0.4f, 0.4f), up(-0.2f, 1.0f), temp(250.0f, 1600.0f), age(0.0f, 1.2f);
    FireParticles particles;
    for (int i = 0; i < 20000; ++i) {
        particles.x.push_back(across(rng));
        particles.y.push_back(up(rng));
        particles.z.push_back(across(rng));
        particles.temperature.push_back(temp(rng));
        particles.age.push_back(age(rng));
    }
    Scene scene;
    scene.render.width = 133;  // not a multiple of the tile size
    scene.render.height = 71;
    const df_render_params params = make_render_params(scene, 0.0);
    Image expected;
    splat_serial(particles, params, expected);
    bool lit = false;
    for (float v : expected.rgba) lit = lit || v > 0.01f;
    ASSERT_TRUE(lit) << "the test particles should light some pixels";
    for (bool tiles : {true, false}) {
        SCOPED_TRACE(tiles ? "tiles" : "atomics");
        backend.set_splat_by_tiles(tiles);
        Image got;
        backend.splat(particles, params, got);
        ASSERT_EQ(got.width, expected.width);
        ASSERT_EQ(got.height, expected.height);
        ASSERT_EQ(got.rgba.size(), expected.rgba.size());
        std::size_t differing = 0;
        for (std::size_t i = 0; i < got.rgba.size(); ++i)
            differing += std::memcmp(&got.rgba[i], &expected.rgba[i], sizeof(float)) != 0;
        EXPECT_EQ(differing, 0u) << "channels that differ from the serial splat";
    }
}

TEST(OpenCL, RepeatedFireCallsDoNotGrowBuffers)
{
    DeviceProbe probe = start_backend();
    if (!probe.backend) GTEST_SKIP() << probe.skip_reason;
    OpenCLBackend& backend = as_opencl(*probe.backend);
    std::vector<float> table(DF_TABLE_SIZE * DF_TABLE_STRIDE, 0.0f);
    for (int i = 0; i < DF_TABLE_SIZE; ++i) {
        float* e = &table[static_cast<std::size_t>(i) * DF_TABLE_STRIDE];
        e[DF_T_PY] = static_cast<float>(i) / (DF_TABLE_SIZE - 1);
        e[DF_T_NX] = 1.0f;
        e[DF_T_BZ] = 1.0f;
        e[DF_T_TEMPERATURE] = 1500.0f;
    }
    const std::vector<float> profile = {0.3f, 1.0f, 0.5f, 0.0f};
    df_fire_spline spline{};
    spline.key = 99;
    spline.candidates = 30000;
    spline.profile_size = static_cast<df_u32>(profile.size());
    spline.radius = 0.1f;
    FireRequest request{{&spline, 1}, table, profile};
    FireParticles out;
    backend.generate_fire(request, out);
    const std::size_t accepted = out.size();
    EXPECT_GT(accepted, 0u);
    const std::uint64_t allocations = backend.buffer_allocations();
    for (int i = 0; i < 4; ++i) backend.generate_fire(request, out);
    EXPECT_EQ(out.size(), accepted) << "same request, same particles";
    EXPECT_EQ(backend.buffer_allocations(), allocations);
}

}  // namespace
}  // namespace dragonfire::core

#endif  // DRAGONFIRE_WITH_OPENCL
