/* vertical.h: the MF vertical model in one place (private to the core): free and effective
 * rolling radius, Fz from the deflection, the deflection (loaded radius) from Fz, and the
 * contact patch. mf.c (the steady-state evaluator) and transient.c / the ODE wheel (through the
 * public mft_vertical_force*, mft_effective_radius of transient.h) use these functions; no
 * other file assembles the vertical force. Equations: Pacejka 2012 appendix 3 (A3.x),
 * Besselink, Schmeitz, Pacejka 2010 (paper eqs. 1-10), the MF 6.2 equation manual. */
#ifndef MFTYRE_VERTICAL_H
#define MFTYRE_VERTICAL_H

#include "mftyre/mftyre.h"

/* Deflection reported at zero load (MFeval: avoids 0/0 in Cz = Fz / rho). */
#define MF_RHO_AT_ZERO_LOAD 1e-6

/// Effective rolling radius Re, free radius R_omega and the spin omega as mft_eval uses them:
/// with omega given (omega_given) Re follows from it (MFeval adds MATLAB's eps to it); else
/// MFeval's fixed point omega = (1 + kappa) Vx / Re from Re = 0.965 R0 (paper eqs. 1, 5, 7).
void mf_effective_radius(const mft_params *p, double Vcx, double Fz, double kappa, double dpi,
                         int omega_given, double omega_in, double *Re, double *Romega,
                         double *omega);

/// What the deflection solve needs of an operating point.
typedef struct mf_vertical_point {
    double Fz;        /* load the MF 6.2 loaded radius is solved for, N (>= 0) */
    double Fz_low;    /* MF 5.2 / 6.1: load of the closed-form deflection (as MFeval's Fz) */
    double Fz_report; /* MF 6.2: load reported in Cz = Fz / rho and tested for zero */
    double omega;     /* spin, rad/s */
    double dpi;       /* pressure increment (P - NOMPRES) / NOMPRES */
    double gamma;     /* inclination angle, rad (MF 6.2 camber terms) */
    double Fx, Fy;    /* forces of the stiffness corrections, N */
    double Romega;    /* free radius, m */
} mf_vertical_point;

/// Deflection rho, loaded radius Rl and vertical stiffness Cz = Fz / rho for the model of p:
/// MF 5.2 / 6.1 (A3.3) solved in closed form, MF 6.2 the equation manual's Fz(Rl) solved for
/// Rl. *flags gets MFT_LIM_RL_UNCONVERGED when the MF 6.2 solve finds no root.
void mf_loaded_radius(const mft_params *p, const mf_vertical_point *v, double *rho, double *Rl,
                      double *Cz, unsigned *flags);

/// Contact patch half length a and half width b at load Fz (paper (9), (10); MF 5.2 from its
/// equation manual), with MFeval's cap at the load that bottoms the tyre on the rim.
void mf_contact_patch(const mft_params *p, double Fz, double dpi, double *a, double *b);

#endif
