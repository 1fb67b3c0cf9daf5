/* mft_bind.c: helpers of the Octave/MATLAB and Python bindings (mft_bind.h). Only the public
 * API is used, so the same file builds into the MEX gateway against any copy of the core. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mft_bind.h"

size_t mft_bind_sizeof(int which)
{
    switch (which) {
    case MFT_BIND_PARAMS:
        return sizeof(mft_params);
    case MFT_BIND_INPUT:
        return sizeof(mft_input);
    case MFT_BIND_OUTPUT:
        return sizeof(mft_output);
    case MFT_BIND_MODE:
        return sizeof(mft_mode);
    case MFT_BIND_ERROR:
        return sizeof(mft_error);
    case MFT_BIND_CHECK_ISSUE:
        return sizeof(mft_check_issue);
    case MFT_BIND_TRANSIENT:
        return sizeof(mft_transient);
    case MFT_BIND_TRANSIENT_INPUT:
        return sizeof(mft_transient_input);
    default:
        return 0;
    }
}

void mft_bind_state_pack(const mft_transient *s, double *v)
{
    v[0] = s->kappa;
    v[1] = s->tan_alpha;
    v[2] = s->sigmax;
    v[3] = s->sigmay;
    v[4] = s->ratio_x;
    v[5] = s->ratio_y;
    v[6] = s->fed_kappa;
    v[7] = s->fed_tan_alpha;
    v[8] = s->direction;
    v[9] = s->damping;
}

void mft_bind_state_unpack(mft_transient *s, const double *v)
{
    s->kappa = v[0];
    s->tan_alpha = v[1];
    s->sigmax = v[2];
    s->sigmay = v[3];
    s->ratio_x = v[4];
    s->ratio_y = v[5];
    s->fed_kappa = v[6];
    s->fed_tan_alpha = v[7];
    s->direction = v[8];
    s->damping = v[9];
}

/* No core setter is public (mft_set_error is internal): fill the caller's struct here. */
static void set_error(mft_error *err, mft_status code, size_t sample, const char *what)
{
    if (!err)
        return;
    err->code = code;
    err->line = (int)sample;
    snprintf(err->file, sizeof err->file, "%s", "cpi sample");
    snprintf(err->message, sizeof err->message, "%s", what);
}

mft_status mft_bind_cpi(const mft_params *p, mft_mode mode, mft_transient *s, size_t n,
                        const double *t, const double *u, ptrdiff_t row_stride,
                        ptrdiff_t col_stride, mft_output *out, mft_error *err)
{
    for (size_t k = 0; k < n; ++k) {
        double in[MFT_CPI_COLUMNS];
        for (int j = 0; j < MFT_CPI_COLUMNS; ++j) {
            in[j] = u[(ptrdiff_t)k * row_stride + j * col_stride];
            if (!isfinite(in[j])) {
                set_error(err, MFT_ERR_INPUT, k + 1, "input is not a finite number");
                return MFT_ERR_INPUT;
            }
        }
        double dt = k == 0 ? 0.0 : t[k] - t[k - 1];
        if (!isfinite(t[k]) || !(dt >= 0.0)) {
            set_error(err, MFT_ERR_INPUT, k + 1, "time is not finite or goes backwards");
            return MFT_ERR_INPUT;
        }
        double Fz = in[MFT_CPI_FZ], Vx = in[MFT_CPI_VX], omega = in[MFT_CPI_OMEGA];
        double P = in[MFT_CPI_P];
        mft_output *o = &out[k];
        if (!(Fz > 0.0)) {
            /* Not in contact: no force, and the deflections relax at once (as the ODE wheel). */
            mft_transient_reset(s);
            memset(o, 0, sizeof *o);
            continue;
        }
        double Re = 0.0;
        mft_effective_radius(p, Fz, omega, P, NULL, &Re);
        mft_transient_input ti;
        memset(&ti, 0, sizeof ti);
        ti.dt = dt;
        ti.Vx = Vx;
        ti.Vsx = Vx - omega * Re; /* Pacejka 2012 (2.3) */
        ti.Vsy = in[MFT_CPI_VY];
        ti.omega = omega;
        ti.Fz = Fz;
        ti.gamma = in[MFT_CPI_GAMMA];
        ti.psidot = in[MFT_CPI_PSIDOT];
        ti.P = P;
        mft_input ein;
        mft_status st = mft_transient_step(s, p, mode, &ti, &ein, err);
        if (st == MFT_OK)
            st = mft_eval(p, &ein, mode, o, err);
        if (st != MFT_OK) {
            if (err)
                err->line = (int)(k + 1);
            return st;
        }
        if (s->dynamics != MFT_DYN_STEADY) {
            /* The transient dynamics evaluate at |Vx| >= VXLOW (transient.h): MFeval's fade of
             * My and of the residual torque to 0 at standstill (book (9.126)) is applied here,
             * and My opposes the actual direction of travel. */
            double wl = mft_low_speed_weight(p, Vx);
            o->My *= wl;
            if ((Vx < 0.0) != (ein.Vx < 0.0))
                o->My = -o->My;
            o->Mz -= (1.0 - wl) * o->Mzr;
            o->Mzr *= wl;
            o->Vx = Vx;
        }
    }
    return MFT_OK;
}
