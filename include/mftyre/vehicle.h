/* vehicle.h: a four-wheeled vehicle with Magic Formula tyres, its quasi-static steady-state
 * cornering solver, drivers, standard handling manoeuvres and their metrics.
 *
 * Three parts, usable separately:
 *   1. Vehicle parameters (no ODE): the vehicle property file (vehicle.def, same reader as .tir),
 *      the static analysis (corner loads, roll stiffnesses, ...) and the steady-state solver.
 *   2. The ODE vehicle: bodies and joints in the caller's world, one mft_ode_wheel per corner.
 *   3. Drivers, manoeuvres and metrics: plain data with _default() constructors; metrics are
 *      computed from recorded signals (no ODE).
 *
 * Axes and signs (ISO 8855 / ISO-W): vehicle x forward, y left, z up; yaw rate > 0 turning left;
 * steering angle > 0 steers left; lateral acceleration > 0 to the left; roll angle > 0 = body
 * rotated about +x (right side down, as in a left turn); sideslip beta = atan(vy/vx) > 0 when the
 * velocity points left of the heading. Corners: MFT_FL, MFT_FR, MFT_RL, MFT_RR.
 * SI units everywhere (m, s, rad, N, kg); the CSV/JSON writers of mft-sim convert nothing either.
 *
 * Ownership: every struct is plain data owned by the caller, except mft_vehicle (opaque: it owns
 * its ODE bodies and joints, not the world or the ground). No global state.
 */
#ifndef MFTYRE_VEHICLE_H
#define MFTYRE_VEHICLE_H

#include "mftyre/mftyre.h"
#include "mftyre/transient.h"

#ifdef __cplusplus
extern "C" {
#endif

/* =============================================================================================
 * 1. Vehicle parameters (src/vehicle/vehicle_file.c, vehicle_params.c)
 * =========================================================================================== */

enum { MFT_FL = 0, MFT_FR = 1, MFT_RL = 2, MFT_RR = 3, MFT_CORNERS = 4 };
/// Axle of a corner (0 front, 1 rear) and side (+1 left, -1 right).
#define MFT_CORNER_AXLE(c) ((c) >> 1)
#define MFT_CORNER_SIDE(c) (((c)&1) ? -1 : 1)

/// Index of every numeric vehicle key: MFT_V_SPRUNG_MASS, ...
typedef enum mft_vehicle_param_id {
#define MFT_VEH(section, name, def, unit, min, max, doc) MFT_V_##name,
#include "mftyre/vehicle.def"
#undef MFT_VEH
    MFT_VEHICLE_PARAM_COUNT
} mft_vehicle_param_id;

/// Index of every text vehicle key: MFT_VS_TYRE_F, ...
typedef enum mft_vehicle_str_id {
#define MFT_VEH_STR(section, name, def, doc) MFT_VS_##name,
#include "mftyre/vehicle.def"
#undef MFT_VEH_STR
    MFT_VEHICLE_STR_COUNT
} mft_vehicle_str_id;

#define MFT_VEH_STR_MAX 512

/// A vehicle: one field per key of vehicle.def (SI units), plus where it was read from.
typedef struct mft_vehicle_params {
#define MFT_VEH(section, name, def, unit, min, max, doc) double name;
#include "mftyre/vehicle.def"
#undef MFT_VEH
#define MFT_VEH_STR(section, name, def, doc) char name[MFT_VEH_STR_MAX];
#include "mftyre/vehicle.def"
#undef MFT_VEH_STR
    unsigned char given[MFT_VEHICLE_PARAM_COUNT];
    unsigned char given_str[MFT_VEHICLE_STR_COUNT];
    char dir[MFT_VEH_STR_MAX]; /* directory of the vehicle file ("" = current): tyre paths are
                                  relative to it */
} mft_vehicle_params;

/// Static description of one vehicle key.
typedef struct mft_vehicle_param_info {
    const char *section, *name;
    double def;
    const char *unit;
    double min, max;
    const char *doc;
} mft_vehicle_param_info;

/// The defaults of vehicle.def (the passenger car), nothing given, dir = "".
MFT_API void mft_vehicle_params_default(mft_vehicle_params *vp);
MFT_API const mft_vehicle_param_info *mft_vehicle_param_info_get(int id);
/// Id of a numeric key (case-insensitive), or -1.
MFT_API int mft_vehicle_param_find(const char *name);
/// Id of a text key (case-insensitive), or -1.
MFT_API int mft_vehicle_str_find(const char *name);
MFT_API double *mft_vehicle_param_ptr(mft_vehicle_params *vp, int id);
MFT_API const double *mft_vehicle_param_cptr(const mft_vehicle_params *vp, int id);

/// Reads a vehicle file (format of a .tir; [UNITS] honoured) into vp and checks it
/// (mft_vehicle_check). Unknown keys and sections, out-of-range values and inconsistent sets
/// are errors at their file:line. opts may be NULL (warnings dropped). err may be NULL.
MFT_API mft_status mft_vehicle_load(const char *path, const mft_tir_options *opts,
                                    mft_vehicle_params *vp, mft_error *err);
/// Same from memory; name is used in messages and its directory becomes vp->dir.
MFT_API mft_status mft_vehicle_parse(const char *text, size_t len, const char *name,
                                     const mft_tir_options *opts, mft_vehicle_params *vp,
                                     mft_error *err);
/// One override "SECTION.KEY=VALUE" or "KEY=VALUE" (value in SI units, or a text for text keys),
/// as mft-sim --set gives it; checked like a file value. err may be NULL.
MFT_API mft_status mft_vehicle_set(mft_vehicle_params *vp, const char *assignment, mft_error *err);
/// Ranges of vehicle.def and the relations between keys (CG_TO_FRONT < WHEELBASE, WHEEL_MASS <
/// UNSPRUNG_MASS, WIDTH >= track, ...). err may be NULL.
MFT_API mft_status mft_vehicle_check(const mft_vehicle_params *vp, mft_error *err);
/// Loads TYRE_F and TYRE_R (relative to vp->dir) into tyres[0] (front) and tyres[1] (rear).
MFT_API mft_status mft_vehicle_load_tyres(const mft_vehicle_params *vp, const mft_tir_options *opts,
                                          mft_params tyres[2], mft_error *err);
/// Writes vp as a vehicle file in SI units (every key); parse(write(vp)) == vp.
MFT_API mft_status mft_vehicle_write(const char *path, const mft_vehicle_params *vp,
                                     mft_error *err);

/* ---------------------------------------------------------------------------------------------
 * Static analysis (src/vehicle/static.c): everything a steady-state analysis needs, derived from
 * the parameters and the tyres at static ride. Written as the `vehicle` block of metrics.json.
 * X-macro: field, JSON name, unit, doc. Per-axle fields end in _f / _r, per-corner in _fl ...
 * ------------------------------------------------------------------------------------------- */
#define MFT_VEHICLE_STATIC_LIST(X)                                                                 \
    X(mass, "mass", "kg", "total mass (sprung + 4 unsprung)")                                      \
    X(sprung_mass, "sprung_mass", "kg", "sprung mass")                                             \
    X(unsprung_mass_f, "unsprung_mass_f", "kg", "unsprung mass per front corner")                  \
    X(unsprung_mass_r, "unsprung_mass_r", "kg", "unsprung mass per rear corner")                   \
    X(wheelbase, "wheelbase", "m", "wheelbase")                                                    \
    X(a, "a", "m", "front axle to the total mass centre")                                          \
    X(b, "b", "m", "total mass centre to the rear axle")                                           \
    X(track_f, "track_f", "m", "front track")                                                      \
    X(track_r, "track_r", "m", "rear track")                                                       \
    X(cg_height, "cg_height", "m", "total mass centre above the ground")                           \
    X(sprung_cg_height, "sprung_cg_height", "m", "sprung mass centre above the ground")            \
    X(izz, "izz", "kg.m2", "yaw inertia of the whole vehicle about its mass centre")               \
    X(fz_fl, "fz_fl", "N", "static load front left")                                               \
    X(fz_fr, "fz_fr", "N", "static load front right")                                              \
    X(fz_rl, "fz_rl", "N", "static load rear left")                                                \
    X(fz_rr, "fz_rr", "N", "static load rear right")                                               \
    X(wheel_centre_height_f, "wheel_centre_height_f", "m", "front wheel centre at static ride")    \
    X(wheel_centre_height_r, "wheel_centre_height_r", "m", "rear wheel centre at static ride")     \
    X(tyre_rate_f, "tyre_rate_f", "N/m", "front tyre vertical stiffness at static load")           \
    X(tyre_rate_r, "tyre_rate_r", "N/m", "rear tyre vertical stiffness at static load")            \
    X(ride_rate_f, "ride_rate_f", "N/m", "front ride rate: spring in series with tyre")            \
    X(ride_rate_r, "ride_rate_r", "N/m", "rear ride rate")                                         \
    X(roll_stiffness_susp_f, "roll_stiffness_susp_f", "N.m/rad",                                   \
      "front roll stiffness of springs and bar (body relative to wheels)")                         \
    X(roll_stiffness_susp_r, "roll_stiffness_susp_r", "N.m/rad", "rear, springs and bar")          \
    X(roll_stiffness_f, "roll_stiffness_f", "N.m/rad",                                             \
      "front roll stiffness including the tyres in series (body relative to the ground)")          \
    X(roll_stiffness_r, "roll_stiffness_r", "N.m/rad", "rear, including the tyres")                \
    X(roll_stiffness_share_f, "roll_stiffness_share_f", "-", "front share of the roll stiffness")  \
    X(roll_centre_height_f, "roll_centre_height_f", "m", "front kinematic roll-centre height")     \
    X(roll_centre_height_r, "roll_centre_height_r", "m", "rear kinematic roll-centre height")      \
    X(roll_arm, "roll_arm", "m", "sprung mass centre above the roll axis")                         \
    X(roll_gradient, "roll_gradient", "rad/(m/s2)", "linear roll angle per lateral acceleration")  \
    X(cornering_stiffness_f, "cornering_stiffness_f", "N/rad",                                     \
      "front axle cornering stiffness (2 Kya at the static load, camber, pressure)")               \
    X(cornering_stiffness_r, "cornering_stiffness_r", "N/rad", "rear axle cornering stiffness")    \
    X(trail_f, "trail_f", "m", "front pneumatic trail at zero slip (-dMz/dFy)")                    \
    X(trail_r, "trail_r", "m", "rear pneumatic trail at zero slip")                                \
    X(understeer_gradient, "understeer_gradient", "rad/(m/s2)",                                    \
      "linear bicycle-model understeer gradient, side forces only (no Mz)")                        \
    X(understeer_gradient_mz, "understeer_gradient_mz", "rad/(m/s2)",                              \
      "linear bicycle-model understeer gradient with the aligning moments (pneumatic trail)")      \
    X(characteristic_speed, "characteristic_speed", "m/s",                                         \
      "sqrt(L/K) for understeer, 0 for neutral or oversteer (critical speed then)")                \
    X(steering_ratio, "steering_ratio", "-", "steering-wheel over mean road-wheel angle")          \
    X(width, "width", "m", "overall width")

typedef struct mft_vehicle_static {
#define MFT_VEHICLE_STATIC_FIELD_(field, json, unit, doc) double field;
    MFT_VEHICLE_STATIC_LIST(MFT_VEHICLE_STATIC_FIELD_)
#undef MFT_VEHICLE_STATIC_FIELD_
} mft_vehicle_static;

/// Computes the static analysis (tyres[0] front, tyres[1] rear, finalized). err may be NULL.
MFT_API mft_status mft_vehicle_static_compute(const mft_vehicle_params *vp,
                                              const mft_params tyres[2], mft_vehicle_static *out,
                                              mft_error *err);

/* ---------------------------------------------------------------------------------------------
 * Quasi-static steady-state cornering (src/vehicle/steady.c): force and yaw-moment balance of
 * the vehicle on a circle of radius R at speed V, with the same tyres (mft_eval, mode 111), the
 * same load transfer (roll stiffness, roll centres, unsprung masses, aero), roll camber, toe,
 * Ackermann and open-differential drive slip as the ODE vehicle.
 * ------------------------------------------------------------------------------------------- */

typedef struct mft_steady_wheel {
    double delta; /* road-wheel steer angle (with toe and Ackermann), rad */
    double Fz, kappa, alpha, gamma; /* ISO-W, as given to mft_eval (alpha, gamma as mounted) */
    double Fx, Fy, Mz;              /* tyre forces in the wheel's ISO-W frame */
    double omega;                   /* spin speed, rad/s */
} mft_steady_wheel;

typedef struct mft_steady_point {
    double R;           /* path radius of the mass centre, m (> 0) */
    double V;           /* speed of the mass centre, m/s */
    int turn;           /* +1 left, -1 right */
    double ay;          /* lateral acceleration V^2/R, signed with the turn, m/s2 */
    double yaw_rate;    /* V/R signed, rad/s */
    double steer;       /* steering-wheel angle, rad */
    double delta_mean;  /* mean front road-wheel angle (steer / STEERING_RATIO), rad */
    double beta;        /* body sideslip at the mass centre, rad */
    double roll;        /* body roll angle, rad */
    double drive_torque;/* total drive torque at the wheels, N.m */
    mft_steady_wheel wheel[MFT_CORNERS];
    int iterations;
    double residual;    /* largest scaled residual at the solution */
} mft_steady_point;

/// Solves the steady state at radius R, speed V, turn +1/-1. guess may be NULL (linear start) or a
/// neighbouring solution. MFT_ERR_VALUE when no equilibrium exists (beyond the grip limit):
/// out then holds the last iterate. err may be NULL.
MFT_API mft_status mft_steady_solve(const mft_vehicle_params *vp, const mft_params tyres[2],
                                    double R, double V, int turn, const mft_steady_point *guess,
                                    mft_steady_point *out, mft_error *err);

/// Steady-state sweep on radius R from speed V0 in steps of ay (m/s2) until no equilibrium; fills
/// at most max points and returns how many (the largest ay with an equilibrium is the last).
MFT_API int mft_steady_sweep(const mft_vehicle_params *vp, const mft_params tyres[2], double R,
                             int turn, double ay_step, mft_steady_point *points, int max,
                             mft_error *err);

/* =============================================================================================
 * The vehicle's inputs and state (plain data, no ODE: recorders and metrics use them)
 * =========================================================================================== */

/// Driver inputs. Each is followed within the step (steering rate limited by STEER_RATE_MAX).
typedef struct mft_vehicle_controls {
    double steer;     /* steering-wheel angle, rad (> 0 left) */
    double throttle;  /* 0..1: share of the drive torque/power limit */
    double brake;     /* 0..1: share of BRAKE_TORQUE_MAX */
    double park;      /* 0..1: share of PARK_BRAKE_TORQUE on the rear wheels */
} mft_vehicle_controls;

/// One corner's state after a step.
typedef struct mft_vehicle_corner {
    double Fx, Fy, Fz, Mz;      /* tyre forces, ISO-W contact frame, N, N.m */
    double kappa, alpha, gamma; /* as given to mft_eval */
    double omega;               /* spin speed, rad/s */
    double delta;               /* road-wheel steer angle, rad */
    double travel;              /* suspension travel from static ride, m (> 0 bump) */
    double drive_torque;        /* applied, N.m */
    double brake_torque;        /* available (bound), N.m */
    int in_contact;
} mft_vehicle_corner;

/// The vehicle's state after a step (world axes unless said; accelerations in the intermediate
/// axis system: yaw only, horizontal, ISO 8855).
typedef struct mft_vehicle_state {
    double t;                      /* simulated time since create, s */
    double pos[3];                 /* sprung mass centre, world, m */
    double yaw, pitch, roll;       /* body Euler angles (z-y-x), rad */
    double vx, vy, vz;             /* mass-centre velocity in the intermediate axes, m/s */
    double ax, ay;                 /* acceleration in the intermediate axes, m/s2 */
    double yaw_rate;               /* rad/s */
    double speed;                  /* |horizontal velocity|, m/s */
    double beta;                   /* sideslip atan2(vy, vx), rad */
    mft_vehicle_controls controls; /* as applied (steer after the rate limit) */
    mft_vehicle_corner corner[MFT_CORNERS];
} mft_vehicle_state;

/* =============================================================================================
 * 2. The ODE vehicle (src/vehicle/vehicle.c). Needs mftyre/ode.h (include it before using it).
 * =========================================================================================== */
#ifdef MFTYRE_ODE_H

/// The vehicle in an ODE world (opaque).
typedef struct mft_vehicle mft_vehicle;

/// What to build. Start from mft_vehicle_def_default().
typedef struct mft_vehicle_def {
    const mft_vehicle_params *params; /* required; copied */
    const mft_params *tyre[2];        /* required: front, rear; copied */
    dWorldID world;                   /* required: the caller's world (gravity is the caller's) */
    /* The ground, as for mft_ode_wheel_def: one of them. */
    dGeomID ground_geom;
    dSpaceID ground_space;
    mft_ground_fn ground_fn;
    void *ground_user;
    double position[3]; /* ground point under the sprung mass centre at start, m (default 0) */
    double yaw;         /* heading at start, rad (default 0: along world +x) */
    double speed;       /* initial forward speed, m/s; wheels spin to match (default 0) */
    mft_mode mode;      /* tyre use mode (default 111) */
    mft_dynamics dynamics; /* tyre slip dynamics (default MFT_DYN_LINEAR) */
    double mu_road;        /* road friction scale (default 1) */
    int cookie_;           /* set by mft_vehicle_def_default; do not touch */
} mft_vehicle_def;

MFT_API mft_vehicle_def mft_vehicle_def_default(void);
/// Builds the chassis, four carriers and four wheels with their joints in def->world, at static
/// ride on the ground below def->position. NULL with err on failure. err may be NULL.
MFT_API mft_vehicle *mft_vehicle_create(const mft_vehicle_def *def, mft_error *err);
/// Removes the vehicle's bodies and joints from the world and frees it. NULL is allowed.
MFT_API void mft_vehicle_destroy(mft_vehicle *v);
MFT_API void mft_vehicle_set_controls(mft_vehicle *v, const mft_vehicle_controls *c);
/// Everything before dWorldStep: steering, tyres, suspension, anti-roll, drive, brakes, aero
/// forces. For a host that steps its own world. dt in [MFT_VEHICLE_DT_MIN, MFT_VEHICLE_DT_MAX].
MFT_API mft_status mft_vehicle_prestep(mft_vehicle *v, double dt, mft_error *err);
/// After the host's dWorldStep: updates the state (accelerations, time).
MFT_API void mft_vehicle_poststep(mft_vehicle *v, double dt);
/// prestep, dWorldStep(world, dt), poststep; then checks the state (MFT_ERR_INPUT with the
/// reason when it is not finite or a wheel is below the road).
MFT_API mft_status mft_vehicle_step(mft_vehicle *v, double dt, mft_error *err);
MFT_API const mft_vehicle_state *mft_vehicle_get_state(const mft_vehicle *v);
MFT_API dBodyID mft_vehicle_get_body(const mft_vehicle *v);
MFT_API mft_ode_wheel *mft_vehicle_get_wheel(const mft_vehicle *v, int corner);

#endif /* MFTYRE_ODE_H */

#define MFT_VEHICLE_DT_MIN 0.0005
#define MFT_VEHICLE_DT_MAX 0.010
#define MFT_VEHICLE_DT_DEFAULT 0.001

/* =============================================================================================
 * 3. Drivers (src/vehicle/driver.c): plain data, stepped by the manoeuvres (or by a user).
 * =========================================================================================== */

/// Speed PI controller: output u in [-1, 1], > 0 throttle, < 0 brake.
typedef struct mft_speed_pi {
    double kp;       /* 1/(m/s), default 0.5 */
    double ki;       /* 1/m, default 0.2 */
    double integral; /* state */
} mft_speed_pi;
MFT_API mft_speed_pi mft_speed_pi_default(void);
MFT_API double mft_speed_pi_update(mft_speed_pi *pi, double v_target, double v, double dt);

/// A path: a polyline of points (x, y world) or a circle. Plain data; the points are the
/// caller's (not copied).
typedef struct mft_path {
    int is_circle;
    double cx, cy, radius; /* circle centre and radius, m */
    int turn;              /* circle: +1 counter-clockwise (left turn), -1 clockwise */
    const double *xy;      /* polyline: 2*n doubles */
    int n;
} mft_path;

/// Path follower with preview (pure pursuit on the front axle): steering-wheel angle.
typedef struct mft_path_follower {
    double preview_time;  /* s, default 0.8 */
    double preview_min;   /* m, default 4 */
    double gain;          /* on the pure-pursuit road-wheel angle, default 1 */
    double ff_curvature;  /* 1: add the path's curvature feed-forward (circles), default 1 */
    int last_index;       /* state: last polyline segment */
} mft_path_follower;
MFT_API mft_path_follower mft_path_follower_default(void);
/// Steering-wheel angle (rad) for the vehicle at (x, y, yaw) with speed v, wheelbase L, ratio is.
MFT_API double mft_path_follower_steer(mft_path_follower *pf, const mft_path *path, double x,
                                       double y, double yaw, double v, double wheelbase,
                                       double steering_ratio);
/// Signed lateral distance of (x, y) from the path (> 0 left of it), m.
MFT_API double mft_path_offset(const mft_path *path, double x, double y);

/// Open-loop table: linear interpolation of v over t (held outside). Points are the caller's.
typedef struct mft_table {
    const double *t, *v;
    int n;
} mft_table;
MFT_API double mft_table_eval(const mft_table *tab, double t);

/* =============================================================================================
 * 4. Metrics from recorded signals (src/vehicle/metrics.c): no ODE, tested on synthetic signals.
 * =========================================================================================== */

/// Understeer gradient from steady points (ISO 4138, constant radius): least-squares slope of
/// steer/steering_ratio against ay over |ay| <= ay_linear (minus d(L/R)/day = 0 on a constant
/// radius), rad/(m/s2). Also the sideslip and roll gradients over the same range.
typedef struct mft_steady_gradients {
    double understeer; /* rad/(m/s2) */
    double sideslip;   /* rad/(m/s2) */
    double roll;       /* rad/(m/s2) */
    double ay_from, ay_to; /* range used, m/s2 */
    int points;            /* points used */
} mft_steady_gradients;
MFT_API mft_status mft_metric_steady_gradients(const double *ay, const double *steer,
                                               const double *beta, const double *roll, int n,
                                               double steering_ratio, double ay_linear,
                                               mft_steady_gradients *out, mft_error *err);

/// ISO 7401 step response of one signal (yaw rate or ay) to a steering step.
typedef struct mft_step_response {
    double steady;        /* steady-state value (mean over the last window) */
    double gain;          /* steady / steering-wheel angle */
    double response_time; /* from 50 % steering to 90 % of steady, s */
    double rise_time;     /* from 10 % to 90 % of steady, s */
    double peak_time;     /* from 50 % steering to the peak, s */
    double peak;          /* largest value */
    double overshoot;     /* (peak - steady)/steady, - */
} mft_step_response;
/// t, steer and signal have n samples; steady is averaged over the last `window` seconds.
MFT_API mft_status mft_metric_step_response(const double *t, const double *steer,
                                            const double *signal, int n, double window,
                                            mft_step_response *out, mft_error *err);

/// FMVSS 126 sine with dwell: yaw-rate ratios and lateral displacement.
typedef struct mft_sine_dwell_result {
    double yaw_rate_peak;  /* first yaw-rate peak after the second steering peak (signed), rad/s */
    double ratio_1s;       /* yaw rate 1.00 s after completion of steer / peak */
    double ratio_175s;     /* at 1.75 s */
    double lateral_disp;   /* lateral displacement of the CG 1.07 s after beginning of steer, m */
    int pass;              /* ratio_1s <= 0.35 and ratio_175s <= 0.20 and lateral_disp >= 1.83 */
} mft_sine_dwell_result;
/// t_start, t_end: beginning and completion of steer (s); y: lateral displacement of the CG
/// relative to its start, perpendicular to the initial heading.
MFT_API mft_status mft_metric_sine_dwell(const double *t, const double *yaw_rate,
                                         const double *y, int n, double t_start, double t_end,
                                         double amplitude_sign, mft_sine_dwell_result *out,
                                         mft_error *err);

/// ISO 3888 cones: one cone at (x, y); a cone is hit when the vehicle's footprint (a rectangle
/// length x width about the CG with the heading yaw) covers it at any sample.
typedef struct mft_cone {
    double x, y;
} mft_cone;
/// Counts the cones hit; hit[i] (may be NULL) gets 1 per cone hit.
MFT_API int mft_metric_cones_hit(const mft_cone *cones, int n_cones, const double *x,
                                 const double *y, const double *yaw, int n, double length,
                                 double width, int *hit);

#ifdef __cplusplus
}
#endif

#endif /* MFTYRE_VEHICLE_H */
