/* Portability layer for code shared by the C++ backends and OpenCL C 1.2 kernels.
 * Only the common subset of both languages is used: no templates, references,
 * overloads or namespaces; float literals carry an f. */
#ifndef DF_COMMON_H
#define DF_COMMON_H

#if defined(__OPENCL_C_VERSION__) || defined(__OPENCL_VERSION__)
#define DF_OPENCL 1
/* PoCL only vectorizes what it can inline. */
#define DF_INLINE inline __attribute__((always_inline))
#define DF_GLOBAL_CONST __global const
#define DF_CONSTANT __constant
/* PoCL unrolls no loop by itself, and a loop left in a kernel keeps the work-group
 * loop from vectorizing: kernels that fix the trip count at build time unroll fully. */
#define DF_UNROLL _Pragma("unroll")
typedef uint df_u32;
typedef int df_i32;
#define DF_SQRT(x) sqrt(x)
#define DF_FLOOR(x) floor(x)
#define DF_AS_UINT(x) as_uint(x)
#define DF_AS_FLOAT(x) as_float(x)
/* Contraction into fma would make kernels round differently from the host. */
#pragma OPENCL FP_CONTRACT OFF
#else
#include <math.h>
#include <stdint.h>
/* Always inlined: a body GCC declines to inline cannot be vectorized. */
#define DF_INLINE static inline __attribute__((always_inline))
#define DF_GLOBAL_CONST const
#define DF_CONSTANT const
#define DF_UNROLL
typedef uint32_t df_u32;
typedef int32_t df_i32;
#define DF_SQRT(x) sqrtf(x)
#define DF_FLOOR(x) floorf(x)
#define DF_AS_UINT(x) __builtin_bit_cast(df_u32, (float)(x))
#define DF_AS_FLOAT(x) __builtin_bit_cast(float, (df_u32)(x))
#endif

/* Selects instead of fminf/fmaxf: those are calls that block vectorization. */
DF_INLINE float df_minf(float a, float b) { return a < b ? a : b; }
DF_INLINE float df_maxf(float a, float b) { return a > b ? a : b; }
DF_INLINE float df_clampf(float x, float lo, float hi) { return df_minf(df_maxf(x, lo), hi); }
/* Two selects, not nested branches: GCC keeps this form branch-free. */
DF_INLINE df_i32 df_clampi(df_i32 x, df_i32 lo, df_i32 hi)
{
    df_i32 y = x > lo ? x : lo;
    return y < hi ? y : hi;
}

#define DF_PI 3.14159265358979323846f
#define DF_TWO_PI 6.28318530717958647692f

#endif
