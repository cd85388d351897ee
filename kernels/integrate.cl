/* Equation 4.1 for every spline point, one substep per launch: one work-item
 * per point, the loop body shared with the host backends
 * (df_integrate_substep). */
#include "df_integrate.h"

/* Built without a count (e.g. a syntax check), the loop runs to the runtime count. */
#ifndef DF_WIND_COUNT
#define DF_WIND_COUNT params.wind_count
#endif
#ifndef DF_BUOYANCY_FORM
#define DF_BUOYANCY_FORM params.buoyancy_form
#endif
#ifndef DF_INTEGRATOR
#define DF_INTEGRATOR params.integrator
#endif
/* 0: a program without the flow noise (its amplitude is 0); 1: with it. */
#ifndef DF_FLOW_NOISE
#define DF_FLOW_NOISE 1
#endif

/* The host builds one program per wind-field count (DF_WIND_COUNT), so the
 * wind loop has a fixed trip count and unrolls: PoCL leaves a kernel with a
 * loop in it scalar. The buoyancy form, integrator and whether the flow noise
 * is on are build-time constants too, so the unused paths fold away. Wind fields sit in __constant memory; params is passed
 * by value. The global size is padded to a multiple of the work-group size,
 * so the index is guarded. */
__kernel void df_integrate_points(__global float* x, __global float* y, __global float* z,
                                  __global float* temperature, __global float* age,
                                  __global const float* vx, __global const float* vy,
                                  __global const float* vz, __global const uint* spline_id,
                                  __global const uint* point_id, const df_integrate_params params,
                                  __constant df_wind* winds, const uint count, const uint substep)
{
    const uint i = get_global_id(0);
    if (i < count) {
        df_integrate_params p = params;
        p.wind_count = DF_WIND_COUNT;
        p.buoyancy_form = DF_BUOYANCY_FORM;
        p.integrator = DF_INTEGRATOR;
        if (!DF_FLOW_NOISE) p.flow_amplitude = 0.0f;
        float px = x[i], py = y[i], pz = z[i], t = temperature[i], a = age[i];
        const df_u32 key = df_key(p.seed, DF_STREAM_DIFFUSION, spline_id[i], point_id[i]);
        df_integrate_substep(&px, &py, &pz, &t, &a, vx[i], vy[i], vz[i], key, substep, &p, winds);
        x[i] = px;
        y[i] = py;
        z[i] = pz;
        temperature[i] = t;
        age[i] = a;
    }
}
