// Every backend against the serial reference, operation by operation: one test
// body per operation, instantiated for every compiled-in backend (a backend
// that cannot start here, e.g. OpenCL without a device, is skipped with the
// reason). Plus thread-count determinism of the OpenMP backend and a whole
// 60-frame run of the shipped campfire scene.
#include "backends/registry.h"
#include "backends/serial/serial_backend.h"
#include "core/sim/backend.h"
#include "core/render/camera.h"
#include "core/model/profile.h"
#include "core/model/scene.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"
#include "core/model/wind.h"
#include "kernels/df_rng.h"
#include "kernels/df_types.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace dragonfire::core {
namespace {

// Tolerances -----------------------------------------------------------------------
//
// Host backends (serial, openmp) are compiled by the same compiler from the
// same loop bodies with -ffp-contract=off and use only the shared portable math
// (kernels/df_math.h, df_splat.h), so every float is expected bit-identical:
// 0 ULP, no absolute floor. A device backend runs the same source through
// another compiler; integration divides and takes square roots, which OpenCL
// 1.2 allows to be off by up to 2.5 and 3 ULP, and the error of one substep
// feeds the next (three substeps, four wind fields here). So for device
// backends integrated values may differ by 16 ULP, or by 1e-6 in absolute
// terms near zero where ULPs shrink to nothing (1e-6 m, 1e-6 K, 1e-6 s are far
// below anything visible). Fire particles and splats use only +, *, floor,
// conversions and selects, so they stay exact on every backend.
struct FloatTolerance {
    std::int64_t max_ulp;
    float abs_floor;
};

bool is_host_backend(const std::string& name) { return name == "serial" || name == "openmp"; }

FloatTolerance integrate_tolerance(const std::string& backend)
{
    return is_host_backend(backend) ? FloatTolerance{0, 0.0f} : FloatTolerance{16, 1e-6f};
}
constexpr FloatTolerance kExact{0, 0.0f};

// Images, OpenImageIO-style: a pixel channel fails when it differs by more than
// fail_threshold; at most fail_fraction of the channels may fail; none may
// differ by more than hard_fail. Splatting quantizes each contribution to
// integer counts and sums integers, so every backend is expected exact.
struct ImageTolerance {
    float fail_threshold;
    double fail_fraction;
    float hard_fail;
};
constexpr ImageTolerance kExactImage{0.0f, 0.0, 0.0f};

// Distance in units in the last place between two floats of the same sign,
// via the usual monotone mapping of float bits onto integers.
std::int64_t ulp_distance(float a, float b)
{
    const auto key = [](float f) {
        std::int32_t i;
        std::memcpy(&i, &f, sizeof i);
        return i < 0 ? std::int64_t(std::numeric_limits<std::int32_t>::min()) - i : std::int64_t(i);
    };
    return std::llabs(key(a) - key(b));
}

bool floats_match(float got, float expected, const FloatTolerance& tol)
{
    if (std::isnan(got) || std::isnan(expected)) return std::isnan(got) && std::isnan(expected);
    if (std::memcmp(&got, &expected, sizeof got) == 0) return true;
    if (std::abs(got - expected) <= tol.abs_floor) return true;
    return ulp_distance(got, expected) <= tol.max_ulp;
}

// Compares two float arrays element by element; on failure names the first
// few offending indices with got/expected.
::testing::AssertionResult arrays_match(const char* what, const std::vector<float>& got,
                                        const std::vector<float>& expected, const FloatTolerance& tol)
{
    if (got.size() != expected.size())
        return ::testing::AssertionFailure()
               << what << ": " << got.size() << " values, expected " << expected.size();
    std::ostringstream first;
    first.precision(9);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
        if (floats_match(got[i], expected[i], tol)) continue;
        if (++bad <= 5)
            first << "\n  [" << i << "] got " << got[i] << " expected " << expected[i] << " ("
                  << ulp_distance(got[i], expected[i]) << " ULP)";
    }
    if (bad == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << what << ": " << bad << " of " << got.size() << " values differ beyond "
                                         << tol.max_ulp << " ULP / " << tol.abs_floor << " absolute:" << first.str();
}

::testing::AssertionResult images_match(const Image& got, const Image& expected, const ImageTolerance& tol)
{
    if (got.width != expected.width || got.height != expected.height || got.rgba.size() != expected.rgba.size())
        return ::testing::AssertionFailure() << "image is " << got.width << "x" << got.height << " ("
                                             << got.rgba.size() << " floats), expected " << expected.width << "x"
                                             << expected.height << " (" << expected.rgba.size() << ")";
    std::ostringstream first;
    first.precision(9);
    std::size_t failing = 0, hard = 0;
    for (std::size_t i = 0; i < got.rgba.size(); ++i) {
        const float g = got.rgba[i], e = expected.rgba[i];
        const float diff = std::isnan(g) || std::isnan(e) ? std::numeric_limits<float>::infinity() : std::abs(g - e);
        if (!(diff > tol.fail_threshold)) continue;
        ++failing;
        hard += diff > tol.hard_fail ? 1 : 0;
        if (failing <= 5) {
            const std::size_t pixel = i / 4;
            first << "\n  pixel (" << pixel % std::size_t(got.width) << ", " << pixel / std::size_t(got.width)
                  << ") channel " << i % 4 << ": got " << g << " expected " << e;
        }
    }
    const double fraction = got.rgba.empty() ? 0.0 : double(failing) / double(got.rgba.size());
    if (hard == 0 && fraction <= tol.fail_fraction) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << failing << " channels (" << fraction * 100.0 << " %, allowed "
                                         << tol.fail_fraction * 100.0 << " %) differ by more than "
                                         << tol.fail_threshold << ", " << hard << " by more than " << tol.hard_fail
                                         << ":" << first.str();
}

// Inputs -----------------------------------------------------------------------------

struct PointSet {
    std::vector<float> x, y, z, temperature, age, vx, vy, vz;
    std::vector<std::uint32_t> spline_id, point_id;

    void add(float px, float py, float pz, float t, float a, float svx, float svy, float svz, std::uint32_t sid,
             std::uint32_t pid)
    {
        x.push_back(px);
        y.push_back(py);
        z.push_back(pz);
        temperature.push_back(t);
        age.push_back(a);
        vx.push_back(svx);
        vy.push_back(svy);
        vz.push_back(svz);
        spline_id.push_back(sid);
        point_id.push_back(pid);
    }
    PointArrays view()
    {
        return {x.data(),  y.data(),  z.data(),         temperature.data(), age.data(),
                vx.data(), vy.data(), vz.data(),        spline_id.data(),   point_id.data(),
                x.size()};
    }
};

WindSettings wind_setting(WindType type, float strength, glm::vec3 origin_or_direction, glm::vec3 axis)
{
    WindSettings w;
    w.type = type;
    w.strength = strength;
    if (type == WindType::uniform) {
        w.direction = origin_or_direction;
    } else {
        w.origin = origin_or_direction;
        w.axis = axis;
    }
    w.core_radius = 0.05f;
    return w;
}

// One field of each type, circular ones on tilted axes through different origins.
std::vector<df_wind> four_winds()
{
    return {
        make_wind(wind_setting(WindType::uniform, 0.4f, {0.6f, 0.1f, -0.3f}, {}), 0.0),
        make_wind(wind_setting(WindType::source, 0.15f, {0.2f, 0.0f, -0.1f}, glm::normalize(glm::vec3(0.1f, 1.0f, 0.2f))),
                  0.0),
        make_wind(wind_setting(WindType::sink, 0.25f, {-0.3f, 0.0f, 0.25f}, glm::vec3(0.0f, 1.0f, 0.0f)), 0.0),
        make_wind(wind_setting(WindType::vortex, 0.8f, {0.05f, 0.0f, 0.0f}, glm::normalize(glm::vec3(0.3f, 1.0f, -0.2f))),
                  0.0),
    };
}

df_integrate_params integrate_params(int wind_count)
{
    df_integrate_params p{};
    p.substeps = 3;
    p.dt = 1.0f / (24.0f * float(p.substeps));
    p.wind_weight = 1.0f;
    p.diffusion_weight = 1.3f;
    p.source_weight = 0.7f;
    p.buoyancy_weight = 1.0f;
    p.thermal_expansion = 3.4e-3f;
    p.gravity = 9.81f;
    p.ambient_temperature = 300.0f;
    p.diffusion = 2.0e-5f;
    p.cooling = 800.0f;
    p.aging = 1.0f;
    p.seed = 20240611u;
    p.step = 37u;
    p.wind_count = wind_count;
    return p;
}

// Random points with random state, then points on and near each circular
// field's axis: exactly on it, at 1e-7 m, inside the core, at the core radius
// and just outside, where the 1/r law is most sensitive.
PointSet test_points(const std::vector<df_wind>& winds)
{
    std::mt19937 rng(12345);
    std::uniform_real_distribution<float> pos(-0.8f, 0.8f), height(0.0f, 1.5f), temp(300.0f, 1800.0f),
        age(0.0f, 0.9f), vel(-0.5f, 0.5f);
    PointSet s;
    for (std::uint32_t i = 0; i < 6000; ++i)
        s.add(pos(rng), height(rng), pos(rng), temp(rng), age(rng), vel(rng), vel(rng), vel(rng), i % 97, i);
    std::uint32_t id = 6000;
    for (const df_wind& w : winds) {
        if (w.type == DF_WIND_UNIFORM) continue;
        const glm::vec3 o(w.origin[0], w.origin[1], w.origin[2]), ax(w.axis[0], w.axis[1], w.axis[2]),
            u(w.u[0], w.u[1], w.u[2]);
        for (float r : {0.0f, 1e-7f, 1e-4f, 0.025f, 0.0499f, 0.05f, 0.0501f, 0.2f}) {
            for (float h : {-0.3f, 0.0f, 0.4f, 1.1f}) {
                const glm::vec3 p = o + ax * h + u * r;
                s.add(p.x, p.y, p.z, temp(rng), age(rng), vel(rng), vel(rng), vel(rng), 200 + id % 5, id);
                ++id;
            }
        }
    }
    return s;
}

// An arc-length table, DF_TABLE_SIZE rows evenly spaced in arc length, from a
// curve given as position and orthonormal (tangent, normal) at arc fraction u.
template <class Curve>
void append_table(std::vector<float>& tables, Curve curve, float base_temperature, float tip_temperature)
{
    for (int e = 0; e < DF_TABLE_SIZE; ++e) {
        const float u = float(e) / float(DF_TABLE_SIZE - 1);
        glm::vec3 p, t, n;
        curve(u, p, t, n);
        const glm::vec3 b = glm::cross(t, n);
        float row[DF_TABLE_STRIDE] = {};
        row[DF_T_PX] = p.x, row[DF_T_PY] = p.y, row[DF_T_PZ] = p.z;
        row[DF_T_NX] = n.x, row[DF_T_NY] = n.y, row[DF_T_NZ] = n.z;
        row[DF_T_BX] = b.x, row[DF_T_BY] = b.y, row[DF_T_BZ] = b.z;
        row[DF_T_TEMPERATURE] = base_temperature + (tip_temperature - base_temperature) * u;
        row[DF_T_AGE] = 0.1f + 0.8f * u;
        tables.insert(tables.end(), row, row + DF_TABLE_STRIDE);
    }
}

struct FireInput {
    std::vector<df_fire_spline> splines;
    std::vector<float> tables, profiles;
    FireRequest request() const { return {splines, tables, profiles}; }
};

// Straight, circular-arc and helical splines (each with a rotation-minimizing
// or otherwise orthonormal frame), candidate counts including 0, 1 and primes,
// three different profiles.
FireInput fire_input(std::uint32_t step)
{
    FireInput in;
    // A straight vertical spline: constant frame.
    append_table(in.tables, [](float u, glm::vec3& p, glm::vec3& t, glm::vec3& n) {
        p = {0.0f, 0.8f * u, 0.0f};
        t = {0.0f, 1.0f, 0.0f};
        n = {1.0f, 0.0f, 0.0f};
    }, 1500.0f, 700.0f);
    // A quarter circle of radius 0.5 in the xy plane: the out-of-plane normal is
    // rotation-minimizing for a planar curve.
    append_table(in.tables, [](float u, glm::vec3& p, glm::vec3& t, glm::vec3& n) {
        const float a = 1.5707963f * u;
        p = {0.5f * (1.0f - std::cos(a)), 0.5f * std::sin(a), 0.1f};
        t = {std::sin(a), std::cos(a), 0.0f};
        n = {0.0f, 0.0f, 1.0f};
    }, 1700.0f, 500.0f);
    // A helix (constant speed, so u is an arc-length fraction) with its Frenet frame.
    append_table(in.tables, [](float u, glm::vec3& p, glm::vec3& t, glm::vec3& n) {
        const float a = 6.0f * u, r = 0.1f, c = 0.15f, len = std::sqrt(r * r + c * c);
        p = {r * std::cos(a) - 0.3f, c * a, r * std::sin(a)};
        t = glm::vec3(-r * std::sin(a), c, r * std::cos(a)) / len;
        n = {-std::cos(a), 0.0f, -std::sin(a)};
    }, 1600.0f, 900.0f);

    const std::vector<float> thesis_like{0.55f, 0.8f, 0.9f, 0.85f, 0.75f, 0.6f, 0.45f, 0.3f, 0.15f, 0.0f};
    const std::vector<float> cone{1.0f, 0.0f};
    const std::vector<float> bulb{0.2f, 0.9f, 1.0f, 0.4f, 0.0f, 0.3f, 0.05f};
    std::vector<std::uint32_t> profile_offset, profile_size;
    for (const auto* prof : {&thesis_like, &cone, &bulb}) {
        profile_offset.push_back(std::uint32_t(in.profiles.size()));
        profile_size.push_back(std::uint32_t(prof->size()));
        in.profiles.insert(in.profiles.end(), prof->begin(), prof->end());
    }

    struct Use {
        int table, profile;
        std::uint32_t candidates;
        float radius;
    };
    const Use uses[] = {{0, 0, 20000, 0.05f}, {1, 1, 0, 0.08f},     {2, 2, 7919, 0.03f},  {0, 1, 1, 0.05f},
                        {1, 0, 100003, 0.06f}, {2, 0, 257, 0.04f}, {0, 2, 0, 0.05f},    {1, 2, 30011, 0.1f}};
    std::uint32_t spline_id = 0;
    for (const Use& use : uses) {
        df_fire_spline s{};
        s.key = df_key(77u, DF_STREAM_FIRE, step, spline_id++);
        s.candidates = use.candidates;
        s.table_offset = std::uint32_t(use.table * DF_TABLE_SIZE * DF_TABLE_STRIDE);
        s.profile_offset = profile_offset[std::size_t(use.profile)];
        s.profile_size = profile_size[std::size_t(use.profile)];
        s.radius = use.radius;
        in.splines.push_back(s);
    }
    return in;
}

// The splines of fire_input with what velocities need: an age map (the test
// tables' ages rise linearly from 0.1 to 0.9 s) and as the previous frame's
// table another of the three. Coherent: particle indices from near 2^32 (they
// wrap), one born every 0.8 s / candidates, so each spline is full.
FireInput fire_input_moving(std::uint32_t step, bool coherent)
{
    FireInput in = fire_input(step);
    const std::uint32_t table_floats = DF_TABLE_SIZE * DF_TABLE_STRIDE;
    const std::uint32_t tables = std::uint32_t(in.tables.size()) / table_floats;
    const std::uint32_t map = std::uint32_t(in.tables.size());
    for (int m = 0; m < DF_AGE_MAP_SIZE; ++m) in.tables.push_back(float(m) / float(DF_AGE_MAP_SIZE - 1));
    // Coherent frames: each table's own centreline and frame.
    const std::uint32_t frames = std::uint32_t(in.tables.size());
    for (std::uint32_t t = 0; t < tables; ++t)
        for (int e = 0; e < DF_TABLE_SIZE; ++e) {
            const float* row = &in.tables[t * table_floats + std::uint32_t(e) * DF_TABLE_STRIDE];
            for (int c : {DF_T_PX, DF_T_PY, DF_T_PZ, DF_T_NX, DF_T_NY, DF_T_NZ, DF_T_BX, DF_T_BY, DF_T_BZ})
                in.tables.push_back(row[c]);
        }
    const std::uint32_t frame_floats = DF_TABLE_SIZE * DF_FRAME_STRIDE;
    for (std::size_t i = 0; i < in.splines.size(); ++i) {
        df_fire_spline& s = in.splines[i];
        s.spline_id = std::uint32_t(3 * i + 1);
        s.flags = DF_FIRE_VELOCITY | (coherent ? DF_FIRE_COHERENT : 0u);
        s.step = step;
        s.map_offset = s.prev_map_offset = map;
        s.age_lo = s.prev_age_lo = 0.1f;
        s.age_scale = s.prev_age_scale = float(DF_AGE_MAP_SIZE - 1) / 0.8f;
        s.prev_table_offset = ((s.table_offset / table_floats + 1u) % tables) * table_floats;
        s.frame_offset = frames + s.table_offset / table_floats * frame_floats;
        s.prev_frame_offset = frames + s.prev_table_offset / table_floats * frame_floats;
        s.start_age = 0.1f;
        s.aging = 1.0f;
        s.dt = 1.0f / 24.0f;
        if (!coherent) continue;
        s.key = df_key(77u, DF_STREAM_FIRE, DF_FIRE_COHERENT_STEP, s.spline_id);
        s.first = 4294967000u + 1000u * step;
        s.birth_interval = 0.8f / float(std::max(s.candidates, 1u));
        s.tau_first = 0.8f - 0.5f * s.birth_interval;
    }
    return in;
}

::testing::AssertionResult fire_matches(const FireParticles& got, const FireParticles& expected,
                                        const FloatTolerance& tol)
{
    if (got.size() != expected.size())
        return ::testing::AssertionFailure() << got.size() << " fire particles, expected " << expected.size();
    for (auto [name, g, e] : {std::tuple{"x", &got.x, &expected.x}, std::tuple{"y", &got.y, &expected.y},
                              std::tuple{"z", &got.z, &expected.z},
                              std::tuple{"temperature", &got.temperature, &expected.temperature},
                              std::tuple{"age", &got.age, &expected.age}, std::tuple{"vx", &got.vx, &expected.vx},
                              std::tuple{"vy", &got.vy, &expected.vy}, std::tuple{"vz", &got.vz, &expected.vz}}) {
        auto r = arrays_match(name, *g, *e, tol);
        if (!r) return r;
    }
    if (got.id != expected.id) return ::testing::AssertionFailure() << "fire particle ids differ";
    return ::testing::AssertionSuccess();
}

// Particles for splatting: most in front of the default camera around the
// flame, some behind it, some off-screen to every side, a few beyond the near
// plane's reach or non-finite.
FireParticles splat_particles()
{
    std::mt19937 rng(987);
    std::uniform_real_distribution<float> xz(-0.3f, 0.3f), h(0.0f, 0.9f), temp(250.0f, 1600.0f), age(0.0f, 1.0f),
        wide(-6.0f, 6.0f);
    FireParticles p;
    const auto add = [&](float x, float y, float z) {
        p.x.push_back(x);
        p.y.push_back(y);
        p.z.push_back(z);
        p.temperature.push_back(temp(rng));
        p.age.push_back(age(rng));
    };
    for (int i = 0; i < 60000; ++i) add(xz(rng), h(rng), xz(rng));
    for (int i = 0; i < 3000; ++i) add(wide(rng), h(rng), 2.5f + std::abs(wide(rng)));  // behind the camera (z 2.2)
    for (int i = 0; i < 3000; ++i) add(wide(rng), wide(rng), xz(rng));                   // mostly off-screen
    add(0.0f, 0.45f, 2.2f);                                                                // at the eye
    add(0.0f, 0.45f, 2.1995f);                                                             // inside the near plane
    add(std::numeric_limits<float>::quiet_NaN(), 0.4f, 0.0f);
    add(0.0f, std::numeric_limits<float>::infinity(), 0.0f);
    add(0.01f, 0.4f, 2.15f);  // close: footprint at the radius clamp
    return p;
}

df_render_params render_params(int width, int height)
{
    Scene scene;
    scene.render.width = width;
    scene.render.height = height;
    return make_render_params(scene, 0.0);
}

// Fixture --------------------------------------------------------------------------

class BackendEquivalence : public ::testing::TestWithParam<std::string> {
protected:
    void SetUp() override
    {
        try {
            backend_ = make_backend(GetParam());
        } catch (const BackendError& e) {
            GTEST_SKIP() << "backend '" << GetParam() << "' cannot start here: " << e.what();
        }
        reference_ = make_serial_backend();
    }

    std::unique_ptr<Backend> backend_, reference_;
};

// Every array integrate writes, got against expected.
void expect_points_match(const PointSet& got, const PointSet& expected, const FloatTolerance& tol)
{
    EXPECT_TRUE(arrays_match("x", got.x, expected.x, tol));
    EXPECT_TRUE(arrays_match("y", got.y, expected.y, tol));
    EXPECT_TRUE(arrays_match("z", got.z, expected.z, tol));
    EXPECT_TRUE(arrays_match("temperature", got.temperature, expected.temperature, tol));
    EXPECT_TRUE(arrays_match("age", got.age, expected.age, tol));
}

// Host work (smoke advection) on the backend's threads: every item once, in
// blocks that do not overlap, for counts around the block sizes.
TEST_P(BackendEquivalence, ForEachBlockVisitsEveryItemOnce)
{
    for (const std::size_t n : {0u, 1u, 63u, 64u, 65u, 1000u, 4097u}) {
        std::vector<int> visits(n, 0);
        std::atomic<std::size_t> blocks{0};
        backend_->for_each_block(n, [&](std::size_t begin, std::size_t end) {
            ASSERT_LT(begin, end);
            ASSERT_LE(end, n);
            for (std::size_t i = begin; i < end; ++i) ++visits[i];
            ++blocks;
        });
        EXPECT_EQ(std::count(visits.begin(), visits.end(), 1), std::ptrdiff_t(n)) << n << " items";
        EXPECT_EQ(blocks.load() == 0, n == 0) << n << " items";
    }
}

TEST_P(BackendEquivalence, IntegrateMatchesSerial)
{
    const std::vector<df_wind> all = four_winds();
    // Each field type alone, then all four together.
    std::vector<std::vector<df_wind>> cases;
    for (const df_wind& w : all) cases.push_back({w});
    cases.push_back(all);
    const FloatTolerance tol = integrate_tolerance(GetParam());
    for (const auto& winds : cases) {
        SCOPED_TRACE(winds.size() == 1 ? "wind type " + std::to_string(winds[0].type) : std::string("four winds"));
        PointSet got = test_points(all), expected = got;
        const df_integrate_params params = integrate_params(int(winds.size()));
        backend_->integrate(got.view(), params, winds);
        reference_->integrate(expected.view(), params, winds);
        expect_points_match(got, expected, tol);
        // The points moved: a comparison of untouched arrays would prove nothing.
        EXPECT_FALSE(arrays_match("x moved", got.x, test_points(all).x, kExact));
    }
}

// The buoyancy forms and integrators (dynamics.buoyancy, dynamics.integrator),
// each with all four wind fields.
TEST_P(BackendEquivalence, IntegrateOptionsMatchSerial)
{
    const std::vector<df_wind> winds = four_winds();
    const FloatTolerance tol = integrate_tolerance(GetParam());
    for (df_i32 form : {DF_BUOYANCY_THESIS, DF_BUOYANCY_MCCAFFREY}) {
        for (df_i32 integrator : {DF_INTEGRATOR_EULER, DF_INTEGRATOR_RK2, DF_INTEGRATOR_RK4}) {
            SCOPED_TRACE("buoyancy form " + std::to_string(form) + ", integrator " + std::to_string(integrator));
            PointSet got = test_points(winds), expected = got;
            df_integrate_params params = integrate_params(int(winds.size()));
            params.buoyancy_form = form;
            params.integrator = integrator;
            params.start_age = 0.1f;
            params.plume_acceleration = 23.4f;
            params.plume_speed = 3.8f;
            params.plume_height = 0.78f;
            backend_->integrate(got.view(), params, winds);
            reference_->integrate(expected.view(), params, winds);
            expect_points_match(got, expected, tol);
            EXPECT_FALSE(arrays_match("y moved", got.y, test_points(winds).y, kExact));
        }
    }
}

// LF02's level-1 flow noise (noise.flow) with Euler and RK4, both buoyancy forms.
TEST_P(BackendEquivalence, IntegrateFlowNoiseMatchesSerial)
{
    const std::vector<df_wind> winds = four_winds();
    const FloatTolerance tol = integrate_tolerance(GetParam());
    for (df_i32 form : {DF_BUOYANCY_THESIS, DF_BUOYANCY_MCCAFFREY}) {
        for (df_i32 integrator : {DF_INTEGRATOR_EULER, DF_INTEGRATOR_RK4}) {
            SCOPED_TRACE("buoyancy form " + std::to_string(form) + ", integrator " + std::to_string(integrator));
            PointSet got = test_points(winds), expected = got, quiet = got;
            df_integrate_params params = integrate_params(int(winds.size()));
            params.buoyancy_form = form;
            params.integrator = integrator;
            params.start_age = 0.1f;
            params.plume_acceleration = 23.4f;
            params.plume_speed = 3.8f;
            params.plume_height = 0.78f;
            params.time = 12.625f;
            params.flow_amplitude = 0.4f;
            params.flow_scale = 0.15f;
            params.flow_speed = 2.0f;
            backend_->integrate(got.view(), params, winds);
            reference_->integrate(expected.view(), params, winds);
            expect_points_match(got, expected, tol);
            // The noise acted: without it the points end elsewhere.
            params.flow_amplitude = 0.0f;
            reference_->integrate(quiet.view(), params, winds);
            EXPECT_FALSE(arrays_match("x noise", expected.x, quiet.x, kExact));
        }
    }
}

TEST_P(BackendEquivalence, GenerateFireMatchesSerial)
{
    for (std::uint32_t step : {0u, 5u}) {
        SCOPED_TRACE("step " + std::to_string(step));
        const FireInput in = fire_input(step);
        FireParticles got, expected;
        backend_->generate_fire(in.request(), got);
        reference_->generate_fire(in.request(), expected);
        ASSERT_GT(expected.size(), 10000u);
        EXPECT_TRUE(fire_matches(got, expected, kExact));
    }
    // Output buffers are reused: a second, smaller request must not keep stale particles.
    FireInput small = fire_input(9);
    small.splines.resize(3);
    FireParticles got, expected;
    backend_->generate_fire(fire_input(1).request(), got);
    backend_->generate_fire(small.request(), got);
    reference_->generate_fire(small.request(), expected);
    EXPECT_TRUE(fire_matches(got, expected, kExact));
    // No splines at all gives no particles.
    backend_->generate_fire(FireRequest{}, got);
    EXPECT_EQ(got.size(), 0u);
}

// Redrawn particles with velocities, and coherent ones (docs/model.md
// "Coherent fire particles"): the same bits, velocities and ids as serial.
TEST_P(BackendEquivalence, MovingFireMatchesSerial)
{
    for (bool coherent : {false, true}) {
        for (std::uint32_t step : {0u, 5u}) {
            SCOPED_TRACE(std::string(coherent ? "coherent" : "redraw") + " step " + std::to_string(step));
            const FireInput in = fire_input_moving(step, coherent);
            FireParticles got, expected;
            backend_->generate_fire(in.request(), got);
            reference_->generate_fire(in.request(), expected);
            ASSERT_GT(expected.size(), 10000u);
            EXPECT_TRUE(fire_matches(got, expected, kExact));
            const bool moving = std::any_of(expected.vy.begin(), expected.vy.end(), [](float v) { return v > 0.1f; });
            EXPECT_TRUE(moving) << "the particles should rise";
            if (coherent) continue;
            // Level 2 moves coherent particles only: a redrawn record that
            // carries its flag keeps its velocities.
            FireInput flagged = in;
            for (df_fire_spline& sp : flagged.splines) sp.flags |= DF_FIRE_TURBULENCE;
            FireParticles flagged_got;
            backend_->generate_fire(flagged.request(), flagged_got);
            EXPECT_TRUE(fire_matches(flagged_got, expected, kExact)) << "redrawn, with the level-2 flag";
        }
    }
}

// The campfire's own frames with every particle option on: coherent
// particles, a spreading jet, level-2 turbulence, flow noise and a plume's
// inherited family. Each frame's records are built on the host from the
// serial run's skeletons, so every backend must give the serial bits.
TEST_P(BackendEquivalence, TurbulentSpreadingFireMatchesSerial)
{
    const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
    ASSERT_TRUE(parsed.scene.has_value());
    Scene scene = *parsed.scene;
    scene.fire.particles_per_segment = 600;
    scene.fire.spread_rate = AnimatedFloat(0.1f);
    scene.noise.turbulence.amplitude = AnimatedFloat(0.01f);
    scene.noise.flow.amplitude = AnimatedFloat(0.3f);
    Simulation sim(scene, *reference_);
    bool plume_seen = false;
    for (int n = 0; n < 30; ++n) {
        const std::vector<Spline> previous = sim.splines();
        sim.step();
        for (const Spline& sp : sim.splines()) plume_seen = plume_seen || sp.particle_family != sp.id;
        if (n % 6 != 5) continue;
        std::vector<df_fire_spline> records;
        std::vector<float> data;
        ResampleScratch scratch;
        append_fire_frame(scene, n - 1, previous, records, data, scratch);
        const std::size_t first = append_fire_frame(scene, n, sim.splines(), records, data, scratch);
        ASSERT_TRUE(records[first].flags & DF_FIRE_TURBULENCE);
        const std::vector<float> profiles = concatenated_profiles(scene);
        FireRequest request;
        request.splines = std::span<const df_fire_spline>(records).subspan(first);
        request.tables = data;
        request.profiles = profiles;
        FireParticles got;
        backend_->generate_fire(request, got);
        ASSERT_GT(got.size(), 1000u);
        EXPECT_TRUE(fire_matches(got, sim.fire(), kExact)) << "frame " << n;
        // The same records without velocities, and without level 2 too: each
        // form of the coherent loops (the OpenMP backend compiles one per form).
        for (df_u32 drop : {DF_FIRE_VELOCITY, DF_FIRE_VELOCITY | DF_FIRE_TURBULENCE, DF_FIRE_TURBULENCE}) {
            std::vector<df_fire_spline> reduced(request.splines.begin(), request.splines.end());
            for (df_fire_spline& r : reduced) r.flags &= ~drop;
            FireRequest less = request;
            less.splines = reduced;
            FireParticles less_got, less_expected;
            backend_->generate_fire(less, less_got);
            reference_->generate_fire(less, less_expected);
            ASSERT_GT(less_expected.size(), 1000u);
            EXPECT_TRUE(fire_matches(less_got, less_expected, kExact)) << "frame " << n << ", flags dropped " << drop;
        }
    }
    EXPECT_TRUE(plume_seen) << "the run should have a breakaway";
}

TEST_P(BackendEquivalence, SplatMatchesSerial)
{
    const FireParticles particles = splat_particles();
    for (auto [w, h] : {std::pair{320, 240}, std::pair{97, 61}}) {
        SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
        const df_render_params params = render_params(w, h);
        Image got, expected;
        // A stale image of the right size must be cleared, not added to.
        got.resize(w, h);
        std::fill(got.rgba.begin(), got.rgba.end(), 0.5f);
        backend_->splat(particles, params, got);
        reference_->splat(particles, params, expected);
        EXPECT_TRUE(images_match(got, expected, kExactImage));
        const bool lit = std::any_of(expected.rgba.begin(), expected.rgba.end(), [](float v) { return v > 0.01f; });
        EXPECT_TRUE(lit) << "the test scene should light some pixels";
    }
    // Nothing to splat: a transparent black image.
    Image empty;
    backend_->splat(FireParticles{}, render_params(16, 8), empty);
    ASSERT_EQ(empty.rgba.size(), 16u * 8u * 4u);
    EXPECT_TRUE(std::all_of(empty.rgba.begin(), empty.rgba.end(), [](float v) { return v == 0.0f; }));
}

// Motion blur: every particle streaked along its own velocity (some fast,
// some still, one non-finite), with and without passes, and particles
// without velocity columns drawn still.
TEST_P(BackendEquivalence, MotionBlurredSplatMatchesSerial)
{
    FireParticles particles = splat_particles();
    std::mt19937 rng(4242);
    std::uniform_real_distribution<float> speed(-3.0f, 3.0f);
    for (std::size_t i = 0; i < particles.x.size(); ++i) {
        const bool still = i % 7 == 0;
        particles.vx.push_back(still ? 0.0f : speed(rng));
        particles.vy.push_back(still ? 0.0f : 2.0f + speed(rng));
        particles.vz.push_back(still ? 0.0f : speed(rng));
    }
    particles.vx[3] = std::numeric_limits<float>::quiet_NaN();
    Scene scene;
    scene.render.width = 240;
    scene.render.height = 180;
    scene.render.motion_blur.enabled = true;
    scene.render.motion_blur.shutter_open = -0.3f;
    scene.render.motion_blur.shutter_close = 0.6f;
    const df_render_params params = make_render_params(scene, 0.0);
    ASSERT_GT(params.shutter_close, params.shutter_open);
    for (const bool passes : {false, true}) {
        SCOPED_TRACE(passes ? "with passes" : "beauty only");
        Image got, expected;
        got.request.passes = expected.request.passes = passes;
        got.request.frame_time = expected.request.frame_time = 1.0f / 24.0f;
        backend_->splat(particles, params, got);
        reference_->splat(particles, params, expected);
        EXPECT_TRUE(images_match(got, expected, kExactImage));
        EXPECT_EQ(got.motion, expected.motion);
        EXPECT_EQ(got.depth, expected.depth);
    }
    FireParticles no_velocity = splat_particles();
    Image got, expected, still;
    backend_->splat(no_velocity, params, got);
    reference_->splat(no_velocity, params, expected);
    EXPECT_TRUE(images_match(got, expected, kExactImage));
    scene.render.motion_blur.enabled = false;
    reference_->splat(no_velocity, make_render_params(scene, 0.0), still);
    EXPECT_TRUE(images_match(expected, still, kExactImage));
}

// A whole run of the shipped campfire scene: per-frame counts equal to serial
// while the structure (splines, segments, control points) is the same, and
// run-level aggregates within 2 %. Host backends are bit-identical, so for
// them the structure must never diverge.
TEST_P(BackendEquivalence, CampfireRunMatchesSerial)
{
    const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
    ASSERT_TRUE(parsed.scene.has_value()) << (parsed.problems.empty() ? "no scene" : parsed.problems[0].line());
    const Scene& scene = *parsed.scene;
    constexpr int kFrames = 60;
    Simulation sim(scene, *backend_), ref(scene, *reference_);

    int diverged_at = -1;
    double length_sum = 0.0, ref_length_sum = 0.0, path = 0.0, ref_path = 0.0, centroid_gap = 0.0;
    int breakaways = 0, ref_breakaways = 0;
    glm::vec3 last{0.0f}, ref_last{0.0f};
    for (int f = 0; f < kFrames; ++f) {
        sim.step();
        ref.step();
        const FrameStats& a = sim.stats();
        const FrameStats& b = ref.stats();
        if (diverged_at < 0 && (a.attached_splines != b.attached_splines ||
                                a.separated_splines != b.separated_splines || a.segments != b.segments ||
                                a.control_points != b.control_points))
            diverged_at = f;
        if (diverged_at < 0) {
            EXPECT_EQ(a.fire_particles, b.fire_particles) << "frame " << f;
            EXPECT_EQ(a.segments, b.segments) << "frame " << f;
            EXPECT_EQ(a.separations, b.separations) << "frame " << f;
        }
        length_sum += a.flame_length;
        ref_length_sum += b.flame_length;
        breakaways += a.separations;
        ref_breakaways += b.separations;
        if (f > 0) {
            path += glm::length(a.fire_centroid - last);
            ref_path += glm::length(b.fire_centroid - ref_last);
        }
        last = a.fire_centroid;
        ref_last = b.fire_centroid;
        centroid_gap += glm::length(a.fire_centroid - b.fire_centroid);
    }
    if (is_host_backend(GetParam())) {
        EXPECT_EQ(diverged_at, -1) << "structure diverged from serial at frame " << diverged_at;
    }

    const double seconds = kFrames / scene.fps;
    const double mean_length = length_sum / kFrames, ref_mean_length = ref_length_sum / kFrames;
    ASSERT_GT(ref_mean_length, 0.0) << "the campfire should burn";
    EXPECT_NEAR(mean_length, ref_mean_length, 0.02 * ref_mean_length) << "mean flame_length, m";
    // Breakaways are few and stochastic: 2 % of them, but at least one breakaway
    // over the run, so one flipped test on a device backend is not a failure.
    const double rate = breakaways / seconds, ref_rate = ref_breakaways / seconds;
    EXPECT_NEAR(rate, ref_rate, std::max(0.02 * ref_rate, 1.0 / seconds)) << "breakaways per second";
    // The centroid path: its length within 2 %, and it stays within 2 % of the
    // mean flame length of the reference path on average.
    EXPECT_NEAR(path, ref_path, 0.02 * std::max(ref_path, ref_mean_length)) << "centroid path length, m";
    EXPECT_LE(centroid_gap / kFrames, 0.02 * ref_mean_length) << "mean distance between centroid paths, m";
}

std::string backend_test_name(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

INSTANTIATE_TEST_SUITE_P(Backends, BackendEquivalence, ::testing::ValuesIn(available_backends()), backend_test_name);

// OpenMP thread-count determinism ----------------------------------------------------

TEST(OpenMPDeterminism, ThreadCountsGiveIdenticalResults)
{
    const std::vector<std::string> names = available_backends();
    if (std::find(names.begin(), names.end(), "openmp") == names.end())
        GTEST_SKIP() << "the openmp backend is not compiled into this build";

    const std::vector<df_wind> winds = four_winds();
    const FireInput fire = fire_input(3);
    const FireInput moving = fire_input_moving(3, true);
    const FireParticles splats = splat_particles();
    const df_render_params params = render_params(200, 150);

    PointSet first_points;
    FireParticles first_fire, first_coherent;
    Image first_image;
    for (int threads : {1, 2, 3, 7}) {
        SCOPED_TRACE(std::to_string(threads) + " threads");
        BackendOptions options;
        options.threads = threads;
        const std::unique_ptr<Backend> omp = make_backend("openmp", options);
        EXPECT_NE(omp->description().find(std::to_string(threads)), std::string::npos) << omp->description();

        PointSet points = test_points(winds);
        omp->integrate(points.view(), integrate_params(int(winds.size())), winds);
        FireParticles particles, coherent;
        omp->generate_fire(fire.request(), particles);
        omp->generate_fire(moving.request(), coherent);
        Image image;
        omp->splat(splats, params, image);
        if (threads == 1) {
            first_points = points;
            first_fire = particles;
            first_coherent = coherent;
            first_image = image;
            continue;
        }
        EXPECT_TRUE(arrays_match("x", points.x, first_points.x, kExact));
        EXPECT_TRUE(arrays_match("y", points.y, first_points.y, kExact));
        EXPECT_TRUE(arrays_match("z", points.z, first_points.z, kExact));
        EXPECT_TRUE(arrays_match("temperature", points.temperature, first_points.temperature, kExact));
        EXPECT_TRUE(arrays_match("age", points.age, first_points.age, kExact));
        EXPECT_TRUE(fire_matches(particles, first_fire, kExact));
        EXPECT_TRUE(fire_matches(coherent, first_coherent, kExact));
        EXPECT_TRUE(images_match(image, first_image, kExactImage));
    }
}

// A coherent request whose level-2 lattice cannot hold its cells is refused,
// naming the record, before any cell is read.
TEST(OpenMPRequests, ALatticeOutsideTheTablesIsAnError)
{
    const std::vector<std::string> names = available_backends();
    if (std::find(names.begin(), names.end(), "openmp") == names.end())
        GTEST_SKIP() << "the openmp backend is not compiled into this build";
    const std::unique_ptr<Backend> omp = make_backend("openmp", BackendOptions{});
    const FireInput moving = fire_input_moving(0, true);
    for (int bad = 0; bad < 3; ++bad) {
        FireInput in = moving;
        df_fire_spline& sp = in.splines[0];
        sp.flags |= DF_FIRE_TURBULENCE;
        sp.turb_offset = sp.prev_turb_offset = 0;
        sp.turb_heights = sp.prev_turb_heights = 4;
        sp.turb_angles = sp.prev_turb_angles = 8;
        if (bad == 0) sp.turb_heights = 1;
        if (bad == 1) sp.prev_turb_angles = 0;
        if (bad == 2) sp.turb_offset = std::uint32_t(in.tables.size()) - 10u;
        FireParticles out;
        try {
            omp->generate_fire(in.request(), out);
            ADD_FAILURE() << "case " << bad << " was accepted";
        } catch (const BackendError& e) {
            EXPECT_NE(std::string(e.what()).find("splines[0]"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("lattice"), std::string::npos) << e.what();
        }
    }
}

TEST(OpenMPDeterminism, NegativeThreadCountIsAnError)
{
    const std::vector<std::string> names = available_backends();
    if (std::find(names.begin(), names.end(), "openmp") == names.end())
        GTEST_SKIP() << "the openmp backend is not compiled into this build";
    BackendOptions options;
    options.threads = -2;
    try {
        make_backend("openmp", options);
        FAIL() << "threads = -2 was accepted";
    } catch (const BackendError& e) {
        EXPECT_NE(std::string(e.what()).find("-2"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace dragonfire::core
