/* vertical.c: the MF vertical model, the one home of its equations (see vertical.h): radii,
 * the vertical force from the deflection (one function for MF 5.2 / 6.1 / 6.2, used by the
 * steady-state evaluator's MF 6.2 loaded-radius solve and by the time-domain hosts), its
 * closed-form inverse for MF 5.2 / 6.1, and the contact patch.
 * Equations: Pacejka 2012 (A3.x); Besselink et al. 2010 (paper eqs. 1-10); MF 6.2 equation
 * manual (camber deflection, Q_FCY2, Sfyg). */
#include <math.h>

#include "mftyre/transient.h"
#include "core_internal.h"
#include "mf_factors.h"
#include "vertical.h"

/* MATLAB's eps, which MFeval adds to a given omega in the effective radius (MFeval). */
#define MATLAB_EPS 2.220446049250313e-16
/* Stop rule of the effective-radius fixed point when omega is estimated (MFeval). */
#define RE_TOL 1e-9
/* A cap on that loop; it converges in 2-4 passes for any real file. */
#define RE_MAX_ITER 100
/* MF 6.2 loaded radius: our solve stops at this residual (N) or step (m). */
#define RL62_FZ_TOL 1e-9
#define RL62_STEP_TOL 1e-14
#define RL62_MAX_ITER 100
#define RL62_NEWTON_ITER 8
/* Points of the last-resort scan of 0 < Rl < R_omega (scan_bracket): a step of R_omega / 512
 * (under 1 mm) is far narrower than the load's maximum over the deflection. */
#define RL62_SCAN_POINTS 512
/* MF 6.2: smallest deflection the stiffness law is evaluated at (m): the camber term can make
 * the total deflection vanish at light load; pow(rho/R0, Q_FCY2) needs it positive. */
#define RHO62_MIN 1e-12

/* ---- radii ---------------------------------------------------------------------------------- */

/* Free-spinning radius R_omega and effective rolling radius Re, paper (1), (5), (7). When omega
 * is not given MFeval iterates omega = (1 + kappa) Vx / Re from Re = 0.965 R0 until Re moves
 * less than RE_TOL; we run the same iteration so the numbers match. */
void mf_effective_radius(const mft_params *p, double Vcx, double Fz, double kappa, double dpi,
                         int omega_given, double omega_in, double *Re, double *Romega,
                         double *omega)
{
    const double R0 = p->UNLOADED_RADIUS;
    const double defl = mf_re_load_deflection(p, Fz, dpi); /* (7), load part */
    if (omega_given) {
        double w = omega_in + MATLAB_EPS;
        double Rw = mf_free_radius(p, w); /* (1) */
        *omega = w;
        *Romega = Rw;
        *Re = Rw - defl; /* (7) */
        return;
    }
    double re = R0 * 0.965, re_old = R0, w = 0, Rw = mf_free_radius(p, 0);
    for (int i = 0; i < RE_MAX_ITER && fabs(re_old - re) > RE_TOL; ++i) {
        re_old = re;
        w = (kappa * Vcx + Vcx) / re; /* (2.5) */
        Rw = mf_free_radius(p, w);    /* (1) */
        re = Rw - defl;               /* (7) */
    }
    *omega = w;
    *Romega = Rw;
    *Re = re;
}

static double pressure_increment(const mft_params *p, double P)
{
    double pres = P != 0.0 ? P : p->INFLPRES;
    return (pres - p->NOMPRES) / p->NOMPRES; /* (4.E2b) */
}

void mft_effective_radius(const mft_params *p, double Fz, double omega, double P, double *Romega,
                          double *Re)
{
    double dpi = pressure_increment(p, P);
    double Rw = mf_free_radius(p, omega); /* paper (1) */
    if (Romega)
        *Romega = Rw;
    if (Re)
        *Re = Rw - mf_re_load_deflection(p, Fz > 0.0 ? Fz : 0.0, dpi); /* paper (7) */
}

/* ---- the vertical force --------------------------------------------------------------------- */

/* What does not depend on the deflection. */
typedef struct vz_ctx {
    const mft_params *p;
    int mf62;
    double Romega, gamma, cam_scale, q_fz1;
    double pressure; /* 1 + PFZ1 dpi, (A3.3) / paper (4) */
    double speed;    /* Q_V2 |omega| R0 / V0, the centrifugal stiffening */
} vz_ctx;

static void vz_init(vz_ctx *z, const mft_params *p, double omega, double dpi, double gamma,
                    double Romega)
{
    z->p = p;
    z->mf62 = p->model == MFT_MODEL_MF62;
    z->Romega = Romega;
    z->gamma = gamma;
    z->cam_scale = z->mf62 ? mf_camber_scale(p, gamma, Romega) : 0;
    z->q_fz1 = mf_q_fz1(p); /* paper (4) solved for Q_FZ1 */
    z->pressure = 1 + p->PFZ1 * dpi;
    z->speed = p->Q_V2 * (p->UNLOADED_RADIUS / p->LONGVL) * fabs(omega);
}

/* Positive root of a x^2 + b x - c = 0 (a >= 0, c >= 0), in the form that does not cancel. */
static double positive_root(double a, double b, double c)
{
    if (!(c > 0.0))
        return 0.0;
    if (!(a > 0.0))
        return b > 0.0 ? c / b : 0.0;
    double disc = b * b + 4.0 * a * c;
    double sq = sqrt(disc);
    return b >= 0.0 ? 2.0 * c / (b + sq) : (-b + sq) / (2.0 * a);
}

/* The spring of the vertical model at the free-rolling deflection rho_zfr = R_omega - Rl
 * (>= 0): Fz = (1 + speed - (Q_FCX Fx/Fz0)^2 - (Q_FCY' (Fy - Sfyg)/Fz0)^2) (1 + PFZ1 dpi)
 * (Q_FZ1 rho/R0 + Q_FZ2 (rho/R0)^2) Fz0, (A3.3) / paper (4); MF 6.2 adds the camber deflection
 * to rho, Q_FCY' = Q_FCY (rho/R0)^Q_FCY2 and the offset Sfyg (equation manual). The forces are
 * either given (ratios = 0) or ratios rx = Fx/Fz, ry = Fy/Fz of the load being solved for
 * (ratios = 1): Fz = G (C0 + B Fz - A Fz^2) is then a quadratic in Fz, solved in closed form.
 * *rho_out gets rho (with camber); *dFz (may be NULL) dFz/drho_zfr: exact for given forces,
 * with the force corrections held for ratios. */
static double vz_spring(const vz_ctx *z, double rho_zfr, double Fx, double Fy, int ratios,
                        double *rho_out, double *dFz)
{
    const mft_params *p = z->p;
    const double R0 = p->UNLOADED_RADIUS, Fz0 = p->FNOMIN;
    double rho_z = rho_zfr, d_rho = 1, Sfyg = 0, d_Sfyg = 0, pw = 1, d_pw = 0;
    if (z->mf62) {
        const double Rl = z->Romega - rho_zfr, r = Rl / z->Romega;
        Sfyg = mf_Sfyg(p, r, z->gamma);
        rho_z = rho_zfr + mf_camber_deflection(p, Rl, z->gamma, rho_zfr, z->cam_scale);
        const double cam = (p->Q_CAM1 * Rl + p->Q_CAM2 * Rl * Rl) * z->gamma;
        d_rho = 1 - p->Q_CAM3 * fabs(z->gamma) -
                2 * cam * (p->Q_CAM1 + 2 * p->Q_CAM2 * Rl) * z->gamma * z->cam_scale;
        d_Sfyg = -(p->Q_FYS2 + 2 * p->Q_FYS3 * r) * z->gamma / z->Romega;
        if (!(rho_z > RHO62_MIN)) {
            rho_z = RHO62_MIN;
            d_rho = 0;
        }
        if (p->Q_FCY2 != 0) {
            pw = pow(rho_z / R0, p->Q_FCY2);
            d_pw = p->Q_FCY2 * pw / rho_z * d_rho;
        }
    }
    *rho_out = rho_z;
    const double x = rho_z / R0;
    const double g = z->q_fz1 * x + p->Q_FZ2 * mf_sq(x); /* (A3.3) */
    const double d_g = (z->q_fz1 / R0 + 2 * p->Q_FZ2 * rho_z / (R0 * R0)) * d_rho;
    if (ratios) {
        const double G = z->pressure * g * Fz0;
        const double X = p->Q_FCX / Fz0, Y = p->Q_FCY * pw / Fz0;
        const double A = X * X * Fx * Fx + Y * Y * Fy * Fy;
        const double B = -2.0 * Y * Y * Fy * Sfyg;
        const double C0 = 1.0 + z->speed - Y * Y * Sfyg * Sfyg;
        const double Fz = positive_root(G * A, 1.0 + G * B, G * C0);
        if (dFz)
            *dFz = G > 0.0 ? (Fz / G) * z->pressure * d_g * Fz0 : 0.0;
        return Fz;
    }
    const double y = p->Q_FCY * (Fy - Sfyg) / Fz0;
    const double fy_term = p->Q_FCY == 0 ? 0 : pw * y;
    const double corr = 1 + z->speed - mf_sq((p->Q_FCX * Fx) / Fz0) - fy_term * fy_term;
    const double fcorr = corr * z->pressure;
    if (dFz) {
        const double d_fy = p->Q_FCY == 0 ? 0 : d_pw * y - pw * p->Q_FCY * d_Sfyg / Fz0;
        const double d_fcorr = -2 * fy_term * d_fy * z->pressure;
        *dFz = (d_fcorr * g + fcorr * d_g) * Fz0;
    }
    return fcorr * g * Fz0;
}

/* ---- the deflection from the load ----------------------------------------------------------- */

/* MF 5.2 / 6.1 deflection: (A3.3) solved for rho (a quadratic in rho/R0). MFeval gets 0/0
 * when Q_FZ2 = 0 and reports rho = 0 and Cz = Inf; the equation is then linear and we solve
 * it as such (a loaded tyre deflects). */
static void deflection_61(const vz_ctx *z, const mf_vertical_point *v, double *rho, double *Rl,
                          double *Cz)
{
    const mft_params *p = z->p;
    const double Fz = v->Fz_low, R0 = p->UNLOADED_RADIUS, Fz0 = p->FNOMIN;
    const double fx = mf_sq(p->Q_FCX * v->Fx / Fz0), fy = mf_sq(p->Q_FCY * v->Fy / Fz0);
    const double external = (1 + z->speed - fx - fy) * z->pressure * Fz0;
    const double A = p->Q_FZ2, B = z->q_fz1, C = -(Fz / external);
    double x;
    if (A != 0)
        x = (-B + sqrt(B * B - 4 * A * C)) / (2 * A);
    else
        x = -C / B;
    double rho_zfr = x * R0;
    if (!(rho_zfr > 0))
        rho_zfr = 0;                 /* MATLAB max(NaN, 0) = 0 */
    double rl = v->Romega - rho_zfr; /* (A3.2) */
    *Rl = rl > 0 ? rl : 0;
    double rho_z = Fz == 0 ? MF_RHO_AT_ZERO_LOAD : rho_zfr;
    *rho = rho_z;
    *Cz = Fz / rho_z;
}

/* MF 6.2 Fz(Rl) and, when dFz is not NULL, dFz/dRl (for Newton's method). */
static double fz62(const vz_ctx *z, const mf_vertical_point *v, double Rl, double *rho_out,
                   double *dFz)
{
    const int below_free = z->Romega - Rl > 0;
    double d;
    const double Fz =
        vz_spring(z, below_free ? z->Romega - Rl : 0, v->Fx, v->Fy, 0, rho_out, dFz ? &d : NULL);
    if (dFz)
        *dFz = below_free ? -d : 0;
    return Fz;
}

/* MF 6.2: the first Rl from R_omega down (on RL62_SCAN_POINTS even steps over 0 < Rl < R_omega)
 * where the load reaches Fz, with the step above it: a bracket [lo, hi] for the solve. For the
 * walk of deflection_62 when it steps over the load's maximum: in the no-limit modes, far
 * beyond FZMAX with a large Fy, the force correction (Q_FCY' (Fy - Sfyg) / Fz0)^2 grows with
 * the deflection (Q_FCY2) until Fz(Rl) rises to a peak and falls again, and MFeval's secant
 * finds the root below that peak. 0 when no Rl gives the load (then the caller flags it). */
static int scan_bracket(const vz_ctx *z, const mf_vertical_point *v, double Fz, double Romega,
                        double *lo, double *f_lo, double *hi, double *f_hi)
{
    double rho_z, x_prev = Romega, f_prev = fz62(z, v, Romega, &rho_z, NULL) - Fz;
    for (int k = 1; k < RL62_SCAN_POINTS; ++k) {
        const double x = Romega * (1 - (double)k / RL62_SCAN_POINTS);
        const double f = fz62(z, v, x, &rho_z, NULL) - Fz;
        if (f >= 0) {
            *lo = x;
            *f_lo = f;
            *hi = x_prev;
            *f_hi = f_prev;
            return 1;
        }
        x_prev = x;
        f_prev = f;
    }
    return 0;
}

/* MF 6.2: solve fz62(Rl) = Fz for Rl below R_omega, where Fz falls as Rl grows. A bracket
 * Newton's method from the MF 6.1 deflection converges in 2-4 steps where Fz falls with Rl; if
 * it leaves that branch, a bracket [lo, hi] is found and regula falsi with the Illinois
 * modification converges. Either stops at RL62_FZ_TOL newtons or RL62_STEP_TOL metres.
 * (MFeval runs an unbracketed secant capped at 20 calls to 1e-6 FNOMIN; it stops unconverged
 * in about 1 % of points and sometimes lands on a root above R_omega, where only the camber
 * term deflects the tyre: see docs/mfeval-choices.md.) When even Rl = R_omega gives more load
 * than Fz (light load and camber), the tyre sits at R_omega. */
static void deflection_62(const vz_ctx *z, const mf_vertical_point *v, double *rho, double *Rl,
                          double *Cz, unsigned *flags)
{
    const double Fz = v->Fz, R0 = z->p->UNLOADED_RADIUS, Romega = v->Romega;
    double rho_z, guess_rho, guess_Rl, guess_Cz;
    deflection_61(z, v, &guess_rho, &guess_Rl, &guess_Cz);
    (void)guess_Rl;
    (void)guess_Cz;
    /* Newton from the MF 6.1 guess: 2-4 steps on the falling branch, the usual case. */
    double x = Romega - (guess_rho > 1e-4 * R0 ? guess_rho : 1e-4 * R0);
    for (int i = 0; i < RL62_NEWTON_ITER; ++i) {
        double dF;
        const double f = fz62(z, v, x, &rho_z, &dF) - Fz;
        if (fabs(f) <= RL62_FZ_TOL)
            goto solved; /* rho_z is that of x */
        if (!(dF < 0))
            break; /* not on the falling branch: bracket instead */
        double next = x - f / dF;
        if (next >= Romega)
            next = 0.5 * (x + Romega);
        if (fabs(next - x) <= RL62_STEP_TOL) {
            x = next;
            goto done;
        }
        x = next;
    }
    double hi = Romega, lo, f_hi = fz62(z, v, hi, &rho_z, NULL) - Fz, f_lo;
    x = hi;
    int ok = 1, scanned = 1;
    if (f_hi >= 0) {
        x = hi; /* no deflection smaller than the camber's own */
    } else {
        /* walk down from the guess, in growing steps, until the load exceeds Fz */
        const double first = guess_rho > 1e-4 * R0 ? guess_rho : 1e-4 * R0;
        double step = 0.25 * first;
        lo = Romega - first;
        f_lo = fz62(z, v, lo, &rho_z, NULL) - Fz;
        for (int i = 0; i < 60 && f_lo < 0; ++i) {
            hi = lo;
            f_hi = f_lo;
            lo -= step;
            step *= 2;
            f_lo = fz62(z, v, lo, &rho_z, NULL) - Fz;
        }
        if (!(f_lo >= 0)) /* stepped over the load's maximum (or met a NaN) */
            scanned = scan_bracket(z, v, Fz, Romega, &lo, &f_lo, &hi, &f_hi);
        if (!(f_lo >= 0) || !scanned) {
            ok = 0;
        } else {
            int side = 0;
            ok = 0;
            for (int i = 0; i < RL62_MAX_ITER; ++i) {
                x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
                const double fx_ = fz62(z, v, x, &rho_z, NULL) - Fz;
                if (fabs(fx_) <= RL62_FZ_TOL || hi - lo <= RL62_STEP_TOL) {
                    ok = 1;
                    break;
                }
                if (fx_ > 0) { /* too much load: radius too small */
                    lo = x;
                    f_lo = fx_;
                    if (side == -1)
                        f_hi *= 0.5;
                    side = -1;
                } else {
                    hi = x;
                    f_hi = fx_;
                    if (side == 1)
                        f_lo *= 0.5;
                    side = 1;
                }
            }
        }
    }
    if (!ok)
        *flags |= MFT_LIM_RL_UNCONVERGED;
done:
    fz62(z, v, x, &rho_z, NULL);
solved:
    *Rl = x;
    if (v->Fz_report == 0)
        rho_z = MF_RHO_AT_ZERO_LOAD;
    *rho = rho_z;
    *Cz = v->Fz_report / rho_z;
}

void mf_loaded_radius(const mft_params *p, const mf_vertical_point *v, double *rho, double *Rl,
                      double *Cz, unsigned *flags)
{
    vz_ctx z;
    vz_init(&z, p, v->omega, v->dpi, v->gamma, v->Romega);
    if (z.mf62)
        deflection_62(&z, v, rho, Rl, Cz, flags);
    else
        deflection_61(&z, v, rho, Rl, Cz);
}

/* ---- contact patch -------------------------------------------------------------------------- */

void mf_contact_patch(const mft_params *p, double Fz, double dpi, double *a, double *b)
{
    const double R0 = p->UNLOADED_RADIUS, w = p->WIDTH, Cz0 = p->VERTICAL_STIFFNESS,
                 Fz0 = p->FNOMIN;
    const double NCz = Cz0 * (1 + p->PFZ1 * dpi); /* (5) */
    const double Rl_approx = R0 - (Fz / NCz);
    if (Rl_approx - (p->RIM_RADIUS + p->BOTTOM_OFFST) < 0)
        Fz = (R0 - p->RIM_RADIUS - p->BOTTOM_OFFST) * NCz;
    if (p->model == MFT_MODEL_MF52) {
        double Q_A1 = p->Q_A1, Q_A2 = p->Q_A2;
        if (Q_A1 == 0 && Q_A2 == 0) {
            /* MFeval's fit of TNO's defaults against R0 Cz0 / Fz0 */
            const double y = log10(R0 * (Cz0 / Fz0));
            Q_A1 = -0.0388 * y * y * y + 0.2509 * y * y + -0.6283 * y + 0.6279;
            Q_A2 = 1.693 * Q_A1 * Q_A1;
        }
        *a = R0 * (Q_A2 * (Fz / Fz0) + Q_A1 * sqrt(Fz / Fz0));
        *b = w / 2;
    } else {
        const double f = Fz / (NCz * R0);
        *a = R0 * (p->Q_RA2 * f + p->Q_RA1 * sqrt(f)); /* (9) */
        *b = w * (p->Q_RB2 * f + p->Q_RB1 * cbrt(f));  /* (10) */
    }
}

/* ---- the time-domain hosts' vertical force (transient.h) ------------------------------------ */

static double vertical_total(const mft_params *p, double rho, double rho_dot, double omega,
                             double gamma, double fxv, double fyv, int ratios, double P,
                             double *dFz_drho)
{
    if (dFz_drho)
        *dFz_drho = 0.0;
    if (!(rho > 0.0))
        return 0.0;
    double Romega;
    mft_effective_radius(p, 0.0, omega, P, &Romega, NULL);
    vz_ctx z;
    vz_init(&z, p, omega, pressure_increment(p, P), gamma, Romega);
    if (!(z.q_fz1 > 0.0))
        z.q_fz1 = 0.0; /* imaginary for a Q_FZ2 too large (mft_check_params reports it) */
    double k, rho_z;
    double Fz = vz_spring(&z, rho, fxv, fyv, ratios, &rho_z, &k);
    /* Bottoming: the rim (plus BOTTOM_OFFST) reaches the road; a linear spring takes over. */
    if (p->BOTTOM_STIFF > 0.0 && p->RIM_RADIUS > 0.0) {
        double pen = p->RIM_RADIUS + p->BOTTOM_OFFST - (Romega - rho);
        if (pen > 0.0) {
            Fz += p->BOTTOM_STIFF * pen;
            k += p->BOTTOM_STIFF;
        }
    }
    Fz += p->VERTICAL_DAMPING * rho_dot;
    if (!(Fz > 0.0))
        return 0.0; /* the tyre pushes, never pulls (also catches a NaN from bad parameters) */
    if (dFz_drho)
        *dFz_drho = k;
    return Fz;
}

double mft_vertical_force(const mft_params *p, double rho, double rho_dot, double omega,
                          double gamma, double Fx, double Fy, double P, double *dFz_drho)
{
    return vertical_total(p, rho, rho_dot, omega, gamma, Fx, Fy, 0, P, dFz_drho);
}

double mft_vertical_force_ratio(const mft_params *p, double rho, double rho_dot, double omega,
                                double gamma, double rx, double ry, double P, double *dFz_drho)
{
    return vertical_total(p, rho, rho_dot, omega, gamma, rx, ry, 1, P, dFz_drho);
}
