/* Equation 4.1 for one spline point over one substep: the loop body shared by
 * every backend. */
#ifndef DF_INTEGRATE_H
#define DF_INTEGRATE_H
#include "df_math.h"
#include "df_noise.h"
#include "df_rng.h"
#include "df_types.h"

/* Speed of a circular field at distance r from its axis: the thesis' s/(2 pi r)
 * outside the core, solid-body (linear in r) inside, so it is bounded at r = 0. */
DF_INLINE float df_circular_speed(float strength, float core_radius, float r)
{
    float rc = core_radius;
    float outside = strength / (DF_TWO_PI * df_maxf(r, rc));
    float inside = strength * r / (DF_TWO_PI * rc * rc);
    return r < rc ? inside : outside;
}

/* Displacement of point p by one wind field over dt (Algorithm 5.3): circular
 * fields move the point in the field's cylindrical coordinates, so a vortex
 * rotates exactly about its axis and a source or sink moves only radially. */
DF_INLINE void df_wind_displacement(DF_CONSTANT df_wind* w, float px, float py, float pz, float dt,
                                    float* dx, float* dy, float* dz)
{
    /* Every field type is computed and the result selected: branches on the type
     * become a switch, which PoCL's vectorizer rejects (the kernel runs scalar). */
    df_i32 type = w->type;
    float rx = px - w->origin[0], ry = py - w->origin[1], rz = pz - w->origin[2];
    float cu = rx * w->u[0] + ry * w->u[1] + rz * w->u[2];
    float cv = rx * w->v[0] + ry * w->v[1] + rz * w->v[2];
    float r = DF_SQRT(cu * cu + cv * cv);
    /* vortex: angular rate = tangential speed / r; inside the core it is constant */
    /* all types are evaluated, so keep every path finite even for a uniform
     * field that carries no core radius */
    float rc = df_maxf(w->core_radius, 1e-6f);
    float omega = r < rc ? w->strength / (DF_TWO_PI * rc * rc)
                         : w->strength / (DF_TWO_PI * df_maxf(r * r, rc * rc));
    float s, c;
    df_sincos(omega * dt, &s, &c);
    float vortex_u = c * cu - s * cv;
    float vortex_v = s * cu + c * cv;
    /* source or sink: radial motion */
    float strength = type == DF_WIND_SINK ? -w->strength : w->strength;
    float rn = df_maxf(r + df_circular_speed(strength, rc, r) * dt, 0.0f);
    float scale = r > 0.0f ? rn / r : 1.0f;
    df_i32 vortex = type == DF_WIND_VORTEX;
    float nu = vortex ? vortex_u : cu * scale;
    float nv = vortex ? vortex_v : cv * scale;
    float du = nu - cu, dv = nv - cv;
    float us = w->strength * dt;
    df_i32 uniform = type == DF_WIND_UNIFORM;
    *dx = uniform ? w->axis[0] * us : du * w->u[0] + dv * w->v[0];
    *dy = uniform ? w->axis[1] * us : du * w->u[1] + dv * w->v[1];
    *dz = uniform ? w->axis[2] * us : du * w->u[2] + dv * w->v[2];
}

/* Three standard normal numbers (Box-Muller, r1 strictly above 0). */
DF_INLINE void df_gaussian3(df_u32 key, float* g0, float* g1, float* g2)
{
    float r1 = df_uniform_pos(df_mix(key, 0u));
    float r2 = df_uniform(df_mix(key, 1u));
    float r3 = df_uniform_pos(df_mix(key, 2u));
    float r4 = df_uniform(df_mix(key, 3u));
    float m1 = DF_SQRT(-2.0f * df_log(r1));
    /* r3 + 0 * m1 is r3 exactly (m1 is finite), but the dependency keeps LLVM's SLP
     * vectorizer from packing the two log chains into 2-wide vectors, which would
     * leave PoCL's work-group loop scalar */
    float m2 = DF_SQRT(-2.0f * df_log(r3 + 0.0f * m1));
    float s1, c1, s2, c2;
    df_sincos(DF_TWO_PI * r2, &s1, &c1);
    df_sincos(DF_TWO_PI * r4, &s2, &c2);
    *g0 = m1 * c1;
    *g1 = m1 * s1;
    *g2 = m2 * c2;
}

/* Height McCaffrey's centreline gas reaches tau seconds after leaving the
 * burner (docs/model.md "Calibration from a heat-release rate"): constant
 * acceleration a (u = sqrt(2 a z), his continuous region) up to the speed u_i,
 * then u_i (intermittent region) up to z2, then u ~ z^(-1/3) (plume), which
 * integrates to z = z2 (1 + 4 u_i (tau - t2) / (3 z2))^(3/4). */
DF_INLINE float df_mccaffrey_rise(float tau, float a, float ui, float z2)
{
    float t1 = ui / a;
    float z1 = 0.5f * ui * t1;
    float t2 = t1 + (z2 - z1) / ui;
    float continuous = 0.5f * a * tau * tau;
    float intermittent = z1 + ui * (tau - t1);
    float s = df_maxf(1.0f + 1.33333333f * ui * (tau - t2) / z2, 1.0f);
    float r = DF_SQRT(s);
    float plume = z2 * r * DF_SQRT(r);
    return tau < t1 ? continuous : (tau < t2 ? intermittent : plume);
}

/* Upward displacement of McCaffrey's gas over one substep, integrated exactly:
 * gas time is the age since birth over the aging rate. */
DF_INLINE float df_mccaffrey_step(float age, const df_integrate_params* P)
{
    float tau = df_maxf((age - P->start_age) / P->aging, 0.0f);
    float a = P->plume_acceleration, ui = P->plume_speed, z2 = P->plume_height;
    return df_mccaffrey_rise(tau + P->dt, a, ui, z2) - df_mccaffrey_rise(tau, a, ui, z2);
}

/* Whether LF02's level-1 flow noise is on: amplitude 0 skips it, so every bit
 * stays as without it. */
DF_INLINE df_i32 df_flow_on(const df_integrate_params* P) { return P->flow_amplitude > 0.0f; }

/* Scene time at the start of substep `substep` of the frame step. */
DF_INLINE float df_substep_time(const df_integrate_params* P, df_u32 substep)
{
    return P->time + (float)substep * P->dt;
}

/* Level 1 (LF02, docs/model.md "Noise levels"): the flow-noise velocity (m/s)
 * at p and scene time t. One field for the whole scene, as the air is one:
 * neighbouring flames sway together. Its pattern rises with the gas at
 * flow_speed (df_flow_noise), i.e. it is carried up the flame. */
DF_INLINE df_flow_noise_params df_flow_params(const df_integrate_params* P)
{
    df_flow_noise_params fp;
    fp.amplitude = P->flow_amplitude;
    fp.scale = P->flow_scale;
    fp.speed = P->flow_speed;
    fp.pad0 = 0.0f;
    return fp;
}

DF_INLINE df_u32 df_flow_key(const df_integrate_params* P) { return df_key(P->seed, DF_STREAM_FLOW_NOISE, 0u, 0u); }

DF_INLINE void df_flow_velocity(const df_integrate_params* P, float px, float py, float pz, float t, float* v)
{
    df_flow_noise_params fp = df_flow_params(P);
    df_flow_noise(&fp, df_flow_key(P), px, py, pz, t, v);
}

/* delta c(T, t): eq. 3.2 with g as a magnitude so hot points rise (a velocity). */
DF_INLINE float df_thesis_lift(float T, float t, const df_integrate_params* P)
{
    return P->buoyancy_weight * P->thermal_expansion * P->gravity * (T - P->ambient_temperature) * t * t;
}

/* Everything of one Euler substep of equation 4.1 but the wind: (wx, wy, wz)
 * is the point's summed wind displacement over this substep (eq. 4.10),
 * (nx, ny, nz) its flow-noise velocity (read only when df_flow_on), and
 * substep the index within the frame step (it keys the diffusion noise).
 * Split out so a backend may sum the wind fields in loops of its own. */
DF_INLINE void df_integrate_terms(float* x, float* y, float* z, float* temperature, float* age,
                                  float wx, float wy, float wz, float vx, float vy, float vz,
                                  float nx, float ny, float nz,
                                  df_u32 point_key, df_u32 substep, const df_integrate_params* P)
{
    float T = *temperature, t = *age;
    float dt = P->dt;
    /* beta d(T): a Wiener increment (sqrt(dt) scaling keeps the spread
     * independent of the substep count), amplitude proportional to T */
    float g0, g1, g2;
    df_gaussian3(df_mix(point_key, P->step * 4096u + substep), &g0, &g1, &g2);
    float diff = P->diffusion_weight * P->diffusion * T * DF_SQRT(dt);
    float drift_y = P->wind_weight * wy + diff * g1;
    float dx = P->wind_weight * wx + diff * g0 + P->source_weight * vx * dt;
    float dy;
    /* thesis: the lift is a velocity; McCaffrey: an exact displacement. A
     * branch, not a select: the form is uniform (a build-time constant in the
     * OpenCL kernel and the OpenMP loops), and the serial loop skips the other. */
    if (P->buoyancy_form == DF_BUOYANCY_MCCAFFREY)
        dy = drift_y + P->source_weight * vy * dt + P->buoyancy_weight * df_mccaffrey_step(t, P);
    else
        dy = drift_y + (P->source_weight * vy + df_thesis_lift(T, t, P)) * dt;
    float dz = P->wind_weight * wz + diff * g2 + P->source_weight * vz * dt;
    /* the flow noise is one more velocity term, added last so that with it off
     * the sums round exactly as before */
    df_i32 flow = df_flow_on(P);
    *x += flow ? dx + nx * dt : dx;
    *y += flow ? dy + ny * dt : dy;
    *z += flow ? dz + nz * dt : dz;
    /* eqs. 4.2 and 4.3 */
    *temperature = df_maxf(T - P->cooling * dt, P->ambient_temperature);
    *age = t + P->aging * dt;
}

/* Velocity of one wind field at p (eqs. 4.8-4.9 as a velocity, with the
 * Rankine core of deviation 6): what the Runge-Kutta integrators sample. */
DF_INLINE void df_wind_velocity(DF_CONSTANT df_wind* w, float px, float py, float pz, float* vx, float* vy,
                                float* vz)
{
    df_i32 type = w->type;
    float rx = px - w->origin[0], ry = py - w->origin[1], rz = pz - w->origin[2];
    float cu = rx * w->u[0] + ry * w->u[1] + rz * w->u[2];
    float cv = rx * w->v[0] + ry * w->v[1] + rz * w->v[2];
    float rc = df_maxf(w->core_radius, 1e-6f);
    float strength = type == DF_WIND_SINK ? -w->strength : w->strength;
    /* speed / r: s / (2 pi r^2) outside the core, s / (2 pi rc^2) inside */
    float k = strength / (DF_TWO_PI * df_maxf(cu * cu + cv * cv, rc * rc));
    df_i32 vortex = type == DF_WIND_VORTEX;
    float su = vortex ? -cv * k : cu * k;
    float sv = vortex ? cu * k : cv * k;
    df_i32 uniform = type == DF_WIND_UNIFORM;
    *vx = uniform ? w->axis[0] * w->strength : su * w->u[0] + sv * w->v[0];
    *vy = uniform ? w->axis[1] * w->strength : su * w->u[1] + sv * w->v[1];
    *vz = uniform ? w->axis[2] * w->strength : su * w->u[2] + sv * w->v[2];
}

/* The deterministic velocity of eq. 4.1 at p for temperature T, age t and
 * scene time ts: alpha w + gamma V + the flow noise, plus the thesis' lift
 * (the McCaffrey rise is added exactly, outside the Runge-Kutta stages). */
DF_INLINE void df_drift_velocity(float px, float py, float pz, float T, float t, float ts, float vx, float vy,
                                 float vz, const df_integrate_params* P, DF_CONSTANT df_wind* winds, float* ox,
                                 float* oy, float* oz)
{
    float wx = 0.0f, wy = 0.0f, wz = 0.0f;
    DF_UNROLL
    for (df_i32 k = 0; k < P->wind_count; ++k) {
        float ux, uy, uz;
        df_wind_velocity(&winds[k], px, py, pz, &ux, &uy, &uz);
        wx += ux;
        wy += uy;
        wz += uz;
    }
    float lift = P->buoyancy_form == DF_BUOYANCY_MCCAFFREY ? 0.0f : df_thesis_lift(T, t, P);
    float bx = P->wind_weight * wx + P->source_weight * vx;
    float by = P->wind_weight * wy + P->source_weight * vy + lift;
    float bz = P->wind_weight * wz + P->source_weight * vz;
    float n[3] = {0.0f, 0.0f, 0.0f};
    df_i32 flow = df_flow_on(P);
    if (flow) df_flow_velocity(P, px, py, pz, ts, n);
    *ox = flow ? bx + n[0] : bx;
    *oy = flow ? by + n[1] : by;
    *oz = flow ? bz + n[2] : bz;
}

/* One Runge-Kutta substep (midpoint RK2 or classical RK4) of the deterministic
 * terms; temperature and age are linear in time within the substep, so each
 * stage sees them at its own time. Diffusion stays an Euler-Maruyama increment
 * (the same draw as the Euler integrator). */
DF_INLINE void df_integrate_rk_substep(float* x, float* y, float* z, float* temperature, float* age, float vx,
                                       float vy, float vz, df_u32 point_key, df_u32 substep,
                                       const df_integrate_params* P, DF_CONSTANT df_wind* winds)
{
    float dt = P->dt, h = 0.5f * P->dt;
    float X = *x, Y = *y, Z = *z, T = *temperature, t = *age;
    float Th = df_maxf(T - P->cooling * h, P->ambient_temperature), th = t + P->aging * h;
    float Te = df_maxf(T - P->cooling * dt, P->ambient_temperature), te = t + P->aging * dt;
    float s0 = df_substep_time(P, substep), sh = s0 + h, se = s0 + dt;
    float k1x, k1y, k1z, k2x, k2y, k2z;
    df_drift_velocity(X, Y, Z, T, t, s0, vx, vy, vz, P, winds, &k1x, &k1y, &k1z);
    df_drift_velocity(X + h * k1x, Y + h * k1y, Z + h * k1z, Th, th, sh, vx, vy, vz, P, winds, &k2x, &k2y, &k2z);
    float mx = k2x, my = k2y, mz = k2z; /* RK2: the midpoint slope */
    if (P->integrator == DF_INTEGRATOR_RK4) {
        float k3x, k3y, k3z, k4x, k4y, k4z;
        df_drift_velocity(X + h * k2x, Y + h * k2y, Z + h * k2z, Th, th, sh, vx, vy, vz, P, winds, &k3x, &k3y,
                          &k3z);
        df_drift_velocity(X + dt * k3x, Y + dt * k3y, Z + dt * k3z, Te, te, se, vx, vy, vz, P, winds, &k4x, &k4y,
                          &k4z);
        mx = (k1x + 2.0f * k2x + 2.0f * k3x + k4x) * (1.0f / 6.0f);
        my = (k1y + 2.0f * k2y + 2.0f * k3y + k4y) * (1.0f / 6.0f);
        mz = (k1z + 2.0f * k2z + 2.0f * k3z + k4z) * (1.0f / 6.0f);
    }
    float g0, g1, g2;
    df_gaussian3(df_mix(point_key, P->step * 4096u + substep), &g0, &g1, &g2);
    float diff = P->diffusion_weight * P->diffusion * T * DF_SQRT(dt);
    float rise = P->buoyancy_form == DF_BUOYANCY_MCCAFFREY ? P->buoyancy_weight * df_mccaffrey_step(t, P) : 0.0f;
    *x = X + (mx * dt + diff * g0);
    *y = Y + (my * dt + diff * g1 + rise);
    *z = Z + (mz * dt + diff * g2);
    *temperature = Te;
    *age = te;
}

/* One substep of equation 4.1 for one point: Euler (the wind as Algorithm
 * 5.3's displacement) or Runge-Kutta (the wind as a velocity). */
DF_INLINE void df_integrate_substep(float* x, float* y, float* z, float* temperature, float* age,
                                    float vx, float vy, float vz, df_u32 point_key, df_u32 substep,
                                    const df_integrate_params* P, DF_CONSTANT df_wind* winds)
{
    if (P->integrator != DF_INTEGRATOR_EULER) {
        df_integrate_rk_substep(x, y, z, temperature, age, vx, vy, vz, point_key, substep, P, winds);
        return;
    }
    /* alpha w(x, t): wind fields summed (eq. 4.10) */
    float wx = 0.0f, wy = 0.0f, wz = 0.0f;
    DF_UNROLL
    for (df_i32 k = 0; k < P->wind_count; ++k) {
        float dx, dy, dz;
        df_wind_displacement(&winds[k], *x, *y, *z, P->dt, &dx, &dy, &dz);
        wx += dx;
        wy += dy;
        wz += dz;
    }
    /* the flow noise at the substep's start, like the wind */
    float n[3] = {0.0f, 0.0f, 0.0f};
    if (df_flow_on(P)) df_flow_velocity(P, *x, *y, *z, df_substep_time(P, substep), n);
    df_integrate_terms(x, y, z, temperature, age, wx, wy, wz, vx, vy, vz, n[0], n[1], n[2], point_key, substep, P);
}

/* Advances one point through every substep of a frame step. (vx, vy, vz) is
 * the point's inherited source velocity (-V of its emitter at birth). */
DF_INLINE void df_integrate_point(float* x, float* y, float* z, float* temperature, float* age,
                                  float vx, float vy, float vz, df_u32 spline_id, df_u32 point_id,
                                  const df_integrate_params* P, DF_CONSTANT df_wind* winds)
{
    df_u32 point_key = df_key(P->seed, DF_STREAM_DIFFUSION, spline_id, point_id);
    for (df_i32 s = 0; s < P->substeps; ++s)
        df_integrate_substep(x, y, z, temperature, age, vx, vy, vz, point_key, (df_u32)s, P, winds);
}

#endif
