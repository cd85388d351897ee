// dragonfire._dragonfire: the public C++17 API (include/dragonfire) for
// Python. Only "dragonfire/..." headers: the binding is a client like any
// other (tests/include_rule.cmake). docs/python.md describes what Python sees.
#include "dragonfire/dragonfire.h"

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/filesystem.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace nb = nanobind;
using namespace nb::literals;

namespace {

const char* kind_name(dragonfire::Error::Kind kind)
{
    switch (kind) {
    case dragonfire::Error::Kind::scene: return "scene";
    case dragonfire::Error::Kind::backend: return "backend";
    case dragonfire::Error::Kind::io: return "io";
    }
    return "unknown";
}

std::vector<std::string> problem_lines(const std::vector<dragonfire::Problem>& problems)
{
    std::vector<std::string> lines;
    lines.reserve(problems.size());
    for (const dragonfire::Problem& problem : problems) lines.push_back(problem.line());
    return lines;
}

// The exception classes live in Python (dragonfire/_errors.py), so they are
// ordinary classes with documented attributes; this raises one of them.
void raise_python(const char* class_name, const nb::object& instance_args)
{
    nb::object cls = nb::module_::import_("dragonfire._errors").attr(class_name);
    nb::object instance = cls(*instance_args);
    PyErr_SetObject(cls.ptr(), instance.ptr());
}

void translate_error(const std::exception_ptr& error, void*)
{
    try {
        std::rethrow_exception(error);
    } catch (const dragonfire::SceneError& e) {
        raise_python("SceneError", nb::make_tuple(e.what(), problem_lines(e.problems())));
    } catch (const dragonfire::Error& e) {
        raise_python("Error", nb::make_tuple(e.what(), kind_name(e.kind())));
    }
}

// numpy array that owns a copy of `values` (capsule frees it with the array).
template <class T>
nb::object numpy_copy(std::vector<T> values, std::vector<std::size_t> shape)
{
    auto* owned = new std::vector<T>(std::move(values));
    nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return nb::cast(nb::ndarray<nb::numpy, T>(owned->data(), shape.size(), shape.data(), owner));
}

nb::object numpy_copy(dragonfire::View<float> view)
{
    return numpy_copy(std::vector<float>(view.begin(), view.end()), {view.size()});
}

nb::tuple vec3_tuple(const dragonfire::Vec3& v) { return nb::make_tuple(v[0], v[1], v[2]); }

// The C++ Simulation allows one call at a time; with the GIL released during
// step() and render(), Python threads could overlap calls on one object.
// Refuse the overlap with an exception instead of racing.
struct PySimulation {
    dragonfire::Simulation sim;
    std::atomic<bool> busy{false};
    explicit PySimulation(const dragonfire::Scene& scene, const dragonfire::SimulationOptions& options)
        : sim(scene, options)
    {
    }
};

class BusyGuard {
public:
    explicit BusyGuard(PySimulation& s) : flag_(s.busy)
    {
        if (flag_.exchange(true)) {
            throw std::runtime_error(
                "Simulation is in use by another thread (expected one call at a time per Simulation)");
        }
    }
    ~BusyGuard() { flag_ = false; }
    BusyGuard(const BusyGuard&) = delete;
    BusyGuard& operator=(const BusyGuard&) = delete;

private:
    std::atomic<bool>& flag_;
};

std::string device_text(const nb::handle& device)
{
    if (device.is_none()) return "";
    if (nb::isinstance<nb::int_>(device)) return std::to_string(nb::cast<long long>(device));
    if (nb::isinstance<nb::str>(device)) return nb::cast<std::string>(device);
    throw nb::type_error("device: expected an index (int), a name substring (str) or None");
}

// A view's float columns by name, in the order Python's dict lists them; the
// uint64 id column follows them.
template <class ParticleView>
using FloatColumns = std::initializer_list<std::pair<const char*, dragonfire::View<float> ParticleView::*>>;

template <class ParticleView>
nb::dict columns_dict(const ParticleView& view, FloatColumns<ParticleView> columns)
{
    nb::dict out;
    for (const auto& [name, column] : columns) out[name] = numpy_copy(view.*column);
    out["id"] = numpy_copy(std::vector<std::uint64_t>(view.id.begin(), view.id.end()), {view.id.size()});
    return out;
}

nb::dict fire_particles(PySimulation& s)
{
    using dragonfire::FireView;
    BusyGuard guard(s);
    return columns_dict<FireView>(s.sim.fire(), {{"x", &FireView::x},
                                                 {"y", &FireView::y},
                                                 {"z", &FireView::z},
                                                 {"temperature", &FireView::temperature},
                                                 {"age", &FireView::age},
                                                 {"vx", &FireView::vx},
                                                 {"vy", &FireView::vy},
                                                 {"vz", &FireView::vz}});
}

nb::dict smoke_particles(PySimulation& s)
{
    using dragonfire::SmokeView;
    BusyGuard guard(s);
    return columns_dict<SmokeView>(s.sim.smoke(), {{"x", &SmokeView::x},
                                                   {"y", &SmokeView::y},
                                                   {"z", &SmokeView::z},
                                                   {"vx", &SmokeView::vx},
                                                   {"vy", &SmokeView::vy},
                                                   {"vz", &SmokeView::vz},
                                                   {"temperature", &SmokeView::temperature},
                                                   {"age", &SmokeView::age},
                                                   {"size", &SmokeView::size},
                                                   {"density", &SmokeView::density}});
}

nb::dict spline_dict(const dragonfire::SkeletonSpline& spline)
{
    const std::size_t n = spline.points.size();
    std::vector<float> position, velocity, temperature, age;
    std::vector<bool> end_point_flags;
    std::vector<std::uint32_t> point_id;
    position.reserve(3 * n);
    velocity.reserve(3 * n);
    for (const dragonfire::SkeletonPoint& p : spline.points) {
        position.insert(position.end(), p.position.begin(), p.position.end());
        velocity.insert(velocity.end(), p.velocity.begin(), p.velocity.end());
        temperature.push_back(p.temperature);
        age.push_back(p.age);
        end_point_flags.push_back(p.end_point);
        point_id.push_back(p.id);
    }
    // std::vector<bool> has no data(); numpy bools are one byte each.
    std::vector<std::uint8_t> end_point(end_point_flags.begin(), end_point_flags.end());
    nb::dict out;
    out["id"] = spline.id;
    out["emitter"] = spline.emitter;
    out["separated"] = spline.separated;
    out["position"] = numpy_copy(std::move(position), {n, 3});
    out["velocity"] = numpy_copy(std::move(velocity), {n, 3});
    out["temperature"] = numpy_copy(std::move(temperature), {n});
    out["age"] = numpy_copy(std::move(age), {n});
    out["end_point"] = numpy_copy(std::move(end_point), {n}).attr("astype")("bool");
    out["point_id"] = numpy_copy(std::move(point_id), {n});
    return out;
}

nb::list splines(PySimulation& s)
{
    BusyGuard guard(s);
    nb::list out;
    for (const dragonfire::SkeletonSpline& spline : s.sim.skeleton()) out.append(spline_dict(spline));
    return out;
}

nb::dict stats(PySimulation& s)
{
    BusyGuard guard(s);
    const dragonfire::FrameStats st = s.sim.stats();
    nb::dict out;
    out["frame"] = st.frame;
    out["time"] = st.time;
    out["attached_splines"] = st.attached_splines;
    out["separated_splines"] = st.separated_splines;
    out["segments"] = st.segments;
    out["control_points"] = st.control_points;
    out["fire_particles"] = st.fire_particles;
    out["smoke_particles"] = st.smoke_particles;
    out["separations"] = st.separations;
    out["flame_length"] = st.flame_length;
    out["fire_centroid"] = vec3_tuple(st.fire_centroid);
    out["fire_bbox"] = nb::make_tuple(vec3_tuple(st.fire_bbox_min), vec3_tuple(st.fire_bbox_max));
    return out;
}

nb::object render(PySimulation& s)
{
    BusyGuard guard(s);
    const std::size_t width = static_cast<std::size_t>(s.sim.width());
    const std::size_t height = static_cast<std::size_t>(s.sim.height());
    std::vector<float> rgba(width * height * 4);
    {
        nb::gil_scoped_release unlocked;
        s.sim.render(rgba.data(), rgba.size());
    }
    return numpy_copy(std::move(rgba), {height, width, 4});
}

void bind_scene(nb::module_& m)
{
    using dragonfire::Scene;
    nb::class_<Scene>(m, "Scene", "Every parameter of the model (docs/scene-format.md); the defaults when built empty.")
        .def(nb::init<>())
        .def_static(
            "from_file", [](const std::filesystem::path& path) { return Scene::from_file(path.string()); }, "path"_a,
            "Read and validate a scene file; raises SceneError with every problem.")
        .def_static("from_json", &Scene::from_json, "text"_a,
                    "Read and validate a scene from JSON text; raises SceneError with every problem.")
        .def_static(
            "from_dict",
            [](nb::handle scene) {
                nb::object text = nb::module_::import_("json").attr("dumps")(scene);
                return Scene::from_json(nb::cast<std::string>(text));
            },
            "scene"_a, "Read and validate a scene from a dict shaped like the JSON file (via json.dumps).")
        .def("problems", [](const Scene& s) { return problem_lines(s.problems()); },
             "Every problem as a 'path: message' line, as `dragonfire validate` prints it; empty when valid.")
        .def("validate", &Scene::validate, "Raise SceneError when problems() is not empty.")
        .def("copy", [](const Scene& s) { return Scene(s); }, "An independent copy.")
        .def("__copy__", [](const Scene& s) { return Scene(s); })
        .def("__deepcopy__", [](const Scene& s, nb::handle) { return Scene(s); }, "memo"_a)
        .def_prop_rw("frames", &Scene::frames, &Scene::set_frames,
                     "Frames to simulate (checked by validate() and Simulation, like --frames).")
        .def_prop_rw("seed", &Scene::seed, &Scene::set_seed, "Random seed (like --seed).")
        .def_prop_ro("fps", &Scene::fps)
        .def_prop_ro("particles_per_segment", &Scene::particles_per_segment)
        .def_prop_ro("width", &Scene::width, "Render width, pixels.")
        .def_prop_ro("height", &Scene::height, "Render height, pixels.");
}

void bind_simulation(nb::module_& m)
{
    nb::class_<PySimulation>(m, "Simulation", "A running simulation of one scene on one backend.")
        .def(
            "__init__",
            [](PySimulation* self, const dragonfire::Scene& scene, const std::string& backend, int threads,
               nb::handle device, bool relaxed_math) {
                dragonfire::SimulationOptions options;
                options.backend = backend;
                options.threads = threads;
                options.device = device_text(device);
                options.relaxed_math = relaxed_math;
                new (self) PySimulation(scene, options);
            },
            "scene"_a, "backend"_a = "auto", "threads"_a = 0, "device"_a = nb::none(), "relaxed_math"_a = false,
            "Validate the scene (SceneError) and start the backend (Error of kind 'backend'). The scene is copied.")
        .def(
            "step",
            [](PySimulation& s) {
                BusyGuard guard(s);
                nb::gil_scoped_release unlocked;
                s.sim.step();
            },
            "Simulate the next frame (releases the GIL).")
        .def_prop_ro("frame", [](PySimulation& s) { BusyGuard g(s); return s.sim.frame(); },
                     "Frames simulated so far (1-based number of the current frame; 0 before the first step).")
        .def_prop_ro("time", [](PySimulation& s) { BusyGuard g(s); return s.sim.time(); },
                     "Time at the end of the current frame, s.")
        .def_prop_ro("backend", [](PySimulation& s) { BusyGuard g(s); return s.sim.backend(); },
                     "The backend that runs it: 'serial', 'openmp' or 'opencl'.")
        .def_prop_ro("width", [](PySimulation& s) { return s.sim.width(); })
        .def_prop_ro("height", [](PySimulation& s) { return s.sim.height(); })
        .def("fire_particles", &fire_particles,
             "The current frame's fire particles: a dict of 1-D numpy arrays, float32 x, y, z, temperature, age, "
             "vx, vy, vz (m/s) and uint64 id (spline id << 32 | particle index; a coherent particle keeps it "
             "across frames), copies that stay valid after the next step().")
        .def("smoke_particles", &smoke_particles,
             "The current frame's soot puffs (empty unless the scene sets smoke.enabled): a dict of 1-D numpy "
             "arrays, float32 x, y, z, vx, vy, vz (m/s), temperature, age, size (m, diameter), density (optical "
             "depth through the centre) and uint64 id (top bit set; kept across frames), copies.")
        .def("splines", &splines,
             "The current skeleton: a list of dicts (id, emitter, separated, and numpy arrays position (N,3), "
             "velocity (N,3), temperature, age, end_point, point_id), copies.")
        .def("stats", &stats, "The current frame's stats.jsonl fields (less timings and backend) as a dict.")
        .def("render", &render,
             "Render the current frame: a new height x width x 4 float32 array, premultiplied linear RGBA, "
             "top row first (releases the GIL).")
        .def(
            "write_frame",
            [](PySimulation& s, const std::filesystem::path& out_dir, bool images, bool particles, bool volumes) {
                BusyGuard guard(s);
                const std::string dir = out_dir.string();
                nb::gil_scoped_release unlocked;
                s.sim.write_frame(dir, dragonfire::FrameOutputs{images, particles, volumes});
            },
            "out_dir"_a, "images"_a = true, "particles"_a = false, "volumes"_a = false,
            "Write the current frame's outputs into out_dir with the CLI's writers and names (releases the GIL).")
        .def(
            "save_state",
            [](PySimulation& s) {
                BusyGuard guard(s);
                const std::vector<std::uint8_t> state = s.sim.save_state();
                return nb::bytes(reinterpret_cast<const char*>(state.data()), state.size());
            },
            "The whole state after the current frame: the bytes of a .dfstate checkpoint (docs/checkpoints.md).")
        .def(
            "restore_state",
            [](PySimulation& s, const nb::bytes& state) {
                BusyGuard guard(s);
                const auto* begin = reinterpret_cast<const std::uint8_t*>(state.c_str());
                s.sim.restore_state(std::vector<std::uint8_t>(begin, begin + state.size()));
            },
            "state"_a,
            "Continue from save_state()'s bytes of a simulation of the same scene and seed: the next step() makes "
            "the frame after theirs, bit for bit. Raises Error (kind 'io'), changing nothing, for damaged bytes or "
            "another dragonfire version, scene or seed; fire_particles() is empty until the next step().")
        .def(
            "set_fire_particles",
            [](PySimulation& s, bool on) {
                BusyGuard guard(s);
                s.sim.set_fire_particles(on);
            },
            "on"_a,
            "Off: the next steps make no fire particles, most of a step's cost; skeleton, smoke, save_state() and "
            "the other stats are as with them (a farm's skeleton pass). On by default.");
}

}  // namespace

NB_MODULE(_dragonfire, m)
{
    m.doc() = "dragonfire: flames by structural modeling (the C++ library's public API).";
    nb::register_exception_translator(&translate_error);
    bind_scene(m);
    bind_simulation(m);
    m.def("backends", &dragonfire::backends, "Compiled-in backend names, fastest first.");
    m.def("devices", &dragonfire::devices, "One line per backend and OpenCL platform/device, as `dragonfire devices`.");
    m.def("version", [] { return std::string(dragonfire::version()); }, "The library's version, MAJOR.MINOR.PATCH.");
}
