/* mf_simd_avx2.c: the lane-parallel evaluator with AVX2 + FMA, 4 lanes (mf_simd_impl.h).
 * Compiled with -mavx2 -mfma (CMakeLists.txt, block "simd"); only run where the CPU has them
 * (mf_simd.c checks). -ffp-contract=off still holds: FMA is only used inside SLEEF. */
#include "mf_simd.h"

#if defined(MFT_SIMD_X86) && defined(__AVX2__)
#include <immintrin.h>

#define MF_SIMD_W 4
#define MF_SIMD_KERNEL mf_simd_kernel_avx2
#define MF_SIMD_FLOOR mf_simd_floor_avx2
#define V_SQRT(x) ((vd)_mm256_sqrt_pd((__m256d)(x)))
#define V_BLEND(m, a, b) ((vd)_mm256_blendv_pd((__m256d)(b), (__m256d)(a), (__m256d)(m)))
#define V_MOVEMASK(m) _mm256_movemask_pd((__m256d)(m))
#if defined(MFT_HAVE_SLEEF)
#include <sleef.h>
#define V_TAN(x) ((vd)Sleef_tand4_u10avx2((__m256d)(x)))
#define V_EXP(x) ((vd)Sleef_expd4_u10avx2((__m256d)(x)))
#define V_CBRT(x) ((vd)Sleef_cbrtd4_u10avx2((__m256d)(x)))
/* pow(x, y) = exp(y log x) for the model's x >= 0 (loads, pressures; log 0 = -inf gives
 * pow's 0 or inf): two 1-ulp calls, ~2x cheaper than SLEEF's pow, a few ulp (|y log x| < 2) */
#define V_LOG(x) ((vd)Sleef_logd4_u10avx2((__m256d)(x)))
#define V_POW(x, y) V_EXP((y)*V_LOG(x))
#endif
#include "mf_simd_impl.h"

#else
/* not compiled for AVX2: never called (mf_simd_level_available says no) */
void mf_simd_kernel_avx2(const mft_params *p, const mft_input *in, size_t n, mft_mode mode,
                         mft_output *out)
{
    (void)p;
    (void)in;
    (void)n;
    (void)mode;
    (void)out;
}

double mf_simd_floor_avx2(const mft_input *in, size_t n, const int *counts)
{
    (void)in;
    (void)n;
    (void)counts;
    return 0;
}
#endif
