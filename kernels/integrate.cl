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
 * by value. The points come packed, `count` values per array: `floats` holds
 * x y z temperature age (updated in place) then vx vy vz, `ids` the spline
 * ids then the point ids. The global size is padded to a multiple of the
 * work-group size, so the index is guarded. */
__kernel void df_integrate_points(__global float* floats, __global const uint* ids, const df_integrate_params params,
                                  __constant df_wind* winds, const uint count, const uint substep)
{
    const uint i = get_global_id(0);
    if (i < count) {
        df_integrate_params p = params;
        p.wind_count = DF_WIND_COUNT;
        p.buoyancy_form = DF_BUOYANCY_FORM;
        p.integrator = DF_INTEGRATOR;
        if (!DF_FLOW_NOISE) p.flow_amplitude = 0.0f;
        __global float* x = floats;
        __global float* y = floats + count;
        __global float* z = floats + 2u * count;
        __global float* temperature = floats + 3u * count;
        __global float* age = floats + 4u * count;
        __global const float* v = floats + 5u * count;
        float px = x[i], py = y[i], pz = z[i], t = temperature[i], a = age[i];
        const df_u32 key = df_key(p.seed, DF_STREAM_DIFFUSION, ids[i], ids[count + i]);
        df_integrate_substep(&px, &py, &pz, &t, &a, v[i], v[count + i], v[2u * count + i], key, substep, &p, winds);
        x[i] = px;
        y[i] = py;
        z[i] = pz;
        temperature[i] = t;
        age[i] = a;
    }
}
