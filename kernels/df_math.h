/* Portable transcendental functions built from +, *, floor and bit casts only.
 * With contraction off they round identically on every backend (g++, PoCL, GPU
 * drivers), which is what lets the backends match the serial reference bit for
 * bit; each platform's own sin/cos/log differ by a few ULP. Accuracy ~2 ULP on
 * the ranges used here (|x| < 1e5 for sin/cos, x > 0 for log). */
#ifndef DF_MATH_H
#define DF_MATH_H
#include "df_common.h"

/* sin(x) and cos(x) together: Cody-Waite reduction by pi/2, then Cephes' minimax
 * polynomials on [-pi/4, pi/4]. */
DF_INLINE void df_sincos(float x, float* s_out, float* c_out)
{
    float k = DF_FLOOR(x * 0.636619772367581343f + 0.5f);
    float r = x - k * 1.5703125f;
    r = r - k * 4.837512969970703125e-4f;
    r = r - k * 7.54978995489188216e-8f;
    float z = r * r;
    float s = ((-1.9515295891e-4f * z + 8.3321608736e-3f) * z - 1.6666654611e-1f) * z * r + r;
    float c = ((2.443315711809948e-5f * z - 1.388731625493765e-3f) * z + 4.166664568298827e-2f) * z * z
              - 0.5f * z + 1.0f;
    df_i32 q = ((df_i32)k) & 3;
    /* bit tests, not an == chain: PoCL turns the chain into a switch and leaves the kernel scalar */
    float sq = (q & 1) ? c : s;
    float cq = (q & 1) ? s : c;
    sq = (q & 2) ? -sq : sq;
    cq = ((q + 1) & 2) ? -cq : cq;
    *s_out = sq;
    *c_out = cq;
}

/* Natural logarithm for x > 0 (Cephes logf). */
DF_INLINE float df_log(float x)
{
    df_u32 bits = DF_AS_UINT(x);
    df_i32 e = (df_i32)((bits >> 23) & 0xffu) - 126;
    float m = DF_AS_FLOAT((bits & 0x007fffffu) | 0x3f000000u); /* m in [0.5, 1) */
    df_i32 small = m < 0.707106781186547524f;
    e = small ? e - 1 : e;
    m = small ? (m + m) - 1.0f : m - 1.0f;
    float z = m * m;
    float y = (((((((( 7.0376836292e-2f * m - 1.1514610310e-1f) * m + 1.1676998740e-1f) * m
              - 1.2420140846e-1f) * m + 1.4249322787e-1f) * m - 1.6668057665e-1f) * m
              + 2.0000714765e-1f) * m - 2.4999993993e-1f) * m + 3.3333331174e-1f) * m * z;
    float fe = (float)e;
    y = y + -2.12194440e-4f * fe;
    y = y - 0.5f * z;
    return (m + y) + 0.693359375f * fe;
}

#endif
