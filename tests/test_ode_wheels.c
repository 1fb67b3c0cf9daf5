/* test_ode_wheels.c: mft_ode_wheels_step (src/ode/wheels.c) gives what stepping the wheels one
 * by one gives. Two identical worlds of four wheels at different combined-slip operating points
 * run 200 steps of dWorldStep: one steps its wheels with mft_ode_wheels_step, the other with
 * mft_ode_wheel_step in order; every wheel's outputs and body states must be equal to the bit
 * (the same operations in the same order). Also: errors of one wheel leave the others stepped. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <ode/ode.h>

#include "check.h"
#include "mftyre/mftyre.h"
#include "mftyre/ode.h"
#include "fixtures.h"

#define NW 4
#define STEPS 200
#define DT 1e-3

typedef struct rig {
    dWorldID world;
    dSpaceID space;
    dBodyID body[NW];
    mft_ode_wheel *wheel[NW];
} rig;

static int rig_make(rig *r, const mft_params *tyre)
{
    r->world = dWorldCreate();
    r->space = dSimpleSpaceCreate(0);
    dWorldSetGravity(r->world, 0, 0, -FIXTURE_RIG_GRAVITY);
    dCreatePlane(r->space, 0, 0, 1, 0);
    const double R = tyre->UNLOADED_RADIUS;
    int ok = 1;
    for (int k = 0; k < NW; ++k) {
        r->body[k] = dBodyCreate(r->world);
        dMass m;
        dMassSetCylinderTotal(&m, 10.0, 2, R, 0.2);
        dBodySetMass(r->body[k], &m);
        const double gamma = 0.02 * k - 0.03, slip = 0.02 * k - 0.03, V = 8.0 + 4.0 * k;
        dMatrix3 Rm;
        dRFromAxisAndAngle(Rm, 1, 0, 0, gamma);
        dBodySetRotation(r->body[k], Rm);
        dBodySetPosition(r->body[k], 3.0 * k, 0.0, (R - 0.02) * cos(gamma));
        dBodySetLinearVel(r->body[k], V, V * slip, 0.0);
        dBodySetAngularVel(r->body[k], 0.0, V * (1.0 + slip) / (0.97 * R), 0.0);
        mft_ode_wheel_def def = mft_ode_wheel_def_default();
        def.body = r->body[k];
        def.params = tyre;
        def.ground_space = r->space;
        r->wheel[k] = mft_ode_wheel_create(&def, NULL);
        ok &= r->wheel[k] != NULL;
    }
    return ok;
}

static void rig_free(rig *r)
{
    for (int k = 0; k < NW; ++k)
        mft_ode_wheel_destroy(r->wheel[k]);
    dSpaceDestroy(r->space);
    dWorldDestroy(r->world);
}

static void same_as_one_by_one(void)
{
    mft_params tyre;
    fixture_load_tyre(FIXTURE_TYRE_MF61, &tyre);
    rig a, b;
    CHECK(rig_make(&a, &tyre));
    CHECK(rig_make(&b, &tyre));
    int differ = 0;
    double Fz_max = 0, Fy_max = 0;
    for (int s = 0; s < STEPS; ++s) {
        mft_status st[NW];
        CHECK_INT(mft_ode_wheels_step(a.wheel, NW, DT, st, NULL), MFT_OK);
        for (int k = 0; k < NW; ++k)
            CHECK_INT(mft_ode_wheel_step(b.wheel[k], DT, NULL), st[k]);
        dWorldStep(a.world, DT);
        dWorldStep(b.world, DT);
        for (int k = 0; k < NW; ++k) {
            const mft_ode_wheel_state *x = mft_ode_wheel_get_state(a.wheel[k]);
            const mft_ode_wheel_state *y = mft_ode_wheel_get_state(b.wheel[k]);
            for (int j = 0; j < MFT_OUTPUT_COUNT; ++j) /* field by field: the struct pads */
                differ += mft_output_get(&x->out, j) != mft_output_get(&y->out, j);
            differ += x->out.limits != y->out.limits || x->in_contact != y->in_contact;
            if (x->out.Fz > Fz_max)
                Fz_max = x->out.Fz;
            if (fabs(x->out.Fy) > Fy_max)
                Fy_max = fabs(x->out.Fy);
            differ += memcmp(dBodyGetPosition(a.body[k]), dBodyGetPosition(b.body[k]),
                             3 * sizeof(dReal)) != 0;
            differ += memcmp(dBodyGetLinearVel(a.body[k]), dBodyGetLinearVel(b.body[k]),
                             3 * sizeof(dReal)) != 0;
        }
    }
    CHECK_INT(differ, 0);
    /* the wheels did work: loaded, with side force */
    CHECK(Fz_max > 100);
    CHECK(Fy_max > 10);
    rig_free(&a);
    rig_free(&b);
}

static void errors(void)
{
    mft_params tyre;
    fixture_load_tyre(FIXTURE_TYRE_MF61, &tyre);
    rig a;
    CHECK(rig_make(&a, &tyre));
    CHECK_INT(mft_ode_wheels_step(NULL, 2, DT, NULL, NULL), MFT_ERR_ARGUMENT);
    CHECK_INT(mft_ode_wheels_step(NULL, 0, DT, NULL, NULL), MFT_OK);
    mft_ode_wheel *w[NW] = {a.wheel[0], NULL, a.wheel[2], a.wheel[3]};
    mft_status st[NW];
    mft_error err;
    memset(&err, 0, sizeof err);
    CHECK_INT(mft_ode_wheels_step(w, NW, DT, st, &err), MFT_ERR_ARGUMENT);
    CHECK_INT(st[0], MFT_OK);
    CHECK_INT(st[1], MFT_ERR_ARGUMENT);
    CHECK_INT(st[3], MFT_OK);
    CHECK_INT(err.code, MFT_ERR_ARGUMENT);
    rig_free(&a);
}

int main(int argc, char **argv)
{
    CHECK_ARGS(argc, argv);
    dInitODE2(0);
    RUN(same_as_one_by_one);
    RUN(errors);
    dCloseODE();
    return check_report("test_ode_wheels");
}
