/* Volume rendering (render.mode "volume") with the shared body of
 * df_march.h: one work-item per pixel marches its ray through the medium (fire
 * voxels, soot voxels, bricks) and
 * writes its premultiplied RGBA and, with passes, its eight pass values (depth,
 * temperature, emission r g b, smoke, motion x y), each a plane of `pixels` floats. */
#include "df_march.h"

__kernel void df_march_pixels(__global const float* fire, __global const float* soot,
                              __global const unsigned char* bricks, const df_march_params march,
                              const df_render_params render, const uint pixels, __global float* rgba,
                              __global float* passes)
{
    const uint i = get_global_id(0);
    if (i >= pixels) return;
    const uint width = (uint)render.camera.width;
    df_march_pixel p;
    df_march_ray(fire, soot, bricks, &march, &render, (df_i32)(i % width), (df_i32)(i / width), &p);
    for (int c = 0; c < 4; ++c) rgba[(size_t)i * 4 + c] = p.rgba[c];
    if (!march.passes) return;
    passes[i] = p.depth;
    passes[pixels + i] = p.temperature;
    for (int c = 0; c < 3; ++c) passes[(size_t)(2 + c) * pixels + i] = p.emission[c];
    passes[(size_t)5 * pixels + i] = p.smoke;
    passes[(size_t)6 * pixels + i] = p.motion[0];
    passes[(size_t)7 * pixels + i] = p.motion[1];
}
