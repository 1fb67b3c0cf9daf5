/* mf_factors.h: the Magic Formula factors that both the evaluator (mf.c) and the coefficient
 * checks (checks.c) evaluate: one copy of each equation, numbered as in Pacejka 2012 section
 * 4.3.2 or Besselink 2010 (Axx). Private to the core. LMUV = 0 and A_mu = 1 (mf.c), so the
 * friction scalings lambda*, lambda' are the file's LMUX, LMUY unless a caller says otherwise. */
#ifndef MFTYRE_MF_FACTORS_H
#define MFTYRE_MF_FACTORS_H

#include <math.h>

#include "fastmath.h"
#include "mftyre/mftyre.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static inline double mf_sign_m(double x) /* MATLAB sign: -1, 0, +1 */
{
    return (double)((x > 0) - (x < 0));
}

static inline double mf_sign_p(double x) /* sign with sign(0) = +1, as MFeval patches it */
{
    return x < 0 ? -1.0 : 1.0;
}

static inline double mf_sq(double x)
{
    return x * x;
}

/* cos(atan(x)) without the two transcendental calls (the same value to rounding). */
static inline double mf_cos_atan(double x)
{
    return 1 / sqrt(1 + x * x);
}

/* The Magic Formula's inner argument atan(Bx - E (Bx - atan(Bx))) of (4.E9) and its kin; the
 * inner atan is skipped when E = 0 (the same value, exactly). */
static inline double mf_atan(double Bx, double E)
{
    return E == 0 ? fm_atan(Bx) : fm_atan(Bx - E * (Bx - fm_atan(Bx)));
}

/* A combined-slip weighting cos(C atan(B x - E (B x - atan(B x)))), (4.E51)/(4.E59). */
static inline double mf_weighting(double B, double C, double E, double x)
{
    return cos(C * mf_atan(B * x, E));
}

static inline double mf_mux(const mft_params *p, double dfz, double dpi, double gamma,
                            double LMUX_star)
{
    return (p->PDX1 + p->PDX2 * dfz) * (1 + p->PPX3 * dpi + p->PPX4 * dpi * dpi) *
           (1 - p->PDX3 * gamma * gamma) * LMUX_star; /* (4.E13) */
}

static inline double mf_SHx(const mft_params *p, double dfz)
{
    return (p->PHX1 + p->PHX2 * dfz) * p->LHX; /* (4.E17) */
}

static inline double mf_Ex(const mft_params *p, double dfz, double kappax)
{
    return (p->PEX1 + p->PEX2 * dfz + p->PEX3 * dfz * dfz) * (1 - p->PEX4 * mf_sign_m(kappax)) *
           p->LEX; /* (4.E14) */
}

static inline double mf_muy(const mft_params *p, double dfz, double dpi, double gamma_star,
                            double LMUY_star)
{
    return (p->PDY1 + p->PDY2 * dfz) * (1 + p->PPY3 * dpi + p->PPY4 * dpi * dpi) *
           (1 - p->PDY3 * gamma_star * gamma_star) * LMUY_star; /* (4.E23) */
}

static inline double mf_Ey(const mft_params *p, double dfz, double gamma_star, double sign_alphay)
{
    return (p->PEY1 + p->PEY2 * dfz) *
           (1 + p->PEY5 * gamma_star * gamma_star -
            (p->PEY3 + p->PEY4 * gamma_star) * sign_alphay) *
           p->LEY; /* (4.E24) */
}

/* (A58), which MFeval uses in place of (4.E40): the book's QBZ6 is in no .tir file. */
static inline double mf_Bt(const mft_params *p, double dfz, double gamma, double LMUY_star)
{
    return (p->QBZ1 + p->QBZ2 * dfz + p->QBZ3 * dfz * dfz) *
           (1 + p->QBZ4 * gamma + p->QBZ5 * fabs(gamma)) * p->LKY / LMUY_star;
}

static inline double mf_SHt(const mft_params *p, double dfz, double gamma_star)
{
    return p->QHZ1 + p->QHZ2 * dfz + (p->QHZ3 + p->QHZ4 * dfz) * gamma_star; /* (4.E35) */
}

/* (4.E44) for Bt Ct alpha_t; the atan is skipped when its coefficient is zero. */
static inline double mf_Et(const mft_params *p, double dfz, double gamma_star, double BtCt_alphat)
{
    const double slope = p->QEZ4 + p->QEZ5 * gamma_star;
    return (p->QEZ1 + p->QEZ2 * dfz + p->QEZ3 * dfz * dfz) *
           (1 + (slope == 0 ? 0 : slope * (2 / M_PI) * fm_atan(BtCt_alphat)));
}

static inline double mf_Bxa(const mft_params *p, double kappa, double gamma_star)
{
    return (p->RBX1 + p->RBX3 * gamma_star * gamma_star) * mf_cos_atan(p->RBX2 * kappa) *
           p->LXAL; /* (4.E54) */
}

static inline double mf_Exa(const mft_params *p, double dfz)
{
    return p->REX1 + p->REX2 * dfz; /* (4.E56) */
}

static inline double mf_Byk(const mft_params *p, double alpha_star, double gamma_star)
{
    return (p->RBY1 + p->RBY4 * gamma_star * gamma_star) *
           mf_cos_atan(p->RBY2 * (alpha_star - p->RBY3)) * p->LYKA; /* (4.E62) */
}

static inline double mf_Eyk(const mft_params *p, double dfz)
{
    return p->REY1 + p->REY2 * dfz; /* (4.E64) */
}

/* ---- radii and the vertical model: shared by mf.c and transient.c ---------------------- */

/* Free-spinning radius with centrifugal growth, Besselink 2010 eq. (1). */
static inline double mf_free_radius(const mft_params *p, double omega)
{
    return p->UNLOADED_RADIUS *
           (p->Q_RE0 + p->Q_V1 * mf_sq((omega * p->UNLOADED_RADIUS) / p->LONGVL));
}

/* The load part of the effective rolling radius Re = R_omega - this, eq. (7), with the
 * pressure-corrected vertical stiffness of eq. (5). Fz >= 0. */
static inline double mf_re_load_deflection(const mft_params *p, double Fz, double dpi)
{
    const double Fz0 = p->FNOMIN, Cz = p->VERTICAL_STIFFNESS * (1 + p->PFZ1 * dpi); /* (5) */
    return (Fz0 / Cz) * (p->DREFF * fm_atan(p->BREFF * (Fz / Fz0)) + p->FREFF * (Fz / Fz0));
}

/* Q_FZ1 from eq. (4) solved for it (NaN when Q_FZ2 is too large for the stiffness). */
static inline double mf_q_fz1(const mft_params *p)
{
    return sqrt(mf_sq(p->VERTICAL_STIFFNESS * p->UNLOADED_RADIUS / p->FNOMIN) - 4 * p->Q_FZ2);
}

/* MF 6.2 (equation manual): lateral-force offset of the camber effect on the stiffness, at
 * r = Rl / R_omega. */
static inline double mf_Sfyg(const mft_params *p, double r, double gamma)
{
    return (p->Q_FYS1 + p->Q_FYS2 * r + p->Q_FYS3 * r * r) * gamma;
}

/* MF 6.2: the part of the camber deflection that does not depend on Rl, (rtw/8) |tan gamma| /
 * ((Q_CAM1 R_omega + Q_CAM2 R_omega^2) gamma)^2 with the reference tread width rtw; 0 where
 * gamma = 0 (the manual's 0/0: no camber, no camber deflection). */
static inline double mf_camber_scale(const mft_params *p, double gamma, double Romega)
{
    const double rtw = (1.075 - 0.5 * p->ASPECT_RATIO) * p->WIDTH;
    const double den = mf_sq((p->Q_CAM1 * Romega + p->Q_CAM2 * Romega * Romega) * gamma);
    return den != 0 ? (rtw / 8) * fabs(tan(gamma)) / den : 0;
}

/* MF 6.2: deflection caused by camber at loaded radius Rl, for a free-rolling deflection
 * rho_zfr = R_omega - Rl (>= 0) and the scale above. */
static inline double mf_camber_deflection(const mft_params *p, double Rl, double gamma,
                                          double rho_zfr, double scale)
{
    return mf_sq((p->Q_CAM1 * Rl + p->Q_CAM2 * Rl * Rl) * gamma) * scale -
           p->Q_CAM3 * rho_zfr * fabs(gamma);
}

/* Which turn-slip groups of a file have data (docs/mfeval-choices.md 3a). A file fitted without
 * turn-slip measurements leaves their coefficients 0, and MFeval's equations are then 0/0: BHyp
 * (4.88) divides by CHyp DHyp, DDrp (4.94) by sin(pi/2 QDRP1), zeta7 by Drp, which is identically
 * 0 when Kzgr0 (4.99) or Mzp_inf (4.95) is. A group without data has no turn-slip effect. One
 * copy for the evaluator (mf.c), its lanes (mf_simd_impl.h) and the checks (checks.c). */
static inline int mf_turn_slip_shift_data(const mft_params *p)
{
    return p->PHYP1 != 0 && (p->PHYP2 != 0 || p->PHYP3 != 0); /* CHyp, DHyp (4.85), (4.86) */
}

static inline int mf_turn_slip_kzgr0_data(const mft_params *p)
{
    return !(p->QDZ8 * p->QDZ9 == 0 && p->QDZ10 == 0 && p->QDZ11 == 0); /* (4.99) */
}

static inline int mf_turn_slip_spin_data(const mft_params *p)
{
    return p->QCRP1 != 0 && p->LMP != 0 && sin(0.5 * M_PI * p->QDRP1) != 0 && /* (4.94) */
           mf_turn_slip_kzgr0_data(p);
}

/* MFeval's smooth low-speed reduction 1 - 0.5 (1 + cos(pi Vx / VXLOW)) for |Vx| <= VXLOW. */
static inline double mf_low_speed_smooth(double Vx, double VXLOW)
{
    return 1 - 0.5 * (1 + cos(M_PI * (Vx / VXLOW)));
}

#endif
