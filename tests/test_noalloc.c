/* test_noalloc.c: the hot paths allocate nothing: mft_eval in every mode (with iKya), the batch
 * call, the transient step and the coefficient checks. The reader may allocate; it must not
 * leak (ASan's leak check covers that). */
#include <stdio.h>

#include "alloc_count.h"
#include "check.h"
#include "mftyre/mftyre.h"
#include "mftyre/transient.h"

int main(void)
{
    const char *names[] = {"MagicFormula61_Paramerters.tir", "MagicFormula62_Paramerters.tir",
                           "MagicFormula52_Paramerters.tir"};
    const int codes[] = {111, 121, 211, 221, 112, 122};
    long loads = 0;
    for (int f = 0; f < 3; ++f) {
        char path[512];
        snprintf(path, sizeof path, "%s/tyres/%s", MFT_SOURCE_DIR, names[f]);
        mft_params p;
        mft_error err;
        long before = alloc_count;
        if (mft_tir_load(path, NULL, &p, &err) != MFT_OK) {
            CHECK_MSG(0, "cannot load %s", path);
            continue;
        }
        loads += alloc_count - before;

        alloc_count = 0;
        for (int m = 0; m < 6; ++m) {
            mft_mode mode;
            mft_mode_decode(codes[m], &mode, NULL);
            mode.want_iKya = 1;
            mode.side = MFT_SIDE_LEFT;
            for (int i = 0; i < 200; ++i) {
                mft_input in = {500.0 + 40 * i,    -0.5 + 0.005 * i, -0.3 + 0.003 * i,
                                0.001 * (i % 50),  0.01 * (i % 7),   -2 + 0.2 * i,
                                i % 3 ? 0 : 2.4e5, i % 5 ? 0 : 60};
                mft_output out;
                mft_eval(&p, &in, mode, &out, &err);
            }
        }
        mft_input batch[64];
        mft_output outs[64];
        for (int i = 0; i < 64; ++i)
            batch[i] = (mft_input){3000, 0.01 * i, -0.01 * i, 0, 0, 20, 0, 0};
        mft_eval_batch(&p, batch, 64, mft_mode_default(), outs, NULL);
        CHECK_INT(alloc_count, 0);

        alloc_count = 0;
        for (int dyn = MFT_DYN_STEADY; dyn <= MFT_DYN_NONLINEAR; ++dyn) {
            mft_transient s;
            mft_transient_init(&s, (mft_dynamics)dyn);
            for (int i = 0; i < 500; ++i) {
                mft_transient_input ti = {0};
                ti.dt = 1e-3;
                ti.Vx = 20 - 0.04 * i;
                ti.Vsx = 0.2;
                ti.Vsy = -0.5;
                ti.omega = ti.Vx / 0.3;
                ti.Fz = 4000;
                mft_input in;
                mft_output out;
                mft_transient_step(&s, &p, mft_mode_default(), &ti, &in, &err);
                mft_eval(&p, &in, mft_mode_default(), &out, &err);
            }
        }
        CHECK_INT(alloc_count, 0);

        alloc_count = 0;
        mft_check_issue issues[8];
        mft_check_params(&p, issues, 8);
        CHECK_INT(alloc_count, 0);
    }
    printf("test_noalloc: the reader made %ld allocations for 3 files; the hot paths none\n",
           loads);
    return check_report("test_noalloc");
}
