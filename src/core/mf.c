/* mf.c: Magic Formula 5.2 / 6.1.2 / 6.2 steady-state evaluation, as MFeval 4.3.1 computes it.
 *
 * Equation numbers: (4.Exx) Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, section 4.3.2;
 * (4.nn) the same chapter's turn-slip section 4.3.3; (A3.x) its appendix 3; (Axx) and (n)
 * Besselink, Schmeitz, Pacejka, "An improved Magic Formula/Swift tyre model that can handle
 * inflation pressure changes", Vehicle System Dynamics 48 (2010); "MFeval" marks a choice of
 * MFeval's that reproduces TNO's solver where the book differs (see docs/mfeval-choices.md).
 *
 * atan is fastmath.h's fm_atan (within 1 ulp of libm, ~1.6x cheaper on this mix); sin and cos
 * stay libm's (glibc's FMA builds are as fast as a portable polynomial).
 *
 * One point at a time, no allocation, no state: the vectorised MATLAB code's masks become
 * branches. MATLAB's sign(0) = 0 is kept where MFeval uses it bare (sign_m) and replaced by +1
 * where MFeval does so itself (sign_p).
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "mftyre/mftyre.h"
#include "core_internal.h"
#include "mf_factors.h"
#include "mf_simd.h"
#include "vertical.h"

/* (4.E6a): small numbers that keep the low-speed and zero-load singularities away. */
#define MF_EPSILON 1e-6
/* Friction decay with slip speed (4.E7): TNO's MF 6.1 files have no LMUV: 0. */
#define LMUV 0.0
/* Digressive friction factor (4.E8): Amu = 1 matches TNO (the book suggests 10). */
#define AMU 1.0
/* Step of the central difference that gives iKya = dFy/dalpha (rad). */
#define IKYA_STEP 1e-6

/* pow(x, y) without the call where it is exactly 1 (y = 0 or x = 1: pressure at nominal). */
static double pow_or_one(double x, double y)
{
    return (y == 0 || x == 1) ? 1 : pow(x, y);
}

/* c * atan(x) when c may be zero: skips the call (the same value, exactly). */
static double c_atan(double c, double x)
{
    return c == 0 ? 0 : c * fm_atan(x);
}

/* The operating point after MFeval's input processing (parseInputs) and the basic
 * quantities of calculateBasic. */
typedef struct mf_point {
    const mft_params *p;
    int limits, alpha_star_mode, turn_slip, mf52;
    /* inputs: u* = as given (Fz clipped at 0); the others limited / reduced */
    double uFz, Fz, Fz_low, ukappa, kappa, kappa_low, ualpha, alpha, ugamma, gamma, phit;
    double Vcx, P, omega, phi, epsilong;
    int low_speed;
    /* turn slip with the file's data for the lateral shift SHyp and the spin moment of Mz;
     * without it the factor has no turn-slip effect (mf_turn_slip_*_data, docs/mfeval-choices.md)
     */
    int ts_shift, ts_spin;
    double reduction_smooth;
    /* calculateBasic */
    double Fz0_prime, dfz, dpi, alpha_star, gamma_star, cos_alpha_prime, tan_alpha, LMUX_star,
        LMUY_star, LMUX_prime, LMUY_prime;
    unsigned flags;
} mf_point;

/* Pure lateral force and the quantities Mz needs (calculateFy0). */
typedef struct mf_fy0 {
    double Fy0, muy, Kya, Kyg0, SHy, SVy, By, Cy, zeta2;
    /* what does not depend on gamma*, for a second evaluation at the same point */
    double zeta3, SHyp, Kya_shape;
} mf_fy0;

/* --- input processing (MFeval parseInputs) ---------------------------------------------- */

/* MFeval's limit checks and low-speed model (parseInputs, use modes 1xx): turn slip scaled by
 * cos(alpha), the low-speed reductions below VXLOW, saturation of alpha, gamma, Fz, P and kappa
 * to the file's ranges (with FZMIN for the moments), each flagged. *tan_input = tan of the
 * input slip angle (reused when alpha is not changed). */
static void limit_inputs(const mft_params *p, mf_point *c, double *tan_input)
{
    const double VXLOW = p->VXLOW, Vcx = c->Vcx;
    c->phit = c->phit * cos(c->alpha); /* MFeval: empirically matches TNO */
    c->low_speed = fabs(Vcx) <= VXLOW;
    if (c->low_speed) {
        c->reduction_smooth = mf_low_speed_smooth(Vcx, VXLOW);
        double reduction_linear = fabs(Vcx / VXLOW);
        c->kappa_low = c->kappa * reduction_linear;
        c->phit = c->phit * reduction_linear;
        c->kappa = c->kappa * reduction_linear;
        c->flags |= MFT_LIM_LOW_SPEED;
    }
    *tan_input = tan(c->alpha);
    double Vsy = *tan_input * Vcx;
    if (Vcx < 0)
        c->phit = -c->phit;
    double speed_sum = fabs(Vcx) + fabs(Vsy);
    if (speed_sum < VXLOW)
        c->alpha = c->alpha * (speed_sum / VXLOW);
    if (c->alpha < p->ALPMIN || c->alpha > p->ALPMAX) {
        c->alpha = c->alpha < p->ALPMIN ? p->ALPMIN : p->ALPMAX;
        c->flags |= MFT_LIM_ALPHA;
    }
    if (c->gamma < p->CAMMIN || c->gamma > p->CAMMAX) {
        c->gamma = c->gamma < p->CAMMIN ? p->CAMMIN : p->CAMMAX;
        c->flags |= MFT_LIM_GAMMA;
    }
    if (c->Fz > p->FZMAX) {
        c->Fz = p->FZMAX;
        c->flags |= MFT_LIM_FZ_HIGH;
    }
    c->Fz_low = c->Fz;
    if (c->Fz < p->FZMIN) {
        c->Fz_low = p->FZMIN;
        c->flags |= MFT_LIM_FZ_LOW;
    }
    if (c->P < p->PRESMIN || c->P > p->PRESMAX) {
        c->P = c->P < p->PRESMIN ? p->PRESMIN : p->PRESMAX;
        c->flags |= MFT_LIM_P;
    }
    if (c->kappa < p->KPUMIN || c->kappa > p->KPUMAX) {
        c->kappa = c->kappa < p->KPUMIN ? p->KPUMIN : p->KPUMAX;
        c->flags |= MFT_LIM_KAPPA;
    }
}

/* MFeval's calculateBasic: nominal load and increments, alpha* and gamma*, slip and contact
 * speeds, the friction scalings. tan_alpha: tan(c->alpha), when already known. */
static void basic_quantities(const mft_params *p, mft_mode mode, mf_point *c, double tan_alpha)
{
    const double Vcx = c->Vcx;
    c->Fz0_prime = p->LFZO * p->FNOMIN;             /* (4.E1) */
    c->dfz = (c->Fz - c->Fz0_prime) / c->Fz0_prime; /* (4.E2a) */
    c->dpi = (c->P - p->NOMPRES) / p->NOMPRES;      /* (4.E2b) */
    c->tan_alpha = tan_alpha;
    if (mode.alpha_star) {
        c->alpha_star = c->tan_alpha * mf_sign_m(Vcx); /* (4.E3) */
        c->gamma_star = sin(c->gamma);                 /* (4.E4) */
    } else {
        c->alpha_star = c->alpha;
        c->gamma_star = c->gamma;
    }
    const double Vsx = -c->kappa * fabs(Vcx);                /* (4.E5) */
    const double Vsy = c->tan_alpha * fabs(Vcx);             /* (2.12), ISO sign */
    const double Vs = sqrt(Vsx * Vsx + Vsy * Vsy);           /* (3.39) */
    const double Vc = sqrt(Vcx * Vcx + Vsy * Vsy);           /* Vcy = Vsy (p. 67) */
    const double Vc_prime = Vc + MF_EPSILON * mf_sign_p(Vc); /* (4.E6a) */
    /* (4.E6) alpha' = acos(Vcx / Vc'); only cos(alpha') is ever used */
    c->cos_alpha_prime = Vcx / Vc_prime;
    c->LMUX_star = p->LMUX / (1 + LMUV * Vs / p->LONGVL); /* (4.E7) */
    c->LMUY_star = p->LMUY / (1 + LMUV * Vs / p->LONGVL);
    c->LMUX_prime = AMU * c->LMUX_star / (1 + (AMU - 1) * c->LMUX_star); /* (4.E8) */
    c->LMUY_prime = AMU * c->LMUY_star / (1 + (AMU - 1) * c->LMUY_star);
}

/* MFeval's parseInputs and calculateBasic: the operating point as the equations see it. */
static void process_inputs(const mft_params *p, const mft_input *in, mft_mode mode, mf_point *c)
{
    memset(c, 0, sizeof *c);
    c->p = p;
    c->limits = mode.limits;
    c->alpha_star_mode = mode.alpha_star;
    c->turn_slip = mode.turn_slip;
    c->mf52 = p->model == MFT_MODEL_MF52;
    const double Fz = in->Fz < 0 ? 0 : in->Fz;
    c->uFz = Fz;
    c->ukappa = in->kappa;
    c->kappa_low = in->kappa;
    c->ualpha = in->alpha;
    c->ugamma = in->gamma;
    c->Vcx = in->Vx;
    c->reduction_smooth = 1;
    /* the values the equations use: the inputs, limited below in the 1xx modes */
    c->Fz = Fz;
    c->Fz_low = Fz;
    c->kappa = in->kappa;
    c->alpha = in->alpha;
    c->gamma = in->gamma;
    c->phit = in->phit;
    c->P = in->P != 0 ? in->P : p->INFLPRES; /* P = 0 means "not given" (MFeval) */
    double tan_alpha;
    if (mode.limits) {
        double tan_input;
        limit_inputs(p, c, &tan_input);
        tan_alpha = c->alpha == in->alpha ? tan_input : tan(c->alpha);
    } else {
        tan_alpha = tan(c->alpha);
    }
    if (c->Vcx == 0)
        c->ualpha = 0; /* MFeval: reported slip angle at standstill */
    basic_quantities(p, mode, c, tan_alpha);
}

/* Spin phi for turn slip (4.75)-(4.76), after omega is known. Vc' is the speed of the contact
 * centre (as the equation manual has it), kept at least VXLOW (text p. 184). z up: no minus
 * sign on the camber term (MFeval). */
static void turn_slip_spin(mf_point *c)
{
    const mft_params *p = c->p;
    c->ts_shift = mf_turn_slip_shift_data(p); /* no data: no turn-slip effect (mf_factors.h) */
    c->ts_spin = mf_turn_slip_spin_data(p);
    c->epsilong = p->PECP1 * (1 + p->PECP2 * c->dfz); /* (4.90) */
    const double Vsy = -c->tan_alpha * fabs(c->Vcx);
    double Vc_prime = sqrt(c->Vcx * c->Vcx + Vsy * Vsy);
    if (fabs(c->Vcx) < p->VXLOW)
        Vc_prime = p->VXLOW * mf_sign_p(c->Vcx);
    const double psi_dot = -c->phit * Vc_prime;                                         /* (4.75) */
    c->phi = (1 / Vc_prime) * (psi_dot - (1 - c->epsilong) * c->omega * sin(c->gamma)); /* (4.76) */
}

/* --- forces ------------------------------------------------------------------------------ */

/* Pure longitudinal slip (4.E9)-(4.E18); Kxk is BxCxDx. */
static double fx0(mf_point *c, double *mux_out, double *Kxk_out)
{
    const mft_params *p = c->p;
    const double Fz = c->Fz, dfz = c->dfz, dpi = c->dpi, kappa = c->kappa, gamma = c->gamma;
    double zeta1 = 1;
    if (c->turn_slip) {
        double Bxp = p->PDXP1 * (1 + p->PDXP2 * dfz) * mf_cos_atan(p->PDXP3 * kappa); /* (4.106) */
        zeta1 = mf_cos_atan(Bxp * p->UNLOADED_RADIUS * c->phi);                       /* (4.105) */
    }
    const double Cx = p->PCX1 * p->LCX;                    /* (4.E11) */
    double mux = mf_mux(p, dfz, dpi, gamma, c->LMUX_star); /* (4.E13) */
    if (Fz == 0)
        mux = 0;
    const double Dx = mux * Fz * zeta1; /* (4.E12) */
    const double Kxk = Fz * (p->PKX1 + p->PKX2 * dfz) * exp(p->PKX3 * dfz) *
                       (1 + p->PPX1 * dpi + p->PPX2 * dpi * dpi) * p->LKX;        /* (4.E15) */
    const double Bx = Kxk / (Cx * Dx + MF_EPSILON * mf_sign_p(Dx));               /* (4.E16) */
    double SHx = mf_SHx(p, dfz);                                                  /* (4.E17) */
    double SVx = Fz * (p->PVX1 + p->PVX2 * dfz) * p->LVX * c->LMUX_prime * zeta1; /* (4.E18) */
    if (c->low_speed) {
        SVx *= c->reduction_smooth;
        SHx *= c->reduction_smooth;
    }
    const double kappax = kappa + SHx; /* (4.E10) */
    double Ex = mf_Ex(p, dfz, kappax); /* (4.E14) */
    if (c->limits && Ex > 1) {
        Ex = 1;
        c->flags |= MFT_LIM_COEFF;
    }
    double Fx0 = Dx * sin(Cx * mf_atan(Bx * kappax, Ex)) + SVx; /* (4.E9) */
    if (c->Vcx < 0)
        Fx0 = -Fx0; /* MFeval: backward running */
    *mux_out = mux;
    *Kxk_out = Kxk;
    return Fx0;
}

/* Pure side slip (4.E19)-(4.E30) with the turn-slip factors (4.77)-(4.89), evaluated at the
 * given gamma* (MFeval evaluates it again at gamma = 0 for the aligning moment). `same`, when
 * not NULL, is an evaluation at the same point and another gamma*: what does not depend on
 * gamma* is taken from it (the same numbers, fewer calls). */
/* Turn slip: the lateral shift SHyp of the pure lateral force (4.80)-(4.89). */
static double turn_slip_shift(mf_point *c, double Kyg0, double zeta3)
{
    const mft_params *p = c->p;
    const double Fz = c->Fz, dfz = c->dfz, dpi = c->dpi, Fz0_prime = c->Fz0_prime;
    const double R0 = p->UNLOADED_RADIUS;
    /* Kya at zero camber (MFeval, after IPG): BCD of Fy at gamma = 0 */
    const double Kya0 = p->PKY1 * Fz0_prime * (1 + p->PPY1 * dpi) *
                        sin(p->PKY4 * fm_atan((Fz / Fz0_prime) / (p->PKY2 * (1 + p->PPY2 * dpi)))) *
                        zeta3 * p->LKY;
    const double Kyao_prime = Kya0 + MF_EPSILON * mf_sign_p(Kya0);
    const double CHyp = p->PHYP1;                                        /* (4.85) */
    const double DHyp = (p->PHYP2 + p->PHYP3 * dfz) * mf_sign_m(c->Vcx); /* (4.86) */
    double EHyp = p->PHYP4;                                              /* (4.87) */
    if (c->limits && EHyp > 1) {
        EHyp = 1;
        c->flags |= MFT_LIM_COEFF;
    }
    const double KyRp0 = Kyg0 / (1 - c->epsilong);          /* (4.89) */
    const double BHyp = KyRp0 / (CHyp * DHyp * Kyao_prime); /* (4.88) */
    /* at Vx = 0, DHyp = 0: no shift (MFeval: 0 * Inf = NaN) */
    if (DHyp == 0)
        return 0;
    return DHyp * sin(CHyp * mf_atan(BHyp * R0 * c->phi, EHyp)) * mf_sign_m(c->Vcx); /* (4.80) */
}

static void fy0(mf_point *c, double gamma_star, mf_fy0 *r, const mf_fy0 *same)
{
    const mft_params *p = c->p;
    const double Fz = c->Fz, dfz = c->dfz, dpi = c->dpi, Fz0_prime = c->Fz0_prime;
    const double R0 = p->UNLOADED_RADIUS;
    double zeta2 = 1, zeta3 = 1, zeta0 = 1, zeta4 = 1;
    if (same) {
        zeta2 = same->zeta2;
        zeta3 = same->zeta3;
    } else if (c->turn_slip) {
        const double phi = c->phi;
        zeta3 = mf_cos_atan(p->PKYP1 * R0 * R0 * phi * phi); /* (4.79) */
        double Byp =
            p->PDYP1 * (1 + p->PDYP2 * dfz) * mf_cos_atan(p->PDYP3 * c->tan_alpha);    /* (4.78) */
        zeta2 = mf_cos_atan(Byp * (R0 * fabs(phi) + p->PDYP4 * sqrt(R0 * fabs(phi)))); /* (4.77) */
    }
    double Kya_shape; /* sin(PKY4 atan(...)): gamma* only enters through PKY5 */
    if (same && p->PKY5 == 0) {
        Kya_shape = same->Kya_shape;
    } else {
        const double Kya_arg = (Fz / Fz0_prime) / ((p->PKY2 + p->PKY5 * gamma_star * gamma_star) *
                                                   (1 + p->PPY2 * dpi));
        Kya_shape = sin(p->PKY4 * fm_atan(Kya_arg));
    }
    const double Kya = p->PKY1 * Fz0_prime * (1 + p->PPY1 * dpi) *
                       (1 - p->PKY3 * fabs(gamma_star)) * Kya_shape * zeta3 * p->LKY; /* (4.E25) */
    const double SVyg =
        Fz * (p->PVY3 + p->PVY4 * dfz) * gamma_star * p->LKYC * c->LMUY_prime * zeta2; /* (4.E28) */
    double Kyg0, SHyp = 0;
    if (same) {
        Kyg0 = same->Kyg0;
    } else if (c->mf52) {
        /* MF 5.2 equation manual (no pressure terms) */
        double Kya0_52 =
            p->PKY1 * Fz0_prime * sin(p->PKY4 * fm_atan(Fz / (p->PKY2 * Fz0_prime))) * p->LKYC;
        Kyg0 = (p->PHY3 * Kya0_52 + Fz * (p->PVY3 + p->PVY4 * dfz)) * p->LKYC;
    } else {
        Kyg0 = Fz * (p->PKY6 + p->PKY7 * dfz) * (1 + p->PPY5 * dpi) * p->LKYC; /* (4.E30) */
    }
    const int shift = c->turn_slip && c->ts_shift;
    if (shift && same) {
        SHyp = same->SHyp;
    } else if (shift) {
        SHyp = turn_slip_shift(c, Kyg0, zeta3);
    }
    if (shift) {
        const double Kya_prime = Kya + MF_EPSILON * mf_sign_p(Kya); /* (4.E39) */
        zeta0 = 0;                                                  /* (4.83) */
        zeta4 = 1 + SHyp - SVyg / Kya_prime;                        /* (4.84) */
    }
    double SHy;
    if (c->mf52)
        SHy = (p->PHY1 + p->PHY2 * dfz) * p->LHY + p->PHY3 * gamma_star * p->LKYC;
    else
        SHy = (p->PHY1 + p->PHY2 * dfz) * p->LHY +
              ((Kyg0 * gamma_star - SVyg) / (Kya + MF_EPSILON * mf_sign_p(Kya))) * zeta0 + zeta4 -
              1; /* (4.E27) */
    double SVy =
        Fz * (p->PVY1 + p->PVY2 * dfz) * p->LVY * c->LMUY_prime * zeta2 + SVyg; /* (4.E29) */
    if (c->low_speed) {
        SVy *= c->reduction_smooth;
        SHy *= c->reduction_smooth;
    }
    const double alphay = c->alpha_star + SHy;                  /* (4.E20) */
    const double Cy = p->PCY1 * p->LCY;                         /* (4.E21) */
    double muy = mf_muy(p, dfz, dpi, gamma_star, c->LMUY_star); /* (4.E23) */
    const double Dy = muy * Fz * zeta2;                         /* (4.E22) */
    double Ey = mf_Ey(p, dfz, gamma_star, mf_sign_p(alphay));   /* (4.E24) */
    if (c->limits && Ey > 1) {
        Ey = 1;
        c->flags |= MFT_LIM_COEFF;
    }
    const double By = Kya / (Cy * Dy + MF_EPSILON * mf_sign_p(Dy)); /* (4.E26) */
    double Fy0 = Dy * sin(Cy * mf_atan(By * alphay, Ey)) + SVy;     /* (4.E19) */
    if (c->alpha_star_mode && c->Vcx < 0)
        Fy0 = -Fy0;
    if (Fz == 0)
        muy = 0;
    r->Fy0 = Fy0;
    r->muy = muy;
    r->Kya = Kya;
    r->Kyg0 = Kyg0;
    r->SHy = SHy;
    r->SVy = SVy;
    r->By = By;
    r->Cy = Cy;
    r->zeta2 = zeta2;
    r->zeta3 = zeta3;
    r->SHyp = SHyp;
    r->Kya_shape = Kya_shape;
}

/* Weighting of Fx under side slip (4.E50)-(4.E57). */
static double gxa(mf_point *c)
{
    const mft_params *p = c->p;
    const double Cxa = p->RCX1;     /* (4.E55) */
    double Exa = mf_Exa(p, c->dfz); /* (4.E56) */
    if (c->limits && Exa > 1) {
        Exa = 1;
        c->flags |= MFT_LIM_COEFF;
    }
    const double SHxa = p->RHX1;                           /* (4.E57) */
    const double Bxa = mf_Bxa(p, c->kappa, c->gamma_star); /* (4.E54) */
    const double alphas = c->alpha_star + SHxa;            /* (4.E53) */
    const double b0 = Bxa * SHxa;
    const double Gxa0 = b0 == 0 ? 1 : mf_weighting(Bxa, Cxa, Exa, SHxa); /* (4.E52) */
    return mf_weighting(Bxa, Cxa, Exa, alphas) / Gxa0;                   /* (4.E51) */
}

/* Weighting of Fy under longitudinal slip (4.E59)-(4.E65) and the kappa-induced side force
 * (4.E66)-(4.E67) for a given muy. */
static double gyk(mf_point *c, double muy, double zeta2, double *SVyk_out)
{
    const mft_params *p = c->p;
    const double dfz = c->dfz, gs = c->gamma_star, as = c->alpha_star, kappa = c->kappa;
    const double DVyk = muy * c->Fz * (p->RVY1 + p->RVY2 * dfz + p->RVY3 * gs) *
                        mf_cos_atan(p->RVY4 * as) * zeta2; /* (4.E67) */
    double SVyk =
        DVyk == 0 ? 0 : DVyk * sin(p->RVY5 * fm_atan(p->RVY6 * kappa)) * p->LVYKA; /* (4.E66) */
    const double SHyk = p->RHY1 + p->RHY2 * dfz;                                   /* (4.E65) */
    double Eyk = mf_Eyk(p, dfz);                                                   /* (4.E64) */
    if (c->limits && Eyk > 1) {
        Eyk = 1;
        c->flags |= MFT_LIM_COEFF;
    }
    const double Cyk = p->RCY1;           /* (4.E63) */
    const double Byk = mf_Byk(p, as, gs); /* (4.E62) */
    const double kappas = kappa + SHyk;   /* (4.E61) */
    const double b0 = Byk * SHyk;
    const double Gyk0 = b0 == 0 ? 1 : mf_weighting(Byk, Cyk, Eyk, SHyk); /* (4.E60) */
    const double Gyk = mf_weighting(Byk, Cyk, Eyk, kappas) / Gyk0;       /* (4.E59) */
    if (c->low_speed)
        SVyk *= c->reduction_smooth;
    *SVyk_out = SVyk;
    return Gyk;
}

/* cos(Cr * u) where Cr = (2/pi) acos(x) may be complex (|x| > 1 in turn slip): MFeval keeps
 * MATLAB's complex result and reports its real part. For x > 1, acos(x) = +-i acosh(x) and
 * cos(i c u) = cosh(c u); for x < -1, acos(x) = pi -+ i acosh(-x) and the real part is
 * cos(2u) cosh(c u). Both are independent of the branch's sign. */
static double cos_cr(double x, double u)
{
    if (x >= -1 && x <= 1)
        return cos((2 / M_PI) * acos(x) * u);
    const double c = (2 / M_PI) * acosh(fabs(x)) * u;
    return x > 1 ? cosh(c) : cos(2 * u) * cosh(c);
}

/* Overturning moment: Besselink 2010 eq. (49) with QSX12-QSX14 (MFeval, matches TNO). MFeval
 * writes it in two algebraically equal arrangements depending on which QSX are non-zero; one
 * is enough. Below FZMIN the load is reduced by (Fz/FZMIN)^2 (MFeval). */
static double overturning_moment(const mf_point *c, double Fy)
{
    const mft_params *p = c->p;
    double Fz = c->Fz;
    if (Fz < p->FZMIN)
        Fz = Fz * mf_sq(Fz / p->FZMIN);
    const double R0 = p->UNLOADED_RADIUS, Fz0 = p->FNOMIN, gamma = c->gamma;
    return R0 * Fz * p->LMX *
               (p->QSX1 * p->LVMX - p->QSX2 * gamma * (1 + p->PPMX1 * c->dpi) -
                p->QSX12 * gamma * fabs(gamma) + p->QSX3 * Fy / Fz0 +
                (p->QSX4 == 0 ? 0
                              : p->QSX4 * cos(c_atan(p->QSX5, mf_sq(p->QSX6 * Fz / Fz0))) *
                                    sin(p->QSX7 * gamma + c_atan(p->QSX8, p->QSX9 * Fy / Fz0))) +
                c_atan(p->QSX10, p->QSX11 * Fz / Fz0) * gamma) +
           R0 * Fy * p->LMX * (p->QSX13 + p->QSX14 * fabs(gamma)); /* (49) */
}

/* Rolling resistance moment: paper (A48) for MF 6.x (the book's (4.E70) has the wrong sign
 * for ISO and Fz for Fz0), the equation manual's for MF 5.2, then MFeval's low-speed shaping. */
static double rolling_moment(const mf_point *c, double Fx)
{
    const mft_params *p = c->p;
    double Fz = c->uFz;
    if (Fz < p->FZMIN)
        Fz = Fz * (Fz / p->FZMIN);
    const double Vcx = c->Vcx, kappa = c->ukappa, gamma = c->gamma;
    const double R0 = p->UNLOADED_RADIUS, Fz0 = p->FNOMIN, V0 = p->LONGVL;
    const double v = Vcx / V0;
    double My;
    if (c->mf52)
        My = -R0 * Fz * p->LMY *
             (p->QSY1 + p->QSY2 * (Fx / Fz0) + p->QSY3 * fabs(v) + p->QSY4 * mf_sq(mf_sq(v)));
    else
        My = -R0 * Fz0 * p->LMY *
             (p->QSY1 + p->QSY2 * (Fx / Fz0) + p->QSY3 * fabs(v) + p->QSY4 * mf_sq(mf_sq(v)) +
              (p->QSY5 + p->QSY6 * (Fz / Fz0)) * gamma * gamma) *
             (pow(Fz / Fz0, p->QSY7) * pow_or_one(c->P / p->NOMPRES, p->QSY8)); /* (A48) */
    if (Vcx < 0)
        My = -My;
    if (Vcx == 0)
        return 0;
    /* MFeval: between kappa = -1 and VXLOW/|Vx| - 1 the moment follows a sine ramp. */
    const double high = p->VXLOW / fabs(Vcx) - 1;
    const double low = -1 - p->VXLOW - high;
    if (kappa >= low && kappa <= high) {
        const double x0 = -1, x1 = high, y1 = M_PI / 2;
        const double reduction = (y1 * (kappa - x0)) / (x1 - x0); /* linear interpolation */
        My *= sin(reduction);
    }
    if (kappa < low)
        My = -My;
    return My;
}

/* Carcass stiffnesses and relaxation lengths (Besselink (17)-(19); MF 5.2 equation manual). */
static void relaxation(const mf_point *c, double Kxk, double Kya, mft_output *o)
{
    const mft_params *p = c->p;
    const double dfz = c->dfz, dpi = c->dpi, Fz = c->Fz, R0 = p->UNLOADED_RADIUS;
    o->Cx = p->LONGITUDINAL_STIFFNESS * (1 + p->PCFX1 * dfz + p->PCFX2 * dfz * dfz) *
            (1 + p->PCFX3 * dpi); /* (17) */
    o->Cy = p->LATERAL_STIFFNESS * (1 + p->PCFY1 * dfz + p->PCFY2 * dfz * dfz) *
            (1 + p->PCFY3 * dpi); /* (18) */
    if (c->mf52) {
        o->sigmax =
            (p->PTX1 + p->PTX2 * dfz) * exp(-p->PTX3 * dfz) * p->LSGKP * R0 * Fz / p->FNOMIN;
        const double sigmayg = 1 - p->PKY3 * fabs(c->gamma);
        const double PTYfzn = p->PTY2 * c->Fz0_prime;
        o->sigmay = p->PTY1 * sin(2 * fm_atan(Fz / PTYfzn)) * sigmayg * R0 * p->LFZO * p->LSGAL;
    } else {
        o->sigmax = fabs(Kxk / o->Cx); /* (19) */
        o->sigmay = fabs(Kya / o->Cy);
    }
}

/* --- the whole evaluation ---------------------------------------------------------------- */

/* Input processing, effective radius (and omega when it is estimated) and the turn-slip spin:
 * what every force needs. */
static void prepare_point(const mft_params *p, const mft_input *in, mft_mode mode, mf_point *c,
                          double *Re, double *Romega)
{
    process_inputs(p, in, mode, c);
    mf_effective_radius(p, c->Vcx, c->uFz, c->ukappa, c->dpi, in->omega != 0, in->omega, Re, Romega,
                        &c->omega);
    if (c->turn_slip)
        turn_slip_spin(c);
}

/* Lateral force under combined slip (4.E58) with the pure-slip quantities the aligning moment
 * needs (f, Gyk, SVyk). */
static double lateral_force(mf_point *c, mf_fy0 *f, double *Gyk, double *SVyk)
{
    fy0(c, c->gamma_star, f, NULL);
    *Gyk = gyk(c, f->muy, c->turn_slip ? f->zeta2 : 1, SVyk);
    return *Gyk * f->Fy0 + *SVyk;
}

/* Fy alone at a point, for iKya: no moments, radii or patch. */
static double lateral_force_only(const mft_params *p, const mft_input *in, mft_mode mode)
{
    mf_point c;
    double Re, Romega, Gyk, SVyk;
    mf_fy0 f;
    prepare_point(p, in, mode, &c, &Re, &Romega);
    return lateral_force(&c, &f, &Gyk, &SVyk);
}

/* The pure-slip aligning-moment quantities (calculateMz0) that the combined moment needs. */
typedef struct mf_mz0 {
    double Fz;             /* load of the moments (FZMIN below it when limits apply) */
    double Kya_prime;      /* (4.E39) */
    double alphar, alphat; /* (4.E37), (4.E34) */
    double Dt, Bt, Ct, Et; /* trail factors (A60), (A58), (4.E41), (4.E44) */
    double Dr, Br;         /* residual moment factors (4.E47), (4.E45) */
    double Cr_arg;         /* turn slip: Cr = zeta7 = (2/pi) acos(Cr_arg) */
    int Cr_is_one;         /* no turn-slip spin moment: Cr = 1 */
} mf_mz0;

/* Turn slip (sect. 4.3.3 of the book, MFeval's calculateMz0): the spin moment's share of the
 * residual moment, zeta0 = 0 and zeta8 = 1 + Drp, and the argument of Cr = zeta7. */
static void spin_moment(mf_point *c, const mf_fy0 *f, double Gyk, mf_mz0 *m, double *zeta0,
                        double *zeta8)
{
    const mft_params *p = c->p;
    const double R0 = p->UNLOADED_RADIUS, Fz = m->Fz, dfz = c->dfz, gamma = c->gamma;
    *zeta0 = 0;
    double Mzp_inf =
        p->QCRP1 * fabs(f->muy) * R0 * Fz * sqrt(Fz / c->Fz0_prime) * p->LMP; /* (4.95) */
    if (Mzp_inf < 0)
        Mzp_inf = 1e-6;                                   /* MFeval: must stay > 0 */
    const double CDrp = p->QDRP1;                         /* (4.96) */
    const double DDrp = Mzp_inf / sin(0.5 * M_PI * CDrp); /* (4.94) */
    const double Kzgr0 = Fz * R0 *
                         (p->QDZ8 * p->QDZ9 * dfz + (p->QDZ10 + p->QDZ11 * dfz * fabs(gamma))) *
                         p->LKZC;                                  /* (4.99) as MFeval has it */
    const double BDrp = Kzgr0 / (CDrp * DDrp * (1 - c->epsilong)); /* equation manual */
    const double Drp = DDrp == 0 ? 0 : DDrp * sin(CDrp * fm_atan(BDrp * R0 * c->phit));
    const double Mzp90 =
        Mzp_inf * (2 / M_PI) * fm_atan(p->QCRP2 * R0 * fabs(c->phit)) * Gyk; /* (4.103) */
    double x = Mzp90 / fabs(Drp);
    if (Drp == 0 || !isfinite(x)) {
        /* MFeval: 0/0 or x/0 -> NaN. At phit = 0 take the limit phit -> 0 of the ratio
         * (both vanish linearly in phit): Mz is continuous in phit, an exact value, not a
         * substitute. Without load or friction there is no spin moment (Mzp_inf = 0: the
         * ratio's limit is 0). Only where Kzgr0 itself is 0 at this point (its load and
         * camber terms cancel) is there no limit: the saturated argument 1 (Cr = 0) is a
         * substitute and flagged. */
        const double lim = Mzp_inf * (2 / M_PI) * p->QCRP2 * Gyk * (1 - c->epsilong) / fabs(Kzgr0);
        if (Mzp_inf == 0) {
            x = 0;
        } else if (Kzgr0 != 0 && isfinite(lim)) {
            x = lim;
        } else {
            x = 1;
            c->flags |= MFT_LIM_NONFINITE;
        }
    }
    m->Cr_arg = x;
    m->Cr_is_one = 0;
    *zeta8 = 1 + Drp;
}

/* Pure-slip aligning moment parameters (calculateMz0). */
static void aligning_moment_pure(mf_point *c, const mf_fy0 *f, double Gyk, mf_mz0 *m)
{
    const mft_params *p = c->p;
    const double R0 = p->UNLOADED_RADIUS;
    const double zeta2 = c->turn_slip ? f->zeta2 : 1;
    /* MFeval uses FZMIN as the load below it when limits apply (but 0 at zero load). */
    const double Fz = c->limits ? (c->Fz <= 0 ? 0 : c->Fz_low) : c->Fz;
    m->Fz = Fz;
    const double dfz = c->dfz, gamma = c->gamma, gs = c->gamma_star, as = c->alpha_star;
    const double SHt = mf_SHt(p, dfz, gs);                                       /* (4.E35) */
    m->Kya_prime = f->Kya + MF_EPSILON * mf_sign_p(f->Kya);                      /* (4.E39) */
    const double SHf = f->SHy + f->SVy / m->Kya_prime;                           /* (4.E38) */
    m->alphar = as + SHf;                                                        /* (4.E37) */
    m->alphat = as + SHt;                                                        /* (4.E34) */
    const double zeta5 = c->turn_slip ? mf_cos_atan(p->QDTP1 * R0 * c->phi) : 1; /* (4.91) */
    /* (A60) instead of (4.E43): gamma, not |gamma*|, on QDZ3 (matches TNO); zeta5 added */
    m->Dt = (p->QDZ1 + p->QDZ2 * dfz) * (1 - p->PPZ1 * c->dpi) *
            (1 + p->QDZ3 * gamma + p->QDZ4 * gamma * gamma) * Fz * (R0 / c->Fz0_prime) * p->LTR *
            zeta5;
    /* (A58) instead of (4.E40), which needs a QBZ6 no file has */
    m->Bt = mf_Bt(p, dfz, gamma, c->LMUY_star);
    m->Ct = p->QCZ1;                                      /* (4.E41) */
    m->Et = mf_Et(p, dfz, gs, m->Bt * m->Ct * m->alphat); /* (4.E44) */
    if (c->limits && m->Et > 1) {
        m->Et = 1;
        c->flags |= MFT_LIM_COEFF;
    }
    double zeta0 = 1, zeta6 = 1, zeta8 = 1;
    m->Cr_arg = 1;
    m->Cr_is_one = 1;
    if (c->turn_slip)
        zeta6 = mf_cos_atan(p->QBRP1 * R0 * c->phi); /* (4.102) */
    if (c->turn_slip && c->ts_spin)
        spin_moment(c, f, Gyk, m, &zeta0, &zeta8);
    const double sVx = mf_sign_m(c->Vcx);
    m->Dr = Fz * R0 *
                ((p->QDZ6 + p->QDZ7 * dfz) * p->LRES * zeta2 +
                 ((p->QDZ8 + p->QDZ9 * dfz) * (1 + p->PPZ2 * c->dpi) +
                  (p->QDZ10 + p->QDZ11 * dfz) * fabs(gs)) *
                     gs * p->LKZC * zeta0) *
                c->LMUY_star * sVx * cos(as) +
            zeta8 - 1;                                                            /* (4.E47) */
    m->Br = (p->QBZ9 * p->LKY / c->LMUY_star + p->QBZ10 * f->By * f->Cy) * zeta6; /* (4.E45) */
}

/* Combined-slip aligning moment (calculateMz) with (A54)-(A56) for (4.E76)-(4.E78): Mz, and
 * the pneumatic trail t and residual moment Mzr it is made of. */
static double aligning_moment(mf_point *c, const mf_fy0 *f, const mf_mz0 *m, double Kxk, double Fx,
                              double Fy, double Gyk, double SVyk, double *t_out, double *Mzr_out)
{
    const mft_params *p = c->p;
    const double R0 = p->UNLOADED_RADIUS, dfz = c->dfz, gamma = c->gamma;
    const double kr = (Kxk / m->Kya_prime) * (Kxk / m->Kya_prime) * c->kappa * c->kappa;
    const double alphar_eq =
        fm_atan(sqrt(mf_sq(tan(m->alphar)) + kr)) * mf_sign_m(m->alphar); /* (A54) */
    const double alphat_eq =
        fm_atan(sqrt(mf_sq(tan(m->alphat)) + kr)) * mf_sign_m(m->alphat); /* (A55) */
    const double s = R0 *
                     (p->SSZ1 + p->SSZ2 * (Fy / p->FNOMIN) + (p->SSZ3 + p->SSZ4 * dfz) * gamma) *
                     p->LS; /* (A56) */
    double Mzr =
        m->Dr * (m->Cr_is_one ? mf_cos_atan(m->Br * alphar_eq)
                              : cos_cr(m->Cr_arg, fm_atan(m->Br * alphar_eq))); /* (4.E75) */
    /* Fy at gamma = 0 (but turn slip kept) weighted by Gyk at the actual camber (MFeval) */
    mf_fy0 f0 = *f;
    if (c->gamma_star != 0)
        fy0(c, 0, &f0, f);
    const double Fy_prime = Gyk * f0.Fy0; /* (4.E74) */
    double t =
        m->Dt * cos(m->Ct * mf_atan(m->Bt * alphat_eq, m->Et)) * c->cos_alpha_prime; /* (4.E73) */
    t = t * p->LFZO; /* MFeval: TNO scales the trail by LFZO */
    if (c->low_speed) {
        t *= c->reduction_smooth;
        Mzr *= c->reduction_smooth;
    }
    *t_out = t;
    *Mzr_out = Mzr;
    if (c->mf52)
        return -t * (Fy - SVyk) + Mzr + s * Fx; /* MF 5.2 equation manual */
    return -t * Fy_prime + Mzr + s * Fx;        /* (4.E71), (4.E72) */
}

/* The outputs in MFeval's order, with the vertical quantities, patch and relaxation. */
static void outputs(mf_point *c, const mf_fy0 *f, double Fx, double Fy, double Mz, double t,
                    double Mzr, double mux, double Kxk, double Re, double Romega, mft_output *o)
{
    const mft_params *p = c->p;
    o->Fx = Fx;
    o->Fy = Fy;
    o->Fz = c->uFz;
    o->Mx = overturning_moment(c, Fy);
    o->My = rolling_moment(c, Fx);
    o->Mz = Mz;
    o->kappa = c->kappa_low;
    o->alpha = c->ualpha;
    o->gamma = c->ugamma;
    o->phit = c->phit;
    o->Vx = c->Vcx;
    o->P = c->P;
    o->Re = Re;
    const mf_vertical_point vp = {c->uFz,   c->Fz_low, c->Fz, c->omega, c->dpi,
                                  c->gamma, Fx,        Fy,    Romega};
    mf_loaded_radius(p, &vp, &o->rho, &o->Rl, &o->Cz, &c->flags);
    double a, b;
    mf_contact_patch(p, c->uFz, c->dpi, &a, &b);
    o->a2 = 2 * a;
    o->b2 = 2 * b;
    o->t = t;
    o->mux = mux;
    o->muy = f->muy;
    if (c->limits && f->muy < 0) {
        o->muy = fabs(f->muy);
        c->flags |= MFT_LIM_MUY_NEG;
    }
    o->omega = c->omega;
    o->Mzr = Mzr;
    o->Kya = f->Kya;
    o->Kxk = Kxk;
    o->iKya = 0;
    relaxation(c, Kxk, f->Kya, o);
    o->limits = c->flags;
}

/* One point: inputs, forces (pure and combined slip), aligning moment, outputs. */
static void evaluate(const mft_params *p, const mft_input *in, mft_mode mode, mft_output *o)
{
    mf_point pt, *c = &pt;
    double Re, Romega;
    prepare_point(p, in, mode, c, &Re, &Romega);
    double mux, Kxk;
    const double Fx0 = fx0(c, &mux, &Kxk);
    const double Fx = gxa(c) * Fx0; /* (4.E50) */
    mf_fy0 f;
    double Gyk, SVyk;
    const double Fy = lateral_force(c, &f, &Gyk, &SVyk); /* (4.E58) */
    mf_mz0 m;
    aligning_moment_pure(c, &f, Gyk, &m);
    double t, Mzr;
    const double Mz = aligning_moment(c, &f, &m, Kxk, Fx, Fy, Gyk, SVyk, &t, &Mzr);
    outputs(c, &f, Fx, Fy, Mz, t, Mzr, mux, Kxk, Re, Romega, o);
}

/* Replaces what is not finite by 0 and says so: MFeval returns NaN/Inf for some degenerate
 * parameter sets (zero stiffness, zero width); a simulation must never see those. */
/* mft_output is MFT_OUTPUT_COUNT doubles in list order, then the flags: checked here once so
 * that the outputs can be read as an array (a copy, no aliasing tricks). */
_Static_assert(MFT_OUTPUT_COUNT % 2 == 0 &&
                   offsetof(mft_output, Kxk) == (MFT_OUTPUT_COUNT - 1) * sizeof(double),
               "mft_output must be its outputs in order, without padding");
_Static_assert(MFT_OUTPUT_COUNT == 30, "MFeval's output layout has 30 columns");

static void sanitize(mft_output *o)
{
    double v[MFT_OUTPUT_COUNT];
    memcpy(v, o, sizeof v);
    /* x - x is 0 for a finite x and NaN otherwise; four partial sums keep it short. */
    double s[4] = {0, 0, 0, 0};
    for (int i = 0; i + 1 < MFT_OUTPUT_COUNT; i += 2) {
        s[(i / 2) & 3] += (v[i] - v[i]) + (v[i + 1] - v[i + 1]);
    }
    if ((s[0] + s[1]) + (s[2] + s[3]) == 0)
        return;
    for (int i = 0; i < MFT_OUTPUT_COUNT; ++i)
        if (!isfinite(v[i]))
            v[i] = 0;
    memcpy(o, v, sizeof v);
    o->limits |= MFT_LIM_NONFINITE;
}

/* Mirror for a tyre mounted on the other side than the file's: lateral inputs flip, and so
 * do the lateral outputs (Fy, Mx, Mz, Mzr and the echoed inputs). */
static int needs_mirror(const mft_params *p, mft_mode mode)
{
    return mode.side != MFT_SIDE_ASIS && mode.side != p->tyreside;
}

static void mirror_outputs(mft_output *o)
{
    o->Fy = -o->Fy;
    o->Mx = -o->Mx;
    o->Mz = -o->Mz;
    o->Mzr = -o->Mzr;
    o->alpha = -o->alpha;
    o->gamma = -o->gamma;
    o->phit = -o->phit;
}

mft_status mft_eval(const mft_params *p, const mft_input *in, mft_mode mode, mft_output *out,
                    mft_error *err)
{
    if (!p || !in || !out) {
        if (out)
            memset(out, 0, sizeof *out);
        mft_set_error(err, MFT_ERR_ARGUMENT, "", 0, "mft_eval: NULL argument");
        return MFT_ERR_ARGUMENT;
    }
    if (p->model == MFT_MODEL_NONE) {
        memset(out, 0, sizeof *out);
        mft_set_error(err, MFT_ERR_MODEL, "", 0,
                      "parameter set has no supported model (FITTYP %g): load it with "
                      "mft_tir_load or call mft_params_finalize",
                      p->FITTYP);
        return MFT_ERR_MODEL;
    }
    if (mode.side != MFT_SIDE_ASIS && mode.side != MFT_SIDE_LEFT && mode.side != MFT_SIDE_RIGHT) {
        memset(out, 0, sizeof *out);
        mft_set_error(err, MFT_ERR_MODE, "", 0, "mode.side = %d is not ASIS, LEFT or RIGHT",
                      (int)mode.side);
        return MFT_ERR_MODE;
    }
    const double v[] = {in->Fz,   in->kappa, in->alpha, in->gamma,
                        in->phit, in->Vx,    in->P,     in->omega};
    static const char *const names[] = {"Fz",   "kappa", "alpha", "gamma",
                                        "phit", "Vx",    "P",     "omega"};
    for (int i = 0; i < 8; ++i) {
        if (!isfinite(v[i])) {
            memset(out, 0, sizeof *out);
            mft_set_error(err, MFT_ERR_INPUT, "", 0, "input %s = %g is not finite", names[i], v[i]);
            return MFT_ERR_INPUT;
        }
    }
    mft_input x = *in;
    const int mirror = needs_mirror(p, mode);
    if (mirror) {
        x.alpha = -x.alpha;
        x.gamma = -x.gamma;
        x.phit = -x.phit;
    }
    evaluate(p, &x, mode, out);
    if (mode.want_iKya) {
        /* iKya: dFy/dalpha by a central difference of the lateral force (MFeval's is a
         * difference between consecutive rows, meaningless for one point). */
        mft_input xp = x, xm = x;
        xp.alpha += IKYA_STEP;
        xm.alpha -= IKYA_STEP;
        out->iKya =
            (lateral_force_only(p, &xp, mode) - lateral_force_only(p, &xm, mode)) / (2 * IKYA_STEP);
    }
    sanitize(out);
    if (mirror)
        mirror_outputs(out);
    return MFT_OK;
}

mft_status mft_eval_batch(const mft_params *p, const mft_input *in, size_t n, mft_mode mode,
                          mft_output *out, mft_status *status)
{
    /* the lane-parallel evaluator where the CPU has one, else this file's mft_eval point by
     * point (mf_simd.c; docs/simd.md): the same results to 1e-12, the same statuses */
    return mf_simd_eval_batch(mf_simd_level_default(), p, in, n, mode, out, status);
}

double mft_output_get(const mft_output *o, int i)
{
    if (!o || i < 0 || i >= MFT_OUTPUT_COUNT)
        return 0;
    double v[MFT_OUTPUT_COUNT];
    memcpy(v, o, sizeof v);
    return v[i];
}

const char *mft_output_name(int i)
{
    static const char *const names[MFT_OUTPUT_COUNT] = {
#define MFT_OUTPUT_NAME_(field, csv, unit, doc) csv,
        MFT_OUTPUT_LIST(MFT_OUTPUT_NAME_)
#undef MFT_OUTPUT_NAME_
    };
    return (i >= 0 && i < MFT_OUTPUT_COUNT) ? names[i] : NULL;
}
