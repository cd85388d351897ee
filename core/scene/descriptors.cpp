// The descriptor tables of the scene format and the generic reading and
// writing they drive (descriptors.h).
#include "core/scene/descriptors.h"

#include <cstdlib>
#include <type_traits>
#include <utility>

namespace dragonfire::core::scene_detail {
namespace {

// Member pointers: the struct a member belongs to, and its type.
template <auto M>
struct Member;
template <class S, class T, T S::*M>
struct Member<M> {
    using Owner = S;
    using Type = T;
    static T& of(void* object) { return static_cast<S*>(object)->*M; }
    static const T& of(const void* object) { return static_cast<const S*>(object)->*M; }
};

template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};
template <class T>
struct without_optional {
    using type = T;
};
template <class T>
struct without_optional<std::optional<T>> {
    using type = T;
};
template <class T>
struct is_vector : std::false_type {};
template <class T>
struct is_vector<std::vector<T>> : std::true_type {};

// Reading one value -------------------------------------------------------------

template <class T>
void read_value(Checker& c, const Json& v, const std::string& path, const Field& f, T& out)
{
    if constexpr (std::is_same_v<T, bool>) {
        if (auto x = c.boolean(v, path)) out = *x;
    } else if constexpr (std::is_enum_v<T>) {
        const std::string expected = "one of " + join(f.names, "\"");
        if (auto name = c.string(v, path, expected)) {
            const auto found = std::find(f.names.begin(), f.names.end(), *name);
            if (found == f.names.end()) {
                c.report(path, c.describe(v, path) + " is not " + std::string(f.form) + " (expected " + expected +
                                   suggestion(*name, f.names) + ")");
            } else {
                out = static_cast<T>(found - f.names.begin());
            }
        }
    } else if constexpr (std::is_integral_v<T>) {
        if (auto x = c.integer(v, path, f.range)) out = static_cast<T>(*x);
    } else if constexpr (std::is_same_v<T, double>) {
        if (auto x = c.number(v, path, f.range, false)) out = *x;
    } else if constexpr (std::is_same_v<T, float>) {
        if (auto x = c.number(v, path, f.range)) out = static_cast<float>(*x);
    } else if constexpr (std::is_same_v<T, std::string>) {
        if (auto x = c.string(v, path, f.form)) out = std::move(*x);
    } else if constexpr (std::is_same_v<T, glm::vec3>) {
        if (auto x = c.vec3(v, path, *f.vec3)) out = *x;
    } else if constexpr (std::is_same_v<T, AnimatedFloat>) {
        if (auto x = c.animated_float(v, path, f.range)) out = std::move(*x);
    } else if constexpr (std::is_same_v<T, AnimatedVec3>) {
        if (auto x = c.animated_vec3(v, path, *f.vec3)) out = std::move(*x);
    } else if constexpr (is_optional<T>::value) {
        if (f.nullable && v.is_null()) return;  // automatic
        // Set even when the value has a problem: then the scene is not used.
        typename T::value_type value{};
        read_value(c, v, path, f, value);
        out = std::move(value);
    } else if constexpr (std::is_same_v<T, std::vector<float>>) {
        if (!c.array(v, path, f.min_items, f.max_items, f.form)) return;
        std::vector<float> values;
        for (std::size_t i = 0; i < v.size(); ++i) {
            if (auto x = c.number(v[i], element(path, i), f.range)) values.push_back(static_cast<float>(*x));
        }
        if (values.size() == v.size()) out = std::move(values);
    } else if constexpr (is_vector<T>::value) {
        if (!c.array(v, path, f.min_items, f.max_items, f.form)) return;
        out.resize(v.size());
        for (std::size_t i = 0; i < v.size(); ++i) read_object(c, v[i], element(path, i), *f.nested, &out[i]);
    } else {
        read_object(c, v, path, *f.nested, &out);
    }
}

template <auto M>
void read_member(Checker& c, const Json& v, const std::string& path, void* object, const Field& f)
{
    read_value(c, v, path, f, Member<M>::of(object));
}

// Writing one value -------------------------------------------------------------

// A float as a file holds it: the shortest decimal that reads back as the
// same float, so a message quotes a value set in code as a file would show it.
Json float_json(float x)
{
    if (!std::isfinite(x)) return Json(static_cast<double>(x));  // refused as "not a finite number"
    return Json(std::strtod(format_float(x).c_str(), nullptr));
}

Json vec3_json(const glm::vec3& v) { return Json::array({float_json(v.x), float_json(v.y), float_json(v.z)}); }

template <class T>
Json plain_json(const T& value)
{
    if constexpr (std::is_same_v<T, float>) {
        return float_json(value);
    } else {
        return vec3_json(value);
    }
}

template <class T>
Json animated_json(const Animated<T>& value)
{
    const auto& keys = value.keys();
    if (keys.size() == 1) return plain_json(keys.front().second);
    Json list = Json::array();
    for (const auto& [t, v] : keys) list.push_back(Json::array({Json(t), plain_json(v)}));
    return Json::object({{"keyframes", std::move(list)}});
}

template <class T>
std::optional<Json> write_value(const T& value, const Field& f)
{
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string> || std::is_same_v<T, double>) {
        return Json(value);
    } else if constexpr (std::is_enum_v<T>) {
        return Json(std::string(f.names[static_cast<std::size_t>(value)]));
    } else if constexpr (std::is_integral_v<T>) {
        return Json(static_cast<std::int64_t>(value));
    } else if constexpr (std::is_same_v<T, float>) {
        return float_json(value);
    } else if constexpr (std::is_same_v<T, glm::vec3>) {
        return vec3_json(value);
    } else if constexpr (std::is_same_v<T, AnimatedFloat> || std::is_same_v<T, AnimatedVec3>) {
        return animated_json(value);
    } else if constexpr (is_optional<T>::value) {
        if (!value) return std::nullopt;
        return write_value(*value, f);
    } else if constexpr (std::is_same_v<T, std::vector<float>>) {
        Json list = Json::array();
        for (float x : value) list.push_back(float_json(x));
        return list;
    } else if constexpr (is_vector<T>::value) {
        Json list = Json::array();
        for (const auto& item : value) list.push_back(write_object(*f.nested, &item));
        return list;
    } else {
        return write_object(*f.nested, &value);
    }
}

template <auto M>
std::optional<Json> write_member(const void* object, const Field& f)
{
    return write_value(Member<M>::of(object), f);
}

// Row builders ------------------------------------------------------------------

template <auto M>
Field row(std::string_view key, ValueType type)
{
    Field f;
    f.key = key;
    f.type = type;
    f.read = &read_member<M>;
    f.write = &write_member<M>;
    return f;
}

// An integer, a number, or an animated number (null = automatic when optional).
template <auto M>
Field number(std::string_view key, const Range& range)
{
    using T = typename Member<M>::Type;
    using V = typename without_optional<T>::type;
    Field f = row<M>(key, std::is_integral_v<V> ? ValueType::integer : ValueType::number);
    f.range = range;
    f.animatable = std::is_same_v<V, AnimatedFloat>;
    f.nullable = is_optional<T>::value;
    return f;
}

// A vec3, animated or not. An optional animated vec3 may be null (automatic);
// an optional constant one is set only when present.
template <auto M>
Field vec3(std::string_view key, const Vec3Rule& rule)
{
    using T = typename Member<M>::Type;
    Field f = row<M>(key, ValueType::vec3);
    f.vec3 = &rule;
    f.animatable = std::is_same_v<T, AnimatedVec3> || std::is_same_v<T, std::optional<AnimatedVec3>>;
    f.nullable = std::is_same_v<T, std::optional<AnimatedVec3>>;
    return f;
}

template <auto M>
Field flag(std::string_view key)
{
    return row<M>(key, ValueType::boolean);
}

template <auto M>
Field text(std::string_view key, std::string_view expected)
{
    Field f = row<M>(key, ValueType::string);
    f.form = expected;
    return f;
}

// `noun` names one value in "is not <noun>", e.g. "a wind type"; `names`
// in the order of the enum's values. An optional enum may be null (automatic).
template <auto M>
Field choice(std::string_view key, std::span<const std::string_view> names, std::string_view noun)
{
    Field f = row<M>(key, ValueType::enumeration);
    f.nullable = is_optional<typename Member<M>::Type>::value;
    f.names = names;
    f.form = noun;
    return f;
}

template <auto M>
Field numbers(std::string_view key, std::size_t lo, std::size_t hi, std::string_view items, const Range& each)
{
    Field f = row<M>(key, ValueType::number_array);
    f.min_items = lo;
    f.max_items = hi;
    f.form = items;
    f.range = each;
    return f;
}

template <auto M>
Field object(std::string_view key, const Table& table)
{
    Field f = row<M>(key, ValueType::object);
    f.nested = &table;
    return f;
}

template <auto M>
Field objects(std::string_view key, const Table& table, std::size_t lo, std::size_t hi, std::string_view items)
{
    Field f = row<M>(key, ValueType::object_array);
    f.nested = &table;
    f.min_items = lo;
    f.max_items = hi;
    f.form = items;
    return f;
}

template <class S>
const void* prototype()
{
    static const S defaults{};
    return &defaults;
}

// What a missing required key should have been.
std::string expected_of(const Field& f)
{
    if (f.type == ValueType::enumeration) return "one of " + join(f.names, "\"");
    return "an array of " + std::to_string(f.min_items) + " to " + std::to_string(f.max_items) + " " +
           std::string(f.form);
}

// The tables ----------------------------------------------------------------------
//
// To add a key: add the member with its default to core/model/scene.h, then
// one row here, in the order the docs list it: number<&S::member>("key", range)
// (integers, float and double numbers, animated and optional numbers: the
// member's type decides), vec3<...>("key", kPoint / kVelocity / kDirection / kUp / kColor),
// flag, text, choice, numbers (number arrays), object, objects (arrays of
// objects); then .about(thesis symbol, unit, meaning), and where it applies
// .with_note(cross-field rule), .for_types("uniform") or .is_required().
// Range's unit is the one messages show. The default is the struct's own.
// Then run `dragonfire schema --update-doc docs/scene-format.md`.

constexpr Range kWeight = closed(-100.0, 100.0);
constexpr Range kTemperature = above(0.0, 10000.0, "kelvin");
constexpr Range kHeight = closed(0.0, 1000.0, "metres");

constexpr std::string_view kBuoyancyForms[] = {"thesis", "mccaffrey"};  // BuoyancyForm's order
constexpr std::string_view kSourceFrames[] = {"thesis", "emitter"};     // SourceFrame's order
constexpr std::string_view kIntegrators[] = {"euler", "rk2", "rk4"};    // Integrator's order
constexpr std::string_view kJitterForms[] = {"thesis", "spacing"};      // JitterForm's order
using D = DynamicsSettings;
const Field kDynamicsFields[] = {
    number<&D::wind_weight>("wind_weight", kWeight).about("α (5.1)", "", "weight of the wind-field term"),
    number<&D::diffusion_weight>("diffusion_weight", kWeight)
        .about("β (5.1)", "", "weight of the diffusion (Brownian) term"),
    number<&D::source_weight>("source_weight", kWeight).about("γ (5.1)", "", "weight of the inherited source velocity"),
    number<&D::buoyancy_weight>("buoyancy_weight", kWeight).about("δ (5.1)", "", "weight of the buoyancy term"),
    number<&D::thermal_expansion>("thermal_expansion", closed(0.0, 1.0, "1/K"))
        .about("β_t (5.1)", "1/K", "thermal expansion coefficient of the buoyancy term"),
    number<&D::ambient_temperature>("ambient_temperature", kTemperature)
        .about("T_0 (5.1)", "K", "air temperature; points never cool below it"),
    number<&D::gravity>("gravity", closed(0.0, 100.0, "m/s^2"))
        .about("g (eq. 3.2)", "m/s²", "magnitude of gravity; acts along −Y, buoyancy lifts hot points along +Y"),
    number<&D::diffusion>("diffusion", closed(0.0, 1.0, "m/(s^0.5 K)"))
        .about("d(T) (eq. 4.1)", "m/(s^0.5·K)", "Brownian amplitude per unit temperature"),
    number<&D::start_temperature>("start_temperature", kTemperature)
        .about("starttemp (5.2)", "K", "temperature of new points")
        .with_note("≥ `ambient_temperature`"),
    // Its upper bound is max_age, checked with the other cross-field rules.
    number<&D::start_age>("start_age", below(0.0, 1000.0, "seconds"))
        .about("start age (5.2)", "s", "age of new points")
        .with_note("< `max_age`"),
    number<&D::cooling>("cooling", closed(0.0, 1e6, "K/s"))
        .about("c, cooling (5.2, eq. 4.2)", "K/s", "temperature lost per second"),
    number<&D::aging>("aging", above(0.0, 100.0, "seconds of age per second"))
        .about("a, aging (5.2, eq. 4.3)", "s/s", "age gained per second"),
    number<&D::max_age>("max_age", above(0.0, 1000.0, "seconds"))
        .about("age_max / t_max (5.2)", "s", "points older than this die"),
    choice<&D::buoyancy>("buoyancy", kBuoyancyForms, "a buoyancy form")
        .about("c(T, t) (eq. 3.2)", "",
               "`thesis`: β_t g (T − T0) t² as a velocity; `mccaffrey`: rise along McCaffrey's centreline laws; "
               "absent or `null`: `mccaffrey` when an emitter has a `heat_release_rate`, else `thesis` "
               "(docs/model.md deviation 2)"),
    choice<&D::source_frame>("source_frame", kSourceFrames, "a source frame")
        .about("V (3.4)", "",
               "frame of a new point's inherited −V: `emitter`, gas left at rest in still air; `thesis`, −V in the "
               "world (a moving torch trails at 2 V·age; docs/model.md deviation 18)"),
    choice<&D::integrator>("integrator", kIntegrators, "an integrator")
        .about("3.5 step 2", "", "integration scheme per substep: `euler`, `rk2` (midpoint) or `rk4` (classical)"),
    choice<&D::jitter>("jitter", kJitterForms, "a jitter form")
        .about("d(T) (eq. 4.1)", "",
               "Brownian jitter of control points: `spacing`, one increment per frame, at most `jitter_fraction` of "
               "the point's spacing; `thesis`, every substep at full amplitude (docs/model.md deviation 20)"),
    number<&D::jitter_fraction>("jitter_fraction", above(0.0, 10.0))
        .about("", "", "`spacing` jitter: largest per-frame jitter (RMS per axis) as a fraction of a point's spacing"),
};

using Sp = SplineSettings;
const Field kSplineFields[] = {
    number<&Sp::growth>("growth", counted(1, 1000, "frames between new segments"))
        .about("growth (5.2)", "frames", "frames between new segments on each base spline"),
    number<&Sp::control_points>("control_points", counted(0, 64, "per segment"))
        .about("CP_count (5.2)", "", "control points in each new segment"),
    number<&Sp::tension>("tension", above(0.0, 10.0)).about("τ (5.2, eq. 4.6)", "", "Catmull-Rom tension"),
    number<&Sp::sampling>("sampling", counted(2, 10000, "samples per curve piece"))
        .about("S_sampling (5.2)", "", "samples per curve piece when measuring arc length (eq. 4.7)"),
};

constexpr std::string_view kSeparationRules[] = {"puffing", "thesis"};  // SeparationRule's order
using Se = SeparationSettings;
const Field kSeparationFields[] = {
    flag<&Se::enabled>("enabled").about("", "", "whether flames break away at all"),
    number<&Se::persistent_height>("persistent_height", kHeight)
        .about("H_p (5.2)", "m", "below it the flame never separates"),
    number<&Se::intermittent_height>("intermittent_height", kHeight)
        .about("H_i (5.2)", "m", "top of the intermittent region")
        .with_note("> `persistent_height`"),
    number<&Se::max_height>("max_height", kHeight)
        .about("H_max (5.2)", "m", "at a test above it the flame always separates; with `puffing` it is held there between tests")
        .with_note("> `persistent_height`"),
    number<&Se::plume_lifetime>("plume_lifetime", closed(0.0, 60.0, "seconds"))
        .about("A (5.2)", "s", "life-span scale of separated plumes, A·i³"),
    number<&Se::frequency>("frequency", above(0.0, 1000.0, "Hz, or null for automatic"))
        .about("f (eq. 3.3)", "Hz", "breakaway frequency; `null` or absent: 0.5·sqrt(g / 2r) per emitter"),
    choice<&Se::rule>("rule", kSeparationRules, "a separation rule")
        .about("D(h) (eq. 3.3)", "",
               "how a due test is decided: `puffing`, past a pinch height drawn from N(μ, σ), held at "
               "`max_height` between tests; `thesis`, eq. 3.3 from H_i on (docs/model.md deviation 10)"),
};

constexpr std::string_view kFireSamplings[] = {"coherent", "redraw"};  // FireSampling's order
using F = FireSettings;
const Field kFireFields[] = {
    number<&F::particles_per_segment>("particles_per_segment", counted(0, 10000000))
        .about("fire density (5.2)", "", "fire particles per segment: born per segment's worth of growth (`coherent`), candidates tested (`redraw`)"),
    numbers<&F::profile>("profile", 2, 4096, "numbers in [0, 1], normalized radii from base to tip",
                         closed(0.0, 1.0, "normalized radius"))
        .about("profile (3.7)", "", "normalized flame radius at evenly spaced heights, base to tip"),
    number<&F::radius_scale>("radius_scale", above(0.0, 100.0, "multiples of the emitter radius"))
        .about("", "", "the profile's unit radius as a multiple of the emitter radius"),
    number<&F::spread_rate>("spread_rate", closed(0.0, 10.0, "metres of radius per metre of arc"))
        .about("", "m/m",
               "a jet's widening: radius added per metre along the flame (a free turbulent jet spreads at about 0.1); "
               "0 keeps the profile's width"),
    choice<&F::sampling>("sampling", kFireSamplings, "a fire sampling")
        .about("3.7", "",
               "`coherent`: persistent particles with ids that rise with the gas; `redraw`: the thesis' rejection "
               "sampling afresh every frame (it boils)"),
};

using E = EmitterSettings;
constexpr std::string_view kImagePath = "a path to a grayscale image file, relative to the scene file's folder";

// A profile image's path is kept for the loader (this layer opens no file): a
// string that can name a file, so neither empty nor holding a NUL. `profile`
// is read before it (table order), so a scene giving both is refused here.
void read_image_path(Checker& c, const Json& v, const std::string& path, void* object, const Field& f)
{
    if (v.is_string() && (v.get_ref<const std::string&>().empty() ||
                          v.get_ref<const std::string&>().find('\0') != std::string::npos)) {
        c.report(path, c.describe(v, path) + " is not a file name (expected " + std::string(kImagePath) + ")");
        Member<&E::profile_image>::of(object) = std::string();  // set: the scene is not used
        return;
    }
    read_member<&E::profile_image>(c, v, path, object, f);
    if (Member<&E::profile>::of(object)) {
        c.report(path, "is given with `profile` (expected one of `profile` or `profile_image`, not both)");
    }
}

Field image_path_row()
{
    Field f = text<&E::profile_image>("profile_image", kImagePath);
    f.read = &read_image_path;
    return f;
}

const Field kEmitterFields[] = {
    text<&E::name>("name", "a string label").about("name", "", "label for messages and statistics"),
    vec3<&E::position>("position", kPoint).about("O (Origin)", "m", "centre of the burning surface"),
    vec3<&E::velocity>("velocity", kVelocity)
        .about("v", "m/s",
               "source velocity new points inherit; absent or `null`: derived from the `position` keyframes"),
    number<&E::splines>("splines", counted(1, 1000)).about("n (Density)", "", "base splines this emitter emits"),
    number<&E::radius>("radius", above(0.0, 100.0, "metres")).about("r", "m", "radius of the burning surface"),
    number<&E::heat_release_rate>("heat_release_rate", above(0.0, 1e7, "kW, or null for none"))
        .about("Q", "kW",
               "heat-release rate; when given, flame height, H_p, H_i, gas speed and f follow from Q and D = 2r "
               "(docs/model.md \"Calibration from a heat-release rate\"); explicit keys still override"),
    numbers<&E::profile>("profile", 2, 4096, "numbers in [0, 1], normalized radii from base to tip",
                         closed(0.0, 1.0, "normalized radius"))
        .about("profile (3.7)", "", "this emitter's flame profile, as `fire.profile`; absent: `fire.profile`"),
    image_path_row()
        .about("profile (3.7)", "",
               "a flame silhouette, bright on dark, whose rows give this emitter's profile (see below); absent: none")
        .with_note("not with `profile`"),
};

constexpr std::string_view kWindTypes[] = {"uniform", "source", "sink", "vortex"};
constexpr std::string_view kCircular = "source sink vortex";
using W = WindSettings;
const Field kWindFields[] = {
    choice<&W::type>("type", kWindTypes, "a wind type").about("", "", "kind of field").is_required(),
    number<&W::strength>("strength", closed(-1e4, 1e4, "m/s for uniform, m^2/s for circular fields"))
        .about("", "m/s (uniform), m²/s (circular)", "magnitude of the field"),
    vec3<&W::direction>("direction", kDirection).about("", "", "blowing direction").for_types("uniform"),
    vec3<&W::origin>("origin", kPoint).about("", "m", "a point on the field's axis").for_types(kCircular),
    vec3<&W::axis>("axis", kDirection).about("", "", "the field's axis").for_types(kCircular),
    // At least 1 mm: a field's speed at its core, strength / (2 pi core_radius), stays bounded.
    number<&W::core_radius>("core_radius", closed(1e-3, 1000.0, "metres"))
        .about("", "m", "within it the 1/r law near the axis becomes linear")
        .for_types(kCircular),
};

using C = CameraSettings;
const Field kCameraFields[] = {
    vec3<&C::position>("position", kPoint).about("", "m", "eye point"),
    vec3<&C::look_at>("look_at", kPoint).about("", "m", "point the camera looks at").with_note("≠ `position`"),
    vec3<&C::up>("up", kUp).about("", "", "up direction").with_note("not parallel to the view direction"),
    number<&C::fov>("fov", open(0.0, 180.0, "degrees, vertical")).about("", "degrees", "vertical field of view"),
};

const Table& camera_table()
{
    static const Table table("render.camera", kCameraFields, &prototype<CameraSettings>);
    return table;
}

// LF02's level-1 flow noise (docs/model.md "Noise levels"). Keep speed x the
// scene's length / scale below about 1e5 cells: the noise lattice coordinate is
// a float.
using FN = FlowNoiseSettings;
const Field kFlowNoiseFields[] = {
    number<&FN::amplitude>("amplitude", closed(0.0, 10.0, "m/s"))
        .about("A (3.2 item 5)", "m/s", "RMS of each component of the flow-noise velocity; 0: off (the thesis' dynamics)"),
    number<&FN::scale>("scale", closed(0.001, 100.0, "metres")).about("L", "m", "size of the swirls"),
    number<&FN::speed>("speed", closed(0.0, 100.0, "m/s"))
        .about("U", "m/s", "the pattern rises along +Y at this speed and renews itself over scale / speed; 0 freezes it"),
};

const Table& flow_noise_table()
{
    static const Table table("noise.flow", kFlowNoiseFields, &prototype<FlowNoiseSettings>);
    return table;
}

// LF02's level-2 turbulence (docs/model.md "Noise levels"). scale_min <=
// scale_max is a cross-field rule (rules.cpp).
using TN = TurbulenceSettings;
const Field kTurbulenceFields[] = {
    number<&TN::amplitude>("amplitude", closed(0.0, 10.0, "metres"))
        .about("A (3.2 item 6)", "m",
               "RMS of each component of the displacement of coherent fire particles; 0: off"),
    number<&TN::scale_max>("scale_max", closed(0.001, 100.0, "metres")).about("ℓ_max", "m", "largest eddy"),
    number<&TN::scale_min>("scale_min", closed(0.001, 100.0, "metres"))
        .about("ℓ_min", "m", "smallest eddy; the lattice particles read is ℓ_min / 2 fine")
        .with_note("≤ `scale_max`"),
    number<&TN::speed>("speed", closed(0.0, 100.0, "m/s"))
        .about("U", "m/s", "speed of the largest eddies: they turn over in scale_max / speed, smaller ones faster; 0 freezes them"),
};

const Table& turbulence_table()
{
    static const Table table("noise.turbulence", kTurbulenceFields, &prototype<TurbulenceSettings>);
    return table;
}

using N = NoiseSettings;
const Field kNoiseFields[] = {
    object<&N::flow>("flow", flow_noise_table()).about("", "", "level 1: flow noise carried up the flame; see `noise.flow`"),
    object<&N::turbulence>("turbulence", turbulence_table())
        .about("", "", "level 2: turbulence that displaces the fire particles; see `noise.turbulence`"),
};

const Table& noise_table()
{
    static const Table table("noise", kNoiseFields, &prototype<NoiseSettings>);
    return table;
}

// Soot puffs (docs/model.md "Smoke"). The memory budget (budget.cpp) bounds
// rate x lifetime x sources.
using SM = SmokeSettings;
const Field kSmokeFields[] = {
    flag<&SM::enabled>("enabled").about("", "", "emit and render smoke; off: nothing of it runs"),
    number<&SM::rate>("rate", closed(0.0, 1e6, "particles per second"))
        .about("", "1/s", "puffs per second leaving each attached flame's tip and each separated plume"),
    number<&SM::lifetime>("lifetime", above(0.0, 3600.0, "seconds"))
        .about("", "s", "mean life of a puff (each lives 0.75 to 1.25 times this); it fades in and out"),
    number<&SM::density>("density", closed(0.0, 100.0, "optical depth"))
        .about("", "", "optical depth through a puff's centre at birth; falls as 1/size² as it grows"),
    number<&SM::size>("size", above(0.0, 100.0, "metres")).about("", "m", "puff diameter at birth"),
    number<&SM::growth>("growth", closed(0.0, 100.0, "m/s")).about("", "m/s", "puff diameter growth per second of age"),
    number<&SM::rise_speed>("rise_speed", closed(0.0, 100.0, "m/s"))
        .about("", "m/s", "buoyant rise at birth, on top of the wind fields and `noise.flow`"),
    number<&SM::rise_decay>("rise_decay", above(0.0, 1e4, "seconds"))
        .about("", "s", "e-folding time of the rise: it slows as the soot mixes with cold air"),
    number<&SM::turbulence>("turbulence", closed(0.0, 10.0, "m/s"))
        .about("", "m/s",
               "RMS of each component of the puffs' own divergence-free eddies, 4 × `size` across, rising with "
               "them; 0: none"),
    vec3<&SM::color>("color", kColor).about("", "", "linear RGB of an opaque puff (soot is dark: about 0.05)"),
};

const Table& smoke_table()
{
    static const Table table("smoke", kSmokeFields, &prototype<SmokeSettings>);
    return table;
}

// Volume grids (docs/volumes.md). The voxel count, which depends on where the
// fire goes, is bounded per frame (kMaxVolumeVoxels, core/render/volume_grid.h).
using VO = VolumeSettings;
const Field kVolumeFields[] = {
    number<&VO::voxel_size>("voxel_size", above(0.0, 10.0, "metres"))
        .about("", "m", "edge of a voxel of the `--volumes` grids; the grid covers the frame's fire and smoke"),
    flag<&VO::half>("half").about("", "", "store the VDB's float grids as 16-bit half floats (half the file size)"),
};

const Table& volume_table()
{
    static const Table table("volume", kVolumeFields, &prototype<VolumeSettings>);
    return table;
}

using VR = VolumeRenderSettings;
const Field kVolumeRenderFields[] = {
    number<&VR::step>("step", closed(0.05, 4.0, "voxels"))
        .about("", "voxels", "distance between a ray's samples; smaller is smoother and slower"),
    number<&VR::density_absorption>("density_absorption", closed(0.0, 1000.0))
        .about("", "", "how much the fire dims the light behind it, per unit of its coverage (0: it only glows)"),
    number<&VR::soot_absorption>("soot_absorption", closed(0.0, 1e6))
        .about("", "",
               "a smoke puff's optical depth through its centre, per unit of its `density` (1: as the splatter "
               "draws it)"),
};

const Table& volume_render_table()
{
    static const Table table("render.volume", kVolumeRenderFields, &prototype<VolumeRenderSettings>);
    return table;
}

using MB = MotionBlurSettings;
const Field kMotionBlurFields[] = {
    flag<&MB::enabled>("enabled")
        .about("", "", "streak the fire and smoke along their velocity while the shutter is open, in both renderers"),
    number<&MB::shutter_open>("shutter_open", closed(-1.0, 1.0, "frames"))
        .about("", "frames", "when the shutter opens, from the frame's instant (−0.25 with 0.25: a 180° shutter)"),
    number<&MB::shutter_close>("shutter_close", closed(-1.0, 1.0, "frames"))
        .about("", "frames", "when it closes; not before `shutter_open`"),
};

const Table& motion_blur_table()
{
    static const Table table("render.motion_blur", kMotionBlurFields, &prototype<MotionBlurSettings>);
    return table;
}

using R = RenderSettings;
constexpr std::string_view kColorModes[] = {"ramp", "blackbody"};
constexpr std::string_view kRenderModes[] = {"splat", "volume"};
const Field* render_fields()
{
    static const Field fields[] = {
        number<&R::width>("width", counted(1, 16384, "pixels")).about("", "pixels", "image width"),
        number<&R::height>("height", counted(1, 16384, "pixels")).about("", "pixels", "image height"),
        object<&R::camera>("camera", camera_table()).about("", "", "see `render.camera`"),
        number<&R::particle_size>("particle_size", above(0.0, 100.0, "metres"))
            .about("", "m", "billboard diameter of a fire particle"),
        number<&R::exposure>("exposure", closed(0.0, 1e6)).about("", "", "brightness multiplier"),
        vec3<&R::background>("background", kColor)
            .about("", "", "absent: the PNG is transparent where there is no fire; set: the PNG is opaque, fire "
                           "composited over this colour (the EXR is always transparent, premultiplied)"),
        flag<&R::darkening>("darkening").about("sh_dark (5.2)", "", "colder particles render darker"),
        flag<&R::alpha_by_age>("alpha_by_age").about("sh_alpha (5.2)", "", "older particles render more transparent"),
        choice<&R::color>("color", kColorModes, "a colour mode")
            .about("", "",
                   "`ramp`: fixed hues by (T − T0)/(Ti − T0), darkened by `darkening`; `blackbody`: Planck's law "
                   "through the CIE 1931 2° observer to linear Rec.709, intensity by Planck radiance"),
        number<&R::white_temperature>("white_temperature", closed(500.0, 40000.0, "kelvin"))
            .about("", "K",
                   "blackbody only: colours Bradford-adapted so a blackbody at this temperature is white; null: "
                   "no adaptation (D65 white)"),
        number<&R::blackbody_exposure>("blackbody_exposure", closed(-30.0, 30.0, "stops"))
            .about("", "stops",
                   "blackbody only: a particle at Ti emits 2^stops (capped at 1 per particle), cooler ones by "
                   "Planck radiance relative to Ti; `exposure` then scales the accumulated sum before the tone curve"),
        flag<&R::png>("png").about("", "", "write `frames/frame.NNNN.png`"),
        flag<&R::exr>("exr").about("", "", "write `frames/frame.NNNN.exr`"),
        flag<&R::passes>("passes")
            .about("", "",
                   "the EXR also holds the passes `Z` (m), `temperature.Y` (K), `motion.X`/`motion.Y` (pixels per "
                   "frame), `emission.R/G/B` and `smoke.A` (docs/rendering.md \"Passes\"); off: R G B A only"),
        choice<&R::mode>("mode", kRenderModes, "a render mode")
            .about("", "",
                   "`splat`: the fire particles as soft discs (thesis 4.8); `volume`: emission-absorption ray "
                   "marching of the frame's `volume` grid (docs/rendering.md \"Volume rendering\")"),
        object<&R::volume>("volume", volume_render_table()).about("", "", "see `render.volume`"),
        object<&R::motion_blur>("motion_blur", motion_blur_table()).about("", "", "see `render.motion_blur`"),
    };
    return fields;
}
constexpr std::size_t kRenderFieldCount = 17;

const Table& table_of(std::string_view name);

const Field* scene_fields()
{
    static const Field fields[] = {
        number<&Scene::seed>("seed", counted(0, 4294967295.0))
            .about("", "", "seed of every random draw; same seed, same output"),
        number<&Scene::frames>("frames", counted(1, 100000)).about("", "frames", "number of frames to simulate"),
        // At least 1 fps: dt = 1 / (fps * substeps) and the scene's length, frames / fps, stay small and finite.
        number<&Scene::fps>("fps", closed(1.0, 1000.0, "frames per second"))
            .about("", "1/s", "frames per second of scene time"),
        number<&Scene::substeps>("substeps", counted(1, 100, "Euler substeps per frame"))
            .about("(Δt)", "", "Euler substeps per frame, dt = 1/(fps·substeps)"),
        object<&Scene::dynamics>("dynamics", table_of("dynamics")).about("", "", "equation 4.1 and amortization"),
        object<&Scene::spline>("spline", table_of("spline")).about("", "", "base splines"),
        object<&Scene::separation>("separation", table_of("separation"))
            .about("", "", "flame separation and flicker"),
        object<&Scene::fire>("fire", table_of("fire")).about("", "", "fire particles"),
        object<&Scene::noise>("noise", noise_table()).about("", "", "LF02's procedural noise"),
        object<&Scene::smoke>("smoke", smoke_table()).about("", "", "soot puffs leaving the flame"),
        objects<&Scene::emitters>("emitters", table_of("emitters[i]"), 1, 1000, "emitter objects")
            .about("", "", "flame sources")
            .is_required(),
        objects<&Scene::wind>("wind", table_of("wind[i]"), 0, 64, "wind field objects").about("", "", "wind fields"),
        object<&Scene::render>("render", table_of("render")).about("", "", "image output"),
        object<&Scene::volume>("volume", volume_table()).about("", "", "volume grids written by `--volumes`"),
    };
    return fields;
}
constexpr std::size_t kSceneFieldCount = 14;

const Table& table_of(std::string_view name)
{
    static const Table dynamics("dynamics", kDynamicsFields, &prototype<DynamicsSettings>);
    static const Table spline("spline", kSplineFields, &prototype<SplineSettings>);
    static const Table separation("separation", kSeparationFields, &prototype<SeparationSettings>);
    static const Table fire("fire", kFireFields, &prototype<FireSettings>);
    static const Table emitter("emitters[i]", kEmitterFields, &prototype<EmitterSettings>);
    static const Table wind("wind[i]", kWindFields, &prototype<WindSettings>, "type");
    static const Table render("render", std::span<const Field>(render_fields(), kRenderFieldCount),
                              &prototype<RenderSettings>);
    for (const Table* t : {&dynamics, &spline, &separation, &fire, &emitter, &wind, &render}) {
        if (t->name == name) return *t;
    }
    return camera_table();
}

// Keys of `table` that apply to the discriminated type `type`, in table order.
std::vector<std::string_view> applicable_keys(const Table& table, std::string_view type)
{
    std::vector<std::string_view> keys;
    for (const Field& f : table.fields) {
        if (f.applies_to(type)) keys.push_back(f.key);
    }
    return keys;
}

}  // namespace

bool Field::applies_to(std::string_view type) const
{
    if (types.empty()) return true;
    for (std::size_t at = 0; at < types.size();) {
        std::size_t end = types.find(' ', at);
        if (end == std::string_view::npos) end = types.size();
        if (types.substr(at, end - at) == type) return true;
        at = end + 1;
    }
    return false;
}

Table::Table(std::string_view name_, std::span<const Field> fields_, const void* (*prototype_)(),
             std::string_view discriminator_)
    : name(name_), fields(fields_), prototype(prototype_), discriminator(discriminator_)
{
    for (const Field& f : fields) keys.push_back(f.key);
}

const Field* Table::field(std::string_view key) const
{
    for (const Field& f : fields) {
        if (f.key == key) return &f;
    }
    return nullptr;
}

const Table& scene_table()
{
    static const Table table("scene", std::span<const Field>(scene_fields(), kSceneFieldCount), &prototype<Scene>);
    return table;
}

std::vector<const Table*> all_tables()
{
    return {&scene_table(),        &table_of("dynamics"), &table_of("spline"), &table_of("separation"),
            &table_of("fire"),     &noise_table(),        &flow_noise_table(),    &turbulence_table(),
            &smoke_table(),
            &table_of("emitters[i]"), &table_of("wind[i]"), &table_of("render"), &camera_table(),
            &volume_render_table(), &motion_blur_table(), &volume_table()};
}

void read_object(Checker& c, const Json& v, const std::string& path, const Table& table, void* object)
{
    ParamReader reader(c, v, path, table.keys);
    if (!reader.ok()) return;
    // A discriminated object (wind): once its type is known, a key of another type is a mistake worth naming.
    std::string type;
    for (const Field& f : table.fields) {
        const Json* value = reader.find(f.key);
        const std::string key_path = child(path, f.key);
        if (value == nullptr) {
            if (f.required) c.report(key_path, "missing (expected " + expected_of(f) + ")");
            continue;
        }
        if (!type.empty() && !f.applies_to(type)) {
            c.report(key_path, "not used by a " + type + " field (expected only " +
                                   join(applicable_keys(table, type)) + ")");
            continue;
        }
        f.read(c, *value, key_path, object, f);
        if (f.key == table.discriminator && value->is_string() &&
            std::find(f.names.begin(), f.names.end(), value->get_ref<const std::string&>()) != f.names.end()) {
            type = value->get<std::string>();
        }
    }
    reader.finish();
}

Json write_object(const Table& table, const void* object)
{
    Json out = Json::object();
    std::string type;
    for (const Field& f : table.fields) {
        if (!type.empty() && !f.applies_to(type)) continue;
        std::optional<Json> value = f.write(object, f);
        if (!value) continue;
        if (f.key == table.discriminator) type = value->get<std::string>();
        out[std::string(f.key)] = std::move(*value);
    }
    return out;
}

Scene read_scene(Checker& c, const Json& root)
{
    Scene scene;
    read_object(c, root, "", scene_table(), &scene);
    return scene;
}

Json write_scene(const Scene& scene) { return write_object(scene_table(), &scene); }

}  // namespace dragonfire::core::scene_detail
