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

/* Everything one substep of equation 4.1 needs besides the points. */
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
    df_i32 buoyancy_form;    /* DF_BUOYANCY_* */
    df_i32 integrator;       /* DF_INTEGRATOR_* */
    float start_age;         /* s: a point's age at birth (gas time 0, McCaffrey form) */
    float plume_acceleration; /* m/s^2: McCaffrey's continuous region, u^2 = 2 a z */
    float plume_speed;       /* m/s: McCaffrey's intermittent-region speed */
    float plume_height;      /* m: where McCaffrey's plume region begins */
    float time;              /* s: scene time at the start of the frame step (flow noise) */
    float flow_amplitude;    /* m/s: LF02 level-1 flow noise A (RMS per component); 0: off */
    float flow_scale;        /* m: L, size of the swirls */
    float flow_speed;        /* m/s: U, the pattern rises along +Y at this speed */
    df_i32 pad0;             /* to 28 members, a multiple of 16 bytes */
    df_i32 pad1;
    df_i32 pad2;
} df_integrate_params;

/* Buoyancy forms: eq. 3.2's beta g (T - T0) t^2 used as a velocity, or the
 * rise along McCaffrey's centreline laws (docs/model.md, deviation 2). */
#define DF_BUOYANCY_THESIS 0
#define DF_BUOYANCY_MCCAFFREY 1

/* Integrators of the deterministic terms of eq. 4.1 per substep. */
#define DF_INTEGRATOR_EULER 0
#define DF_INTEGRATOR_RK2 1
#define DF_INTEGRATOR_RK4 2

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

/* One spline's share of the fire-particle work (thesis 4.4 step 4). Redraw
 * (the thesis): `candidates` points drawn afresh each frame. Coherent
 * (docs/model.md "Coherent fire particles"): candidate i is particle
 * first + i of the spline, born at the base tau_first - i * birth_interval
 * seconds ago; its gas age picks its arc fraction through the age map. */
#define DF_FIRE_COHERENT 1u   /* flags: persistent particles instead of redraw */
#define DF_FIRE_VELOCITY 2u   /* flags: age maps present, velocities computed */
#define DF_FIRE_TURBULENCE 4u /* flags: coherent particles displaced by level 2 (turb_* lattices) */
/* The step of a coherent spline's key: no redrawn frame uses it. */
#define DF_FIRE_COHERENT_STEP 0xffffffffu
/* Age map after each table: DF_AGE_MAP_SIZE arc fractions at evenly spaced
 * gas ages from age_lo to age_lo + (DF_AGE_MAP_SIZE - 1) / age_scale. */
#define DF_AGE_MAP_SIZE 256
/* Coherent particles' frames: per table row the centreline smoothed along the
 * arc and an offset frame (m, k) normal to it that does not twist with the
 * spine's kinks (docs/model.md "Coherent fire particles"). */
#define DF_FRAME_STRIDE 9
#define DF_F_PX 0
#define DF_F_MX 3
#define DF_F_KX 6
typedef struct {
    df_u32 key;            /* redraw: df_key(seed, DF_STREAM_FIRE, step, spline id); coherent: step DF_FIRE_COHERENT_STEP */
    df_u32 candidates;     /* redraw: particles_per_segment x segments; coherent: particles alive */
    df_u32 table_offset;   /* first float of this spline's table */
    df_u32 profile_offset; /* first float of the emitter's profile */
    df_u32 profile_size;   /* >= 2 samples, radius at evenly spaced heights 0..1 */
    float radius;          /* m: the profile's unit radius */
    df_u32 spline_id;      /* high 32 bits of every particle id */
    df_u32 flags;          /* DF_FIRE_COHERENT | DF_FIRE_VELOCITY */
    df_u32 step;           /* frame index these records belong to */
    df_u32 first;          /* coherent: particle index of candidate 0 (mod 2^32) */
    float tau_first;       /* coherent: s since particle `first` was born */
    float birth_interval;  /* coherent: s between births on this spline */
    float start_age;       /* gas age at the base at birth, s */
    float aging;           /* gas age per second */
    float dt;              /* frame length, s: velocities are per this step */
    df_u32 map_offset;     /* first float of this table's age map */
    float age_lo;          /* age map: age of entry 0 */
    float age_scale;       /* age map: entries per second of age (0: one age) */
    df_u32 prev_table_offset; /* the previous frame's table of this spline (this one if none) */
    df_u32 prev_map_offset;
    float prev_age_lo;
    float prev_age_scale;
    df_u32 frame_offset;      /* coherent: first float of the smoothed frames (DF_FRAME_STRIDE per row) */
    df_u32 prev_frame_offset; /* coherent: the previous frame's */
    float growth;          /* m: radius added at the tip, spread rate x arc length (0: none) */
    float prev_growth;     /* the previous frame's */
    df_u32 skeleton_id;    /* the skeleton spline this record maps (spline_id is its particle family's) */
    float length;          /* m: arc length of the spline */
    float prev_length;     /* the previous frame's */
    /* Level-2 turbulence lattice (DF_FIRE_TURBULENCE; kernels/df_noise.h): first
     * float, rows (heights), columns (angles; + 1 stored) and node spacing (m). */
    df_u32 turb_offset;
    df_i32 turb_heights;
    df_i32 turb_angles;
    float turb_spacing;
    df_u32 prev_turb_offset; /* the previous frame's lattice (this one's if none) */
    df_i32 prev_turb_heights;
    df_i32 prev_turb_angles;
    float prev_turb_spacing;
    df_u32 pad0;           /* to 40 members, a multiple of 16 bytes */
    df_u32 pad1;
} df_fire_spline;

#endif
