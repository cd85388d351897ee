// Temporally coherent fire particles (issue 8 item 6, docs/model.md "Coherent
// fire particles"): stable unique ids, velocities consistent with the motion,
// frames that are a pure function of two skeletons, determinism across thread
// counts, and the image figures (grain, coarse change) on the campfire.
#include "backends/registry.h"
#include "backends/serial/serial_backend.h"
#include "core/model/catmull_rom.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"
#include "image_metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

namespace dragonfire::core {
namespace {

Scene campfire(int particles_per_segment = 0)
{
    const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
    EXPECT_TRUE(parsed.scene.has_value()) << (parsed.problems.empty() ? "no scene" : parsed.problems[0].line());
    Scene s = parsed.scene.value_or(Scene{});
    if (particles_per_segment > 0) s.fire.particles_per_segment = particles_per_segment;
    return s;
}

double median(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b)
{
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

::testing::AssertionResult identical(const FireParticles& a, const FireParticles& b)
{
    if (a.size() != b.size()) return ::testing::AssertionFailure() << a.size() << " particles vs " << b.size();
    const std::vector<float>* columns[][2] = {{&a.x, &b.x},   {&a.y, &b.y},   {&a.z, &b.z},
                                              {&a.temperature, &b.temperature}, {&a.age, &b.age},
                                              {&a.vx, &b.vx}, {&a.vy, &b.vy}, {&a.vz, &b.vz}};
    for (std::size_t k = 0; k < std::size(columns); ++k)
        if (!same_bits(*columns[k][0], *columns[k][1])) return ::testing::AssertionFailure() << "float column " << k << " differs";
    if (a.id != b.id) return ::testing::AssertionFailure() << "ids differ";
    return ::testing::AssertionSuccess();
}

std::unordered_map<std::uint64_t, std::size_t> index_by_id(const FireParticles& p)
{
    std::unordered_map<std::uint64_t, std::size_t> map;
    map.reserve(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) map.emplace(p.id[i], i);
    return map;
}

TEST(CoherentParticles, IdsAreUniqueInEveryFrame)
{
    for (FireSampling sampling : {FireSampling::coherent, FireSampling::redraw}) {
        Scene scene = campfire(400);
        scene.fire.sampling = sampling;
        const auto backend = make_serial_backend();
        Simulation sim(scene, *backend);
        int with_plumes = 0;
        for (int f = 0; f < 48; ++f) {
            sim.step();
            with_plumes += sim.stats().separated_splines > 0;
            std::vector<std::uint64_t> ids = sim.fire().id;
            ASSERT_EQ(ids.size(), sim.fire().size());
            std::sort(ids.begin(), ids.end());
            ASSERT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end()) << "a repeated id in frame " << f;
        }
        EXPECT_GT(sim.fire().size(), 1000u);
        if (sampling == FireSampling::coherent) EXPECT_GT(with_plumes, 0) << "plumes should be covered too";
    }
}

// Most particles of a frame are still there in the next, under the same id,
// except in a frame with breakaways: particles above a cut go on in the plume
// under the plume's ids.
TEST(CoherentParticles, IdsAreStableAcrossFrames)
{
    const Scene scene = campfire(400);
    const auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 12; ++f) sim.step();
    int quiet = 0;
    for (int f = 0; f < 36; ++f) {
        const FireParticles before = sim.fire();
        sim.step();
        if (sim.stats().separations > 0) continue;
        ++quiet;
        const FireParticles& after = sim.fire();
        const auto earlier = index_by_id(before);
        std::size_t kept = 0;
        for (std::size_t i = 0; i < after.size(); ++i) kept += earlier.count(after.id[i]);
        EXPECT_GT(double(kept), 0.75 * double(after.size())) << "frame " << f;
    }
    EXPECT_GT(quiet, 10);
}

// The velocity is the particle's motion: over matched ids the median
// |p(t + D) - p(t) - v D| against the median |v D|, D one frame. Without
// Brownian diffusion the estimate is exact; with the campfire's diffusion
// each frame adds an offset no velocity can foresee.
double velocity_error_ratio(const Scene& scene)
{
    const auto backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 12; ++f) sim.step();
    const double D = 1.0 / scene.fps;
    std::vector<double> error, step;
    for (int f = 0; f < 36; ++f) {
        const FireParticles before = sim.fire();
        sim.step();
        const FireParticles& after = sim.fire();
        const auto earlier = index_by_id(before);
        for (std::size_t i = 0; i < after.size(); ++i) {
            const auto it = earlier.find(after.id[i]);
            if (it == earlier.end()) continue;
            const std::size_t j = it->second;
            const double ex = after.x[i] - before.x[j] - before.vx[j] * D;
            const double ey = after.y[i] - before.y[j] - before.vy[j] * D;
            const double ez = after.z[i] - before.z[j] - before.vz[j] * D;
            error.push_back(std::sqrt(ex * ex + ey * ey + ez * ez));
            step.push_back(D * std::hypot(before.vx[j], before.vy[j], before.vz[j]));
        }
    }
    EXPECT_GT(step.size(), 10000u);
    const double e = median(error), s = median(step);
    EXPECT_GT(s, 0.0);
    std::printf("median |p(t+D) - p(t) - v D| = %.3g m, median |v D| = %.3g m, ratio %.3f\n", e, s, e / s);
    return s > 0.0 ? e / s : 1.0;
}

TEST(CoherentParticles, VelocityMatchesTheMotion)
{
    Scene still = campfire(400);
    still.dynamics.diffusion = 0.0f;
    still.noise.turbulence.amplitude = AnimatedFloat(0.0f);
    EXPECT_LE(velocity_error_ratio(still), 0.01);
    // The shipped campfire: its spacing-scaled jitter, drawn once a frame, and
    // its level-2 eddies' own change are what no velocity can foresee
    // (measured 0.040; with the thesis' per-substep jitter 0.23).
    EXPECT_LE(velocity_error_ratio(campfire(400)), 0.10);
    Scene thesis = campfire(400);
    thesis.dynamics.jitter = JitterForm::thesis;
    EXPECT_GT(velocity_error_ratio(thesis), 0.10);
}

// LF02's level 2 moves particles, never the skeleton: the same particles
// exist with and without it, each displaced by about the amplitude (RMS per
// component), and the velocity still matches the motion.
TEST(CoherentParticles, TurbulenceDisplacesEachParticleByItsAmplitude)
{
    const float amplitude = 0.01f;
    Scene still = campfire(300);
    still.noise.turbulence.amplitude = AnimatedFloat(0.0f);
    Scene turbulent = still;
    turbulent.noise.turbulence.amplitude = AnimatedFloat(amplitude);
    const auto backend = make_serial_backend();
    Simulation a(still, *backend), b(turbulent, *backend);
    double square = 0.0;
    std::size_t n = 0;
    for (int f = 0; f < 30; ++f) {
        a.step();
        b.step();
        const FireParticles& pa = a.fire();
        const FireParticles& pb = b.fire();
        ASSERT_EQ(pa.id, pb.id) << "frame " << f;
        if (f < 10) continue;
        for (std::size_t i = 0; i < pa.size(); ++i) {
            const double dx = pb.x[i] - pa.x[i], dy = pb.y[i] - pa.y[i], dz = pb.z[i] - pa.z[i];
            square += dx * dx + dy * dy + dz * dz;
            ++n;
        }
    }
    ASSERT_GT(n, 10000u);
    const double rms = std::sqrt(square / (3.0 * double(n)));
    std::printf("level 2 at A = %.3f m: RMS displacement per component %.4f m\n", amplitude, rms);
    EXPECT_NEAR(rms, amplitude, 0.3 * amplitude);

    turbulent.dynamics.diffusion = 0.0f;
    // The field's own change over the coming frame is not foreseen: at the
    // default speed it stays a small share (0.5 m/s: 0.2).
    EXPECT_LE(velocity_error_ratio(turbulent), 0.10);

}

// Frame n made again from the skeletons of frames n - 1 and n alone (no
// simulation state) gives the same bits.
TEST(CoherentParticles, FrameIsAPureFunctionOfTwoSkeletons)
{
    for (FireSampling sampling : {FireSampling::coherent, FireSampling::redraw}) {
        Scene scene = campfire(300);
        scene.fire.sampling = sampling;
        scene.noise.turbulence.amplitude = AnimatedFloat(0.01f);  // its lattices too
        const auto backend = make_serial_backend();
        Simulation sim(scene, *backend);
        for (int n = 0; n < 30; ++n) {
            const std::vector<Spline> previous = sim.splines();
            sim.step();  // frame n
            if (n % 7 != 3) continue;
            std::vector<df_fire_spline> records;
            std::vector<float> data;
            ResampleScratch scratch;
            append_fire_frame(scene, n - 1, previous, records, data, scratch);
            const std::size_t first = append_fire_frame(scene, n, sim.splines(), records, data, scratch);
            FireRequest request;
            request.splines = std::span<const df_fire_spline>(records).subspan(first);
            request.tables = data;
            request.profiles = scene.fire.profile;
            FireParticles again;
            backend->generate_fire(request, again);
            ASSERT_GT(again.size(), 0u);
            EXPECT_TRUE(identical(again, sim.fire())) << "frame " << n;
        }
    }
}

// Whole coherent runs on OpenMP with 1, 2 and 3 threads equal the serial run.
TEST(CoherentParticles, RunsAreIdenticalForAnyThreadCount)
{
    const std::vector<std::string> names = available_backends();
    if (std::find(names.begin(), names.end(), "openmp") == names.end())
        GTEST_SKIP() << "the openmp backend is not compiled into this build";
    const Scene scene = campfire(1500);
    const auto serial = make_serial_backend();
    Simulation reference(scene, *serial);
    std::vector<std::unique_ptr<Backend>> backends;
    std::vector<Simulation> sims;
    sims.reserve(3);
    for (int threads : {1, 2, 3}) {
        BackendOptions options;
        options.threads = threads;
        backends.push_back(make_backend("openmp", options));
    }
    for (auto& b : backends) sims.emplace_back(scene, *b);
    for (int f = 0; f < 20; ++f) {
        reference.step();
        for (std::size_t i = 0; i < sims.size(); ++i) {
            sims[i].step();
            EXPECT_TRUE(identical(sims[i].fire(), reference.fire())) << "frame " << f << ", backend " << i;
        }
    }
}

struct ImageFigures {
    double grain = 0.0;   // mean over the frames
    double ratio = 0.0;   // coarse change, lag 1 over lag 4
};

// Renders kFigureFrames frames of a scene after 24 frames of warm-up: three
// seconds, so the lag-4 changes average over several breakaways.
constexpr int kFigureFrames = 72;
ImageFigures image_figures(const Scene& scene)
{
    const std::vector<std::string> names = available_backends();
    const bool omp = std::find(names.begin(), names.end(), "openmp") != names.end();
    const auto backend = make_backend(omp ? "openmp" : "serial");
    Simulation sim(scene, *backend);
    for (int f = 0; f < 24; ++f) sim.step();
    std::vector<Image> frames;
    ImageFigures out;
    for (int f = 0; f < kFigureFrames; ++f) {
        sim.step();
        Image image;
        sim.render(image);
        out.grain += test::grain(image) / kFigureFrames;
        frames.push_back(std::move(image));
    }
    out.ratio = test::coarse_change_ratio(frames);
    return out;
}

// The campfire rendered with the shipped splatter: grain <= 0.03 and a coarse
// change ratio (8x8 blocks, lag 1 over lag 4) <= 0.7 over three seconds. The
// ratio is set mostly by the skeleton: the thesis' per-substep jitter kinks
// the spine anew every frame, the spacing-scaled jitter does not.
TEST(CoherentParticles, CampfireIsSmoothAndChangesCoherently)
{
    const Scene shipped = campfire();
    const ImageFigures coherent = image_figures(shipped);
    Scene thesis = shipped;
    thesis.dynamics.jitter = JitterForm::thesis;
    thesis.fire.sampling = FireSampling::redraw;  // which ignores level 2
    const ImageFigures redraw = image_figures(thesis);
    std::printf("campfire: grain %.4f, coarse-change ratio %.3f; thesis jitter and redraw: grain %.4f, ratio %.3f\n",
                coherent.grain, coherent.ratio, redraw.grain, redraw.ratio);
    RecordProperty("grain", std::to_string(coherent.grain));
    RecordProperty("coarse_change_ratio", std::to_string(coherent.ratio));
    EXPECT_LE(coherent.grain, 0.03);
    EXPECT_LE(coherent.ratio, 0.7);
    EXPECT_LT(coherent.ratio, redraw.ratio);
    // Without LF02's level 2 (docs/model.md "Noise levels") as well.
    Scene smooth = shipped;
    smooth.noise.turbulence.amplitude = AnimatedFloat(0.0f);
    const ImageFigures calm = image_figures(smooth);
    std::printf("campfire without level 2: grain %.4f, coarse-change ratio %.3f\n", calm.grain, calm.ratio);
    EXPECT_LE(calm.grain, 0.03);
    EXPECT_LE(calm.ratio, 0.7);
}

}  // namespace
}  // namespace dragonfire::core

