/* wheels.c: several wheels stepped in one call (mft_ode_wheels_step, include/mftyre/ode.h).
 *
 * Today each wheel runs its own mft_ode_wheel_step in array order, so the results are those of
 * stepping the wheels one by one by construction. The vector evaluator (src/core/mf_simd*.c)
 * could take the four tyre evaluations of a vehicle in one call once wheel.c splits its update
 * into the part before mft_eval (ground, kinematics, transient: the mft_input) and the part
 * after it (wrench); docs/simd.md, "Several wheels". */
#include <stddef.h>

#include "mftyre/ode.h"

mft_status mft_ode_wheels_step(mft_ode_wheel *const *wheels, int n, double dt, mft_status *status,
                               mft_error *err)
{
    if (n > 0 && !wheels)
        return MFT_ERR_ARGUMENT;
    mft_status first = MFT_OK;
    for (int i = 0; i < n; ++i) {
        /* only the first failure's description is kept in err */
        const mft_status s = mft_ode_wheel_step(wheels[i], dt, first == MFT_OK ? err : NULL);
        if (status)
            status[i] = s;
        if (s != MFT_OK && first == MFT_OK)
            first = s;
    }
    return first;
}
