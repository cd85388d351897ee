// Blackbody emission (issue 9 items 1 and 8): the table's chromaticity against
// the published Planckian locus, the table itself, bit-exact splats on every
// backend, and the colours of a rendered campfire frame.
#include "backends/registry.h"
#include "backends/serial/serial_backend.h"
#include "core/model/scene.h"
#include "core/render/blackbody.h"
#include "core/render/camera.h"
#include "core/render/display.h"
#include "core/render/image.h"
#include "core/scene/scene_parse.h"
#include "core/sim/backend.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

// CIE 1931 2-degree xy of the Planckian radiator (c2 = 1.4388e-2 m K), 4
// digits, as tabulated in M. Charity's "Blackbody Color Datafile"
// (bbr_color.txt, 2-degree rows, computed with the 1 nm CIE 1931 table) and
// in the Planckian-locus tables of Wyszecki & Stiles, Color Science, 2nd ed.
// (Wiley 1982).
struct LocusPoint {
    double kelvin, x, y;
};
constexpr LocusPoint kLocus[] = {
    {1000.0, 0.6528, 0.3444}, {1500.0, 0.5857, 0.3931}, {2000.0, 0.5267, 0.4133},
    {3000.0, 0.4369, 0.4041}, {6500.0, 0.3135, 0.3237},
};

TEST(Blackbody, ChromaticityFollowsThePlanckianLocus)
{
    for (const LocusPoint& p : kLocus) {
        SCOPED_TRACE(std::to_string(p.kelvin) + " K");
        const auto xy = chromaticity(blackbody_xyz(p.kelvin));
        EXPECT_NEAR(xy[0], p.x, 0.003);
        EXPECT_NEAR(xy[1], p.y, 0.003);
        // The linear Rec.709 the table is made of carries the same chromaticity.
        const auto back = chromaticity(rec709_to_xyz(blackbody_rec709(p.kelvin, std::nullopt)));
        EXPECT_NEAR(back[0], p.x, 0.003);
        EXPECT_NEAR(back[1], p.y, 0.003);
    }
}

TEST(Blackbody, AdaptationMakesTheChosenWhiteNeutral)
{
    for (double white : {1200.0, 1800.0, 3000.0}) {
        const Rgb rgb = blackbody_rec709(white, white);
        EXPECT_NEAR(rgb[1] / rgb[0], 1.0, 2e-3) << white;
        EXPECT_NEAR(rgb[2] / rgb[0], 1.0, 2e-3) << white;
    }
    // Cooler than the white stays redder; unadapted, 1800 K is far from neutral.
    const Rgb cool = blackbody_rec709(1000.0, 1800.0);
    EXPECT_GT(cool[0], 1.5 * cool[1]);
    const Rgb plain = blackbody_rec709(1800.0, std::nullopt);
    EXPECT_GT(plain[0], 2.0 * plain[2]);
}

TEST(Blackbody, TableNodesFollowPlanckRadiance)
{
    df_render_params p{};
    fill_blackbody_table(300.0, 1500.0, std::nullopt, 0.0, true, &p);
    const float* top = p.blackbody + 4 * (DF_BLACKBODY_SIZE - 1);
    EXPECT_EQ(top[3], 0.0f) << "the node at Ti has intensity 2^0 = 1";
    EXPECT_EQ(std::max({top[0], top[1], top[2]}), 1.0f);
    for (int k = 0; k < DF_BLACKBODY_SIZE; ++k) {
        const float* node = p.blackbody + 4 * k;
        const double kelvin = 300.0 + 1200.0 * k / (DF_BLACKBODY_SIZE - 1);
        const Rgb rgb = blackbody_rec709(kelvin, std::nullopt);
        const double peak = std::max({rgb[0], rgb[1], rgb[2]});
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(node[c], std::max(rgb[c], 0.0) / peak, 1e-6) << k;
        // -ln(intensity) falls as the node gets hotter: colder is darker.
        if (k > 0) EXPECT_LT(node[3], p.blackbody[4 * (k - 1) + 3]) << k;
    }
    // Planck: the red of 1000 K against 1500 K is about exp(-c2/620nm (1/1000 - 1/1500)) ~ 4e-4.
    const Rgb hot = blackbody_rec709(1500.0, std::nullopt), cold = blackbody_rec709(1000.0, std::nullopt);
    EXPECT_NEAR(std::log(cold[0] / hot[0]), -7.7, 0.6);

    // One stop down halves every intensity; darkening off gives them all 2^stops.
    df_render_params dim{};
    fill_blackbody_table(300.0, 1500.0, std::nullopt, -1.0, true, &dim);
    EXPECT_NEAR(dim.blackbody[4 * (DF_BLACKBODY_SIZE - 1) + 3], std::log(2.0), 1e-6);
    df_render_params flat{};
    fill_blackbody_table(300.0, 1500.0, std::nullopt, -1.0, false, &flat);
    for (int k = 0; k < DF_BLACKBODY_SIZE; ++k) EXPECT_NEAR(flat.blackbody[4 * k + 3], std::log(2.0), 1e-6) << k;
}

// Splats on every backend --------------------------------------------------------

FireParticles test_particles()
{
    std::mt19937 rng(4242);
    std::uniform_real_distribution<float> xz(-0.3f, 0.3f), h(0.0f, 0.9f), temp(250.0f, 1600.0f), age(0.0f, 1.0f);
    FireParticles p;
    for (int i = 0; i < 20000; ++i) {
        p.x.push_back(xz(rng));
        p.y.push_back(h(rng));
        p.z.push_back(xz(rng));
        p.temperature.push_back(temp(rng));
        p.age.push_back(age(rng));
    }
    return p;
}

Scene splat_scene(int width, int height)
{
    Scene scene;
    scene.render.width = width;
    scene.render.height = height;
    scene.render.color = ColorMode::blackbody;
    scene.render.white_temperature = 1400.0f;
    scene.render.blackbody_exposure = AnimatedFloat{3.0f};
    return scene;
}

bool same_bits(const Image& a, const Image& b)
{
    return a.rgba.size() == b.rgba.size() &&
           (a.rgba.empty() || std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0);
}

class BlackbodySplat : public ::testing::TestWithParam<std::string> {};

TEST_P(BlackbodySplat, MatchesSerialBitForBit)
{
    std::unique_ptr<Backend> backend;
    try {
        backend = make_backend(GetParam());
    } catch (const BackendError& e) {
        GTEST_SKIP() << "backend '" << GetParam() << "' cannot start here: " << e.what();
    }
    const std::unique_ptr<Backend> reference = make_serial_backend();
    const FireParticles particles = test_particles();
    for (auto [w, h] : {std::pair{320, 240}, std::pair{97, 61}}) {
        SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
        const df_render_params params = make_render_params(splat_scene(w, h), 0.0);
        ASSERT_EQ(params.color_mode, DF_COLOR_BLACKBODY);
        Image got, expected;
        backend->splat(particles, params, got);
        reference->splat(particles, params, expected);
        EXPECT_TRUE(same_bits(got, expected));
        EXPECT_TRUE(std::any_of(expected.rgba.begin(), expected.rgba.end(), [](float v) { return v > 0.01f; }));
        // The colour mode is in effect: the ramp gives other bits.
        df_render_params ramp = params;
        ramp.color_mode = DF_COLOR_RAMP;
        Image ramped;
        backend->splat(particles, ramp, ramped);
        EXPECT_FALSE(same_bits(ramped, expected));
    }
}

std::string backend_name(const ::testing::TestParamInfo<std::string>& info) { return info.param; }
INSTANTIATE_TEST_SUITE_P(Backends, BlackbodySplat, ::testing::ValuesIn(available_backends()), backend_name);

// The campfire frame (issue 9 item 8) ------------------------------------------------

double srgb(double linear)
{
    linear = std::clamp(linear, 0.0, 1.0);
    return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

struct Display {
    double r, g, b;
    double hue() const  // HSV hue, degrees: 0 red, 60 yellow
    {
        const double hi = std::max({r, g, b}), lo = std::min({r, g, b});
        if (hi <= lo) return 0.0;
        if (hi == r) return 60.0 * std::fmod((g - b) / (hi - lo) + 6.0, 6.0);
        if (hi == g) return 60.0 * ((b - r) / (hi - lo) + 2.0);
        return 60.0 * ((r - g) / (hi - lo) + 4.0);
    }
    double saturation() const { return r > 0.0 ? 1.0 - std::min({r, g, b}) / std::max({r, g, b}) : 0.0; }
    double luma() const { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }
};

// The PNG's colour of a pixel: premultiplied scene-linear fire -> display
// transform -> straight colour -> sRGB.
Display display(const Image& image, std::size_t i)
{
    const float a = image.rgba[4 * i + 3];
    const auto shown = [&](int c) { return srgb(display_tone(image.rgba[4 * i + c]) / a); };
    return {shown(0), shown(1), shown(2)};
}

Display mean(const std::vector<Display>& v, std::size_t from, std::size_t to)
{
    Display m{0.0, 0.0, 0.0};
    for (std::size_t i = from; i < to; ++i) m = {m.r + v[i].r, m.g + v[i].g, m.b + v[i].b};
    const double n = double(to - from);
    return {m.r / n, m.g / n, m.b / n};
}

TEST(BlackbodyCampfire, TipsAreDeepOrangeRedAndTheCoreYellowWhite)
{
    const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
    ASSERT_TRUE(parsed.scene.has_value());
    Scene scene = *parsed.scene;
    ASSERT_EQ(scene.render.color, ColorMode::blackbody) << "the shipped campfire renders blackbody emission";
    scene.fire.particles_per_segment = 1000;
    scene.smoke.enabled = false;  // the fire's own colours: soot's grey would count as dim "fire"
    const std::unique_ptr<Backend> backend = make_serial_backend();
    Simulation sim(scene, *backend);
    for (int f = 0; f < 24; ++f) sim.step();
    Image image;
    sim.render(image);

    std::vector<Display> lit;
    for (std::size_t i = 0; i < image.rgba.size() / 4; ++i)
        if (image.rgba[4 * i + 3] > 0.05f) lit.push_back(display(image, i));
    ASSERT_GT(lit.size(), 2000u);
    std::sort(lit.begin(), lit.end(), [](const Display& a, const Display& b) { return a.luma() < b.luma(); });
    const Display tips = mean(lit, 0, lit.size() / 10);
    const Display core = mean(lit, lit.size() - lit.size() / 20, lit.size());

    // The displayed hue of an (unadapted) 1500 K blackbody.
    const Rgb bb = blackbody_rec709(1500.0, std::nullopt);
    const double peak = std::max({bb[0], bb[1], bb[2]});
    const Display bb1500{srgb(bb[0] / peak), srgb(std::max(bb[1], 0.0) / peak), srgb(std::max(bb[2], 0.0) / peak)};
    RecordProperty("tips_hue", std::to_string(tips.hue()));
    RecordProperty("core_hue", std::to_string(core.hue()));
    std::printf("tips hue %.1f sat %.2f luma %.3f; core hue %.1f sat %.2f luma %.3f; 1500 K hue %.1f\n", tips.hue(),
                tips.saturation(), tips.luma(), core.hue(), core.saturation(), core.luma(), bb1500.hue());
    EXPECT_LE(tips.hue(), bb1500.hue()) << "tips: deep orange-red";
    EXPECT_GT(tips.saturation(), 0.5) << "tips: coloured, not grey";
    EXPECT_GE(core.r, core.g) << "core: yellow-white (red >= green >= blue)";
    EXPECT_GE(core.g, core.b);
    EXPECT_LT(core.saturation(), 0.45) << "core: towards white";
    EXPECT_GT(core.luma(), 0.8);
    // The tips are much redder than the core.
    EXPECT_LT(tips.hue() + 20.0, core.hue());
}

}  // namespace
}  // namespace dragonfire::core
