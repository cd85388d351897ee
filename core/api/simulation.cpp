#include "dragonfire/simulation.h"

#include "backends/registry.h"
#include "core/api/scene_data.h"
#include "core/io/checkpoint.h"
#include "core/io/frame_writer.h"
#include "core/render/image.h"
#include "core/sim/backend.h"
#include "core/sim/simulation.h"

#include <glm/vec3.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <new>
#include <span>
#include <stdexcept>

namespace dragonfire {

namespace detail {

struct SimulationData {
    core::Scene scene;
    std::unique_ptr<core::Backend> backend;
    std::unique_ptr<core::Simulation> simulation;
    core::Image image;
    // One writer per output folder, so each folder's stats.jsonl starts anew
    // with this simulation and then gains a line per written frame.
    std::map<std::filesystem::path, core::FrameWriter> writers;
};

}  // namespace detail

namespace {

Vec3 to_public(const glm::vec3& v) { return {v.x, v.y, v.z}; }

template <class Action>
auto as_backend_error(Action&& action) -> decltype(action())
{
    try {
        return action();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& error) {
        throw Error(Error::Kind::backend, error.what());
    }
}

}  // namespace

Simulation::Simulation(const Scene& scene, const SimulationOptions& options)
    : data_(std::make_unique<detail::SimulationData>())
{
    data_->scene = detail::checked_scene(scene.data());
    core::BackendOptions backend_options;
    backend_options.threads = options.threads;
    backend_options.device = options.device;
    backend_options.relaxed_math = options.relaxed_math;
    if (options.threads < 0 || options.threads > core::max_threads()) {
        throw Error(Error::Kind::backend, "threads: " + std::to_string(options.threads) +
                                              " is out of range (expected 0 to " +
                                              std::to_string(core::max_threads()) + ", 0 for every hardware thread)");
    }
    data_->backend = as_backend_error([&] { return core::make_backend(options.backend, backend_options); });
    data_->simulation = std::make_unique<core::Simulation>(data_->scene, *data_->backend);
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

void Simulation::step()
{
    as_backend_error([&] {
        data_->simulation->step();
        return 0;
    });
}

int Simulation::frame() const { return data_->simulation->frames_done(); }
double Simulation::time() const { return data_->simulation->time(); }
std::string Simulation::backend() const { return data_->backend->name(); }

FireView Simulation::fire() const
{
    const core::FireParticles& fire = data_->simulation->fire();
    const std::size_t n = fire.size();
    return {{fire.x.data(), n},   {fire.y.data(), n},  {fire.z.data(), n},  {fire.temperature.data(), n},
            {fire.age.data(), n}, {fire.vx.data(), n}, {fire.vy.data(), n}, {fire.vz.data(), n},
            {fire.id.data(), n}};
}

SmokeView Simulation::smoke() const
{
    const core::SmokeParticles& smoke = data_->simulation->smoke();
    const std::size_t n = smoke.count();
    return {{smoke.x.data(), n},   {smoke.y.data(), n},           {smoke.z.data(), n},
            {smoke.vx.data(), n},  {smoke.vy.data(), n},          {smoke.vz.data(), n},
            {smoke.temperature.data(), n}, {smoke.age.data(), n}, {smoke.size.data(), n},
            {smoke.density.data(), n},     {smoke.id.data(), n}};
}

std::vector<SkeletonSpline> Simulation::skeleton() const
{
    std::vector<SkeletonSpline> result;
    const std::vector<core::Spline>& splines = data_->simulation->splines();
    result.reserve(splines.size());
    for (const core::Spline& spline : splines) {
        SkeletonSpline& out = result.emplace_back();
        out.id = spline.id;
        out.emitter = spline.emitter;
        out.separated = spline.separated;
        out.points.reserve(spline.points.size());
        for (const core::SplinePoint& p : spline.points) {
            out.points.push_back({to_public(p.position), to_public(p.velocity), p.temperature, p.age, p.end_point, p.id});
        }
    }
    return result;
}

FrameStats Simulation::stats() const
{
    const core::FrameStats& s = data_->simulation->stats();
    FrameStats out;
    out.frame = data_->simulation->frames_done();
    out.time = s.time;
    out.attached_splines = s.attached_splines;
    out.separated_splines = s.separated_splines;
    out.segments = s.segments;
    out.control_points = s.control_points;
    out.fire_particles = s.fire_particles;
    out.smoke_particles = s.smoke_particles;
    out.separations = s.separations;
    out.flame_length = s.flame_length;
    out.fire_centroid = to_public(s.fire_centroid);
    out.fire_bbox_min = to_public(s.fire_bbox_min);
    out.fire_bbox_max = to_public(s.fire_bbox_max);
    return out;
}

int Simulation::width() const { return data_->scene.render.width; }
int Simulation::height() const { return data_->scene.render.height; }

void Simulation::render(float* rgba, std::size_t floats)
{
    const std::size_t expected = static_cast<std::size_t>(width()) * static_cast<std::size_t>(height()) * 4;
    if (rgba == nullptr || floats != expected) {
        throw Error(Error::Kind::io, "render: the buffer holds " + std::to_string(floats) + " floats (expected " +
                                         std::to_string(expected) + " = width " + std::to_string(width()) +
                                         " x height " + std::to_string(height()) + " x 4)");
    }
    as_backend_error([&] {
        data_->simulation->render(data_->image);
        return 0;
    });
    std::memcpy(rgba, data_->image.rgba.data(), expected * sizeof(float));
}

void Simulation::write_frame(const std::string& out_dir, const FrameOutputs& outputs)
{
    if (data_->simulation->frames_done() == 0) {
        throw Error(Error::Kind::io, "write_frame: no frame simulated yet (call step() first)");
    }
    core::FrameFileKinds kinds;
    kinds.png = outputs.images && data_->scene.render.png;
    kinds.exr = outputs.images && data_->scene.render.exr;
    kinds.particles = outputs.particles;
    kinds.volumes = outputs.volumes;
    try {
        const std::filesystem::path folder(out_dir);
        auto found = data_->writers.find(folder);
        // Other kinds of file than before: the folders they need may be
        // missing, so the folder starts anew.
        if (found != data_->writers.end() && !(found->second.kinds() == kinds)) {
            data_->writers.erase(found);
            found = data_->writers.end();
        }
        if (found == data_->writers.end()) {
            found = data_->writers.try_emplace(folder, folder, kinds, data_->scene.render.background).first;
        }
        core::StatsLineExtras extras;
        extras.backend = data_->backend->name();
        found->second.write(*data_->simulation, data_->image, data_->simulation->frames_done(), extras);
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& error) {
        throw Error(Error::Kind::io, error.what());
    }
}

std::vector<std::uint8_t> Simulation::save_state() const
{
    const std::vector<std::byte> bytes = core::checkpoint_bytes(*data_->simulation);
    std::vector<std::uint8_t> state(bytes.size());
    std::memcpy(state.data(), bytes.data(), bytes.size());
    return state;
}

void Simulation::set_fire_particles(bool on) { data_->simulation->set_fire_particles(on); }

void Simulation::restore_state(const std::vector<std::uint8_t>& state)
{
    try {
        core::restore_checkpoint_bytes(std::as_bytes(std::span<const std::uint8_t>(state)), *data_->simulation);
    } catch (const core::CheckpointError& error) {
        throw Error(Error::Kind::io, std::string("restore_state: ") + error.what());
    }
}

}  // namespace dragonfire
