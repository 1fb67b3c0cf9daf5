/* test_ode_noalloc.c: the per-step wheel update (ground ray, kinematics, transient, vertical
 * model, evaluation, apply) allocates nothing in mftyre's code, on a plane and on a callback
 * ground, in all three dynamics. (ODE's own allocations inside libode are not counted.) */
#include <ode/ode.h>
#include <stdio.h>
#include <string.h>

#include "alloc_count.h"
#include "check.h"
#include "mftyre/mftyre.h"
#include "mftyre/ode.h"
#include "fixtures.h"

static bool flat_ground(void *user, double x, double y, double *z, double normal[3],
                        double *mu_scale)
{
    (void)user;
    (void)x;
    (void)y;
    *z = 0;
    normal[0] = normal[1] = 0;
    normal[2] = 1;
    *mu_scale = 1;
    return true;
}

static mft_params tyre;
static long steps;

/* 300 wheel steps in each dynamics over a plane (ground = 0) or the callback (1). */
static void steps_on(int ground)
{
    mft_error err;
    for (int dyn = MFT_DYN_STEADY; dyn <= MFT_DYN_NONLINEAR; ++dyn) {
        dWorldID world = dWorldCreate();
        dSpaceID space = dSimpleSpaceCreate(0);
        dWorldSetGravity(world, 0, 0, -FIXTURE_RIG_GRAVITY);
        dCreatePlane(space, 0, 0, 1, 0);
        dBodyID body = dBodyCreate(world);
        dMass m;
        dMassSetCylinderTotal(&m, 20.0, 2, 0.3, 0.2);
        dBodySetMass(body, &m);
        dBodySetPosition(body, 0, 0, 0.30);
        dBodySetLinearVel(body, 15, 0, 0);
        dBodySetAngularVel(body, 0, 15 / 0.3 * 1.02, 0);
        mft_ode_wheel_def def =
            fixture_wheel_def(body, &tyre, ground ? 0 : space, (mft_dynamics)dyn);
        if (ground)
            def.ground_fn = flat_ground;
        mft_ode_wheel *w = fixture_wheel_create(&def);
        if (!w) {
            dSpaceDestroy(space);
            dWorldDestroy(world);
            continue;
        }
        alloc_count = 0;
        for (int i = 0; i < 300; ++i, ++steps) {
            mft_ode_wheel_step(w, 1e-3, &err);
            long ours = alloc_count;
            dWorldStep(world, 1e-3);
            alloc_count = ours; /* dWorldStep is ODE's business */
        }
        CHECK_INT(alloc_count, 0);
        mft_ode_wheel_destroy(w);
        dSpaceDestroy(space);
        dWorldDestroy(world);
    }
}

static void plane_ground(void)
{
    steps_on(0);
}

static void callback_ground(void)
{
    steps_on(1);
}

int main(int argc, char **argv)
{
    CHECK_ARGS(argc, argv);
    dInitODE2(0);
    if (!fixture_load_tyre(FIXTURE_TYRE_MF61, &tyre)) {
        dCloseODE();
        return check_report("test_ode_noalloc");
    }
    RUN(plane_ground);
    RUN(callback_ground);
    printf("test_ode_noalloc: %ld wheel steps without a heap allocation in mftyre\n", steps);
    dCloseODE();
    return check_report("test_ode_noalloc");
}
