#include "core/sim/simulation.h"

#include "core/model/arc_table.h"
#include "core/model/calibration.h"
#include "core/render/camera.h"
#include "core/render/smoke_composite.h"
#include "core/sim/turbulence_lattice.h"
#include "core/sim/volume_render.h"
#include "core/model/catmull_rom.h"
#include "core/model/jitter.h"
#include "core/model/profile.h"
#include "core/model/separation.h"
#include "core/model/wind.h"
#include "kernels/df_noise.h"
#include "kernels/df_rng.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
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

// The emitter's motion along its keyframed path over the coming frame of
// length h (the frame before it at the end of the path).
glm::vec3 path_velocity(const EmitterSettings& em, double t, double h)
{
    const glm::vec3 a = em.position.at(t), b = em.position.at(t + h);
    if (b != a) return (b - a) / static_cast<float>(h);
    return (a - em.position.at(t - h)) / static_cast<float>(h);
}

}  // namespace

Simulation::Simulation(const Scene& scene, Backend& backend) : scene_(scene), backend_(backend)
{
    for (std::size_t e = 0; e < scene_.emitters.size(); ++e) {
        for (int j = 0; j < scene_.emitters[e].splines; ++j) {
            Spline s;
            s.id = next_spline_id_++;
            s.particle_family = s.id;
            s.emitter = static_cast<int>(e);
            splines_.push_back(std::move(s));
            emitter_slot_.push_back(j);
        }
    }
    attached_count_ = splines_.size();
    separation_clock_.assign(attached_count_, 0.0);
    separation_tests_.assign(attached_count_, 0u);
    mean_speed_.assign(attached_count_, 0.0f);
    profiles_ = concatenated_profiles(scene_);  // fire.profile, then each emitter's own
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
    volume_valid_ = false;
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

    if (scene_.smoke.enabled) {  // off: nothing of it runs
        phase = Clock::now();
        smoke_.step(scene_, frames_done_, splines_, attached_count_, backend_);
        stats_.timings_ms.emplace_back("smoke", ms_since(phase));
    }

    ++frames_done_;
    collect_stats(time());
    stats_.transfer_bytes = backend_.take_transfer_bytes();
}

void Simulation::render(Image& image)
{
    if (scene_.render.mode == RenderMode::volume) {
        render_volume(image);
        return;
    }
    const auto start = Clock::now();
    const df_render_params params = make_render_params(scene_, time());
    image.request.passes = scene_.render.passes;
    image.request.frame_time = static_cast<float>(1.0 / scene_.fps);
    backend_.splat(fire_, params, image);
    // The host's passes (render.passes): the fire before smoke, smoke's coverage.
    const bool passes = scene_.render.passes;
    if (passes) store_emission(image);
    if (scene_.smoke.enabled) {  // soot absorbs over the fire, on the host for every backend
        accumulate_smoke_depth(smoke_.particles(), params, smoke_depth_);
        composite_smoke(smoke_depth_, scene_.smoke.color, image, passes ? &image.smoke : nullptr);
    } else if (passes) {
        image.smoke.assign(image.pixels(), 0.0f);
    }
    stats_.timings_ms.emplace_back("render", ms_since(start));
    stats_.transfer_bytes += backend_.take_transfer_bytes();
}

// render.mode "volume": the medium's soot comes from the puffs, so there is
// no separate smoke pass over the image.
void Simulation::render_volume(Image& image)
{
    const VolumeGrid& grid = volume();
    const auto start = Clock::now();
    core::render_volume(scene_, time(), grid, smoke_.particles(), backend_, medium_, image);
    stats_.timings_ms.emplace_back("render", ms_since(start));
    stats_.transfer_bytes += backend_.take_transfer_bytes();
}

const VolumeGrid& Simulation::volume()
{
    if (!volume_valid_) {
        const auto start = Clock::now();
        const df_volume_params params = volume_params(scene_, time(), fire_, smoke_.particles());
        backend_.rasterize(fire_, smoke_.particles(), params, volume_);
        volume_valid_ = true;
        stats_.timings_ms.emplace_back("rasterize", ms_since(start));
        stats_.transfer_bytes += backend_.take_transfer_bytes();
    }
    return volume_;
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
    // Buoyancy form, its McCaffrey rise (calibration.h) and the integrator.
    const BuoyancyForm form = effective_buoyancy(scene_);
    params.buoyancy_form = form == BuoyancyForm::mccaffrey ? DF_BUOYANCY_MCCAFFREY : DF_BUOYANCY_THESIS;
    params.integrator = d.integrator == Integrator::rk4   ? DF_INTEGRATOR_RK4
                        : d.integrator == Integrator::rk2 ? DF_INTEGRATOR_RK2
                                                          : DF_INTEGRATOR_EULER;
    params.start_age = d.start_age.at(t);
    const PlumeRise plume = scene_plume(scene_, t);
    params.plume_acceleration = plume.acceleration;
    params.plume_speed = plume.speed;
    params.plume_height = plume.plume_height;
    // LF02's level-1 flow noise, at the frame step's start time.
    const FlowNoiseSettings& flow = scene_.noise.flow;
    params.time = static_cast<float>(t);
    params.flow_amplitude = flow.amplitude.at(t);
    params.flow_scale = flow.scale.at(t);
    params.flow_speed = flow.speed.at(t);
    winds_.clear();
    for (const WindSettings& w : scene_.wind) winds_.push_back(make_wind(w, t));
    params.wind_count = static_cast<df_i32>(winds_.size());

    // Spacing-scaled jitter (core/model/jitter.h) is drawn here once per frame
    // instead of per substep on the backend.
    const bool spacing_jitter = d.jitter == JitterForm::spacing;
    if (spacing_jitter) {
        const float thesis_rms_per_kelvin =
            params.diffusion_weight * params.diffusion * static_cast<float>(std::sqrt(frame_dt()));
        const float fraction = d.jitter_fraction.at(t);
        jitter_rms_.resize(n);
        i = 0;
        for (const Spline& s : splines_)
            for (std::size_t k = 0; k < s.points.size(); ++k, ++i)
                jitter_rms_[i] = spacing_jitter_rms(thesis_rms_per_kelvin * s.points[k].temperature,
                                                    point_spacing(s.points, k), fraction);
        params.diffusion_weight = 0.0f;
    }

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
            glm::vec3 moved(px_[i], py_[i], pz_[i]);
            if (spacing_jitter) moved += frame_jitter(scene_.seed, s.id, p.id, params.step, jitter_rms_[i]);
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
        // Thesis 3.4 / 4.4: new points inherit -V. The thesis applies it in the
        // world; in the emitter's frame it is relative to the emitter, which
        // moves along its path: gas left by a torch rests in the air, and an
        // explicit velocity on a still emitter (a jet's mouth) blows it out.
        base.velocity = d.source_frame == SourceFrame::thesis ? -velocity
                                                              : path_velocity(em, t, frame_dt()) - velocity;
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
    return path_velocity(em, t, frame_dt());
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
            // Tests fall due once per period 1/f, only at them can a flame break
            // away (H_max included: D = 1 above it), so the rate is at most f.
            // (At most one test per frame: a frequency above the frame rate
            // cannot be resolved by per-frame tests.)
            separation_clock_[si] += dt;
            const double period = f > 0.0 ? 1.0 / f : std::numeric_limits<double>::infinity();
            const bool test_due = separation_clock_[si] >= period;
            if (test_due) separation_clock_[si] = std::fmod(separation_clock_[si], period);
            BreakawayTest test;
            test.rule = sep.rule;
            test.height = s.segment_count() > 0 ? spline_length(s, tension, samples, scratch_) : 0.0;
            test.persistent_height = hp;
            test.intermittent_height = hi;
            test.max_height = hmax;
            test.mean_speed = mean_speed_[si];
            test.frequency = f;
            const bool tested = test_due && breakaway_tested(test);
            const BreakawayDraws draw =
                tested ? breakaway_draws(scene_.seed, s.id, separation_tests_[si]++) : BreakawayDraws{};
            const double cut = tested ? breakaway_cut(test, draw) : -1.0;
            if (cut <= 0.0) {
                // Puffing: between tests H_max is the flame's height limit, the
                // gas above it burns out (no plume, no breakaway).
                if (sep.rule == SeparationRule::puffing && test.height > hmax)
                    trim_spline(s, static_cast<float>(hmax), tension, samples, scratch_);
                continue;
            }
            Spline plume = split_spline(s, static_cast<float>(cut), tension, samples, scratch_);
            ++separations_this_frame_;
            if (plume.points.size() < 2) continue;
            plume.id = next_spline_id_++;
            plume.particle_family = s.particle_family;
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

// Fire records ------------------------------------------------------------------
namespace {

constexpr std::size_t kTableFloats = std::size_t(DF_TABLE_SIZE) * DF_TABLE_STRIDE;

// The age map of a table (df_fire_arc_at_age): arc fractions at evenly spaced
// gas ages from the base's age to the oldest. Ages are made non-decreasing
// from the base first (a running maximum), so the map is monotone even where
// interpolation left a dip.
void build_age_map(const float* table, float* map, float* lo, float* scale)
{
    float envelope[DF_TABLE_SIZE];
    float running = table[DF_T_AGE];
    for (int j = 0; j < DF_TABLE_SIZE; ++j) {
        running = std::max(running, table[j * DF_TABLE_STRIDE + DF_T_AGE]);
        envelope[j] = running;
    }
    const float a0 = envelope[0], a1 = envelope[DF_TABLE_SIZE - 1];
    *lo = a0;
    *scale = a1 > a0 ? float(DF_AGE_MAP_SIZE - 1) / (a1 - a0) : 0.0f;
    int j = 0;
    for (int m = 0; m < DF_AGE_MAP_SIZE; ++m) {
        const float age = a0 + (a1 - a0) * float(m) / float(DF_AGE_MAP_SIZE - 1);
        while (j < DF_TABLE_SIZE - 2 && envelope[j + 1] < age) ++j;
        const float span = envelope[j + 1] - envelope[j];
        const float f = span > 0.0f ? std::clamp((age - envelope[j]) / span, 0.0f, 1.0f) : 0.0f;
        map[m] = (float(j) + f) / float(DF_TABLE_SIZE - 1);
    }
}

// Rows each side over which coherent particles' centreline is averaged and
// their frame's tangent taken: about 10 % of the flame's length, several control
// points, so the Brownian kinks of single points are smoothed out.
constexpr int kSmoothRows = 24;

// Coherent particles' frames (DF_FRAME_STRIDE floats per table row): the
// centreline averaged over rows [j - w, j + w] (w shrinking to 0 at the ends,
// so base and tip stay where they are), the tangent as the chord over
// [j - kSmoothRows, j + kSmoothRows], and the offset frame m = the base's
// normal made normal to that tangent, k = tangent x m. The table's own frame
// is used where the chord or m vanishes.
void build_coherent_frames(const float* table, float* frames)
{
    const auto at = [&](int j, int c) { return table[j * DF_TABLE_STRIDE + c]; };
    const int last = DF_TABLE_SIZE - 1;
    double sum[3][DF_TABLE_SIZE + 1] = {};
    for (int j = 0; j < DF_TABLE_SIZE; ++j)
        for (int c = 0; c < 3; ++c) sum[c][j + 1] = sum[c][j] + at(j, DF_T_PX + c);
    const glm::vec3 n0(at(0, DF_T_NX), at(0, DF_T_NY), at(0, DF_T_NZ));
    for (int j = 0; j < DF_TABLE_SIZE; ++j) {
        float* row = frames + j * DF_FRAME_STRIDE;
        const int w = std::min({kSmoothRows, j, last - j});
        for (int c = 0; c < 3; ++c)
            row[DF_F_PX + c] = static_cast<float>((sum[c][j + w + 1] - sum[c][j - w]) / double(2 * w + 1));
        const int lo = std::max(j - kSmoothRows, 0), hi = std::min(j + kSmoothRows, last);
        const glm::vec3 n(at(j, DF_T_NX), at(j, DF_T_NY), at(j, DF_T_NZ));
        const glm::vec3 b(at(j, DF_T_BX), at(j, DF_T_BY), at(j, DF_T_BZ));
        glm::vec3 t(at(hi, DF_T_PX) - at(lo, DF_T_PX), at(hi, DF_T_PY) - at(lo, DF_T_PY), at(hi, DF_T_PZ) - at(lo, DF_T_PZ));
        const float chord = glm::length(t);
        t = chord > 1e-7f ? t / chord : glm::cross(n, b);
        glm::vec3 m = n0 - glm::dot(n0, t) * t;
        const float len = glm::length(m);
        m = len > 1e-3f ? m / len : n;
        const glm::vec3 k = len > 1e-3f ? glm::cross(t, m) : b;
        for (int c = 0; c < 3; ++c) {
            row[DF_F_MX + c] = m[c];
            row[DF_F_KX + c] = k[c];
        }
    }
}

// The previous frame's record of spline `id` among records[0, end), or null.
const df_fire_spline* find_previous(const std::vector<df_fire_spline>& records, std::size_t end, df_u32 step,
                                    std::uint32_t skeleton_id)
{
    for (std::size_t r = 0; r < end; ++r)
        if (records[r].step == step && records[r].skeleton_id == skeleton_id) return &records[r];
    return nullptr;
}

// A family's records cover adjacent gas-age ranges (a plume's starts where
// its parent was cut), so their particle ranges may share a boundary index
// after rounding: the later record gives it up, keeping every id unique.
void clip_to_family(df_fire_spline& fs, const std::vector<df_fire_spline>& records, std::size_t first)
{
    for (std::size_t r = first; r < records.size() && fs.candidates > 0; ++r) {
        const df_fire_spline& o = records[r];
        if (o.spline_id != fs.spline_id || o.candidates == 0) continue;
        const df_u32 o_end = o.first + o.candidates, fs_end = fs.first + fs.candidates;
        if (fs.first < o.first && fs_end > o.first) {
            fs.candidates = o.first - fs.first;  // overlaps o's start: end before it
        } else if (fs.first >= o.first && fs.first < o_end) {
            const df_u32 skip = std::min(o_end - fs.first, fs.candidates);  // starts inside o: start after it
            fs.first += skip;
            fs.candidates -= skip;
            fs.tau_first -= float(skip) * fs.birth_interval;
        }
    }
}

// Coherent particles of one spline: particle k is born at the base at
// k / rate s, so at time `now` the ones alive are those whose gas age
// start + aging (now - k / rate) lies in the table's [lo, hi).
void set_coherent_range(df_fire_spline& fs, double now, double rate, float lo, float hi)
{
    if (rate <= 0.0 || !(hi > lo)) return;
    const double tau_lo = (double(lo) - fs.start_age) / fs.aging, tau_hi = (double(hi) - fs.start_age) / fs.aging;
    const double k_first = std::floor(rate * (now - tau_hi)) + 1.0;
    const double k_last = std::floor(rate * (now - tau_lo));
    if (k_last < k_first) return;
    const double count = std::min(k_last - k_first + 1.0, double(std::numeric_limits<df_u32>::max()));
    fs.candidates = static_cast<df_u32>(count);
    // Ids wrap modulo 2^32 (unique while a spline holds fewer particles).
    fs.first = static_cast<df_u32>(static_cast<std::int64_t>(k_first));
    fs.tau_first = static_cast<float>(now - k_first / rate);
    fs.birth_interval = static_cast<float>(1.0 / rate);
}

}  // namespace

std::size_t append_fire_frame(const Scene& scene, int frame, std::span<const Spline> splines,
                              std::vector<df_fire_spline>& records, std::vector<float>& data,
                              ResampleScratch& scratch, float* lengths, Backend* host)
{
    // Scene values at the frame's start, the birth schedule at its end (when
    // the skeleton is the one given).
    const double t = frame / scene.fps, now = (frame + 1) / scene.fps;
    const float tension = scene.spline.tension.at(t);
    const float radius_scale = scene.fire.radius_scale.at(t);
    const float spread_rate = scene.fire.spread_rate.at(t);
    const bool coherent = scene.fire.sampling == FireSampling::coherent;
    // One segment holds `growth` frames of gas, so particles_per_segment per
    // segment is this many births per second.
    const double rate = double(std::max(scene.fire.particles_per_segment, 0)) * scene.fps / scene.spline.growth;
    const df_u32 step = static_cast<df_u32>(frame);
    const std::size_t first = records.size();
    for (std::size_t si = 0; si < splines.size(); ++si) {
        const Spline& s = splines[si];
        const int segments = s.segment_count();
        if (segments == 0) continue;
        const std::size_t offset = data.size();
        data.resize(offset + kFireRecordFloats);
        float* table = data.data() + offset;
        const float length = build_arc_table(s, tension, scene.spline.sampling, scratch, table);
        if (lengths) lengths[si] = length;
        df_fire_spline fs{};
        build_age_map(table, table + kTableFloats, &fs.age_lo, &fs.age_scale);
        if (coherent) build_coherent_frames(table, table + kTableFloats + DF_AGE_MAP_SIZE);
        fs.spline_id = coherent ? s.particle_family : s.id;
        fs.skeleton_id = s.id;
        fs.step = step;
        fs.flags = DF_FIRE_VELOCITY | (coherent ? DF_FIRE_COHERENT : 0u);
        fs.table_offset = static_cast<df_u32>(offset);
        fs.map_offset = static_cast<df_u32>(offset + kTableFloats);
        fs.frame_offset = static_cast<df_u32>(offset + kTableFloats + DF_AGE_MAP_SIZE);
        fs.profile_offset = static_cast<df_u32>(emitter_profile_offset(scene, std::size_t(s.emitter)));
        fs.profile_size = static_cast<df_u32>(emitter_profile(scene, std::size_t(s.emitter)).size());
        fs.radius = scene.emitters[s.emitter].radius.at(t) * radius_scale;
        fs.growth = spread_rate * length;
        fs.prev_growth = fs.growth;
        fs.length = length;
        fs.prev_length = length;
        fs.start_age = scene.dynamics.start_age.at(t);
        fs.aging = scene.dynamics.aging.at(t);
        fs.dt = static_cast<float>(1.0 / scene.fps);
        fs.prev_table_offset = fs.table_offset;
        fs.prev_map_offset = fs.map_offset;
        fs.prev_frame_offset = fs.frame_offset;
        fs.prev_age_lo = fs.age_lo;
        fs.prev_age_scale = fs.age_scale;
        // A plume's first frame moves on from its parent's skeleton.
        const df_fire_spline* prev = find_previous(records, first, step - 1u, s.id);
        if (!prev && coherent && s.particle_family != s.id)
            prev = find_previous(records, first, step - 1u, s.particle_family);
        if (prev) {
            fs.prev_table_offset = prev->table_offset;
            fs.prev_map_offset = prev->map_offset;
            fs.prev_frame_offset = prev->frame_offset;
            fs.prev_age_lo = prev->age_lo;
            fs.prev_age_scale = prev->age_scale;
            fs.prev_growth = prev->growth;
            fs.prev_length = prev->length;
        }
        if (coherent) {
            fs.key = df_key(scene.seed, DF_STREAM_FIRE, DF_FIRE_COHERENT_STEP, s.particle_family);
            const float hi = fs.age_scale > 0.0f ? fs.age_lo + float(DF_AGE_MAP_SIZE - 1) / fs.age_scale : fs.age_lo;
            set_coherent_range(fs, now, rate, fs.age_lo, hi);
            clip_to_family(fs, records, first);
            append_turbulence_lattice(scene, now, s.particle_family, fs, data, host);
            if (prev && (prev->flags & DF_FIRE_TURBULENCE) && (fs.flags & DF_FIRE_TURBULENCE)) {
                fs.prev_turb_offset = prev->turb_offset;
                fs.prev_turb_heights = prev->turb_heights;
                fs.prev_turb_angles = prev->turb_angles;
                fs.prev_turb_spacing = prev->turb_spacing;
            }
        } else {
            fs.key = df_key(scene.seed, DF_STREAM_FIRE, step, s.id);
            fs.candidates = static_cast<df_u32>(scene.fire.particles_per_segment) * static_cast<df_u32>(segments);
        }
        records.push_back(fs);
    }
    return first;
}

void drop_fire_records(std::vector<df_fire_spline>& records, std::vector<float>& data, std::size_t count)
{
    count = std::min(count, records.size());
    if (count == 0) return;
    // Records' data lie in record order; a record with a lattice holds more
    // than kFireRecordFloats.
    const std::size_t floats = count < records.size() ? records[count].table_offset : data.size();
    records.erase(records.begin(), records.begin() + static_cast<std::ptrdiff_t>(count));
    data.erase(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(floats));
    const df_u32 shift = static_cast<df_u32>(floats);
    for (df_fire_spline& r : records) {
        r.table_offset -= shift;
        r.map_offset -= shift;
        r.frame_offset -= shift;
        r.turb_offset = (r.flags & DF_FIRE_TURBULENCE) ? r.turb_offset - shift : 0u;
        // The previous frame's offsets of these records pointed at what was
        // just dropped; they are never read again, so point them at themselves.
        r.prev_table_offset = r.table_offset;
        r.prev_map_offset = r.map_offset;
        r.prev_frame_offset = r.frame_offset;
        r.prev_turb_offset = r.turb_offset;
        r.prev_turb_heights = r.turb_heights;
        r.prev_turb_angles = r.turb_angles;
        r.prev_turb_spacing = r.turb_spacing;
        r.prev_length = r.length;
    }
}

// Step 5: arc tables and age maps in the core, particles on the backend. The
// previous frame's records stay in fire_splines_/tables_ (before this frame's)
// for velocities; older ones are dropped.
void Simulation::generate_fire(double t)
{
    auto phase = Clock::now();
    if (!fire_particles_) {
        // Skeleton only: no records either (restoring rebuilds them), just
        // the arc lengths the stats report (flame_length).
        skeleton_lengths(t);
        stats_.timings_ms.emplace_back("tables", ms_since(phase));
        return;
    }
    const df_u32 previous = static_cast<df_u32>(frames_done_) - 1u;
    std::size_t stale = 0;
    while (stale < fire_splines_.size() && fire_splines_[stale].step != previous) ++stale;
    drop_fire_records(fire_splines_, tables_, stale);
    lengths_.assign(splines_.size(), 0.0f);
    const std::size_t first =
        append_fire_frame(scene_, frames_done_, splines_, fire_splines_, tables_, scratch_, lengths_.data(), &backend_);
    stats_.timings_ms.emplace_back("tables", ms_since(phase));

    phase = Clock::now();
    FireRequest request;
    request.splines = std::span<const df_fire_spline>(fire_splines_).subspan(first);
    request.tables = tables_;
    request.profiles = profiles_;
    backend_.generate_fire(request, fire_);
    stats_.timings_ms.emplace_back("fire", ms_since(phase));
}

void Simulation::skeleton_lengths(double t)
{
    fire_splines_.clear();
    tables_.clear();
    fire_.resize(0);
    lengths_.assign(splines_.size(), 0.0f);
    const float tension = scene_.spline.tension.at(t);
    for (std::size_t si = 0; si < attached_count_; ++si) {  // the stats read the attached ones only
        if (splines_[si].segment_count() == 0) continue;
        // The length build_arc_table returns in a full run, without the table.
        spline_positions(splines_[si], scratch_.positions);
        lengths_[si] = sampled_length(scratch_.positions, tension, scene_.spline.sampling, scratch_.samples);
    }
}

namespace {

// Particles per chunk of the frame stats: few enough that every backend's
// host threads share the chunks (OpenCL splits from 256 items on).
constexpr std::size_t kStatsChunk = 1024;

// One chunk's sum and bounds of each coordinate.
struct CoordinateSums {
    double sum[3];
    float lo[3], hi[3];

    // Of v[0, count) for axis `axis`: eight running sums and bounds, lane k
    // taking v[k], v[k + 8], ..., then the lanes in order. The lanes are GCC
    // vectors of 32 bytes, the sums two of four lanes each (a vector of 64
    // bytes went through the stack where AVX2 is the widest): written as loops
    // over arrays, GCC left them scalar. Each lane does what std::min,
    // std::max and += do, so the bits are the arrays'.
    void add(int axis, const float* v, std::size_t count)
    {
        constexpr std::size_t kLanes = 8;
        using Floats = float __attribute__((vector_size(kLanes * sizeof(float))));
        using Floats4 = float __attribute__((vector_size(4 * sizeof(float))));
        using Doubles4 = double __attribute__((vector_size(4 * sizeof(double))));
        Doubles4 sum_low = {}, sum_high = {};  // lanes 0-3 and 4-7
        Floats lane_lo, lane_hi;
        for (std::size_t k = 0; k < kLanes; ++k) {
            lane_lo[k] = std::numeric_limits<float>::max();
            lane_hi[k] = -std::numeric_limits<float>::max();
        }
        std::size_t i = 0;
        for (; i + kLanes <= count; i += kLanes) {
            Floats x;
            std::memcpy(&x, v + i, sizeof x);
            const Floats4 low = __builtin_shufflevector(x, x, 0, 1, 2, 3);
            const Floats4 high = __builtin_shufflevector(x, x, 4, 5, 6, 7);
            sum_low += __builtin_convertvector(low, Doubles4);
            sum_high += __builtin_convertvector(high, Doubles4);
            lane_lo = x < lane_lo ? x : lane_lo;  // std::min(lo, x)
            lane_hi = lane_hi < x ? x : lane_hi;  // std::max(hi, x)
        }
        double lane_sums[kLanes];
        float lows[kLanes], highs[kLanes];
        for (std::size_t k = 0; k < kLanes; ++k) {
            lane_sums[k] = k < 4 ? sum_low[k] : sum_high[k - 4];
            lows[k] = lane_lo[k];
            highs[k] = lane_hi[k];
        }
        for (std::size_t k = 0; i < count; ++i, ++k) {
            lane_sums[k] += v[i];
            lows[k] = std::min(lows[k], v[i]);
            highs[k] = std::max(highs[k], v[i]);
        }
        sum[axis] = 0.0;
        lo[axis] = lows[0];
        hi[axis] = highs[0];
        for (std::size_t k = 0; k < kLanes; ++k) {
            sum[axis] += lane_sums[k];
            lo[axis] = std::min(lo[axis], lows[k]);
            hi[axis] = std::max(hi[axis], highs[k]);
        }
    }
};

}  // namespace

void Simulation::collect_stats(double t)
{
    FrameStats& st = stats_;
    st.frame = frames_done_ - 1;
    st.time = t;
    st.separations = separations_this_frame_;
    st.smoke_particles = smoke_.particles().count();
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
    // Sums and bounds per chunk of kStatsChunk particles, on the backend's
    // threads, then the chunks' in chunk order: a fixed order whatever the
    // split (the same bits on every backend and thread count).
    std::vector<CoordinateSums> partials((n + kStatsChunk - 1) / kStatsChunk);
    const float* coords[3] = {fire_.x.data(), fire_.y.data(), fire_.z.data()};
    backend_.for_each_block(partials.size(), [&](std::size_t first, std::size_t last) {
        for (std::size_t c = first; c < last; ++c)
            for (int axis = 0; axis < 3; ++axis)
                partials[c].add(axis, coords[axis] + c * kStatsChunk, std::min(kStatsChunk, n - c * kStatsChunk));
    });
    for (int axis = 0; axis < 3; ++axis) {
        double total = 0.0;
        st.fire_bbox_min[axis] = partials[0].lo[axis];
        st.fire_bbox_max[axis] = partials[0].hi[axis];
        for (const CoordinateSums& part : partials) {
            total += part.sum[axis];
            st.fire_bbox_min[axis] = std::min(st.fire_bbox_min[axis], part.lo[axis]);
            st.fire_bbox_max[axis] = std::max(st.fire_bbox_max[axis], part.hi[axis]);
        }
        st.fire_centroid[axis] = float(total / double(n));
    }
}

// Saved state ------------------------------------------------------------------
// What step() reads from the frames before: the skeleton, the emitters'
// separation clocks and counters, the id counter and the smoke. Random numbers
// are keyed by ids and counters (kernels/df_rng.h), so there is no generator
// to save. The last frame's fire records (which the next frame's coherent
// particles and velocities link to) are a pure function of the scene, the
// frame and the skeleton, so restoring rebuilds them rather than storing
// about a megabyte of tables. The flat buffers, scratch, fire_ and stats_ are
// rebuilt by every step; profiles_ comes from the scene.
namespace {

void save_spline(StateWriter& out, const Spline& s)
{
    out.value(s.id);
    out.value(s.particle_family);
    out.value(static_cast<std::int32_t>(s.emitter));
    out.value(static_cast<std::uint8_t>(s.separated));
    out.value(s.plume_time_left);
    out.value(s.next_point_id);
    out.value(static_cast<std::uint64_t>(s.points.size()));
    for (const SplinePoint& p : s.points) {
        for (int c = 0; c < 3; ++c) out.value(p.position[c]);
        for (int c = 0; c < 3; ++c) out.value(p.velocity[c]);
        out.value(p.temperature);
        out.value(p.age);
        out.value(static_cast<std::uint8_t>(p.end_point));
        out.value(p.id);
    }
}

bool read_flag(StateReader& in)
{
    const auto flag = in.value<std::uint8_t>();
    if (flag > 1) throw StateError("a flag that is neither 0 nor 1");
    return flag == 1;
}

Spline restore_spline(StateReader& in, std::size_t emitters)
{
    Spline s;
    s.id = in.value<std::uint32_t>();
    s.particle_family = in.value<std::uint32_t>();
    s.emitter = in.value<std::int32_t>();
    if (s.emitter < 0 || std::size_t(s.emitter) >= emitters) throw StateError("a spline of an emitter the scene lacks");
    s.separated = read_flag(in);
    s.plume_time_left = in.value<float>();
    s.next_point_id = in.value<std::uint32_t>();
    constexpr std::size_t kPointBytes = 8 * 4 + 1 + 4;
    s.points.resize(in.count(kPointBytes));
    for (SplinePoint& p : s.points) {
        for (int c = 0; c < 3; ++c) p.position[c] = in.value<float>();
        for (int c = 0; c < 3; ++c) p.velocity[c] = in.value<float>();
        p.temperature = in.value<float>();
        p.age = in.value<float>();
        p.end_point = read_flag(in);
        p.id = in.value<std::uint32_t>();
    }
    return s;
}

}  // namespace

void Simulation::save_state(std::vector<std::byte>& bytes) const
{
    StateWriter out(bytes);
    out.value(static_cast<std::int32_t>(frames_done_));
    out.value(next_spline_id_);
    out.value(static_cast<std::uint64_t>(attached_count_));
    out.value(static_cast<std::int32_t>(separations_this_frame_));  // the last frame's, for its stats
    out.value(static_cast<std::uint64_t>(splines_.size()));
    for (const Spline& s : splines_) save_spline(out, s);
    std::vector<std::int32_t> slots(emitter_slot_.begin(), emitter_slot_.end());
    out.vector(slots);
    out.vector(separation_clock_);
    out.vector(separation_tests_);
    out.vector(mean_speed_);
    smoke_.save_state(out);
}

void Simulation::restore_state(std::span<const std::byte> state)
{
    volume_valid_ = false;
    StateReader in(state);
    const std::int32_t frames_done = in.value<std::int32_t>();
    if (frames_done < 0) throw StateError("a negative frame count");
    const std::uint32_t next_spline_id = in.value<std::uint32_t>();
    if (in.value<std::uint64_t>() != attached_count_)
        throw StateError("another number of attached splines than the scene's emitters make");
    const std::int32_t separations = in.value<std::int32_t>();
    std::vector<Spline> splines(in.count(1));
    for (Spline& s : splines) s = restore_spline(in, scene_.emitters.size());
    if (splines.size() < attached_count_) throw StateError("fewer splines than the scene's emitters make");
    std::vector<std::int32_t> slots;
    std::vector<double> clocks;
    std::vector<std::uint32_t> tests;
    std::vector<float> speeds;
    in.vector(slots);
    in.vector(clocks);
    in.vector(tests);
    in.vector(speeds);
    for (std::size_t n : {slots.size(), clocks.size(), tests.size(), speeds.size()})
        if (n != attached_count_) throw StateError("per-spline lists of another length than the attached splines");
    SmokeSystem smoke;
    smoke.restore_state(in);
    in.expect_end();

    frames_done_ = frames_done;
    next_spline_id_ = next_spline_id;
    splines_ = std::move(splines);
    emitter_slot_.assign(slots.begin(), slots.end());
    separation_clock_ = std::move(clocks);
    separation_tests_ = std::move(tests);
    mean_speed_ = std::move(speeds);
    smoke_ = std::move(smoke);
    fire_splines_.clear();
    tables_.clear();
    lengths_.assign(splines_.size(), 0.0f);
    if (frames_done_ > 0)  // the records generate_fire left, from the same skeleton
        append_fire_frame(scene_, frames_done_ - 1, splines_, fire_splines_, tables_, scratch_, lengths_.data(),
                          &backend_);
    separations_this_frame_ = separations;
    fire_.resize(0);
    stats_ = FrameStats{};
}

void Simulation::restore_frame(std::span<const std::byte> previous, std::span<const std::byte> current)
{
    volume_valid_ = false;
    // Frame N - 1's fire records, rebuilt from its skeleton, are what frame
    // N's coherent particles and velocities link to.
    Simulation before(scene_, backend_);
    if (!previous.empty()) before.restore_state(previous);
    StateReader peek(current);
    if (peek.value<std::int32_t>() != before.frames_done_ + 1)
        throw StateError("the two states are not of consecutive frames");
    restore_state(current);
    fire_splines_ = std::move(before.fire_splines_);
    tables_ = std::move(before.tables_);
    backend_.take_transfer_bytes();  // count this frame's traffic only
    --frames_done_;  // generate_fire makes the frame being finished, as in step()
    generate_fire(time());
    ++frames_done_;
    collect_stats(time());
    stats_.transfer_bytes = backend_.take_transfer_bytes();
}

}  // namespace dragonfire::core
