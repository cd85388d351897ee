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
} df_render_params;

#endif
