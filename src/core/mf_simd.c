/* mf_simd.c: run-time choice of the lane-parallel evaluator and the batch driver around its
 * kernels (mf_simd.h; docs/simd.md). Compiled without special instruction-set flags: it only
 * asks the CPU and calls the kernel of a level the CPU has. */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "mf_simd.h"

/* Largest lane count of any level: the size of the tail buffer. */
#define MF_SIMD_MAX_LANES 8

static const char *const level_names[MF_SIMD_LEVEL_COUNT] = {"scalar", "avx2", "avx512"};

const char *mf_simd_level_name(mf_simd_level level)
{
    return (level >= 0 && level < MF_SIMD_LEVEL_COUNT) ? level_names[level] : "unknown";
}

int mf_simd_lanes(mf_simd_level level)
{
    return level == MF_SIMD_AVX512 ? 8 : level == MF_SIMD_AVX2 ? 4 : 1;
}

int mf_simd_level_available(mf_simd_level level)
{
    if (level == MF_SIMD_SCALAR)
        return 1;
#if defined(MFT_SIMD_X86) && (defined(__GNUC__) || defined(__clang__))
    __builtin_cpu_init();
    if (level == MF_SIMD_AVX2)
        return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    if (level == MF_SIMD_AVX512)
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
#endif
    return 0;
}

/* The highest available level not above `want`. */
static mf_simd_level lower_to_available(mf_simd_level want)
{
    int l = want;
    if (l >= MF_SIMD_LEVEL_COUNT)
        l = MF_SIMD_LEVEL_COUNT - 1;
    while (l > MF_SIMD_SCALAR && !mf_simd_level_available((mf_simd_level)l))
        --l;
    return l < 0 ? MF_SIMD_SCALAR : (mf_simd_level)l;
}

static mf_simd_level level_from_environment(void)
{
    const char *s = getenv("MFT_SIMD");
    mf_simd_level want = (mf_simd_level)(MF_SIMD_LEVEL_COUNT - 1);
    if (s && *s) {
        for (int l = 0; l < MF_SIMD_LEVEL_COUNT; ++l)
            if (strcmp(s, level_names[l]) == 0)
                want = (mf_simd_level)l;
    }
    return lower_to_available(want);
}

mf_simd_level mf_simd_level_default(void)
{
    /* The one piece of process state of the core: a cache of a value that depends only on the
     * CPU and the environment at the first call. Racing first calls compute the same value. */
    static atomic_int cached = -1;
    int l = atomic_load_explicit(&cached, memory_order_relaxed);
    if (l < 0) {
        l = level_from_environment();
        atomic_store_explicit(&cached, l, memory_order_relaxed);
    }
    return (mf_simd_level)l;
}

int mf_simd_covers(const mft_params *p, mft_mode mode)
{
    if (!p)
        return 0;
    if (p->model != MFT_MODEL_MF52 && p->model != MFT_MODEL_MF61 && p->model != MFT_MODEL_MF62)
        return 0;
    if (mode.side != MFT_SIDE_ASIS && mode.side != MFT_SIDE_LEFT && mode.side != MFT_SIDE_RIGHT)
        return 0;
    return 1;
}

static int input_finite(const mft_input *x)
{
    /* x - x is 0 for a finite x, NaN otherwise */
    const double s = (x->Fz - x->Fz) + (x->kappa - x->kappa) + (x->alpha - x->alpha) +
                     (x->gamma - x->gamma) + (x->phit - x->phit) + (x->Vx - x->Vx) + (x->P - x->P) +
                     (x->omega - x->omega);
    return s == 0;
}

static void run_kernel(mf_simd_level level, const mft_params *p, const mft_input *in, size_t n,
                       mft_mode mode, mft_output *out)
{
    if (level == MF_SIMD_AVX512)
        mf_simd_kernel_avx512(p, in, n, mode, out);
    else
        mf_simd_kernel_avx2(p, in, n, mode, out);
}

static mft_status scalar_batch(const mft_params *p, const mft_input *in, size_t n, mft_mode mode,
                               mft_output *out, mft_status *status)
{
    mft_status first = MFT_OK;
    for (size_t i = 0; i < n; ++i) {
        const mft_status s = mft_eval(p, &in[i], mode, &out[i], NULL);
        if (status)
            status[i] = s;
        if (s != MFT_OK && first == MFT_OK)
            first = s;
    }
    return first;
}

mft_status mf_simd_eval_batch(mf_simd_level level, const mft_params *p, const mft_input *in,
                              size_t n, mft_mode mode, mft_output *out, mft_status *status)
{
    if (n > 0 && (!in || !out))
        return MFT_ERR_ARGUMENT;
    level = lower_to_available(level);
    if (level == MF_SIMD_SCALAR || !mf_simd_covers(p, mode))
        return scalar_batch(p, in, n, mode, out, status);
    const size_t w = (size_t)mf_simd_lanes(level);
    mft_status first = MFT_OK;
    size_t i = 0;
    while (i + w <= n) {
        /* the longest run of whole blocks with finite inputs goes to the kernel in one call */
        size_t j = i;
        while (j + w <= n) {
            int ok = 1;
            for (size_t l = 0; l < w; ++l)
                ok &= input_finite(&in[j + l]);
            if (!ok)
                break;
            j += w;
        }
        if (j > i) {
            run_kernel(level, p, in + i, j - i, mode, out + i);
            if (status)
                for (size_t l = i; l < j; ++l)
                    status[l] = MFT_OK;
            i = j;
            continue;
        }
        /* a block with a non-finite input: mft_eval gives each point its status */
        const mft_status s = scalar_batch(p, in + i, w, mode, out + i, status ? status + i : NULL);
        if (s != MFT_OK && first == MFT_OK)
            first = s;
        i += w;
    }
    if (i < n) {
        /* the tail: padded with copies of its last point to a whole block */
        const size_t m = n - i;
        int ok = 1;
        for (size_t l = 0; l < m; ++l)
            ok &= input_finite(&in[i + l]);
        if (ok) {
            mft_input pad[MF_SIMD_MAX_LANES];
            mft_output res[MF_SIMD_MAX_LANES];
            for (size_t l = 0; l < w; ++l)
                pad[l] = in[i + (l < m ? l : m - 1)];
            run_kernel(level, p, pad, w, mode, res);
            memcpy(out + i, res, m * sizeof *res);
            if (status)
                for (size_t l = i; l < n; ++l)
                    status[l] = MFT_OK;
        } else {
            const mft_status s =
                scalar_batch(p, in + i, m, mode, out + i, status ? status + i : NULL);
            if (s != MFT_OK && first == MFT_OK)
                first = s;
        }
    }
    return first;
}

double mf_simd_floor(mf_simd_level level, const mft_input *in, size_t n, const int *counts)
{
    level = lower_to_available(level);
    if (level == MF_SIMD_AVX512)
        return mf_simd_floor_avx512(in, n, counts);
    if (level == MF_SIMD_AVX2)
        return mf_simd_floor_avx2(in, n, counts);
    return 0;
}
