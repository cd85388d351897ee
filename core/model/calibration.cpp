#include "core/model/calibration.h"

#include "kernels/df_integrate.h"

#include <algorithm>
#include <cmath>

namespace dragonfire::core {
namespace {

// Q^(2/5), m kW^(-2/5) scale of every McCaffrey height.
double q25(double q_kw) { return std::pow(q_kw, 0.4); }

// Boundaries of McCaffrey's regions in z / Q^(2/5), m kW^(-2/5).
constexpr double kContinuousTop = 0.08;
constexpr double kIntermittentTop = 0.2;

}  // namespace

double heskestad_flame_height(double q_kw, double diameter) { return 0.235 * q25(q_kw) - 1.02 * diameter; }

double mccaffrey_persistent_height(double q_kw) { return kContinuousTop * q25(q_kw); }

double mccaffrey_intermittent_height(double q_kw) { return kIntermittentTop * q25(q_kw); }

double mccaffrey_centreline_speed(double height, double q_kw)
{
    const double zq = height / q25(q_kw), q15 = std::pow(q_kw, 0.2);
    if (zq < kContinuousTop) return 6.84 * std::sqrt(zq) * q15;
    if (zq < kIntermittentTop) return 1.93 * q15;
    return 1.12 * std::pow(zq, -1.0 / 3.0) * q15;
}

double cetegen_ahmed_frequency(double diameter) { return 1.5 / std::sqrt(diameter); }

PlumeRise mccaffrey_plume(double q_kw)
{
    PlumeRise p;
    p.acceleration = static_cast<float>(6.84 * 6.84 / 2.0);
    p.speed = static_cast<float>(1.93 * std::pow(q_kw, 0.2));
    p.plume_height = static_cast<float>(mccaffrey_intermittent_height(q_kw));
    return p;
}

// The kernel's own function, so the calibration inverts exactly what the
// integrator does.
double plume_rise(const PlumeRise& p, double tau)
{
    return df_mccaffrey_rise(static_cast<float>(tau), p.acceleration, p.speed, p.plume_height);
}

double plume_rise_time(const PlumeRise& p, double height)
{
    double lo = 0.0, hi = 1.0;
    while (plume_rise(p, hi) < height && hi < 1e6) hi *= 2.0;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (plume_rise(p, mid) < height ? lo : hi) = mid;
    }
    return hi;
}

double mean_attached_height(double top, double hp, double hi, double hmax, double speed, double period,
                            double frame_time)
{
    const double mu = hp + (hi - hp) / 2.0, sigma = (hi - hp) / 4.0;
    const double upper = std::min(0.98 * top, hmax);
    // Midpoint rule over the normal draw, mu +- 5 sigma.
    constexpr int kSteps = 400;
    double sum = 0.0, weight = 0.0;
    for (int k = 0; k < kSteps; ++k) {
        const double x = -5.0 + 10.0 * (k + 0.5) / kSteps;
        const double w = std::exp(-0.5 * x * x);
        const double cut = std::clamp(mu + sigma * x, hp, std::max(upper, hp));
        // Regrowth from the cut at `speed`, then the flame stays at `top`.
        // Seen at frame ends, the cut height itself is one of the samples,
        // which delays the regrowth by half a frame on average.
        const double regrow = (top - cut) / speed;
        const double mean = regrow + 0.5 * frame_time >= period
                                ? cut + 0.5 * speed * (period - frame_time)
                                : top - (top - cut) * (regrow + frame_time) / (2.0 * period);
        sum += w * mean;
        weight += w;
    }
    return sum / weight;
}

FlameCalibration calibrate_flame(double q_kw, double diameter, double start_age, double aging, double frame_time)
{
    FlameCalibration c;
    c.persistent_height = mccaffrey_persistent_height(q_kw);
    c.intermittent_height = mccaffrey_intermittent_height(q_kw);
    // Heskestad's line goes below McCaffrey's continuous flame for very low
    // Q* (large, weak pools); the flame is kept above H_p there.
    c.flame_height = std::max(heskestad_flame_height(q_kw, diameter), 1.25 * c.persistent_height);
    c.frequency = cetegen_ahmed_frequency(diameter);
    c.plume = mccaffrey_plume(q_kw);

    // H_max caps the attached flame (the puffing rule trims it there between
    // tests): the cap that gives a mean height of L, by bisection on the
    // saw-tooth model, the flame regrowing at the gas speed near L.
    const double speed = mccaffrey_centreline_speed(c.flame_height, q_kw);
    const double period = 1.0 / c.frequency;
    const auto mean = [&](double top) {
        return mean_attached_height(top, c.persistent_height, c.intermittent_height, top, speed, period, frame_time);
    };
    double lo = c.flame_height, hi = 4.0 * c.flame_height;
    if (mean(hi) > c.flame_height) {
        for (int i = 0; i < 60; ++i) {
            const double mid = 0.5 * (lo + hi);
            (mean(mid) < c.flame_height ? lo : hi) = mid;
        }
    }
    c.top_height = hi;
    c.max_height = hi;
    // The gas lives to rise one frame past the cap, so age never cuts the
    // flame below it.
    c.max_age = start_age + aging * (plume_rise_time(c.plume, c.top_height) + frame_time);
    return c;
}

const EmitterSettings* calibrating_emitter(const Scene& scene)
{
    for (const EmitterSettings& e : scene.emitters)
        if (e.heat_release_rate) return &e;
    return nullptr;
}

BuoyancyForm effective_buoyancy(const Scene& scene)
{
    if (scene.dynamics.buoyancy) return *scene.dynamics.buoyancy;
    return calibrating_emitter(scene) ? BuoyancyForm::mccaffrey : BuoyancyForm::thesis;
}

PlumeRise scene_plume(const Scene& scene, double t)
{
    if (const EmitterSettings* e = calibrating_emitter(scene)) return mccaffrey_plume(*e->heat_release_rate);
    // Q with McCaffrey's plume region starting at H_i: Q^(2/5) = H_i / 0.2.
    const double hi = std::max(double(scene.separation.intermittent_height.at(t)), 1e-3);
    return mccaffrey_plume(std::pow(hi / kIntermittentTop, 2.5));
}

void apply_calibration(Scene& scene, const std::set<std::string>& explicit_keys)
{
    const EmitterSettings* e = calibrating_emitter(scene);
    if (!e) return;
    const FlameCalibration c = calibrate_flame(*e->heat_release_rate, 2.0 * e->radius.at(0.0),
                                               scene.dynamics.start_age.at(0.0), scene.dynamics.aging.at(0.0),
                                               1.0 / scene.fps);
    const auto set = [&](const char* key, AnimatedFloat& value, double calibrated) {
        if (!explicit_keys.count(key)) value = AnimatedFloat(static_cast<float>(calibrated));
    };
    set("separation.persistent_height", scene.separation.persistent_height, c.persistent_height);
    set("separation.intermittent_height", scene.separation.intermittent_height, c.intermittent_height);
    set("separation.max_height", scene.separation.max_height, c.max_height);
    set("dynamics.max_age", scene.dynamics.max_age, c.max_age);
    if (!scene.separation.frequency && !explicit_keys.count("separation.frequency"))
        scene.separation.frequency = AnimatedFloat(static_cast<float>(c.frequency));
}

}  // namespace dragonfire::core
