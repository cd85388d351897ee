/* Render parameters shared by host and kernels (pinhole camera + particle shading). */
#ifndef DF_RENDER_H
#define DF_RENDER_H
#include "df_common.h"

/* Nodes of the blackbody table (core/render/blackbody.h), evenly spaced in
 * temperature from T0 to T_i; 4 floats each keep the struct, passed by value
 * to OpenCL kernels, at 656 bytes. */
#define DF_BLACKBODY_SIZE 32

/* df_render_params::color_mode */
#define DF_COLOR_RAMP 0
#define DF_COLOR_BLACKBODY 1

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
    df_i32 color_mode;         /* DF_COLOR_RAMP or DF_COLOR_BLACKBODY */
    /* Motion blur (render.motion_blur): the shutter is open from shutter_open
     * to shutter_close, in seconds from the frame's instant; equal: no blur. */
    float shutter_open;
    float shutter_close;
    float pad1;
    /* Per node k (temperature T0 + (T_i - T0) k / (DF_BLACKBODY_SIZE - 1)):
     * linear Rec.709 divided by its largest component, then -ln(intensity)
     * in [0, 87]. Intensity is interpolated in the log so Planck's steep
     * fall-off stays exponential between nodes. */
    float blackbody[DF_BLACKBODY_SIZE * 4];
} df_render_params;

#endif
