/* Equation 4.1 for one spline point over one substep: the loop body shared by
 * every backend. */
#ifndef DF_INTEGRATE_H
#define DF_INTEGRATE_H
#include "df_math.h"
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

/* Everything of one Euler substep of equation 4.1 but the wind: (wx, wy, wz)
 * is the point's summed wind displacement over this substep (eq. 4.10), and
 * substep the index within the frame step (it keys the diffusion noise).
 * Split out so a backend may sum the wind fields in loops of its own. */
DF_INLINE void df_integrate_terms(float* x, float* y, float* z, float* temperature, float* age,
                                  float wx, float wy, float wz, float vx, float vy, float vz,
                                  df_u32 point_key, df_u32 substep, const df_integrate_params* P)
{
    float T = *temperature, t = *age;
    float dt = P->dt;
    /* beta d(T): a Wiener increment (sqrt(dt) scaling keeps the spread
     * independent of the substep count), amplitude proportional to T */
    float g0, g1, g2;
    df_gaussian3(df_mix(point_key, P->step * 4096u + substep), &g0, &g1, &g2);
    float diff = P->diffusion_weight * P->diffusion * T * DF_SQRT(dt);
    /* delta c(T, t): eq. 3.2 with g as a magnitude so hot points rise */
    float lift = P->buoyancy_weight * P->thermal_expansion * P->gravity * (T - P->ambient_temperature) * t * t;
    *x += P->wind_weight * wx + diff * g0 + P->source_weight * vx * dt;
    *y += P->wind_weight * wy + diff * g1 + (P->source_weight * vy + lift) * dt;
    *z += P->wind_weight * wz + diff * g2 + P->source_weight * vz * dt;
    /* eqs. 4.2 and 4.3 */
    *temperature = df_maxf(T - P->cooling * dt, P->ambient_temperature);
    *age = t + P->aging * dt;
}

/* One Euler substep of equation 4.1 for one point. */
DF_INLINE void df_integrate_substep(float* x, float* y, float* z, float* temperature, float* age,
                                    float vx, float vy, float vz, df_u32 point_key, df_u32 substep,
                                    const df_integrate_params* P, DF_CONSTANT df_wind* winds)
{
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
    df_integrate_terms(x, y, z, temperature, age, wx, wy, wz, vx, vy, vz, point_key, substep, P);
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
