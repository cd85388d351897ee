#include "blackbody.h"

#include <algorithm>
#include <cmath>

namespace dragonfire::core {
namespace {

// CIE 1931 2-degree standard colorimetric observer x-bar, y-bar, z-bar, the
// 10 nm subset (380-780 nm) of the 1 nm table published in ISO/CIE 11664-1
// (CIE S 014-1) and CIE 015:2004 "Colorimetry"; also in Wyszecki & Stiles,
// Color Science, 2nd ed. (Wiley 1982). Summed at 10 nm, Planckian xy lands
// within 0.0002 of the published 4-digit locus at 1000-6500 K
// (tests/test_blackbody.cpp checks 0.003).
constexpr int kCmfCount = 41;
constexpr double kCmfFirstNm = 380.0;
constexpr double kCmfStepNm = 10.0;
constexpr double kCmf[kCmfCount][3] = {
    {0.001368, 0.000039, 0.006450}, {0.004243, 0.000120, 0.020050}, {0.014310, 0.000396, 0.067850},
    {0.043510, 0.001210, 0.207400}, {0.134380, 0.004000, 0.645600}, {0.283900, 0.011600, 1.385600},
    {0.348280, 0.023000, 1.747060}, {0.336200, 0.038000, 1.772110}, {0.290800, 0.060000, 1.669200},
    {0.195360, 0.090980, 1.287640}, {0.095640, 0.139020, 0.812950}, {0.032010, 0.208020, 0.465180},
    {0.004900, 0.323000, 0.272000}, {0.009300, 0.503000, 0.158200}, {0.063270, 0.710000, 0.078250},
    {0.165500, 0.862000, 0.042160}, {0.290400, 0.954000, 0.020300}, {0.433450, 0.994950, 0.008750},
    {0.594500, 0.995000, 0.003900}, {0.762100, 0.952000, 0.002100}, {0.916300, 0.870000, 0.001650},
    {1.026300, 0.757000, 0.001100}, {1.062200, 0.631000, 0.000800}, {1.002600, 0.503000, 0.000340},
    {0.854450, 0.381000, 0.000190}, {0.642400, 0.265000, 0.000050}, {0.447900, 0.175000, 0.000020},
    {0.283500, 0.107000, 0.000000}, {0.164900, 0.061000, 0.000000}, {0.087400, 0.032000, 0.000000},
    {0.046770, 0.017000, 0.000000}, {0.022700, 0.008210, 0.000000}, {0.011359, 0.004102, 0.000000},
    {0.005790, 0.002091, 0.000000}, {0.002899, 0.001047, 0.000000}, {0.001440, 0.000520, 0.000000},
    {0.000690, 0.000249, 0.000000}, {0.000332, 0.000120, 0.000000}, {0.000166, 0.000060, 0.000000},
    {0.000083, 0.000030, 0.000000}, {0.000042, 0.000015, 0.000000},
};

constexpr double kC2 = 1.4388e-2;  // second radiation constant, m K (ITS-90)

using Mat3 = std::array<std::array<double, 3>, 3>;

// Rec.709 / sRGB primaries with the D65 white (IEC 61966-2-1).
constexpr Mat3 kXyzToRec709 = {{{3.2404542, -1.5371385, -0.4985314},
                                {-0.9692660, 1.8760108, 0.0415560},
                                {0.0556434, -0.2040259, 1.0572252}}};
constexpr Mat3 kRec709ToXyz = {{{0.4124564, 0.3575761, 0.1804375},
                                {0.2126729, 0.7151522, 0.0721750},
                                {0.0193339, 0.1191920, 0.9503041}}};
// Bradford cone response (Lam 1985); its inverse is computed (inverse()).
constexpr Mat3 kBradford = {{{0.8951, 0.2664, -0.1614}, {-0.7502, 1.7135, 0.0367}, {0.0389, -0.0685, 1.0296}}};
constexpr Xyz kD65 = {0.95047, 1.0, 1.08883};

std::array<double, 3> apply(const Mat3& m, const std::array<double, 3>& v)
{
    std::array<double, 3> r{};
    for (int i = 0; i < 3; ++i) r[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
    return r;
}

Mat3 inverse(const Mat3& m)
{
    Mat3 r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)  // cofactor of m[j][i]
            r[i][j] = m[(j + 1) % 3][(i + 1) % 3] * m[(j + 2) % 3][(i + 2) % 3] -
                      m[(j + 1) % 3][(i + 2) % 3] * m[(j + 2) % 3][(i + 1) % 3];
    const double det = m[0][0] * r[0][0] + m[0][1] * r[1][0] + m[0][2] * r[2][0];
    for (auto& row : r)
        for (double& v : row) v /= det;
    return r;
}

// Planck spectral radiance up to the constant c1: lambda^-5 / (exp(c2 / (lambda T)) - 1).
double planck(double lambda_m, double kelvin)
{
    const double x = kC2 / (lambda_m * kelvin);
    if (x > 700.0) return 0.0;  // exp would overflow; the radiance is 0 to double precision
    return 1.0 / (std::pow(lambda_m, 5.0) * std::expm1(x));
}

// Bradford: cone responses scaled by the D65 / source-white ratios.
Xyz adapt(const Xyz& xyz, const Xyz& white)
{
    const auto src = apply(kBradford, white);
    const auto dst = apply(kBradford, kD65);
    auto cone = apply(kBradford, xyz);
    for (int i = 0; i < 3; ++i) cone[i] *= src[i] > 0.0 ? dst[i] / src[i] : 0.0;
    static const Mat3 back = inverse(kBradford);
    return apply(back, cone);
}

}  // namespace

Xyz blackbody_xyz(double kelvin)
{
    Xyz xyz{0.0, 0.0, 0.0};
    if (!(kelvin > 0.0) || !std::isfinite(kelvin)) return xyz;
    for (int i = 0; i < kCmfCount; ++i) {
        const double lambda = (kCmfFirstNm + kCmfStepNm * i) * 1e-9;
        const double radiance = planck(lambda, kelvin);
        for (int c = 0; c < 3; ++c) xyz[c] += radiance * kCmf[i][c];
    }
    // Scaled so a 1000 K body has Y of order 1 (keeps doubles far from underflow).
    for (double& v : xyz) v *= kCmfStepNm * 1e-9 * 1e-20;
    return xyz;
}

std::array<double, 2> chromaticity(const Xyz& xyz)
{
    const double sum = xyz[0] + xyz[1] + xyz[2];
    if (!(sum > 0.0)) return {0.0, 0.0};
    return {xyz[0] / sum, xyz[1] / sum};
}

Rgb xyz_to_rec709(const Xyz& xyz) { return apply(kXyzToRec709, xyz); }
Xyz rec709_to_xyz(const Rgb& rgb) { return apply(kRec709ToXyz, rgb); }

Rgb blackbody_rec709(double kelvin, std::optional<double> white_kelvin)
{
    Xyz xyz = blackbody_xyz(kelvin);
    if (white_kelvin && *white_kelvin > 0.0 && std::isfinite(*white_kelvin)) {
        Xyz white = blackbody_xyz(*white_kelvin);
        if (white[1] > 0.0) {
            const double y = white[1];
            for (double& v : white) v /= y;
            xyz = adapt(xyz, white);
        }
    }
    return xyz_to_rec709(xyz);
}

void fill_blackbody_table(double ambient_kelvin, double start_kelvin, std::optional<double> white_kelvin,
                          double stops, bool planck_intensity, df_render_params* p)
{
    constexpr int n = DF_BLACKBODY_SIZE;
    const double span = start_kelvin > ambient_kelvin ? start_kelvin - ambient_kelvin : 0.0;
    const Rgb top = blackbody_rec709(start_kelvin, white_kelvin);
    const double top_max = std::max({top[0], top[1], top[2]});
    const double gain = std::exp2(std::isfinite(stops) ? stops : 0.0);
    for (int k = 0; k < n; ++k) {
        const double kelvin = span > 0.0 ? ambient_kelvin + span * k / (n - 1) : start_kelvin;
        const Rgb rgb = blackbody_rec709(kelvin, white_kelvin);
        const double peak = std::max({rgb[0], rgb[1], rgb[2]});
        float* node = p->blackbody + 4 * k;
        double intensity = 0.0;
        for (int c = 0; c < 3; ++c) node[c] = peak > 0.0 ? static_cast<float>(std::max(rgb[c], 0.0) / peak) : 0.0f;
        if (peak > 0.0) intensity = planck_intensity ? (top_max > 0.0 ? peak / top_max : 0.0) * gain : gain;
        // The kernel takes exp(-v) for v in [0, 87]; 87 is black (e^-87 < 1e-37).
        const double v = intensity > 0.0 ? -std::log(std::min(intensity, 1.0)) : 87.0;
        node[3] = static_cast<float>(std::clamp(v, 0.0, 87.0));
    }
}

}  // namespace dragonfire::core
