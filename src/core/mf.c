/* mf.c: placeholder until the evaluator lands. */
#include <string.h>

#include "mftyre/mftyre.h"
#include "core_internal.h"

mft_status mft_eval(const mft_params *p, const mft_input *in, mft_mode mode, mft_output *out,
                    mft_error *err)
{
    (void)p;
    (void)in;
    (void)mode;
    memset(out, 0, sizeof *out);
    mft_set_error(err, MFT_ERR_MODEL, "", 0, "not implemented");
    return MFT_ERR_MODEL;
}
