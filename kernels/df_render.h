/* Render parameters shared by host and kernels (pinhole camera + particle shading). */
#ifndef DF_RENDER_H
#define DF_RENDER_H
#include "df_common.h"

typedef struct {
    float position[3];
    float right[3];    /* camera basis, orthonormal */
    float up[3];
    float forward[3];
    float focal_px;    /* focal length in pixels: (height / 2) / tan(fov / 2) */
    df_i32 width;
    df_i32 height;
    float pad0;
} df_camera;

typedef struct {
    df_camera camera;
    float particle_size;       /* billboard diameter, m */
    float exposure;
    float ambient_temperature; /* T0, K */
    float start_temperature;   /* T_i, K */
    float max_age;             /* t_max, s */
    df_i32 darkening;          /* sh_dark */
    df_i32 alpha_by_age;       /* sh_alpha */
    float pad0;
    /* Derived by make_render_params so the shared splat code needs no division
     * (OpenCL's single-precision divide is not correctly rounded everywhere). */
    float near_plane;          /* m: particles nearer than this along forward are skipped */
    float inv_temperature_range; /* 1 / (T_i - T0); 0 when T_i <= T0 */
    float temperature_bias;    /* added to (T - T0) / (T_i - T0): 0, or 1 when T_i <= T0 */
    float inv_max_age;         /* 1 / t_max; 0 when t_max <= 0 (age then never fades) */
    float radius_scale_px;     /* particle_size / 2 * focal_px: pixel radius at depth 1 m */
    float min_radius_px;       /* footprint radius clamp, px */
    float max_radius_px;
    float inv_min_radius_px;   /* 1 / min_radius_px */
} df_render_params;

#endif
