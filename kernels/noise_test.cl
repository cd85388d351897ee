/* The noise functions of df_noise.h on a device, one work-item per sample, so
 * tests/test_noise.cpp can check they give the host's bits. Not part of the
 * backend: the test builds this file itself. */
#include "df_noise.h"

__kernel void df_noise_test_flow(__global const df_flow_noise_params* params, uint key, __global const float* x,
                                 __global const float* y, __global const float* z, __global const float* t,
                                 __global float* out)
{
    const size_t i = get_global_id(0);
    const df_flow_noise_params p = params[0];
    float v[3];
    df_flow_noise(&p, key, x[i], y[i], z[i], t[i], v);
    out[3 * i + 0] = v[0];
    out[3 * i + 1] = v[1];
    out[3 * i + 2] = v[2];
}

__kernel void df_noise_test_turbulence(__global const df_turbulence_params* params, uint key, float radius,
                                       __global const float* s, __global const float* theta,
                                       __global const float* t, __global float* out)
{
    const size_t i = get_global_id(0);
    const df_turbulence_params p = params[0];
    float d[3];
    df_turbulence(&p, key, radius, s[i], theta[i], t[i], d);
    out[3 * i + 0] = d[0];
    out[3 * i + 1] = d[1];
    out[3 * i + 2] = d[2];
}

__kernel void df_noise_test_lookup(__global const float* lattice, int heights, int angles, float spacing,
                                   __global const float* s, __global const float* theta, __global float* out)
{
    const size_t i = get_global_id(0);
    float d[3];
    df_turbulence_lookup(lattice, heights, angles, spacing, s[i], theta[i], d);
    out[3 * i + 0] = d[0];
    out[3 * i + 1] = d[1];
    out[3 * i + 2] = d[2];
}
