// Cross-field rules and the camera (rules.h); the budget is in budget.cpp.
#include "core/scene/rules.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <set>
#include <string>
#include <vector>

namespace dragonfire::core::scene_detail {

void check_budget(Checker& c, const Scene& scene);  // budget.cpp

namespace {

// Times at which two piecewise-linear values can first break a relation: t=0
// and every key time of either (between keys both are linear, so checking the
// ends of each piece is enough).
template <class A, class B>
std::vector<double> check_times(const Animated<A>& a, const Animated<B>& b)
{
    std::set<double> times{0.0};
    for (const auto& key : a.keys()) times.insert(key.first);
    for (const auto& key : b.keys()) times.insert(key.first);
    return {times.begin(), times.end()};
}

std::string at_time(double t) { return " at t=" + format_number(t) + " s"; }

// An animated value at increasing times, exactly as Animated::at gives it,
// in one pass over the keys: at() searches from the first key, so calling it
// at every key time of a long animation would cost quadratic time.
template <class T>
class IncreasingSampler {
public:
    explicit IncreasingSampler(const Animated<T>& value) : keys_(value.keys()) {}

    T at(double time)
    {
        if (keys_.size() == 1 || time <= keys_.front().first) return keys_.front().second;
        if (time >= keys_.back().first) return keys_.back().second;
        while (keys_[hi_].first < time) ++hi_;  // earlier times left hi_ at or before this one's key
        const auto& [t0, v0] = keys_[hi_ - 1];
        const auto& [t1, v1] = keys_[hi_];
        const float f = static_cast<float>((time - t0) / (t1 - t0));
        return v0 + (v1 - v0) * f;
    }

private:
    const std::vector<std::pair<double, T>>& keys_;
    std::size_t hi_ = 1;
};

// Reports `path_a` when `holds(a(t), b(t))` fails, once, at the first such time.
template <class Holds>
void require(Checker& c, const AnimatedFloat& a, const std::string& path_a, const AnimatedFloat& b,
             const std::string& path_b, Holds holds, std::string_view failure, std::string_view rule)
{
    if (!c.clean(path_a) || !c.clean(path_b)) return;  // already reported; the defaults would mislead
    IncreasingSampler<float> sample_a(a), sample_b(b);
    for (double t : check_times(a, b)) {
        const float va = sample_a.at(t), vb = sample_b.at(t);
        if (!holds(va, vb)) {
            c.report(path_a, format_float(va) + " is " + std::string(failure) + " " + path_b + " (" + format_float(vb) +
                                 ")" + at_time(t) + " (expected " + std::string(rule) + ")");
            return;
        }
    }
}

void check_camera(Checker& c, const CameraSettings& camera)
{
    const std::string path = "render.camera";
    if (!c.clean(path)) return;
    std::set<double> times{0.0};
    for (const AnimatedVec3* v : {&camera.position, &camera.look_at, &camera.up}) {
        for (const auto& key : v->keys()) times.insert(key.first);
    }
    bool look_reported = false, up_reported = false;
    IncreasingSampler<glm::vec3> look_at(camera.look_at), position(camera.position), up_at(camera.up);
    for (double t : times) {
        const glm::dvec3 view = glm::dvec3(look_at.at(t)) - glm::dvec3(position.at(t));
        const glm::dvec3 up(up_at.at(t));
        const double view_length = glm::length(view), up_length = glm::length(up);
        if (!(view_length > kMinVectorLength)) {
            if (!look_reported) {
                c.report(path + ".look_at", "equals render.camera.position" + at_time(t) +
                                                " (expected a point the camera looks at, away from its position)");
            }
            look_reported = true;
            continue;
        }
        // sin of the angle between up and the view direction; 1e-3 is about 0.06 degrees.
        if (!up_reported && !(glm::length(glm::cross(view / view_length, up / up_length)) > 1e-3)) {
            c.report(path + ".up", "is parallel to the view direction (look_at - position)" + at_time(t) +
                                       " (expected an up vector not parallel to the view direction)");
            up_reported = true;
        }
    }
}

void check_relations(Checker& c, const Scene& s)
{
    const DynamicsSettings& d = s.dynamics;
    require(c, d.start_temperature, "dynamics.start_temperature", d.ambient_temperature,
            "dynamics.ambient_temperature", [](float a, float b) { return a >= b; }, "below",
            "start_temperature >= ambient_temperature");
    require(c, d.start_age, "dynamics.start_age", d.max_age, "dynamics.max_age",
            [](float a, float b) { return a < b; }, "not below", "start_age < max_age");
    const SeparationSettings& p = s.separation;
    require(c, p.intermittent_height, "separation.intermittent_height", p.persistent_height,
            "separation.persistent_height", [](float a, float b) { return a > b; }, "not above",
            "intermittent_height > persistent_height");
    // Not held to H_i: with puffing a flame may be held below H_i (a heat-release
    // calibration does that for mid-size fires); above H_p a test can still happen.
    require(c, p.max_height, "separation.max_height", p.persistent_height, "separation.persistent_height",
            [](float a, float b) { return a > b; }, "not above", "max_height > persistent_height");
    const TurbulenceSettings& turbulence = s.noise.turbulence;
    require(c, turbulence.scale_min, "noise.turbulence.scale_min", turbulence.scale_max, "noise.turbulence.scale_max",
            [](float a, float b) { return a <= b; }, "above", "scale_min <= scale_max");
    check_camera(c, s.render.camera);
    const MotionBlurSettings& blur = s.render.motion_blur;
    if (c.clean("render.motion_blur") && !(blur.shutter_open <= blur.shutter_close)) {
        c.report("render.motion_blur.shutter_open",
                 format_float(blur.shutter_open) + " is above render.motion_blur.shutter_close (" +
                     format_float(blur.shutter_close) + ") (expected shutter_open <= shutter_close)");
    }
}

}  // namespace

// The rules over the whole scene: the cross-field rules and, for an otherwise
// valid scene (only there the estimate means something), the memory budget.
void check_whole_scene(Checker& c, const Scene& scene)
{
    check_relations(c, scene);
    if (!c.any()) check_budget(c, scene);
}

}  // namespace dragonfire::core::scene_detail
