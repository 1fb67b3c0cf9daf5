/* mf_simd_impl.h: the lane-parallel evaluator, included once per instruction set by
 * mf_simd_avx2.c / mf_simd_avx512.c after they define
 *   MF_SIMD_W            lanes (4, 8)
 *   MF_SIMD_KERNEL       the kernel's name (mf_simd_kernel_avx2, ...)
 *   MF_SIMD_FLOOR        the name of its floor function (mft-bench)
 *   V_SQRT(x)            correctly rounded vector sqrt (an intrinsic)
 *   V_TAN, V_EXP, V_CBRT, V_POW(x, y)   when SLEEF is there (1.0-ulp variants); else lanes
 *                        call libm one by one for these few calls
 *   V_BLEND(m, a, b), V_MOVEMASK(m)     optional: one-instruction select and lane test
 *
 * It is mf.c's evaluate() lane by lane, in the same order of operations (the project builds
 * with -ffp-contract=off, so no fused multiply-add changes a rounding): branches on data become
 * masks and selects, branches on the parameter set or the mode stay branches (they are the same
 * for every lane). atan is fastmath.h's fm_atan with its three argument ranges merged into one
 * polynomial (bit for bit the scalar's: 8 M random arguments over 13 decades, none differs);
 * sin and cos are fastmath.h's kernels with the quadrant picked per lane (within 1 ulp of the
 * libm calls mf.c makes). Equation numbers: see mf.c. */
#ifndef MF_SIMD_W
#error "define MF_SIMD_W before including mf_simd_impl.h"
#endif

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "mftyre/mftyre.h"
#include "fastmath.h"
#include "mf_factors.h"
#include "mf_simd.h"
#include "vertical.h"

#define W MF_SIMD_W
typedef double vd __attribute__((vector_size(8 * W)));
typedef int64_t vm __attribute__((vector_size(8 * W))); /* a lane mask: all ones or zero */

#define MF_EPSILON 1e-6                  /* (4.E6a), as mf.c */
#define MATLAB_EPS 2.220446049250313e-16 /* vertical.c: MFeval adds it to a given omega */
#define RE_TOL 1e-9                      /* vertical.c: effective-radius fixed point */
#define RE_MAX_ITER 100
#define IKYA_STEP 1e-6 /* mf.c: central difference of iKya */

/* ---- lane helpers --------------------------------------------------------------------------- */

/* splat (not (vd){0} + x: that addition is not folded, -0 + 0 being +0) */
#if W == 4
#define VSPLAT_(x)                                                                                 \
    {                                                                                              \
        x, x, x, x                                                                                 \
    }
#elif W == 8
#define VSPLAT_(x)                                                                                 \
    {                                                                                              \
        x, x, x, x, x, x, x, x                                                                     \
    }
#else
#error "MF_SIMD_W must be 4 or 8"
#endif
static inline vd vs(double x)
{
    return (vd)VSPLAT_(x);
}

static inline vd vsel(vm m, vd a, vd b) /* m ? a : b per lane */
{
#ifdef V_BLEND
    return V_BLEND(m, a, b);
#else
    return (vd)(((vm)a & m) | ((vm)b & ~m));
#endif
}

#define VSIGN_BIT INT64_MIN /* the sign bit of a double */

static inline vd vabs(vd x)
{
    return (vd)((vm)x & ~VSIGN_BIT);
}

static inline vd vcopysign(vd a, vd s)
{
    return (vd)(((vm)a & ~VSIGN_BIT) | ((vm)s & VSIGN_BIT));
}

/* some / every lane of a mask; V_MOVEMASK (the sign bits as an integer) where the ISA has it */
static inline int vany(vm m)
{
#ifdef V_MOVEMASK
    return V_MOVEMASK(m) != 0;
#else
    int64_t r = 0;
    for (int l = 0; l < W; ++l)
        r |= m[l];
    return r != 0;
#endif
}

static inline int vall(vm m)
{
#ifdef V_MOVEMASK
    return V_MOVEMASK(m) == (1 << W) - 1;
#else
    int64_t r = -1;
    for (int l = 0; l < W; ++l)
        r &= m[l];
    return r == -1;
#endif
}

/* MATLAB sign (-1, 0, +1) and sign with sign(0) = +1, as mf_factors.h */
static inline vd vsign_m(vd x)
{
    return vsel((vm)(x > 0), vs(1), vsel((vm)(x < 0), vs(-1), vs(0)));
}

static inline vd vsign_p(vd x)
{
    return vsel((vm)(x < 0), vs(-1), vs(1));
}

static inline vd vcos_atan(vd x)
{
    return 1 / V_SQRT(1 + x * x);
}

static inline vd vsq(vd x)
{
    return x * x;
}

/* ---- atan, sin, cos (fastmath.h's, per lane) ------------------------------------------------ */

static inline vd v_atan_poly(vd u)
{
    const vd u2 = u * u, u4 = u2 * u2, u8 = u4 * u4;
    const vd e0 = FM_ATAN0 + FM_ATAN1 * u, e1 = FM_ATAN2 + FM_ATAN3 * u;
    const vd e2 = FM_ATAN4 + FM_ATAN5 * u, e3 = FM_ATAN6 + FM_ATAN7 * u;
    const vd e4 = FM_ATAN8 + FM_ATAN9 * u, e5 = FM_ATAN10 + FM_ATAN11 * u;
    const vd q0 = e0 + e1 * u2, q1 = e2 + e3 * u2, q2 = e4 + e5 * u2;
    return (q0 + q1 * u4) + q2 * u8;
}

/* fm_atan: the small range (a <= 1/2) is the general reconstruction with hi = lo = 0 and
 * z = a / 1, which gives the scalar's a + a u A(u) exactly (s = a, err = 0, 0 + x = x); the
 * two reductions share one division. NaN takes the last range, as in fm_atan. */
static inline vd v_atan(vd x)
{
    const vd a = vabs(x);
    const vm small = (vm)(a <= 0.5), mid = (vm)(a <= 2.0) & ~small;
    const vd d = a + 1.0, bb = d - a;
    const vd dd = (a - (d - bb)) + (1.0 - bb);
    const vd num = vsel(small, a, vsel(mid, a - 1.0, vs(-1.0)));
    const vd den = vsel(small, vs(1.0), vsel(mid, d, a));
    const vd z = num / den;
    const vd hi = vsel(small, vs(0), vsel(mid, vs(FM_PIO4_HI), vs(FM_PIO2_HI)));
    const vd lo_mid = FM_PIO4_LO - (z * dd) * (0.5 * (1.0 - z));
    const vd lo = vsel(small, vs(0), vsel(mid, lo_mid, vs(FM_PIO2_LO)));
    const vd u = z * z, zu = z * u;
    const vd s = hi + z;
    const vd err = (hi - s) + z;
    const vd r = s + ((err + lo) + zu * v_atan_poly(u));
    return vcopysign(r, x);
}

static inline vd v_sin_kernel(vd y, vd ylo)
{
    const vd u = y * y, u2 = u * u, yu = y * u;
    const vd p =
        (FM_SIN0 + FM_SIN1 * u) + u2 * ((FM_SIN2 + FM_SIN3 * u) + u2 * (FM_SIN4 + FM_SIN5 * u));
    return y + (yu * p + (ylo - (0.5 * u) * ylo));
}

static inline vd v_cos_kernel(vd y, vd ylo)
{
    const vd u = y * y, u2 = u * u;
    const vd h = 0.5 * u, w = 1.0 - h;
    const vd p =
        (FM_COS0 + FM_COS1 * u) + u2 * ((FM_COS2 + FM_COS3 * u) + u2 * (FM_COS4 + FM_COS5 * u));
    return w + (((1.0 - w) - h) + (u2 * p - y * ylo));
}

/* sin(x + shift pi/2), shift 0 (sin) or 1 (cos): fm_rem_pio2_ per lane (the quadrant is the
 * low bits of t = x 2/pi + 1.5 2^52, the integer it holds), both kernels, a select. Lanes
 * beyond FM_TRIG_BOUND (never in the model's ranges) are redone by libm. */
static inline vd v_sincos_q(vd x, int shift)
{
    const vd t = x * FM_2_PI + FM_ROUND_SHIFT;
    const vd k = t - FM_ROUND_SHIFT;
    const vd r1 = x - k * FM_PIO2_1;
    const vd kp2 = k * FM_PIO2_2;
    const vd y = r1 - kp2;
    const vd ylo = ((r1 - y) - kp2) - k * FM_PIO2_3;
    const vm q = ((vm)t + shift) & 3;
    const vd ks = v_sin_kernel(y, ylo), kc = v_cos_kernel(y, ylo);
    vd r = vsel((vm)((q & 1) != 0), kc, ks);
    r = vsel((vm)((q & 2) != 0), -r, r);
    const vd a = vabs(x);
    if (!shift)
        r = vsel((vm)(a < 0x1p-26), x, r);
    const vm far = ~(vm)(a <= FM_TRIG_BOUND);
    if (vany(far)) {
        for (int l = 0; l < W; ++l)
            if (far[l])
                r[l] = shift ? cos(x[l]) : sin(x[l]);
    }
    return r;
}

static inline vd v_sin(vd x)
{
    return v_sincos_q(x, 0);
}

static inline vd v_cos(vd x)
{
    return v_sincos_q(x, 1);
}

/* mf_atan(Bx, E): the inner atan only where some lane needs it (E = 0 gives Bx exactly). */
static inline vd v_mf_atan(vd Bx, vd E)
{
    const vm zero = (vm)(E == 0);
    if (vall(zero))
        return v_atan(Bx);
    return v_atan(vsel(zero, Bx, Bx - E * (Bx - v_atan(Bx))));
}

static inline vd v_weighting(vd B, double C, vd E, vd x)
{
    return v_cos(C * v_mf_atan(B * x, E));
}

#ifndef V_TAN
static inline vd v_lanes_tan(vd x)
{
    for (int l = 0; l < W; ++l)
        x[l] = tan(x[l]);
    return x;
}
static inline vd v_lanes_exp(vd x)
{
    for (int l = 0; l < W; ++l)
        x[l] = exp(x[l]);
    return x;
}
static inline vd v_lanes_cbrt(vd x)
{
    for (int l = 0; l < W; ++l)
        x[l] = cbrt(x[l]);
    return x;
}
static inline vd v_lanes_pow(vd x, vd y)
{
    for (int l = 0; l < W; ++l)
        x[l] = pow(x[l], y[l]);
    return x;
}
#define V_TAN(x) v_lanes_tan(x)
#define V_EXP(x) v_lanes_exp(x)
#define V_CBRT(x) v_lanes_cbrt(x)
#define V_POW(x, y) v_lanes_pow(x, y)
#endif

/* ---- the operating point (mf.c's mf_point) -------------------------------------------------- */

/* What does not change between lanes: the parameter set, the mode and what follows from them. */
typedef struct vctx {
    const mft_params *p;
    int limits, alpha_star_mode, turn_slip, mf52, mf62;
    int ts_shift, ts_spin; /* turn slip with the file's data for SHyp / the spin moment (mf.c) */
    double Fz0_prime, LMUX_star, LMUY_star, LMUX_prime, LMUY_prime;
} vctx;

typedef struct vpoint {
    vd uFz, Fz, Fz_low, ukappa, kappa, kappa_low, ualpha, alpha, ugamma, gamma, phit;
    vd Vcx, P, omega, Re, Romega;
    vm low_speed;
    vd rs; /* reduction_smooth where low_speed, else 1 (x * 1 = x: no select needed) */
    vd dfz, dpi, alpha_star, gamma_star, cos_alpha_prime, tan_alpha;
    vd phi, epsilong; /* turn slip: spin (4.76) and (4.90); 0 without turn slip */
    vm flags;
} vpoint;

/* Lane loads from the array of structures. */
#define V_LOAD(dst, in, field)                                                                     \
    do {                                                                                           \
        for (int l_ = 0; l_ < W; ++l_)                                                             \
            (dst)[l_] = (in)[l_].field;                                                            \
    } while (0)

static void vctx_init(vctx *k, const mft_params *p, mft_mode mode)
{
    /* (4.E7), (4.E8) with LMUV = 0 and A_mu = 1 exactly as mf.c forms them (Vs drops out) */
    const double LMUV = 0.0, AMU = 1.0, Vs = 0.0;
    k->p = p;
    k->limits = mode.limits;
    k->alpha_star_mode = mode.alpha_star;
    k->turn_slip = mode.turn_slip;
    /* a turn-slip group whose coefficients are 0 has no turn-slip effect (mf_factors.h) */
    k->ts_shift = mf_turn_slip_shift_data(p);
    k->ts_spin = mf_turn_slip_spin_data(p);
    k->mf52 = p->model == MFT_MODEL_MF52;
    k->mf62 = p->model == MFT_MODEL_MF62;
    k->Fz0_prime = p->LFZO * p->FNOMIN; /* (4.E1) */
    k->LMUX_star = p->LMUX / (1 + LMUV * Vs / p->LONGVL);
    k->LMUY_star = p->LMUY / (1 + LMUV * Vs / p->LONGVL);
    k->LMUX_prime = AMU * k->LMUX_star / (1 + (AMU - 1) * k->LMUX_star);
    k->LMUY_prime = AMU * k->LMUY_star / (1 + (AMU - 1) * k->LMUY_star);
}

/* x clipped to [lo, hi] with the flag where it was outside (the limit checks of parseInputs). */
static inline vd vclip(vd x, double lo, double hi, vm *flags, unsigned bit)
{
    const vm below = (vm)(x < lo), above = (vm)(x > hi);
    *flags |= (below | above) & (int64_t)bit;
    return vsel(below, vs(lo), vsel(above, vs(hi), x));
}

/* mf.c process_inputs + mf_effective_radius (vertical.c). in: W points, already mirrored. */
static void v_prepare(const vctx *k, const mft_input *in, vpoint *c)
{
    const mft_params *p = k->p;
    vd Fz, kappa, alpha, gamma, phit, Vcx, P, omega_in;
    V_LOAD(Fz, in, Fz);
    V_LOAD(kappa, in, kappa);
    V_LOAD(alpha, in, alpha);
    V_LOAD(gamma, in, gamma);
    V_LOAD(phit, in, phit);
    V_LOAD(Vcx, in, Vx);
    V_LOAD(P, in, P);
    V_LOAD(omega_in, in, omega);
    c->flags = (vm){0};
    Fz = vsel((vm)(Fz < 0), vs(0), Fz);
    c->uFz = Fz;
    c->ukappa = kappa;
    c->kappa_low = kappa;
    c->ualpha = alpha;
    c->ugamma = gamma;
    c->Vcx = Vcx;
    P = vsel((vm)(P != 0), P, vs(p->INFLPRES));
    vd Fz_low = Fz;
    const vd alpha_in = alpha;
    vd tan_input = vs(0);
    c->rs = vs(1);
    c->low_speed = (vm){0};
    if (k->limits) {
        const double VXLOW = p->VXLOW;
        if (vany((vm)(phit != 0)))
            phit = phit * v_cos(alpha);
        c->low_speed = (vm)(vabs(Vcx) <= VXLOW);
        if (vany(c->low_speed)) {
            const vd smooth = 1 - 0.5 * (1 + v_cos(M_PI * (Vcx / VXLOW))); /* MFeval */
            c->rs = vsel(c->low_speed, smooth, vs(1));
            const vd reduction_linear = vabs(Vcx / VXLOW);
            c->kappa_low = vsel(c->low_speed, kappa * reduction_linear, kappa);
            phit = vsel(c->low_speed, phit * reduction_linear, phit);
            kappa = vsel(c->low_speed, kappa * reduction_linear, kappa);
            c->flags |= c->low_speed & MFT_LIM_LOW_SPEED;
        }
        tan_input = V_TAN(alpha);
        const vd Vsy = tan_input * Vcx;
        phit = vsel((vm)(Vcx < 0), -phit, phit);
        const vd speed_sum = vabs(Vcx) + vabs(Vsy);
        alpha = vsel((vm)(speed_sum < VXLOW), alpha * (speed_sum / VXLOW), alpha);
        alpha = vclip(alpha, p->ALPMIN, p->ALPMAX, &c->flags, MFT_LIM_ALPHA);
        gamma = vclip(gamma, p->CAMMIN, p->CAMMAX, &c->flags, MFT_LIM_GAMMA);
        const vm high = (vm)(Fz > p->FZMAX);
        c->flags |= high & MFT_LIM_FZ_HIGH;
        Fz = vsel(high, vs(p->FZMAX), Fz);
        const vm lowfz = (vm)(Fz < p->FZMIN);
        c->flags |= lowfz & MFT_LIM_FZ_LOW;
        Fz_low = vsel(lowfz, vs(p->FZMIN), Fz);
        P = vclip(P, p->PRESMIN, p->PRESMAX, &c->flags, MFT_LIM_P);
        kappa = vclip(kappa, p->KPUMIN, p->KPUMAX, &c->flags, MFT_LIM_KAPPA);
    }
    c->ualpha = vsel((vm)(Vcx == 0), vs(0), c->ualpha);
    c->Fz = Fz;
    c->Fz_low = Fz_low;
    c->kappa = kappa;
    c->alpha = alpha;
    c->gamma = gamma;
    c->phit = phit;
    c->P = P;

    /* calculateBasic */
    c->dfz = (Fz - k->Fz0_prime) / k->Fz0_prime; /* (4.E2a) */
    c->dpi = (P - p->NOMPRES) / p->NOMPRES;      /* (4.E2b) */
    if (k->limits) {
        const vm same = (vm)(alpha == alpha_in);
        c->tan_alpha = vall(same) ? tan_input : vsel(same, tan_input, V_TAN(alpha));
    } else {
        c->tan_alpha = V_TAN(alpha);
    }
    if (k->alpha_star_mode) {
        c->alpha_star = c->tan_alpha * vsign_m(Vcx); /* (4.E3) */
        c->gamma_star = v_sin(gamma);                /* (4.E4) */
    } else {
        c->alpha_star = alpha;
        c->gamma_star = gamma;
    }
    const vd Vsy = c->tan_alpha * vabs(Vcx);           /* (2.12) */
    const vd Vc = V_SQRT(Vcx * Vcx + Vsy * Vsy);       /* (3.39) */
    const vd Vc_prime = Vc + MF_EPSILON * vsign_p(Vc); /* (4.E6a) */
    c->cos_alpha_prime = Vcx / Vc_prime;               /* (4.E6) */

    /* vertical.c mf_effective_radius: paper (1), (5), (7) */
    const double R0 = p->UNLOADED_RADIUS, Fz0 = p->FNOMIN;
    const vd Cz = p->VERTICAL_STIFFNESS * (1 + p->PFZ1 * c->dpi); /* (5) */
    const vd defl = (Fz0 / Cz) * (p->DREFF * v_atan(p->BREFF * (c->uFz / Fz0)) +
                                  p->FREFF * (c->uFz / Fz0)); /* (7), load part */
    const vm given = (vm)(omega_in != 0);
#define V_FREE_RADIUS(w) (R0 * (p->Q_RE0 + p->Q_V1 * vsq(((w)*R0) / p->LONGVL))) /* (1) */
    vd w = vs(0), Rw = V_FREE_RADIUS(vs(0)), re = vs(R0 * 0.965), re_old = vs(R0);
    vm active = ~given & (vm)(vabs(re_old - re) > RE_TOL);
    const vd ukappa = c->ukappa;
    for (int i = 0; i < RE_MAX_ITER && vany(active); ++i) {
        re_old = vsel(active, re, re_old);
        w = vsel(active, (ukappa * Vcx + Vcx) / re, w); /* (2.5) */
        Rw = vsel(active, V_FREE_RADIUS(w), Rw);
        re = vsel(active, Rw - defl, re);
        active &= (vm)(vabs(re_old - re) > RE_TOL);
    }
    const vd wg = omega_in + MATLAB_EPS;
    const vd Rwg = V_FREE_RADIUS(wg);
#undef V_FREE_RADIUS
    c->omega = vsel(given, wg, w);
    c->Romega = vsel(given, Rwg, Rw);
    c->Re = vsel(given, Rwg - defl, re);

    /* mf.c turn_slip_spin: (4.75), (4.76), (4.90) */
    c->phi = vs(0);
    c->epsilong = vs(0);
    if (k->turn_slip) {
        c->epsilong = p->PECP1 * (1 + p->PECP2 * c->dfz); /* (4.90) */
        const vd Vsy_t = -c->tan_alpha * vabs(Vcx);
        vd Vc_t = V_SQRT(Vcx * Vcx + Vsy_t * Vsy_t);
        Vc_t = vsel((vm)(vabs(Vcx) < p->VXLOW), p->VXLOW * vsign_p(Vcx), Vc_t);
        const vd psi_dot = -c->phit * Vc_t; /* (4.75) */
        c->phi =
            (1 / Vc_t) * (psi_dot - (1 - c->epsilong) * c->omega * v_sin(c->gamma)); /* (4.76) */
    }
}

/* ---- forces --------------------------------------------------------------------------------- */

static vd v_fx0(const vctx *k, vpoint *c, vd *mux_out, vd *Kxk_out)
{
    const mft_params *p = k->p;
    const vd Fz = c->Fz, dfz = c->dfz, dpi = c->dpi, kappa = c->kappa, gamma = c->gamma;
    vd zeta1 = vs(1);
    if (k->turn_slip) {
        const vd Bxp = p->PDXP1 * (1 + p->PDXP2 * dfz) * vcos_atan(p->PDXP3 * kappa); /* (4.106) */
        zeta1 = vcos_atan(Bxp * p->UNLOADED_RADIUS * c->phi);                         /* (4.105) */
    }
    const double Cx = p->PCX1 * p->LCX; /* (4.E11) */
    vd mux = (p->PDX1 + p->PDX2 * dfz) * (1 + p->PPX3 * dpi + p->PPX4 * dpi * dpi) *
             (1 - p->PDX3 * gamma * gamma) * k->LMUX_star; /* (4.E13) */
    mux = vsel((vm)(Fz == 0), vs(0), mux);
    const vd Dx = mux * Fz * zeta1; /* (4.E12) */
    const vd Kxk = Fz * (p->PKX1 + p->PKX2 * dfz) * V_EXP(p->PKX3 * dfz) *
                   (1 + p->PPX1 * dpi + p->PPX2 * dpi * dpi) * p->LKX; /* (4.E15) */
    const vd Bx = Kxk / (Cx * Dx + MF_EPSILON * vsign_p(Dx));          /* (4.E16) */
    const vd SHx = ((p->PHX1 + p->PHX2 * dfz) * p->LHX) * c->rs;       /* (4.E17) */
    const vd SVx =
        (Fz * (p->PVX1 + p->PVX2 * dfz) * p->LVX * k->LMUX_prime * zeta1) * c->rs; /* (4.E18) */
    const vd kappax = kappa + SHx;                                                 /* (4.E10) */
    vd Ex = (p->PEX1 + p->PEX2 * dfz + p->PEX3 * dfz * dfz) * (1 - p->PEX4 * vsign_m(kappax)) *
            p->LEX; /* (4.E14) */
    if (k->limits) {
        const vm m = (vm)(Ex > 1);
        c->flags |= m & MFT_LIM_COEFF;
        Ex = vsel(m, vs(1), Ex);
    }
    vd Fx0 = Dx * v_sin(Cx * v_mf_atan(Bx * kappax, Ex)) + SVx; /* (4.E9) */
    Fx0 = vsel((vm)(c->Vcx < 0), -Fx0, Fx0);
    *mux_out = mux;
    *Kxk_out = Kxk;
    return Fx0;
}

typedef struct vfy0 {
    vd Fy0, muy, Kya, Kyg0, SHy, SVy, By, Kya_shape;
    vd zeta2, zeta3, SHyp; /* turn slip (1, 1, 0 without) */
} vfy0;

/* mf.c fy0 with the turn-slip factors (4.77)-(4.89) (all 1, SHyp 0, without turn slip: x * 1
 * is x, so the products keep them); same: the evaluation at the point's own gamma* (Kyg0,
 * zeta2, zeta3, SHyp and, when PKY5 = 0, the Kya shape are taken from it). */
static void v_fy0(const vctx *k, vpoint *c, vd gamma_star, vfy0 *r, const vfy0 *same)
{
    const mft_params *p = k->p;
    const vd Fz = c->Fz, dfz = c->dfz, dpi = c->dpi;
    const double Fz0_prime = k->Fz0_prime, R0 = p->UNLOADED_RADIUS;
    vd zeta2 = vs(1), zeta3 = vs(1), zeta0 = vs(1), zeta4 = vs(1);
    if (same) {
        zeta2 = same->zeta2;
        zeta3 = same->zeta3;
    } else if (k->turn_slip) {
        const vd phi = c->phi;
        zeta3 = vcos_atan(p->PKYP1 * R0 * R0 * phi * phi); /* (4.79) */
        const vd Byp =
            p->PDYP1 * (1 + p->PDYP2 * dfz) * vcos_atan(p->PDYP3 * c->tan_alpha);      /* (4.78) */
        zeta2 = vcos_atan(Byp * (R0 * vabs(phi) + p->PDYP4 * V_SQRT(R0 * vabs(phi)))); /* (4.77) */
    }
    vd Kya_shape;
    if (same && p->PKY5 == 0) {
        Kya_shape = same->Kya_shape;
    } else {
        const vd Kya_arg = (Fz / Fz0_prime) /
                           ((p->PKY2 + p->PKY5 * gamma_star * gamma_star) * (1 + p->PPY2 * dpi));
        Kya_shape = v_sin(p->PKY4 * v_atan(Kya_arg));
    }
    const vd Kya = p->PKY1 * Fz0_prime * (1 + p->PPY1 * dpi) * (1 - p->PKY3 * vabs(gamma_star)) *
                   Kya_shape * zeta3 * p->LKY; /* (4.E25) */
    const vd SVyg =
        Fz * (p->PVY3 + p->PVY4 * dfz) * gamma_star * p->LKYC * k->LMUY_prime * zeta2; /* (4.E28) */
    vd Kyg0;
    if (same) {
        Kyg0 = same->Kyg0;
    } else if (k->mf52) {
        const vd Kya0_52 =
            p->PKY1 * Fz0_prime * v_sin(p->PKY4 * v_atan(Fz / (p->PKY2 * Fz0_prime))) * p->LKYC;
        Kyg0 = (p->PHY3 * Kya0_52 + Fz * (p->PVY3 + p->PVY4 * dfz)) * p->LKYC;
    } else {
        Kyg0 = Fz * (p->PKY6 + p->PKY7 * dfz) * (1 + p->PPY5 * dpi) * p->LKYC; /* (4.E30) */
    }
    vd SHyp = vs(0);
    const int shift = k->turn_slip && k->ts_shift;
    if (shift && same) {
        SHyp = same->SHyp;
    } else if (shift) {
        /* Kya at zero camber (MFeval, after IPG): BCD of Fy at gamma = 0 */
        const vd Kya0 =
            p->PKY1 * Fz0_prime * (1 + p->PPY1 * dpi) *
            v_sin(p->PKY4 * v_atan((Fz / Fz0_prime) / (p->PKY2 * (1 + p->PPY2 * dpi)))) * zeta3 *
            p->LKY;
        const vd Kyao_prime = Kya0 + MF_EPSILON * vsign_p(Kya0);
        const double CHyp = p->PHYP1;                                  /* (4.85) */
        const vd DHyp = (p->PHYP2 + p->PHYP3 * dfz) * vsign_m(c->Vcx); /* (4.86) */
        double EHyp = p->PHYP4;                                        /* (4.87) */
        if (k->limits && EHyp > 1) {
            EHyp = 1;
            c->flags |= (int64_t)MFT_LIM_COEFF;
        }
        const vd KyRp0 = Kyg0 / (1 - c->epsilong);          /* (4.89) */
        const vd BHyp = KyRp0 / (CHyp * DHyp * Kyao_prime); /* (4.88) */
        const vm nz = (vm)(DHyp != 0); /* at Vx = 0 no shift (MFeval: 0 * Inf = NaN) */
        if (vany(nz))
            SHyp =
                vsel(nz,
                     DHyp * v_sin(CHyp * v_mf_atan(vsel(nz, BHyp * R0 * c->phi, vs(0)), vs(EHyp))) *
                         vsign_m(c->Vcx),
                     vs(0)); /* (4.80) */
    }
    if (shift) {
        const vd Kya_prime = Kya + MF_EPSILON * vsign_p(Kya); /* (4.E39) */
        zeta0 = vs(0);                                        /* (4.83) */
        zeta4 = 1 + SHyp - SVyg / Kya_prime;                  /* (4.84) */
    }
    vd SHy;
    if (k->mf52)
        SHy = (p->PHY1 + p->PHY2 * dfz) * p->LHY + p->PHY3 * gamma_star * p->LKYC;
    else
        SHy = (p->PHY1 + p->PHY2 * dfz) * p->LHY +
              ((Kyg0 * gamma_star - SVyg) / (Kya + MF_EPSILON * vsign_p(Kya))) * zeta0 + zeta4 -
              1;                                                                     /* (4.E27) */
    vd SVy = Fz * (p->PVY1 + p->PVY2 * dfz) * p->LVY * k->LMUY_prime * zeta2 + SVyg; /* (4.E29) */
    SVy = SVy * c->rs;
    SHy = SHy * c->rs;
    const vd alphay = c->alpha_star + SHy; /* (4.E20) */
    const double Cy = p->PCY1 * p->LCY;    /* (4.E21) */
    vd muy = (p->PDY1 + p->PDY2 * dfz) * (1 + p->PPY3 * dpi + p->PPY4 * dpi * dpi) *
             (1 - p->PDY3 * gamma_star * gamma_star) * k->LMUY_star; /* (4.E23) */
    const vd Dy = muy * Fz * zeta2;                                  /* (4.E22) */
    vd Ey = (p->PEY1 + p->PEY2 * dfz) *
            (1 + p->PEY5 * gamma_star * gamma_star -
             (p->PEY3 + p->PEY4 * gamma_star) * vsign_p(alphay)) *
            p->LEY; /* (4.E24) */
    if (k->limits) {
        const vm m = (vm)(Ey > 1);
        c->flags |= m & MFT_LIM_COEFF;
        Ey = vsel(m, vs(1), Ey);
    }
    const vd By = Kya / (Cy * Dy + MF_EPSILON * vsign_p(Dy));   /* (4.E26) */
    vd Fy0 = Dy * v_sin(Cy * v_mf_atan(By * alphay, Ey)) + SVy; /* (4.E19) */
    if (k->alpha_star_mode)
        Fy0 = vsel((vm)(c->Vcx < 0), -Fy0, Fy0);
    muy = vsel((vm)(Fz == 0), vs(0), muy);
    r->Fy0 = Fy0;
    r->muy = muy;
    r->Kya = Kya;
    r->Kyg0 = Kyg0;
    r->SHy = SHy;
    r->SVy = SVy;
    r->By = By;
    r->Kya_shape = Kya_shape;
    r->zeta2 = zeta2;
    r->zeta3 = zeta3;
    r->SHyp = SHyp;
}

/* mf.c gxa: (4.E50)-(4.E57) */
static vd v_gxa(const vctx *k, vpoint *c)
{
    const mft_params *p = k->p;
    const double Cxa = p->RCX1;          /* (4.E55) */
    vd Exa = p->REX1 + p->REX2 * c->dfz; /* (4.E56) */
    if (k->limits) {
        const vm m = (vm)(Exa > 1);
        c->flags |= m & MFT_LIM_COEFF;
        Exa = vsel(m, vs(1), Exa);
    }
    const double SHxa = p->RHX1; /* (4.E57) */
    const vd Bxa = (p->RBX1 + p->RBX3 * c->gamma_star * c->gamma_star) *
                   vcos_atan(p->RBX2 * c->kappa) * p->LXAL; /* (4.E54) */
    const vd alphas = c->alpha_star + SHxa;                 /* (4.E53) */
    vd Gxa0 = vs(1);
    if (SHxa != 0) {
        const vm b0 = (vm)(Bxa * SHxa == 0);
        Gxa0 = vsel(b0, vs(1), v_weighting(Bxa, Cxa, Exa, vs(SHxa))); /* (4.E52) */
    }
    return v_weighting(Bxa, Cxa, Exa, alphas) / Gxa0; /* (4.E51) */
}

/* mf.c gyk: (4.E59)-(4.E67) */
static vd v_gyk(const vctx *k, vpoint *c, vd muy, vd zeta2, vd *SVyk_out)
{
    const mft_params *p = k->p;
    const vd dfz = c->dfz, gs = c->gamma_star, as = c->alpha_star, kappa = c->kappa;
    const vd DVyk = muy * c->Fz * (p->RVY1 + p->RVY2 * dfz + p->RVY3 * gs) *
                    vcos_atan(p->RVY4 * as) * zeta2; /* (4.E67) */
    vd SVyk = vsel((vm)(DVyk == 0), vs(0),
                   DVyk * v_sin(p->RVY5 * v_atan(p->RVY6 * kappa)) * p->LVYKA); /* (4.E66) */
    const vd SHyk = p->RHY1 + p->RHY2 * dfz;                                    /* (4.E65) */
    vd Eyk = p->REY1 + p->REY2 * dfz;                                           /* (4.E64) */
    if (k->limits) {
        const vm m = (vm)(Eyk > 1);
        c->flags |= m & MFT_LIM_COEFF;
        Eyk = vsel(m, vs(1), Eyk);
    }
    const double Cyk = p->RCY1; /* (4.E63) */
    const vd Byk =
        (p->RBY1 + p->RBY4 * gs * gs) * vcos_atan(p->RBY2 * (as - p->RBY3)) * p->LYKA; /* (4.E62) */
    const vd kappas = kappa + SHyk;                                                    /* (4.E61) */
    const vm b0 = (vm)(Byk * SHyk == 0);
    vd Gyk0 = vs(1);
    if (!vall(b0))
        Gyk0 = vsel(b0, vs(1), v_weighting(Byk, Cyk, Eyk, SHyk)); /* (4.E60) */
    const vd Gyk = v_weighting(Byk, Cyk, Eyk, kappas) / Gyk0;     /* (4.E59) */
    *SVyk_out = SVyk * c->rs;
    return Gyk;
}

static vd v_lateral_force(const vctx *k, vpoint *c, vfy0 *f, vd *Gyk, vd *SVyk)
{
    v_fy0(k, c, c->gamma_star, f, NULL);
    *Gyk = v_gyk(k, c, f->muy, f->zeta2, SVyk); /* zeta2 = 1 without turn slip */
    return *Gyk * f->Fy0 + *SVyk;
}

/* c_atan(c, x) of mf.c: c atan(x), 0 when c = 0 (c is a coefficient: the same for all lanes) */
static inline vd v_c_atan(double cf, vd x)
{
    return cf == 0 ? vs(0) : cf * v_atan(x);
}

/* mf.c overturning_moment: Besselink 2010 (49) */
static vd v_overturning(const vctx *k, const vpoint *c, vd Fy)
{
    const mft_params *p = k->p;
    vd Fz = c->Fz;
    Fz = vsel((vm)(Fz < p->FZMIN), Fz * vsq(Fz / p->FZMIN), Fz);
    const double R0 = p->UNLOADED_RADIUS, Fz0 = p->FNOMIN;
    const vd gamma = c->gamma;
    const vd qsx4 = p->QSX4 == 0
                        ? vs(0)
                        : p->QSX4 * v_cos(v_c_atan(p->QSX5, vsq(p->QSX6 * Fz / Fz0))) *
                              v_sin(p->QSX7 * gamma + v_c_atan(p->QSX8, p->QSX9 * Fy / Fz0));
    return R0 * Fz * p->LMX *
               (p->QSX1 * p->LVMX - p->QSX2 * gamma * (1 + p->PPMX1 * c->dpi) -
                p->QSX12 * gamma * vabs(gamma) + p->QSX3 * Fy / Fz0 + qsx4 +
                v_c_atan(p->QSX10, p->QSX11 * Fz / Fz0) * gamma) +
           R0 * Fy * p->LMX * (p->QSX13 + p->QSX14 * vabs(gamma)); /* (49) */
}

/* mf.c rolling_moment: (A48) / MF 5.2, MFeval's low-speed shaping */
static vd v_rolling(const vctx *k, const vpoint *c, vd Fx)
{
    const mft_params *p = k->p;
    vd Fz = c->uFz;
    Fz = vsel((vm)(Fz < p->FZMIN), Fz * (Fz / p->FZMIN), Fz);
    const vd Vcx = c->Vcx, kappa = c->ukappa, gamma = c->gamma;
    const double R0 = p->UNLOADED_RADIUS, Fz0 = p->FNOMIN, V0 = p->LONGVL;
    const vd v = Vcx / V0;
    vd My;
    if (k->mf52) {
        My = -R0 * Fz * p->LMY *
             (p->QSY1 + p->QSY2 * (Fx / Fz0) + p->QSY3 * vabs(v) + p->QSY4 * vsq(vsq(v)));
    } else {
        const vd pw7 = p->QSY7 == 0 ? vs(1) : V_POW(Fz / Fz0, vs(p->QSY7)); /* pow(x, 0) = 1 */
        vd pw8 = vs(1);
        if (p->QSY8 != 0) {
            const vd x = c->P / p->NOMPRES;
            const vm one = (vm)(x == 1);
            if (!vall(one))
                pw8 = vsel(one, vs(1), V_POW(x, vs(p->QSY8)));
        }
        My = -R0 * Fz0 * p->LMY *
             (p->QSY1 + p->QSY2 * (Fx / Fz0) + p->QSY3 * vabs(v) + p->QSY4 * vsq(vsq(v)) +
              (p->QSY5 + p->QSY6 * (Fz / Fz0)) * gamma * gamma) *
             (pw7 * pw8); /* (A48) */
    }
    My = vsel((vm)(Vcx < 0), -My, My);
    const vd high = p->VXLOW / vabs(Vcx) - 1;
    const vd low = -1 - p->VXLOW - high;
    const vm ramp = (vm)(kappa >= low) & (vm)(kappa <= high);
    if (vany(ramp)) {
        const double x0 = -1, y1 = M_PI / 2;
        const vd reduction = (y1 * (kappa - x0)) / (high - x0);
        My = vsel(ramp, My * v_sin(vsel(ramp, reduction, vs(0))), My);
    }
    My = vsel((vm)(kappa < low), -My, My);
    return vsel((vm)(Vcx == 0), vs(0), My);
}

/* vertical.c deflection_61 (MF 5.2 / 6.1), lane by lane */
static void v_deflection_61(const vctx *k, const vpoint *c, vd Fx, vd Fy, vd *rho, vd *Rl, vd *Cz)
{
    const mft_params *p = k->p;
    const vd Fz = c->Fz_low;
    const double R0 = p->UNLOADED_RADIUS, Fz0 = p->FNOMIN;
    const vd speed = p->Q_V2 * (p->UNLOADED_RADIUS / p->LONGVL) * vabs(c->omega);
    const vd pressure = 1 + p->PFZ1 * c->dpi;
    const vd fx = vsq(p->Q_FCX * Fx / Fz0), fy = vsq(p->Q_FCY * Fy / Fz0);
    const vd external = (1 + speed - fx - fy) * pressure * Fz0;
    const double A = p->Q_FZ2, B = mf_q_fz1(p);
    const vd C = -(Fz / external);
    vd x;
    if (A != 0)
        x = (-B + V_SQRT(B * B - 4 * A * C)) / (2 * A);
    else
        x = -C / B;
    vd rho_zfr = x * R0;
    rho_zfr = vsel((vm)(rho_zfr > 0), rho_zfr, vs(0)); /* also NaN -> 0 */
    const vd rl = c->Romega - rho_zfr;
    *Rl = vsel((vm)(rl > 0), rl, vs(0));
    const vd rho_z = vsel((vm)(Fz == 0), vs(MF_RHO_AT_ZERO_LOAD), rho_zfr);
    *rho = rho_z;
    *Cz = Fz / rho_z;
}

/* vertical.c's MF 6.2 loaded-radius solve, its usual path in lanes: the Newton iteration of
 * deflection_62 from the MF 6.1 guess, with vz_spring's Fz(Rl) for given forces and its
 * derivative, the same stop rules. A lane that leaves Newton's path (not on the falling branch,
 * or no stop within RL62_NEWTON_ITER steps) is solved again by vertical.c (bracket, scan). */
#define RL62_FZ_TOL 1e-9 /* vertical.c */
#define RL62_STEP_TOL 1e-14
#define RL62_NEWTON_ITER 8
#define RHO62_MIN 1e-12

typedef struct vz62 {
    vd Romega, gamma, cam_scale, pressure, speed, Fx, Fy;
    double q_fz1;
} vz62;

/* fz62 of vertical.c: Fz(Rl), dFz/dRl and the deflection rho_z (with camber) */
static vd v_fz62(const mft_params *p, const vz62 *z, vd Rl, vd *rho_out, vd *dFz)
{
    const double R0 = p->UNLOADED_RADIUS, Fz0 = p->FNOMIN;
    const vm below_free = (vm)(z->Romega - Rl > 0);
    const vd rho_zfr = vsel(below_free, z->Romega - Rl, vs(0));
    /* vz_spring, MF 6.2, given forces */
    const vd Rl_ = z->Romega - rho_zfr, r = Rl_ / z->Romega;
    const vd gamma = z->gamma;
    const vd Sfyg = (p->Q_FYS1 + p->Q_FYS2 * r + p->Q_FYS3 * r * r) * gamma;
    vd rho_z = rho_zfr + (vsq((p->Q_CAM1 * Rl_ + p->Q_CAM2 * Rl_ * Rl_) * gamma) * z->cam_scale -
                          p->Q_CAM3 * rho_zfr * vabs(gamma));
    const vd cam = (p->Q_CAM1 * Rl_ + p->Q_CAM2 * Rl_ * Rl_) * gamma;
    vd d_rho = 1 - p->Q_CAM3 * vabs(gamma) -
               2 * cam * (p->Q_CAM1 + 2 * p->Q_CAM2 * Rl_) * gamma * z->cam_scale;
    const vd d_Sfyg = -(p->Q_FYS2 + 2 * p->Q_FYS3 * r) * gamma / z->Romega;
    const vm tiny = ~(vm)(rho_z > RHO62_MIN);
    rho_z = vsel(tiny, vs(RHO62_MIN), rho_z);
    d_rho = vsel(tiny, vs(0), d_rho);
    vd pw = vs(1), d_pw = vs(0);
    if (p->Q_FCY2 != 0) {
        pw = V_POW(rho_z / R0, vs(p->Q_FCY2));
        d_pw = p->Q_FCY2 * pw / rho_z * d_rho;
    }
    *rho_out = rho_z;
    const vd x = rho_z / R0;
    const vd g = z->q_fz1 * x + p->Q_FZ2 * vsq(x); /* (A3.3) */
    const vd d_g = (z->q_fz1 / R0 + 2 * p->Q_FZ2 * rho_z / (R0 * R0)) * d_rho;
    const vd y = p->Q_FCY * (z->Fy - Sfyg) / Fz0;
    const vd fy_term = p->Q_FCY == 0 ? vs(0) : pw * y;
    const vd corr = 1 + z->speed - vsq((p->Q_FCX * z->Fx) / Fz0) - fy_term * fy_term;
    const vd fcorr = corr * z->pressure;
    const vd d_fy = p->Q_FCY == 0 ? vs(0) : d_pw * y - pw * p->Q_FCY * d_Sfyg / Fz0;
    const vd d_fcorr = -2 * fy_term * d_fy * z->pressure;
    const vd d = (d_fcorr * g + fcorr * d_g) * Fz0;
    *dFz = vsel(below_free, -d, vs(0));
    return fcorr * g * Fz0;
}

/* MF 6.2 rho, Rl, Cz for W lanes; lanes off Newton's path go to vertical.c one by one. */
static void v_loaded_radius_62(const vctx *k, vpoint *c, vd Fx, vd Fy, vd *rho_o, vd *Rl_o,
                               vd *Cz_o)
{
    const mft_params *p = k->p;
    const double R0 = p->UNLOADED_RADIUS;
    vz62 z;
    z.Romega = c->Romega;
    z.gamma = c->gamma;
    { /* mf_camber_scale per lane (tan gamma) */
        const double rtw = (1.075 - 0.5 * p->ASPECT_RATIO) * p->WIDTH;
        const vd den = vsq((p->Q_CAM1 * c->Romega + p->Q_CAM2 * c->Romega * c->Romega) * c->gamma);
        const vm nz = (vm)(den != 0);
        z.cam_scale = vs(0);
        if (vany(nz))
            z.cam_scale = vsel(nz, (rtw / 8) * vabs(V_TAN(c->gamma)) / den, vs(0));
    }
    z.q_fz1 = mf_q_fz1(p);
    z.pressure = 1 + p->PFZ1 * c->dpi;
    z.speed = p->Q_V2 * (p->UNLOADED_RADIUS / p->LONGVL) * vabs(c->omega);
    z.Fx = Fx;
    z.Fy = Fy;
    const vd Fz = c->uFz;
    vd guess_rho, guess_Rl, guess_Cz;
    v_deflection_61(k, c, Fx, Fy, &guess_rho, &guess_Rl, &guess_Cz);
    vd x = c->Romega - vsel((vm)(guess_rho > 1e-4 * R0), guess_rho, vs(1e-4 * R0));
    vd rho_z = vs(0);
    vm active = ~(vm){0}, finished = (vm){0}, redo_rho = (vm){0};
    for (int i = 0; i < RL62_NEWTON_ITER && vany(active); ++i) {
        vd dF, rz;
        const vd f = v_fz62(p, &z, x, &rz, &dF) - Fz;
        const vm solved = active & (vm)(vabs(f) <= RL62_FZ_TOL);
        rho_z = vsel(solved, rz, rho_z);
        finished |= solved;
        active &= ~solved;
        active &= (vm)(dF < 0); /* off the falling branch: vertical.c brackets */
        vd next = x - f / dF;
        next = vsel((vm)(next >= c->Romega), 0.5 * (x + c->Romega), next);
        const vm small_step = active & (vm)(vabs(next - x) <= RL62_STEP_TOL);
        finished |= small_step;
        redo_rho |= small_step;
        x = vsel(active, next, x);
        active &= ~small_step;
    }
    if (vany(redo_rho)) {
        vd dF, rz;
        v_fz62(p, &z, x, &rz, &dF);
        rho_z = vsel(redo_rho, rz, rho_z);
    }
    const vd Fz_report = c->Fz;
    const vd rho = vsel((vm)(Fz_report == 0), vs(MF_RHO_AT_ZERO_LOAD), rho_z);
    *Rl_o = x;
    *rho_o = rho;
    *Cz_o = Fz_report / rho;
    if (!vall(finished)) {
        for (int l = 0; l < W; ++l) {
            if (finished[l])
                continue;
            const mf_vertical_point vp = {c->uFz[l],   c->Fz_low[l], c->Fz[l],
                                          c->omega[l], c->dpi[l],    c->gamma[l],
                                          Fx[l],       Fy[l],        c->Romega[l]};
            double rl, rh, cz;
            unsigned fl = 0;
            mf_loaded_radius(p, &vp, &rh, &rl, &cz, &fl);
            (*rho_o)[l] = rh;
            (*Rl_o)[l] = rl;
            (*Cz_o)[l] = cz;
            c->flags[l] |= (int64_t)fl;
        }
    }
}

/* vertical.c mf_contact_patch, lane by lane; Q_A1, Q_A2 of MF 5.2 come from the caller */
static void v_contact_patch(const mft_params *p, int mf52, double Q_A1, double Q_A2, vd Fz, vd dpi,
                            vd *a, vd *b)
{
    const double R0 = p->UNLOADED_RADIUS, w = p->WIDTH, Cz0 = p->VERTICAL_STIFFNESS,
                 Fz0 = p->FNOMIN;
    const vd NCz = Cz0 * (1 + p->PFZ1 * dpi); /* (5) */
    const vd Rl_approx = R0 - (Fz / NCz);
    Fz = vsel((vm)(Rl_approx - (p->RIM_RADIUS + p->BOTTOM_OFFST) < 0),
              (R0 - p->RIM_RADIUS - p->BOTTOM_OFFST) * NCz, Fz);
    if (mf52) {
        *a = R0 * (Q_A2 * (Fz / Fz0) + Q_A1 * V_SQRT(Fz / Fz0));
        *b = vs(w / 2);
    } else {
        const vd f = Fz / (NCz * R0);
        *a = R0 * (p->Q_RA2 * f + p->Q_RA1 * V_SQRT(f)); /* (9) */
        *b = w * (p->Q_RB2 * f + p->Q_RB1 * V_CBRT(f));  /* (10) */
    }
}

/* The outputs, one vector per column of MFeval's list. */
enum {
#define V_OUT_ENUM_(field, csv, unit, doc) VO_##field,
    MFT_OUTPUT_LIST(V_OUT_ENUM_)
#undef V_OUT_ENUM_
        VO_COUNT
};

/* mf.c evaluate(), W lanes; o gets the columns, *flags the limit bits. */
static void v_evaluate(const vctx *k, const mft_input *in, double Q_A1, double Q_A2, vd *o,
                       vm *flags_out)
{
    const mft_params *p = k->p;
    vpoint pt, *c = &pt;
    v_prepare(k, in, c);
    const double R0 = p->UNLOADED_RADIUS;

    vd mux, Kxk;
    const vd Fx0 = v_fx0(k, c, &mux, &Kxk);
    const vd Fx = v_gxa(k, c) * Fx0; /* (4.E50) */
    vfy0 f;
    vd Gyk, SVyk;
    const vd Fy = v_lateral_force(k, c, &f, &Gyk, &SVyk); /* (4.E58) */

    const vd Fz = k->limits ? vsel((vm)(c->Fz <= 0), vs(0), c->Fz_low) : c->Fz;
    const vd dfz = c->dfz, gamma = c->gamma, gs = c->gamma_star, as = c->alpha_star;
    const vd SHt = p->QHZ1 + p->QHZ2 * dfz + (p->QHZ3 + p->QHZ4 * dfz) * gs; /* (4.E35) */
    const vd Kya_prime = f.Kya + MF_EPSILON * vsign_p(f.Kya);                /* (4.E39) */
    const vd SHf = f.SHy + f.SVy / Kya_prime;                                /* (4.E38) */
    const vd alphar = as + SHf;                                              /* (4.E37) */
    const vd alphat = as + SHt;                                              /* (4.E34) */
    const vd zeta2 = f.zeta2; /* 1 without turn slip */
    const vd zeta5 = k->turn_slip ? vcos_atan(p->QDTP1 * R0 * c->phi) : vs(1); /* (4.91) */
    const vd Dt = (p->QDZ1 + p->QDZ2 * dfz) * (1 - p->PPZ1 * c->dpi) *
                  (1 + p->QDZ3 * gamma + p->QDZ4 * gamma * gamma) * Fz * (R0 / k->Fz0_prime) *
                  p->LTR * zeta5; /* (A60) */
    const vd Bt = (p->QBZ1 + p->QBZ2 * dfz + p->QBZ3 * dfz * dfz) *
                  (1 + p->QBZ4 * gamma + p->QBZ5 * vabs(gamma)) * p->LKY / k->LMUY_star; /* (A58) */
    const double Ct = p->QCZ1; /* (4.E41) */
    vd Et;
    { /* mf_Et (4.E44) */
        const vd slope = p->QEZ4 + p->QEZ5 * gs;
        const vm zero = (vm)(slope == 0);
        vd term = vs(0);
        if (!vall(zero))
            term = vsel(zero, vs(0), slope * (2 / M_PI) * v_atan(Bt * Ct * alphat));
        Et = (p->QEZ1 + p->QEZ2 * dfz + p->QEZ3 * dfz * dfz) * (1 + term);
    }
    if (k->limits) {
        const vm m = (vm)(Et > 1);
        c->flags |= m & MFT_LIM_COEFF;
        Et = vsel(m, vs(1), Et);
    }
    vd zeta0 = vs(1), zeta6 = vs(1), zeta8 = vs(1), Cr_arg = vs(1); /* Cr = (2/pi) acos(Cr_arg) */
    if (k->turn_slip)
        zeta6 = vcos_atan(p->QBRP1 * R0 * c->phi); /* (4.102) */
    const int spin = k->turn_slip && k->ts_spin;
    if (spin) {
        zeta0 = vs(0);
        vd Mzp_inf =
            p->QCRP1 * vabs(f.muy) * R0 * Fz * V_SQRT(Fz / k->Fz0_prime) * p->LMP; /* (4.95) */
        Mzp_inf = vsel((vm)(Mzp_inf < 0), vs(1e-6), Mzp_inf); /* MFeval: must stay > 0 */
        const double CDrp = p->QDRP1;                         /* (4.96) */
        const vd DDrp = Mzp_inf / sin(0.5 * M_PI * CDrp);     /* (4.94), a coefficient's sin */
        const vd Kzgr0 = Fz * R0 *
                         (p->QDZ8 * p->QDZ9 * dfz + (p->QDZ10 + p->QDZ11 * dfz * vabs(gamma))) *
                         p->LKZC;                                  /* (4.99) as MFeval has it */
        const vd BDrp = Kzgr0 / (CDrp * DDrp * (1 - c->epsilong)); /* equation manual */
        const vm ddz = (vm)(DDrp == 0);
        const vd Drp =
            vsel(ddz, vs(0), DDrp * v_sin(CDrp * v_atan(vsel(ddz, vs(0), BDrp * R0 * c->phit))));
        const vd Mzp90 =
            Mzp_inf * (2 / M_PI) * v_atan(p->QCRP2 * R0 * vabs(c->phit)) * Gyk; /* (4.103) */
        vd x = Mzp90 / vabs(Drp);
        /* MFeval: 0/0 or x/0 -> NaN; mf.c: the limit phit -> 0 of the ratio, 0 without
         * Mzp_inf, the saturated 1 (flagged) where Kzgr0 is 0 */
        const vm bad = (vm)(Drp == 0) | ~(vm)(vabs(x) <= DBL_MAX);
        if (vany(bad)) {
            const vd lim = Mzp_inf * (2 / M_PI) * p->QCRP2 * Gyk * (1 - c->epsilong) / vabs(Kzgr0);
            const vm zero = (vm)(Mzp_inf == 0);
            const vm lim_ok = ~zero & (vm)(Kzgr0 != 0) & (vm)(vabs(lim) <= DBL_MAX);
            x = vsel(bad, vsel(zero, vs(0), vsel(lim_ok, lim, vs(1))), x);
            c->flags |= bad & ~zero & ~lim_ok & MFT_LIM_NONFINITE;
        }
        Cr_arg = x;
        zeta8 = 1 + Drp;
    }
    const vd sVx = vsign_m(c->Vcx);
    const vd Dr = Fz * R0 *
                      ((p->QDZ6 + p->QDZ7 * dfz) * p->LRES * zeta2 +
                       ((p->QDZ8 + p->QDZ9 * dfz) * (1 + p->PPZ2 * c->dpi) +
                        (p->QDZ10 + p->QDZ11 * dfz) * vabs(gs)) *
                           gs * p->LKZC * zeta0) *
                      k->LMUY_star * sVx * v_cos(as) +
                  zeta8 - 1; /* (4.E47) */
    const vd Br = (p->QBZ9 * p->LKY / k->LMUY_star + p->QBZ10 * f.By * (p->PCY1 * p->LCY)) *
                  zeta6; /* (4.E45) */

    const vd kr = (Kxk / Kya_prime) * (Kxk / Kya_prime) * c->kappa * c->kappa;
    const vd alphar_eq = v_atan(V_SQRT(vsq(V_TAN(alphar)) + kr)) * vsign_m(alphar); /* (A54) */
    const vd alphat_eq = v_atan(V_SQRT(vsq(V_TAN(alphat)) + kr)) * vsign_m(alphat); /* (A55) */
    const vd s = R0 * (p->SSZ1 + p->SSZ2 * (Fy / p->FNOMIN) + (p->SSZ3 + p->SSZ4 * dfz) * gamma) *
                 p->LS; /* (A56) */
    vd Mzr;
    if (!spin) {
        Mzr = Dr * vcos_atan(Br * alphar_eq); /* (4.E75), Cr = 1 */
    } else {
        /* cos(Cr u), Cr = (2/pi) acos(x) possibly complex (mf.c cos_cr): lane by lane */
        const vd u = v_atan(Br * alphar_eq);
        vd cc;
        for (int l = 0; l < W; ++l) {
            const double xl = Cr_arg[l], ul = u[l];
            if (xl >= -1 && xl <= 1) {
                cc[l] = cos((2 / M_PI) * acos(xl) * ul);
            } else {
                const double ch = (2 / M_PI) * acosh(fabs(xl)) * ul;
                cc[l] = xl > 1 ? cosh(ch) : cos(2 * ul) * cosh(ch);
            }
        }
        Mzr = Dr * cc; /* (4.E75) */
    }
    vd Fy0_g0 = f.Fy0;
    const vm gs_nz = (vm)(gs != 0);
    if (vany(gs_nz)) {
        vfy0 f0;
        v_fy0(k, c, vs(0), &f0, &f);
        Fy0_g0 = vsel(gs_nz, f0.Fy0, f.Fy0);
    }
    const vd Fy_prime = Gyk * Fy0_g0;                                           /* (4.E74) */
    vd t = Dt * v_cos(Ct * v_mf_atan(Bt * alphat_eq, Et)) * c->cos_alpha_prime; /* (4.E73) */
    t = t * p->LFZO;
    t = t * c->rs;
    Mzr = Mzr * c->rs;
    vd Mz;
    if (k->mf52)
        Mz = -t * (Fy - SVyk) + Mzr + s * Fx;
    else
        Mz = -t * Fy_prime + Mzr + s * Fx; /* (4.E71), (4.E72) */

    o[VO_Fx] = Fx;
    o[VO_Fy] = Fy;
    o[VO_Fz] = c->uFz;
    o[VO_Mx] = v_overturning(k, c, Fy);
    o[VO_My] = v_rolling(k, c, Fx);
    o[VO_Mz] = Mz;
    o[VO_kappa] = c->kappa_low;
    o[VO_alpha] = c->ualpha;
    o[VO_gamma] = c->ugamma;
    o[VO_phit] = c->phit;
    o[VO_Vx] = c->Vcx;
    o[VO_P] = c->P;
    o[VO_Re] = c->Re;
    if (k->mf62) {
        v_loaded_radius_62(k, c, Fx, Fy, &o[VO_rho], &o[VO_Rl], &o[VO_Cz]);
    } else {
        v_deflection_61(k, c, Fx, Fy, &o[VO_rho], &o[VO_Rl], &o[VO_Cz]);
    }
    vd a, b;
    v_contact_patch(p, k->mf52, Q_A1, Q_A2, c->uFz, c->dpi, &a, &b);
    o[VO_a2] = 2 * a;
    o[VO_b2] = 2 * b;
    o[VO_t] = t;
    o[VO_mux] = mux;
    o[VO_muy] = f.muy;
    if (k->limits) {
        const vm neg = (vm)(f.muy < 0);
        o[VO_muy] = vsel(neg, vabs(f.muy), f.muy);
        c->flags |= neg & MFT_LIM_MUY_NEG;
    }
    o[VO_omega] = c->omega;
    o[VO_Mzr] = Mzr;
    o[VO_Kya] = f.Kya;
    o[VO_Kxk] = Kxk;
    o[VO_iKya] = vs(0);
    /* relaxation (Besselink (17)-(19); MF 5.2 equation manual) */
    const vd Cxs = p->LONGITUDINAL_STIFFNESS * (1 + p->PCFX1 * dfz + p->PCFX2 * dfz * dfz) *
                   (1 + p->PCFX3 * c->dpi); /* (17) */
    const vd Cys = p->LATERAL_STIFFNESS * (1 + p->PCFY1 * dfz + p->PCFY2 * dfz * dfz) *
                   (1 + p->PCFY3 * c->dpi); /* (18) */
    o[VO_Cx] = Cxs;
    o[VO_Cy] = Cys;
    if (k->mf52) {
        o[VO_sigmax] =
            (p->PTX1 + p->PTX2 * dfz) * V_EXP(-p->PTX3 * dfz) * p->LSGKP * R0 * c->Fz / p->FNOMIN;
        const vd sigmayg = 1 - p->PKY3 * vabs(c->gamma);
        const double PTYfzn = p->PTY2 * k->Fz0_prime;
        o[VO_sigmay] =
            p->PTY1 * v_sin(2 * v_atan(c->Fz / PTYfzn)) * sigmayg * R0 * p->LFZO * p->LSGAL;
    } else {
        o[VO_sigmax] = vabs(Kxk / Cxs); /* (19) */
        o[VO_sigmay] = vabs(f.Kya / Cys);
    }
    *flags_out = c->flags;
}

/* Fy alone (mf.c lateral_force_only), for iKya */
static vd v_lateral_only(const vctx *k, const mft_input *in)
{
    vpoint c;
    vfy0 f;
    vd Gyk, SVyk;
    v_prepare(k, in, &c);
    return v_lateral_force(k, &c, &f, &Gyk, &SVyk);
}

/* mf.c sanitize */
static void lane_sanitize(mft_output *o)
{
    double v[MFT_OUTPUT_COUNT];
    memcpy(v, o, sizeof v);
    double s = 0;
    for (int i = 0; i < MFT_OUTPUT_COUNT; ++i)
        s += v[i] - v[i];
    if (s == 0)
        return;
    for (int i = 0; i < MFT_OUTPUT_COUNT; ++i)
        if (!isfinite(v[i]))
            v[i] = 0;
    memcpy(o, v, sizeof v);
    o->limits |= MFT_LIM_NONFINITE;
}

void MF_SIMD_KERNEL(const mft_params *p, const mft_input *in, size_t n, mft_mode mode,
                    mft_output *out)
{
    vctx k;
    vctx_init(&k, p, mode);
    const int mirror = mode.side != MFT_SIDE_ASIS && mode.side != p->tyreside;
    /* MF 5.2 patch coefficients: MFeval's fit of TNO's defaults when the file has none */
    double Q_A1 = p->Q_A1, Q_A2 = p->Q_A2;
    if (k.mf52 && Q_A1 == 0 && Q_A2 == 0) {
        const double y = log10(p->UNLOADED_RADIUS * (p->VERTICAL_STIFFNESS / p->FNOMIN));
        Q_A1 = -0.0388 * y * y * y + 0.2509 * y * y + -0.6283 * y + 0.6279;
        Q_A2 = 1.693 * Q_A1 * Q_A1;
    }
    for (size_t i = 0; i < n; i += W) {
        mft_input x[W];
        memcpy(x, in + i, sizeof x);
        if (mirror) {
            for (int l = 0; l < W; ++l) {
                x[l].alpha = -x[l].alpha;
                x[l].gamma = -x[l].gamma;
                x[l].phit = -x[l].phit;
            }
        }
        vd o[VO_COUNT];
        vm flags;
        v_evaluate(&k, x, Q_A1, Q_A2, o, &flags);
        if (mode.want_iKya) {
            mft_input xp[W], xm[W];
            for (int l = 0; l < W; ++l) {
                xp[l] = x[l];
                xm[l] = x[l];
                xp[l].alpha += IKYA_STEP;
                xm[l].alpha -= IKYA_STEP;
            }
            o[VO_iKya] = (v_lateral_only(&k, xp) - v_lateral_only(&k, xm)) / (2 * IKYA_STEP);
        }
        /* mf.c sanitize: x - x is 0 for finite x; only a lane with a non-finite output is
         * looked at one by one */
        vd fin = vs(0);
        for (int j = 0; j < MFT_OUTPUT_COUNT; ++j)
            fin += o[j] - o[j];
        const vm finite = (vm)(fin == 0);
        for (int l = 0; l < W; ++l) {
            mft_output *r = &out[i + (size_t)l];
#define V_STORE_(field, csv, unit, doc) r->field = o[VO_##field][l];
            MFT_OUTPUT_LIST(V_STORE_)
#undef V_STORE_
            r->limits = (unsigned)flags[l];
            if (!finite[l])
                lane_sanitize(r);
            if (mirror) {
                r->Fy = -r->Fy;
                r->Mx = -r->Mx;
                r->Mz = -r->Mz;
                r->Mzr = -r->Mzr;
                r->alpha = -r->alpha;
                r->gamma = -r->gamma;
                r->phit = -r->phit;
            }
        }
    }
}

/* The floor of mft-bench's batch-floor-ratio: the vector transcendental calls of n evaluations
 * and nothing else, counts[] = {sin, cos, tan, atan, exp, pow, sqrt, cbrt} per point, with
 * arguments that depend on the points (so none is folded) in the ranges the model uses. */
double MF_SIMD_FLOOR(const mft_input *in, size_t n, const int *counts)
{
    vd acc = vs(0);
    for (size_t i = 0; i + W <= n; i += W) {
        vd a, k, g, f;
        V_LOAD(a, in + i, alpha);
        V_LOAD(k, in + i, kappa);
        V_LOAD(g, in + i, gamma);
        V_LOAD(f, in + i, Fz);
        f = f * 1e-4;
        for (int j = 0; j < counts[0]; ++j)
            acc += v_sin(a + j * 0.01);
        for (int j = 0; j < counts[1]; ++j)
            acc += v_cos(k + j * 0.01);
        for (int j = 0; j < counts[2]; ++j)
            acc += V_TAN(a + j * 0.01);
        for (int j = 0; j < counts[3]; ++j)
            acc += v_atan(a * (10 + j));
        for (int j = 0; j < counts[4]; ++j)
            acc += V_EXP(-f * (1 + j));
        for (int j = 0; j < counts[5]; ++j)
            acc += V_POW(f + 0.5, g + 0.5 + j * 0.1);
        for (int j = 0; j < counts[6]; ++j)
            acc += V_SQRT(f + k * k + j);
        for (int j = 0; j < counts[7]; ++j)
            acc += V_CBRT(f + j);
    }
    double s = 0;
    for (int l = 0; l < W; ++l)
        s += acc[l];
    return s;
}

#undef W
