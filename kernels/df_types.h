/* Plain parameter blocks shared by host and kernels. Every member is a 4-byte
 * scalar so the layout is identical in C++ and OpenCL C; host code uploads
 * these structs to device buffers unchanged. */
#ifndef DF_TYPES_H
#define DF_TYPES_H
#include "df_common.h"

/* Wind field types (thesis 4.5). */
#define DF_WIND_UNIFORM 0
#define DF_WIND_SOURCE 1
#define DF_WIND_SINK 2
#define DF_WIND_VORTEX 3

/* One wind field, evaluated for the current frame. For circular fields (u, v,
 * axis) is an orthonormal basis with axis along the field's axis; for a uniform
 * field axis holds the unit direction. Strength is in m/s for uniform fields and
 * m^2/s (circulation, or volume flux per unit length) for circular ones. */
typedef struct {
    df_i32 type;
    float strength;
    float core_radius; /* m: below it the 1/r law becomes linear (Rankine core) */
    float pad0;
    float origin[3];
    float axis[3];
    float u[3];
    float v[3];
} df_wind;

/* Everything one Euler substep of equation 4.1 needs besides the points. */
typedef struct {
    float dt;                /* substep length, s */
    float wind_weight;       /* alpha */
    float diffusion_weight;  /* beta */
    float source_weight;     /* gamma */
    float buoyancy_weight;   /* delta */
    float thermal_expansion; /* beta_t, 1/K */
    float gravity;           /* |g|, m/s^2; buoyancy acts along +Y */
    float ambient_temperature; /* T0, K */
    float diffusion;         /* Brownian amplitude, m / (s^0.5 K) */
    float cooling;           /* c, K/s */
    float aging;             /* a, s/s */
    df_u32 seed;
    df_u32 step;             /* frame step index */
    df_i32 substeps;
    df_i32 wind_count;
    df_i32 pad0;
} df_integrate_params;

/* Arc-length table of one spline: DF_TABLE_SIZE samples evenly spaced in arc
 * length from the base (entry 0) to the tip, each DF_TABLE_STRIDE floats. */
#define DF_TABLE_SIZE 256
#define DF_TABLE_STRIDE 12
#define DF_T_PX 0
#define DF_T_PY 1
#define DF_T_PZ 2
#define DF_T_NX 3 /* rotation-minimizing normal */
#define DF_T_NY 4
#define DF_T_NZ 5
#define DF_T_BX 6 /* binormal = tangent x normal */
#define DF_T_BY 7
#define DF_T_BZ 8
#define DF_T_TEMPERATURE 9
#define DF_T_AGE 10

/* One spline's share of the fire-particle work (thesis 4.4 step 4). */
typedef struct {
    df_u32 key;            /* df_key(seed, DF_STREAM_FIRE, step, spline id) */
    df_u32 candidates;     /* particles_per_segment x segments */
    df_u32 table_offset;   /* first float of this spline's table */
    df_u32 profile_offset; /* first float of the emitter's profile */
    df_u32 profile_size;   /* >= 2 samples, radius at evenly spaced heights 0..1 */
    float radius;          /* m: the profile's unit radius */
    df_u32 pad0;
    df_u32 pad1;
} df_fire_spline;

#endif
