#include "core/sim/simulation.h"

#include "core/model/arc_table.h"
#include "core/render/camera.h"
#include "core/model/catmull_rom.h"
#include "core/model/separation.h"
#include "core/model/wind.h"
#include "kernels/df_rng.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace dragonfire::core {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Base offset of spline j of an emitter with n splines: a golden-angle
// spiral over the inner 80 % of the burning surface, so several splines of
// one emitter start apart and merge visually (thesis 4.3.1).
glm::vec3 base_offset(int j, int n, float radius)
{
    if (n <= 1) return glm::vec3(0.0f);
    const float rho = 0.8f * radius * std::sqrt((float(j) + 0.5f) / float(n));
    const float phi = float(j) * 2.39996323f;
    return {rho * std::cos(phi), 0.0f, rho * std::sin(phi)};
}

}  // namespace

Simulation::Simulation(const Scene& scene, Backend& backend) : scene_(scene), backend_(backend)
{
    for (std::size_t e = 0; e < scene_.emitters.size(); ++e) {
        for (int j = 0; j < scene_.emitters[e].splines; ++j) {
            Spline s;
            s.id = next_spline_id_++;
            s.emitter = static_cast<int>(e);
            splines_.push_back(std::move(s));
            emitter_slot_.push_back(j);
        }
    }
    attached_count_ = splines_.size();
    separation_clock_.assign(attached_count_, 0.0);
    separation_tests_.assign(attached_count_, 0u);
    mean_speed_.assign(attached_count_, 0.0f);
    profiles_.assign(scene_.fire.profile.begin(), scene_.fire.profile.end());
}

double Simulation::time() const { return frames_done_ / scene_.fps; }

double Simulation::frame_dt() const { return 1.0 / scene_.fps; }

// One frame, in this order (docs/model.md "One frame step"): 1 integrate,
// 2 emit, 3 resample, 4 separate and retire, 5 arc tables and fire particles.
// Rendering (6) is the separate render() call.
void Simulation::step()
{
    const double t = time();
    stats_ = FrameStats{};
    separations_this_frame_ = 0;
    backend_.take_transfer_bytes();  // count this frame's traffic only

    auto phase = Clock::now();
    integrate(t);
    stats_.timings_ms.emplace_back("integrate", ms_since(phase));

    phase = Clock::now();
    emit(t);
    resample(t);
    stats_.timings_ms.emplace_back("emit_resample", ms_since(phase));

    phase = Clock::now();
    separate_and_retire(t);
    stats_.timings_ms.emplace_back("separate", ms_since(phase));

    generate_fire(t);  // records "tables" and "fire"

    ++frames_done_;
    collect_stats(time());
    stats_.transfer_bytes = backend_.take_transfer_bytes();
}

void Simulation::render(Image& image)
{
    const auto start = Clock::now();
    const df_render_params params = make_render_params(scene_, time());
    backend_.splat(fire_, params, image);
    stats_.timings_ms.emplace_back("render", ms_since(start));
    stats_.transfer_bytes += backend_.take_transfer_bytes();
}

// Step 1: every point moves by eq. 4.1 on the backend, then cools and ages.
void Simulation::integrate(double t)
{
    std::size_t n = 0;
    for (const Spline& s : splines_) n += s.points.size();
    for (auto* v : {&px_, &py_, &pz_, &pt_, &pa_, &pvx_, &pvy_, &pvz_}) v->resize(n);
    pspline_.resize(n);
    ppoint_.resize(n);
    std::size_t i = 0;
    for (const Spline& s : splines_) {
        for (const SplinePoint& p : s.points) {
            px_[i] = p.position.x;
            py_[i] = p.position.y;
            pz_[i] = p.position.z;
            pt_[i] = p.temperature;
            pa_[i] = p.age;
            pvx_[i] = p.velocity.x;
            pvy_[i] = p.velocity.y;
            pvz_[i] = p.velocity.z;
            pspline_[i] = s.id;
            ppoint_[i] = p.id;
            ++i;
        }
    }
    if (n == 0) return;

    const DynamicsSettings& d = scene_.dynamics;
    df_integrate_params params{};
    params.substeps = scene_.substeps;
    params.dt = static_cast<float>(frame_dt() / scene_.substeps);
    params.wind_weight = d.wind_weight.at(t);
    params.diffusion_weight = d.diffusion_weight.at(t);
    params.source_weight = d.source_weight.at(t);
    params.buoyancy_weight = d.buoyancy_weight.at(t);
    params.thermal_expansion = d.thermal_expansion.at(t);
    params.gravity = d.gravity.at(t);
    params.ambient_temperature = d.ambient_temperature.at(t);
    params.diffusion = d.diffusion.at(t);
    params.cooling = d.cooling.at(t);
    params.aging = d.aging.at(t);
    params.seed = scene_.seed;
    params.step = static_cast<df_u32>(frames_done_);
    winds_.clear();
    for (const WindSettings& w : scene_.wind) winds_.push_back(make_wind(w, t));
    params.wind_count = static_cast<df_i32>(winds_.size());

    PointArrays view;
    view.x = px_.data();
    view.y = py_.data();
    view.z = pz_.data();
    view.temperature = pt_.data();
    view.age = pa_.data();
    view.vx = pvx_.data();
    view.vy = pvy_.data();
    view.vz = pvz_.data();
    view.spline_id = pspline_.data();
    view.point_id = ppoint_.data();
    view.count = n;
    backend_.integrate(view, params, winds_);

    // Scatter back, measuring each attached spline's mean control-point speed
    // |Vc| for the separation test.
    const float inv_dt = static_cast<float>(1.0 / frame_dt());
    i = 0;
    for (std::size_t si = 0; si < splines_.size(); ++si) {
        Spline& s = splines_[si];
        double speed_sum = 0.0;
        int speed_count = 0;
        for (SplinePoint& p : s.points) {
            const glm::vec3 moved(px_[i], py_[i], pz_[i]);
            if (!p.end_point || s.points.size() <= 2) {
                speed_sum += glm::length(moved - p.position) * inv_dt;
                ++speed_count;
            }
            p.position = moved;
            p.temperature = pt_[i];
            p.age = pa_[i];
            ++i;
        }
        if (si < attached_count_) mean_speed_[si] = speed_count ? float(speed_sum / speed_count) : 0.0f;
    }
}

// Step 2 (after the move, so a new point sits on the burning surface in the
// frame it is born, thesis 3.5): every `growth` frames each attached spline
// gets a new base end point and control points between it and the old base.
void Simulation::emit(double t)
{
    if (frames_done_ % scene_.spline.growth != 0) return;
    const DynamicsSettings& d = scene_.dynamics;
    const float start_temperature = d.start_temperature.at(t);
    const float start_age = d.start_age.at(t);
    const int n_cp = scene_.spline.control_points;
    for (std::size_t si = 0; si < attached_count_; ++si) {
        Spline& s = splines_[si];
        const EmitterSettings& em = scene_.emitters[s.emitter];
        const glm::vec3 velocity = emitter_velocity(em, t);

        SplinePoint base;
        base.position = em.position.at(t) + base_offset(emitter_slot_[si], em.splines, em.radius.at(t));
        base.velocity = -velocity;  // thesis 3.4 / 4.4: new points inherit -V
        base.temperature = start_temperature;
        base.age = start_age;
        base.end_point = true;
        base.id = s.next_point_id++;

        if (!s.points.empty()) {
            // Control points evenly between the new base and the old one, with
            // attributes interpolated linearly (4.4 step 3).
            const SplinePoint old = s.points.front();
            s.points.insert(s.points.begin(), static_cast<std::size_t>(n_cp), SplinePoint{});
            for (int k = 0; k < n_cp; ++k) {
                const float f = float(k + 1) / float(n_cp + 1);
                SplinePoint& cp = s.points[static_cast<std::size_t>(k)];
                cp.position = base.position + (old.position - base.position) * f;
                cp.velocity = base.velocity + (old.velocity - base.velocity) * f;
                cp.temperature = base.temperature + (old.temperature - base.temperature) * f;
                cp.age = base.age + (old.age - base.age) * f;
                cp.end_point = false;
                cp.id = s.next_point_id++;
            }
        }
        s.points.insert(s.points.begin(), base);
    }
}

glm::vec3 Simulation::emitter_velocity(const EmitterSettings& em, double t) const
{
    if (em.velocity) return em.velocity->at(t);
    // Derived from the keyframed path: the motion over the coming frame (the
    // frame before it at the end of the path).
    const double h = frame_dt();
    const glm::vec3 a = em.position.at(t), b = em.position.at(t + h);
    if (b != a) return (b - a) / static_cast<float>(h);
    return (a - em.position.at(t - h)) / static_cast<float>(h);
}

// Step 3: Algorithm 5.1 on every attached spline; plumes are left as cut.
void Simulation::resample(double t)
{
    const float tension = scene_.spline.tension.at(t);
    for (std::size_t si = 0; si < attached_count_; ++si)
        resample_spline(splines_[si], tension, scene_.spline.sampling, scratch_);
}

// Step 4: breakaway tests (3.6), then death by age and plume expiry.
void Simulation::separate_and_retire(double t)
{
    const SeparationSettings& sep = scene_.separation;
    const float tension = scene_.spline.tension.at(t);
    const int samples = scene_.spline.sampling;
    const double dt = frame_dt();
    if (sep.enabled) {
        const double hp = sep.persistent_height.at(t), hi = sep.intermittent_height.at(t);
        const double hmax = sep.max_height.at(t);
        const double lifetime_scale = sep.plume_lifetime.at(t);
        for (std::size_t si = 0; si < attached_count_; ++si) {
            Spline& s = splines_[si];
            const EmitterSettings& em = scene_.emitters[s.emitter];
            const double f = sep.frequency ? double(sep.frequency->at(t))
                                           : breakaway_frequency(scene_.dynamics.gravity.at(t), em.radius.at(t));
            const double h = s.segment_count() > 0 ? spline_length(s, tension, samples, scratch_) : 0.0;
            // Tests run at the breakaway frequency while the flame reaches the
            // intermittent region; above H_max separation is certain at once.
            // (At most one test per frame: a frequency above the frame rate
            // cannot be resolved by per-frame tests.)
            separation_clock_[si] += dt;
            const double period = f > 0.0 ? 1.0 / f : std::numeric_limits<double>::infinity();
            const bool test_due = separation_clock_[si] >= period;
            if (test_due) separation_clock_[si] = std::fmod(separation_clock_[si], period);
            if (h <= hp || !(test_due || h > hmax)) continue;
            const BreakawayDraws draw = breakaway_draws(scene_.seed, s.id, separation_tests_[si]++);
            if (draw.test >= breakaway_probability(h, mean_speed_[si], f, hp, hi, hmax)) continue;
            const double mu = cut_height_mean(hp, hi), sigma = cut_height_sigma(hp, hi);
            // A cut drawn outside the flame is clamped into [H_p, 0.98 h] (the
            // breakaway happens, the plume is never empty) and never leaves
            // more than H_max standing: H_max is the flame's height limit.
            const double cut = std::clamp(mu + sigma * draw.normal, hp, std::min(0.98 * h, hmax));
            if (cut <= 0.0) continue;
            Spline plume = split_spline(s, static_cast<float>(cut), tension, samples, scratch_);
            ++separations_this_frame_;
            if (plume.points.size() < 2) continue;
            plume.id = next_spline_id_++;
            plume.plume_time_left = static_cast<float>(lifetime_scale * draw.lifetime * draw.lifetime * draw.lifetime);
            splines_.push_back(std::move(plume));
        }
    }

    // Death at max age: a spline ends at its first dead point from the base,
    // and the new tip becomes an end point (a shorter last segment).
    const float max_age = scene_.dynamics.max_age.at(t);
    for (Spline& s : splines_) {
        auto dead = std::find_if(s.points.begin(), s.points.end(), [&](const SplinePoint& p) { return p.age > max_age; });
        s.points.erase(dead, s.points.end());
        if (!s.points.empty()) s.points.back().end_point = true;
    }
    // Plumes expire after A i^3 seconds, or when too few points are left.
    for (std::size_t si = attached_count_; si < splines_.size(); ++si) splines_[si].plume_time_left -= float(dt);
    const auto expired = [](const Spline& s) { return s.plume_time_left <= 0.0f || s.points.size() < 2; };
    splines_.erase(std::remove_if(splines_.begin() + static_cast<std::ptrdiff_t>(attached_count_), splines_.end(), expired),
                   splines_.end());
}

// Step 5: arc tables in the core, candidates on the backend.
void Simulation::generate_fire(double t)
{
    auto phase = Clock::now();
    const float tension = scene_.spline.tension.at(t);
    const float radius_scale = scene_.fire.radius_scale.at(t);
    const df_u32 profile_size = static_cast<df_u32>(profiles_.size());
    fire_splines_.clear();
    std::size_t tables = 0;
    for (const Spline& s : splines_) tables += s.segment_count() > 0 ? 1 : 0;
    tables_.resize(tables * DF_TABLE_SIZE * DF_TABLE_STRIDE);
    lengths_.assign(splines_.size(), 0.0f);
    std::size_t table = 0;
    for (std::size_t si = 0; si < splines_.size(); ++si) {
        const Spline& s = splines_[si];
        const int segments = s.segment_count();
        if (segments == 0) continue;
        float* out = tables_.data() + table * DF_TABLE_SIZE * DF_TABLE_STRIDE;
        lengths_[si] = build_arc_table(s, tension, scene_.spline.sampling, scratch_, out);
        df_fire_spline fs{};
        fs.key = df_key(scene_.seed, DF_STREAM_FIRE, static_cast<df_u32>(frames_done_), s.id);
        fs.candidates = static_cast<df_u32>(scene_.fire.particles_per_segment) * static_cast<df_u32>(segments);
        fs.table_offset = static_cast<df_u32>(table * DF_TABLE_SIZE * DF_TABLE_STRIDE);
        fs.profile_offset = 0;
        fs.profile_size = profile_size;
        fs.radius = scene_.emitters[s.emitter].radius.at(t) * radius_scale;
        fire_splines_.push_back(fs);
        ++table;
    }
    stats_.timings_ms.emplace_back("tables", ms_since(phase));

    phase = Clock::now();
    FireRequest request;
    request.splines = fire_splines_;
    request.tables = tables_;
    request.profiles = profiles_;
    backend_.generate_fire(request, fire_);
    stats_.timings_ms.emplace_back("fire", ms_since(phase));
}

void Simulation::collect_stats(double t)
{
    FrameStats& st = stats_;
    st.frame = frames_done_ - 1;
    st.time = t;
    st.separations = separations_this_frame_;
    for (std::size_t si = 0; si < splines_.size(); ++si) {
        const Spline& s = splines_[si];
        if (s.points.empty()) continue;
        (si < attached_count_ ? st.attached_splines : st.separated_splines) += 1;
        st.segments += s.segment_count();
        for (const SplinePoint& p : s.points) st.control_points += p.end_point ? 0 : 1;
        if (si < attached_count_) st.flame_length = std::max(st.flame_length, double(lengths_[si]));
    }
    const std::size_t n = fire_.size();
    st.fire_particles = n;
    if (n == 0) return;
    double sx = 0, sy = 0, sz = 0;
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 p(fire_.x[i], fire_.y[i], fire_.z[i]);
        sx += p.x;
        sy += p.y;
        sz += p.z;
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    st.fire_centroid = glm::vec3(float(sx / n), float(sy / n), float(sz / n));
    st.fire_bbox_min = lo;
    st.fire_bbox_max = hi;
}

}  // namespace dragonfire::core
