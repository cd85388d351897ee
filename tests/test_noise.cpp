// LF02's two noise levels (kernels/df_noise.h): level 1 is divergence-free,
// smooth over its scale, zero-mean and scaled by its amplitude; level 2 has a
// Kolmogorov -5/3 energy spectrum, measured by FFT, and its lattice keeps it;
// both are pure functions, and PoCL computes the host's bits.
#include "kernels/df_noise.h"

#ifdef DRAGONFIRE_WITH_OPENCL
#include "tests/cl_test_program.h"
#endif

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;

df_flow_noise_params flow_params(float amplitude = 0.8f, float scale = 0.1f, float speed = 1.5f)
{
    return {amplitude, scale, speed, 0.0f};
}

// Points spread over many cells: each row is one (x, y, z, t).
std::vector<std::array<float, 4>> random_points(std::size_t n, float extent, float duration)
{
    std::vector<std::array<float, 4>> points(n);
    for (std::size_t i = 0; i < n; ++i) {
        const df_u32 key = df_key(99, 1, static_cast<df_u32>(i), 0);
        points[i] = {extent * (df_uniform(df_mix(key, 0)) - 0.5f), extent * df_uniform(df_mix(key, 1)),
                     extent * (df_uniform(df_mix(key, 2)) - 0.5f), duration * df_uniform(df_mix(key, 3))};
    }
    return points;
}

using Field = std::function<void(float x, float y, float z, float* v)>;

// RMS of the central-difference divergence of a field, over RMS of its
// individual partial derivatives: ~0 for a solenoidal field, O(1) otherwise.
double relative_divergence(const Field& field, float h, const std::vector<std::array<float, 4>>& points)
{
    double div2 = 0.0, partial2 = 0.0;
    for (const auto& p : points) {
        double div = 0.0;
        for (int a = 0; a < 3; ++a) {
            float lo[3] = {p[0], p[1], p[2]}, hi[3] = {p[0], p[1], p[2]};
            lo[a] -= h;
            hi[a] += h;
            float vlo[3], vhi[3];
            field(lo[0], lo[1], lo[2], vlo);
            field(hi[0], hi[1], hi[2], vhi);
            const double step = double(hi[a]) - double(lo[a]);
            for (int c = 0; c < 3; ++c) partial2 += std::pow((double(vhi[c]) - double(vlo[c])) / step, 2);
            div += (double(vhi[a]) - double(vlo[a])) / step;
        }
        div2 += div * div;
    }
    return std::sqrt(div2 / double(points.size())) / std::sqrt(partial2 / (9.0 * double(points.size())));
}

TEST(FlowNoise, IsDivergenceFree)
{
    const df_flow_noise_params p = flow_params();
    const auto points = random_points(400, 2.0f, 5.0f);
    for (float t : {0.0f, 2.37f}) {
        const Field curl = [&](float x, float y, float z, float* v) { df_flow_noise(&p, 17, x, y, z, t, v); };
        const double divergence = relative_divergence(curl, 1e-3f * p.scale, points);
        RecordProperty("divergence_t" + std::to_string(t), std::to_string(divergence));
        EXPECT_LT(divergence, 0.01) << "t = " << t;
    }
    // The check can fail: the gradient of one potential component has the
    // same smoothness and scale but a divergence (its Laplacian).
    const Field gradient = [&](float x, float y, float z, float* v) {
        float psi[3], d[9];
        df_noise_potential4(17, x / p.scale, y / p.scale, z / p.scale, 0.3f, psi, d);
        for (int a = 0; a < 3; ++a) v[a] = d[a];
    };
    const double control = relative_divergence(gradient, 1e-3f * p.scale, points);
    RecordProperty("gradient_divergence", std::to_string(control));
    EXPECT_GT(control, 0.3);
}

// Correlation of component c between sample pairs a distance `lag` apart along x (or in time).
double correlation(const df_flow_noise_params& p, float lag_x, float lag_t, int c)
{
    const auto points = random_points(4000, 4.0f, 10.0f);
    double ab = 0.0, aa = 0.0, bb = 0.0;
    for (const auto& q : points) {
        float a[3], b[3];
        df_flow_noise(&p, 5, q[0], q[1], q[2], q[3], a);
        df_flow_noise(&p, 5, q[0] + lag_x, q[1], q[2], q[3] + lag_t, b);
        ab += double(a[c]) * b[c];
        aa += double(a[c]) * a[c];
        bb += double(b[c]) * b[c];
    }
    return ab / std::sqrt(aa * bb);
}

TEST(FlowNoise, IsSmoothOverItsScaleInSpaceAndTime)
{
    const df_flow_noise_params p = flow_params();
    for (int c = 0; c < 3; ++c) {
        EXPECT_GT(correlation(p, 0.1f * p.scale, 0.0f, c), 0.9) << "component " << c;
        EXPECT_LT(std::fabs(correlation(p, 3.0f * p.scale, 0.0f, c)), 0.15) << "component " << c;
        // In the time it takes the pattern to rise a tenth of its scale it barely changes ...
        EXPECT_GT(correlation(p, 0.0f, 0.1f * p.scale / p.speed, c), 0.9) << "component " << c;
        // ... and after rising three scales it is new.
        EXPECT_LT(std::fabs(correlation(p, 0.0f, 3.0f * p.scale / p.speed, c)), 0.15) << "component " << c;
    }
    // A larger scale is smoother at the same distance.
    EXPECT_GT(correlation(flow_params(0.8f, 0.4f), 0.15f, 0.0f, 0), correlation(p, 0.15f, 0.0f, 0) + 0.3);
}

TEST(FlowNoise, HasZeroMeanAndItsAmplitudeAsRms)
{
    const df_flow_noise_params p = flow_params(0.8f, 0.1f);
    const auto points = random_points(40000, 10.0f, 20.0f);
    double sum[3] = {}, sum2[3] = {};
    for (const auto& q : points) {
        float v[3];
        df_flow_noise(&p, 3, q[0], q[1], q[2], q[3], v);
        for (int c = 0; c < 3; ++c) {
            sum[c] += v[c];
            sum2[c] += double(v[c]) * v[c];
        }
    }
    const double n = double(points.size());
    for (int c = 0; c < 3; ++c) {
        EXPECT_LT(std::fabs(sum[c] / n), 0.03 * p.amplitude) << "component " << c;
        EXPECT_NEAR(std::sqrt(sum2[c] / n), p.amplitude, 0.1 * p.amplitude) << "component " << c;
    }
}

TEST(FlowNoise, IsAPureFunctionScaledByAmplitude)
{
    const df_flow_noise_params p = flow_params(0.5f);
    const df_flow_noise_params twice = flow_params(1.0f);
    const df_flow_noise_params frozen = flow_params(0.5f, 0.1f, 0.0f);
    int differ = 0;
    for (const auto& q : random_points(200, 2.0f, 5.0f)) {
        float a[3], b[3], c[3], d[3], e[3], f[3];
        df_flow_noise(&p, 11, q[0], q[1], q[2], q[3], a);
        df_flow_noise(&p, 11, q[0], q[1], q[2], q[3], b);
        df_flow_noise(&twice, 11, q[0], q[1], q[2], q[3], c);
        df_flow_noise(&p, 12, q[0], q[1], q[2], q[3], d);
        df_flow_noise(&frozen, 11, q[0], q[1], q[2], q[3], e);
        df_flow_noise(&frozen, 11, q[0], q[1], q[2], 0.0f, f);
        EXPECT_EQ(std::memcmp(a, b, sizeof a), 0);
        EXPECT_EQ(std::memcmp(e, f, sizeof e), 0) << "speed 0 freezes the pattern";
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(c[k], 2.0f * a[k]) << "amplitude scales the field exactly";
            differ += d[k] != a[k];
        }
    }
    EXPECT_GT(differ, 590) << "another key gives another field";
}

// Level 2 ---------------------------------------------------------------------

// A small radix-2 FFT, in place; the size must be a power of two.
void fft(std::vector<std::complex<double>>& a)
{
    const std::size_t n = a.size();
    for (std::size_t i = 1, j = 0; i < n; ++i) {
        std::size_t bit = n >> 1;
        for (; j & bit; bit >>= 1) j ^= bit;
        j ^= bit;
        if (i < j) std::swap(a[i], a[j]);
    }
    for (std::size_t len = 2; len <= n; len <<= 1) {
        const double angle = -2.0 * kPi / double(len);
        const std::complex<double> step(std::cos(angle), std::sin(angle));
        for (std::size_t i = 0; i < n; i += len) {
            std::complex<double> w(1.0);
            for (std::size_t j = 0; j < len / 2; ++j) {
                const std::complex<double> u = a[i + j], v = a[i + j + len / 2] * w;
                a[i + j] = u + v;
                a[i + j + len / 2] = u - v;
                w *= step;
            }
        }
    }
}

// One line of samples, dx apart: sample(line, i, out[3]).
using LineSampler = std::function<void(int line, int i, float* out)>;

constexpr int kSamples = 1 << 16;
constexpr double kDx = 1e-3;  // m
constexpr int kLines = 6;

// Log-log slope of the energy spectrum of every component on kLines lines,
// Hann-windowed periodograms averaged and binned 10 per decade, fitted
// between k_lo and k_hi (cycles per metre).
double spectral_slope(const LineSampler& sample, double k_lo, double k_hi)
{
    std::vector<double> power(kSamples / 2, 0.0);
    std::vector<float> values(3 * kSamples);
    for (int line = 0; line < kLines; ++line) {
        for (int i = 0; i < kSamples; ++i) sample(line, i, &values[3 * i]);
        for (int c = 0; c < 3; ++c) {
            double mean = 0.0;
            for (int i = 0; i < kSamples; ++i) mean += values[3 * i + c];
            mean /= kSamples;
            std::vector<std::complex<double>> a(kSamples);
            for (int i = 0; i < kSamples; ++i)
                a[i] = (values[3 * i + c] - mean) * (0.5 - 0.5 * std::cos(2.0 * kPi * i / kSamples));
            fft(a);
            for (int k = 0; k < kSamples / 2; ++k) power[k] += std::norm(a[k]);
        }
    }
    const double length = kSamples * kDx;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int bins = 0;
    for (double e = std::log10(k_lo); e < std::log10(k_hi) - 1e-9; e += 0.1) {
        double sum = 0.0;
        int count = 0;
        for (int k = 1; k < kSamples / 2; ++k) {
            const double e_k = std::log10(k / length);
            if (e_k >= e && e_k < e + 0.1) {
                sum += power[k];
                ++count;
            }
        }
        if (count == 0) continue;
        const double x = e + 0.05, y = std::log10(sum / count);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        ++bins;
    }
    return (bins * sxy - sx * sy) / (bins * sxx - sx * sx);
}

// Eddies from 2.048 m down to 4 mm (10 octaves, 2.7 decades); the fit spans
// 1.6 decades in the middle, away from both band edges.
const df_turbulence_params kTurbulence = {0.05f, 2.048f, 0.004f, 0.5f};
constexpr float kRadius = 0.2f;
constexpr double kFitLo = 1.0, kFitHi = 40.0;
constexpr double kKolmogorov = -5.0 / 3.0;

float line_angle(int line) { return 0.7f + 1.3f * float(line); }

TEST(Turbulence, OctavesSpanTheScaleRange)
{
    EXPECT_EQ(df_turbulence_octaves(&kTurbulence), 10);
    const df_turbulence_params one = {1.0f, 0.1f, 0.1f, 1.0f};
    EXPECT_EQ(df_turbulence_octaves(&one), 1);
    const df_turbulence_params wide = {1.0f, 100.0f, 1e-6f, 1.0f};
    EXPECT_EQ(df_turbulence_octaves(&wide), DF_TURB_MAX_OCTAVES);
}

TEST(Turbulence, HasAKolmogorovSpectrum)
{
    const LineSampler field = [](int line, int i, float* out) {
        df_turbulence(&kTurbulence, 1234u + line, kRadius, float(i * kDx), line_angle(line), 3.7f, out);
    };
    const double slope = spectral_slope(field, kFitLo, kFitHi);
    RecordProperty("slope", std::to_string(slope));
    EXPECT_NEAR(slope, kKolmogorov, 0.2);
}

TEST(Turbulence, SpectrumTestRejectsOtherSpectra)
{
    // White noise: slope 0.
    const LineSampler white = [](int line, int i, float* out) {
        for (int c = 0; c < 3; ++c) out[c] = df_uniform(df_key(5, line, i, c)) - 0.5f;
    };
    const double white_slope = spectral_slope(white, kFitLo, kFitHi);
    RecordProperty("white_slope", std::to_string(white_slope));
    EXPECT_GT(std::fabs(white_slope - kKolmogorov), 0.2);
    // The same octaves with amplitudes ~ k^(-1/2) (E ~ k^-2) and ~ k^(-1/6) (E ~ k^(-4/3)).
    for (float ratio : {0.70710678f, 0.89089872f}) {
        const LineSampler wrong = [ratio](int line, int i, float* out) {
            const df_i32 octaves = df_turbulence_octaves(&kTurbulence);
            float scale = kTurbulence.scale_max, rate = kTurbulence.speed / scale, weight = 1.0f;
            out[0] = out[1] = out[2] = 0.0f;
            for (df_i32 o = 0; o < octaves; ++o) {
                float n[3];
                df_turbulence_octave(df_mix(1234u + line, df_u32(o)), scale, rate, kRadius, float(i * kDx),
                                     line_angle(line), 3.7f, n);
                for (int c = 0; c < 3; ++c) out[c] += weight * n[c];
                scale *= 0.5f;
                rate *= 1.587401052f;
                weight *= ratio;
            }
        };
        const double slope = spectral_slope(wrong, kFitLo, kFitHi);
        RecordProperty("slope_ratio_" + std::to_string(ratio), std::to_string(slope));
        EXPECT_GT(std::fabs(slope - kKolmogorov), 0.2) << "ratio " << ratio;
    }
}

// A spline's lattice, but only the two columns a line at `angle` reads (the
// others stay zero, unread), so a 65 m line fits in memory.
struct LineLattice {
    float radius;
    df_i32 heights, angles;
    float spacing;
    df_i32 column;
    std::vector<float> nodes;

    LineLattice(const df_turbulence_params& p, df_u32 key, float radius_m, float angle, float length, float t)
        : radius(radius_m), heights(df_turbulence_heights(length, df_turbulence_spacing(&p))),
          angles(df_turbulence_angles(radius, df_turbulence_spacing(&p))), spacing(df_turbulence_spacing(&p)),
          column(df_i32(std::floor(angle / (2.0 * kPi) * angles)) % angles),
          nodes(df_turbulence_lattice_floats(heights, angles), 0.0f)
    {
        for (df_i32 i = 0; i < heights; ++i)
            for (df_i32 j : {column, column + 1})
                df_turbulence_node(&p, key, radius, spacing, angles, i, j, t,
                                   &nodes[3 * (std::size_t(i) * (angles + 1) + j)]);
    }
};

TEST(Turbulence, LatticeKeepsTheSpectrum)
{
    std::vector<LineLattice> lattices;
    for (int line = 0; line < kLines; ++line)
        lattices.emplace_back(kTurbulence, 1234u + line, 0.0015f, line_angle(line), float(kSamples * kDx), 3.7f);
    const LineSampler looked_up = [&](int line, int i, float* out) {
        const LineLattice& l = lattices[line];
        df_turbulence_lookup(l.nodes.data(), l.heights, l.angles, l.spacing, float(i * kDx), line_angle(line), out);
    };
    const double slope = spectral_slope(looked_up, kFitLo, kFitHi);
    RecordProperty("slope", std::to_string(slope));
    EXPECT_NEAR(slope, kKolmogorov, 0.2);
}

TEST(Turbulence, LatticeNodesAreTheFieldAndLookupsInterpolate)
{
    const float angle = line_angle(2);
    const LineLattice l(kTurbulence, 77, kRadius, angle, 0.5f, 1.25f);
    const float node_angle = float(l.column) * (DF_TWO_PI / float(l.angles));
    double err2 = 0.0, field2 = 0.0;
    for (int i = 0; i < 200; ++i) {
        float direct[3], looked[3];
        // At a node, the lookup returns it exactly.
        df_turbulence(&kTurbulence, 77, kRadius, float(i) * l.spacing, node_angle, 1.25f, direct);
        df_turbulence_lookup(l.nodes.data(), l.heights, l.angles, l.spacing, float(i) * l.spacing, node_angle, looked);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(looked[c], direct[c], 1e-4f * kTurbulence.amplitude);
        // Between nodes it is close to the field (the error is the finest octave's curvature).
        const float s = (float(i) + 0.37f) * l.spacing;
        df_turbulence(&kTurbulence, 77, kRadius, s, angle, 1.25f, direct);
        df_turbulence_lookup(l.nodes.data(), l.heights, l.angles, l.spacing, s, angle, looked);
        for (int c = 0; c < 3; ++c) {
            err2 += std::pow(double(looked[c]) - direct[c], 2);
            field2 += double(direct[c]) * direct[c];
        }
    }
    EXPECT_LT(std::sqrt(err2 / field2), 0.2);
    // The extra column closes the lattice: it is column 0 to the bit.
    for (df_i32 i = 0; i < 5; ++i) {
        float first[3], last[3];
        df_turbulence_node(&kTurbulence, 77, kRadius, l.spacing, l.angles, i, 0, 1.25f, first);
        df_turbulence_node(&kTurbulence, 77, kRadius, l.spacing, l.angles, i, l.angles, 1.25f, last);
        EXPECT_EQ(std::memcmp(first, last, sizeof first), 0);
    }
}

TEST(Turbulence, HasZeroMeanItsAmplitudeAndClosesAroundTheFlame)
{
    double sum[3] = {}, sum2[3] = {};
    const int n = 40000;
    for (int i = 0; i < n; ++i) {
        const df_u32 key = df_key(3, 4, df_u32(i), 0);
        // Far more than the largest eddy in height and turnover time, so the sample means settle.
        const float s = 200.0f * df_uniform(df_mix(key, 0)), theta = DF_TWO_PI * df_uniform(df_mix(key, 1));
        const float t = 400.0f * df_uniform(df_mix(key, 2));
        float d[3], wrapped[3];
        df_turbulence(&kTurbulence, 8, kRadius, s, theta, t, d);
        df_turbulence(&kTurbulence, 8, kRadius, s, theta + DF_TWO_PI, t, wrapped);
        for (int c = 0; c < 3; ++c) {
            sum[c] += d[c];
            sum2[c] += double(d[c]) * d[c];
            EXPECT_NEAR(wrapped[c], d[c], 2e-3f * kTurbulence.amplitude);
        }
    }
    for (int c = 0; c < 3; ++c) {
        EXPECT_LT(std::fabs(sum[c] / n), 0.05 * kTurbulence.amplitude) << "component " << c;
        EXPECT_NEAR(std::sqrt(sum2[c] / n), kTurbulence.amplitude, 0.15 * kTurbulence.amplitude) << "component " << c;
    }
}

TEST(Turbulence, SmallEddiesTurnOverFasterThanLargeOnes)
{
    // Correlation in time of one octave at its own scale: after the same lag a
    // small octave (rate ~ k^(2/3)) has decorrelated more than a large one.
    auto time_correlation = [](int octave, float lag) {
        float scale = kTurbulence.scale_max, rate = kTurbulence.speed / scale;
        for (int o = 0; o < octave; ++o) {
            scale *= 0.5f;
            rate *= 1.587401052f;
        }
        double ab = 0, aa = 0, bb = 0;
        for (int i = 0; i < 4000; ++i) {
            float a[3], b[3];
            const float s = 0.37f * scale * float(i), t = 0.5f;
            df_turbulence_octave(df_mix(9, df_u32(octave)), scale, rate, kRadius, s, 1.0f, t, a);
            df_turbulence_octave(df_mix(9, df_u32(octave)), scale, rate, kRadius, s, 1.0f, t + lag, b);
            ab += double(a[0]) * b[0];
            aa += double(a[0]) * a[0];
            bb += double(b[0]) * b[0];
        }
        return ab / std::sqrt(aa * bb);
    };
    const float lag = 0.25f * kTurbulence.scale_max / kTurbulence.speed;
    EXPECT_GT(time_correlation(0, lag), 0.7);
    EXPECT_LT(std::fabs(time_correlation(6, lag)), 0.2);
}

TEST(Turbulence, IsAPureFunctionScaledByAmplitude)
{
    df_turbulence_params twice = kTurbulence;
    twice.amplitude = 2.0f * kTurbulence.amplitude;
    int differ = 0;
    for (int i = 1; i <= 100; ++i) {
        float a[3], b[3], c[3], d[3];
        const float s = 0.013f * float(i), theta = 0.061f * float(i), t = 0.1f * float(i);
        df_turbulence(&kTurbulence, 4, kRadius, s, theta, t, a);
        df_turbulence(&kTurbulence, 4, kRadius, s, theta, t, b);
        df_turbulence(&twice, 4, kRadius, s, theta, t, c);
        df_turbulence(&kTurbulence, 5, kRadius, s, theta, t, d);
        EXPECT_EQ(std::memcmp(a, b, sizeof a), 0);
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(c[k], 2.0f * a[k]);
            differ += d[k] != a[k];
        }
    }
    EXPECT_EQ(differ, 300) << "another key gives another field";
}

// OpenCL: the same functions compiled by the device ---------------------------

#ifdef DRAGONFIRE_WITH_OPENCL
using namespace dragonfire::core;

// The noise functions' kernels: run(name, n, bind) returns the 3n floats the
// kernel writes to its last argument.
struct NoiseDevice : ClTestProgram {
    NoiseDevice() : ClTestProgram("noise_test.cl") {}

    std::vector<float> run(const char* name, std::size_t n, const std::function<void(cl_kernel)>& bind)
    {
        ClMem out = output(3 * n * sizeof(float));
        launch(name, n, [&](cl_kernel k) {
            bind(k);
            cl_uint count = 0;
            clGetKernelInfo(k, CL_KERNEL_NUM_ARGS, sizeof count, &count, nullptr);
            set_arg(k, count - 1, out.get());
        });
        return read<float>(out, 3 * n);
    }
};

std::size_t bit_mismatches(const std::vector<float>& a, const std::vector<float>& b)
{
    std::size_t bad = a.size() == b.size() ? 0 : a.size() + b.size();
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) bad += std::memcmp(&a[i], &b[i], sizeof(float)) != 0;
    return bad;
}

TEST(NoiseOpenCL, DeviceGivesTheHostBits)
{
    NoiseDevice device;
    if (!device.skip_reason.empty()) GTEST_SKIP() << device.skip_reason;
    const std::size_t n = 4096;
    std::vector<float> x(n), y(n), z(n), t(n);
    for (std::size_t i = 0; i < n; ++i) {
        const df_u32 key = df_key(21, 0, df_u32(i), 0);
        // Negative coordinates too: floor and the lattice hash must agree there.
        x[i] = 3.0f * (df_uniform(df_mix(key, 0)) - 0.5f);
        y[i] = 2.0f * df_uniform(df_mix(key, 1)) - 0.2f;
        z[i] = 3.0f * (df_uniform(df_mix(key, 2)) - 0.5f);
        t[i] = 30.0f * df_uniform(df_mix(key, 3));
    }

    const df_flow_noise_params flow = flow_params();
    std::vector<float> host(3 * n);
    for (std::size_t i = 0; i < n; ++i) df_flow_noise(&flow, 17u, x[i], y[i], z[i], t[i], &host[3 * i]);
    ClMem flow_mem = device.input(&flow, sizeof flow), xm = device.input(x.data(), n * 4),
          ym = device.input(y.data(), n * 4), zm = device.input(z.data(), n * 4), tm = device.input(t.data(), n * 4);
    const std::vector<float> flow_device = device.run("df_noise_test_flow", n, [&](cl_kernel k) {
        set_arg(k, 0, flow_mem.get());
        set_arg(k, 1, cl_uint(17));
        set_arg(k, 2, xm.get());
        set_arg(k, 3, ym.get());
        set_arg(k, 4, zm.get());
        set_arg(k, 5, tm.get());
    });
    EXPECT_EQ(bit_mismatches(flow_device, host), 0u) << "level 1 on " << device.info.name;

    // Level 2: heights along y, angles from x (any value: it wraps), times t.
    for (std::size_t i = 0; i < n; ++i) df_turbulence(&kTurbulence, 31u, kRadius, y[i], 4.0f * x[i], t[i], &host[3 * i]);
    ClMem turb_mem = device.input(&kTurbulence, sizeof kTurbulence);
    std::vector<float> theta(n);
    for (std::size_t i = 0; i < n; ++i) theta[i] = 4.0f * x[i];
    ClMem angle_m = device.input(theta.data(), n * 4);
    const std::vector<float> turb_device = device.run("df_noise_test_turbulence", n, [&](cl_kernel k) {
        set_arg(k, 0, turb_mem.get());
        set_arg(k, 1, cl_uint(31));
        set_arg(k, 2, kRadius);
        set_arg(k, 3, ym.get());
        set_arg(k, 4, angle_m.get());
        set_arg(k, 5, tm.get());
    });
    EXPECT_EQ(bit_mismatches(turb_device, host), 0u) << "level 2 on " << device.info.name;

    // The lattice lookup, on a lattice of the host's nodes.
    const float spacing = df_turbulence_spacing(&kTurbulence);
    const df_i32 heights = df_turbulence_heights(1.8f, spacing), angles = df_turbulence_angles(kRadius, spacing);
    std::vector<float> lattice(df_turbulence_lattice_floats(heights, angles));
    for (df_i32 i = 0; i < heights; ++i)
        for (df_i32 j = 0; j <= angles; ++j)
            df_turbulence_node(&kTurbulence, 31u, kRadius, spacing, angles, i, j, 2.0f,
                               &lattice[3 * (std::size_t(i) * (angles + 1) + j)]);
    for (std::size_t i = 0; i < n; ++i)
        df_turbulence_lookup(lattice.data(), heights, angles, spacing, y[i], theta[i], &host[3 * i]);
    ClMem lattice_m = device.input(lattice.data(), lattice.size() * 4);
    const std::vector<float> lookup_device = device.run("df_noise_test_lookup", n, [&](cl_kernel k) {
        set_arg(k, 0, lattice_m.get());
        set_arg(k, 1, cl_int(heights));
        set_arg(k, 2, cl_int(angles));
        set_arg(k, 3, spacing);
        set_arg(k, 4, ym.get());
        set_arg(k, 5, angle_m.get());
    });
    EXPECT_EQ(bit_mismatches(lookup_device, host), 0u) << "lattice lookup on " << device.info.name;
}
#endif

}  // namespace
