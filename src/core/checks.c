/* checks.c: coefficient checks. Reports the coefficients of a parameter set that make the
 * Magic Formula physically implausible or unstable over the file's own operating ranges, the
 * restrictions Pacejka (2012) marks on the factors of section 4.3.2 and MFeval's
 * coefficientCheck tests: Cx > 0, Dx > 0, Ex <= 1, Cy > 0, Dy > 0, Ey <= 1, Bt > 0, Ct > 0,
 * Et <= 1 and the combined-slip Bxa > 0, Exa <= 1, Gxa > 0, Byk > 0, Eyk <= 1, Gyk > 0; plus
 * the structural values that make the evaluator divide by zero or take a square root of a
 * negative number. docs/checks.md lists every check with its equation and range.
 *
 * The factors are computed with the evaluator's equations (mf.c, MFeval's Solver.m), not
 * with coefficientCheck's own copies where those differ (its Bt and its pressure reference);
 * docs/checks.md says where and why.
 *
 * Each check walks a grid over the ranges it depends on (FZMIN..FZMAX, KPUMIN..KPUMAX,
 * ALPMIN..ALPMAX, CAMMIN..CAMMAX, PRESMIN..PRESMAX), keeps the worst value and reports it once,
 * with its place. No allocation: the grid is a few small arrays on the stack.
 *
 * Severity (mft_check_severity; all rules live in severity_of and the check table below):
 * structure, non-finite values, an unsupported model and the factors that must be positive
 * (Cx, Dx, Cy, Dy, Bt, Ct) are errors; the curvature factors (Ex, Ey, Et, Exa, Eyk) are
 * warnings, since the evaluator clips them to 1; the combined-slip Bxa, Gxa, Byk, Gyk are
 * warnings when every failing grid point lies in the outer tenth of one of its ranges (an edge
 * or corner), else errors. Any grid finding that disappears when the bounds the file did not give
 * are replaced by the nominal point (Fz0', NOMPRES, no slip, no camber) is a warning whatever its
 * kind, and its reason ends with "[defaults: KEY, ...]" naming those bounds.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "mftyre/mftyre.h"
#include "core_internal.h"
#include "mf_factors.h"

/* Points per range axis. MFeval's coefficientCheck uses linspace(min, max, 11); 21 points
 * contain those 11 (every second one) and halve the step, so whatever MFeval flags is
 * flagged here too. The 4-D combined-slip grids are 21^4 = 194481 points: a few ms. */
#define GRID_N 21

/* The edge band of a range, for the combined-slip weightings: the outer tenth on each side,
 * one step of MFeval's 11-point grid (2 steps of ours). A weighting that turns negative only
 * there (a sliver of Fy reversal at |kappa| > 1.35 of 1.5, say) is a warning. */
#define MFEVAL_GRID_STEPS 10
#define EDGE_STEPS ((GRID_N - 1) / MFEVAL_GRID_STEPS)

/* How a failed grid check is judged (severity_of). */
typedef enum rule {
    RULE_ERROR,     /* a factor that must be positive: the model is wrong there */
    RULE_CURVATURE, /* E > 1: the evaluator clips it to 1 in limit-check modes (as MFeval) */
    RULE_WEIGHTING  /* combined slip: a warning when it fails only in the edge band */
} rule;

/* The factor checks that walk a grid, in report order, with their rule. */
typedef enum check_id {
    CK_DX,
    CK_EX,
    CK_DY,
    CK_EY,
    CK_BT,
    CK_ET,
    CK_BXA,
    CK_EXA,
    CK_GXA,
    CK_BYK,
    CK_EYK,
    CK_GYK,
    CK_COUNT
} check_id;

static const rule check_rule[CK_COUNT] = {
    [CK_DX] = RULE_ERROR,      [CK_EX] = RULE_CURVATURE,  [CK_DY] = RULE_ERROR,
    [CK_EY] = RULE_CURVATURE,  [CK_BT] = RULE_ERROR,      [CK_ET] = RULE_CURVATURE,
    [CK_BXA] = RULE_WEIGHTING, [CK_EXA] = RULE_CURVATURE, [CK_GXA] = RULE_WEIGHTING,
    [CK_BYK] = RULE_WEIGHTING, [CK_EYK] = RULE_CURVATURE, [CK_GYK] = RULE_WEIGHTING,
};

/* The severity of a failed grid check. edge_only: every failing point lies in the edge band
 * (EDGE_STEPS) of one of the ranges it depends on; defaults_only: it passes once the bounds the
 * file left at MFeval's defaults are replaced by the nominal point. (Everything that is not a grid
 * check is an error.) */
static mft_check_severity severity_of(rule k, int edge_only, int defaults_only)
{
    if (defaults_only || k == RULE_CURVATURE || (k == RULE_WEIGHTING && edge_only))
        return MFT_CHECK_WARNING;
    return MFT_CHECK_ERROR;
}

/* The axes a factor can depend on. */
enum { AX_FZ, AX_KAPPA, AX_ALPHA, AX_GAMMA, AX_P, AX_COUNT };

typedef struct axis {
    const char *name;              /* quantity, as printed */
    const char *unit;              /* with its leading blank, "" when dimensionless */
    int lo_id, hi_id;              /* the range keys */
    double v[GRID_N];              /* grid values */
    double trusted_lo, trusted_hi; /* the range with defaulted bounds replaced by nominal */
} axis;

typedef struct grid {
    const mft_params *p;
    axis ax[AX_COUNT];
    double dfz[GRID_N]; /* (4.E2a) at each Fz of the grid */
    double dpi[GRID_N]; /* (4.E2b) at each P of the grid */
    int mf52;           /* no pressure terms to print */
} grid;

/* The worst value of one factor and where it is (grid index per axis, -1 = not involved). */
typedef struct worst {
    const grid *g;
    double v;
    int at[AX_COUNT];
    int sign; /* sign of alpha_y for Ey (+1/-1), 0 = none */
    int seen;
    int edge_only; /* every failing point so far lies in the edge band of a range */
} worst;

typedef struct report {
    mft_check_issue *issues;
    int max;
    int count;
    int probe;             /* 1: only record which grid checks fail, add nothing */
    int failed[CK_COUNT];  /* the grid check failed (in this pass) */
    int index[CK_COUNT];   /* its issue number in the full pass, -1 = none */
    worst where[CK_COUNT]; /* its worst point in the full pass */
} report;

static void add_issue(report *r, mft_check_severity sev, int param, const char *key,
                      const char *fmt, ...) MFT_PRINTF(5, 6);

static void add_issue(report *r, mft_check_severity sev, int param, const char *key,
                      const char *fmt, ...)
{
    if (r->probe)
        return;
    if (r->issues && r->count < r->max) {
        mft_check_issue *is = &r->issues[r->count];
        is->severity = sev;
        is->param = param;
        snprintf(is->key, sizeof is->key, "%s", key);
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(is->reason, sizeof is->reason, fmt, ap);
        va_end(ap);
    }
    ++r->count;
}

static const char *key_name(int id)
{
    const mft_param_info *info = mft_param_info_get(id);
    return info ? info->name : "?";
}

/* Error on one key of the table, named by its id (structure and the one-number factors). */
#define ADD_KEY(r, id, ...) add_issue((r), MFT_CHECK_ERROR, (id), key_name(id), __VA_ARGS__)

/* --- the factors: the evaluator's own equations (mf_factors.h) at the nominal scalings ---- */

static double mux_of(const mft_params *p, double dfz, double dpi, double gamma)
{
    return mf_mux(p, dfz, dpi, gamma, p->LMUX);
}

static double Ex_of(const mft_params *p, double dfz, double kappa)
{
    return mf_Ex(p, dfz, kappa + mf_SHx(p, dfz)); /* kappa_x (4.E10) */
}

static double muy_of(const mft_params *p, double dfz, double dpi, double gamma)
{
    return mf_muy(p, dfz, dpi, gamma, p->LMUY);
}

static double Ey_of(const mft_params *p, double dfz, double gamma, double sign_alphay)
{
    return mf_Ey(p, dfz, gamma, sign_alphay);
}

static double Bt_of(const mft_params *p, double dfz, double gamma)
{
    return mf_Bt(p, dfz, gamma, p->LMUY);
}

static double Et_of(const mft_params *p, double dfz, double gamma, double alpha)
{
    const double alphat = alpha + mf_SHt(p, dfz, gamma); /* (4.E34) */
    return mf_Et(p, dfz, gamma, Bt_of(p, dfz, gamma) * p->QCZ1 * alphat);
}

static double weighting(double B, double C, double E, double x)
{
    return mf_weighting(B, C, E, x);
}

static double Bxa_of(const mft_params *p, double kappa, double gamma)
{
    return mf_Bxa(p, kappa, gamma);
}

static double Exa_of(const mft_params *p, double dfz)
{
    return mf_Exa(p, dfz);
}

static double Byk_of(const mft_params *p, double alpha, double gamma)
{
    return mf_Byk(p, alpha, gamma);
}

static double Eyk_of(const mft_params *p, double dfz)
{
    return mf_Eyk(p, dfz);
}

/* --- worst value over the grid ----------------------------------------------------------- */

static void worst_init(worst *w, const grid *g)
{
    memset(w, 0, sizeof *w);
    w->g = g;
    w->edge_only = 1;
    for (int a = 0; a < AX_COUNT; ++a)
        w->at[a] = -1;
}

/* The point lies in the edge band of one of its (non-degenerate) ranges: within EDGE_STEPS
 * grid steps of a bound. */
static int on_edge(const grid *g, const int at[AX_COUNT])
{
    for (int a = 0; a < AX_COUNT; ++a) {
        const axis *ax = &g->ax[a];
        if (at[a] >= 0 && ax->v[0] != ax->v[GRID_N - 1] &&
            (at[a] <= EDGE_STEPS || at[a] >= GRID_N - 1 - EDGE_STEPS))
            return 1;
    }
    return 0;
}

/* lower: the check is "> 0", keep the minimum; else it is "<= 1", keep the maximum. A NaN is
 * the worst of all (the evaluator would produce it), the first one found is kept. */
static int fails_value(double v, int lower)
{
    return lower ? !(v > 0) : !(v <= 1);
}

static void consider(worst *w, int lower, double v, int iFz, int ik, int ia, int ig, int iP,
                     int sign)
{
    if (w->edge_only && fails_value(v, lower)) {
        const int at[AX_COUNT] = {iFz, ik, ia, ig, iP};
        if (!on_edge(w->g, at))
            w->edge_only = 0;
    }
    int take;
    if (!w->seen)
        take = 1;
    else if (isnan(w->v))
        take = 0;
    else if (isnan(v))
        take = 1;
    else
        take = lower ? v < w->v : v > w->v;
    if (!take)
        return;
    w->v = v;
    w->at[AX_FZ] = iFz;
    w->at[AX_KAPPA] = ik;
    w->at[AX_ALPHA] = ia;
    w->at[AX_GAMMA] = ig;
    w->at[AX_P] = iP;
    w->sign = sign;
    w->seen = 1;
}

static int fails(const worst *w, int lower)
{
    return fails_value(w->v, lower);
}

/* Writes " at Fz = 8000 N, kappa = 0.4" for the axes w depends on into place. */
static void describe_place(const grid *g, const worst *w, char *place, size_t psize)
{
    size_t n = 0;
    place[0] = '\0';
    const char *sep = " at ";
    for (int a = 0; a < AX_COUNT && n < psize; ++a) {
        if (w->at[a] < 0 || (a == AX_P && g->mf52))
            continue;
        n += (size_t)snprintf(place + n, psize - n, "%s%s = %.6g%s", sep, g->ax[a].name,
                              g->ax[a].v[w->at[a]], g->ax[a].unit);
        sep = ", ";
    }
    if (w->sign && n < psize)
        snprintf(place + n, psize - n, "%salpha_y %s 0", sep, w->sign > 0 ? ">" : "<");
}

/* For a finding that only the defaulted bounds produce: " [defaults: FZMAX, PRESMAX]", the
 * defaulted bounds beyond which its worst point lies (all defaulted bounds of the axes it
 * depends on when the worst point itself is inside the trusted ranges). */
static void describe_defaults(const grid *g, const worst *w, char *note, size_t nsize)
{
    size_t n = 0;
    note[0] = '\0';
    const char *dsep = " [defaults: ";
    for (int pass = 0; pass < 2 && n == 0; ++pass)
        for (int a = 0; a < AX_COUNT && n < nsize; ++a) {
            const axis *ax = &g->ax[a];
            if (w->at[a] < 0 || (a == AX_P && g->mf52))
                continue;
            const double v = ax->v[w->at[a]];
            for (int side = 0; side < 2 && n < nsize; ++side) {
                const int id = side ? ax->hi_id : ax->lo_id;
                const int beyond = side ? v > ax->trusted_hi : v < ax->trusted_lo;
                if (g->p->given[id] || (pass == 0 && !beyond))
                    continue;
                n += (size_t)snprintf(note + n, nsize - n, "%s%s", dsep, key_name(id));
                dsep = ", ";
            }
        }
    if (n > 0 && n < nsize)
        snprintf(note + n, nsize - n, "]");
}

/* Reports w when it fails: "<what> = <value> > 1 at <place> <eq>: <why>". param/key name the
 * coefficient blamed (-1 and the quantity for a combination). In a probe pass it only records
 * that the check failed. */
static void judge(report *r, const grid *g, check_id id, const worst *w, int lower, int param,
                  const char *key, const char *what, const char *eq, const char *why)
{
    if (!w->seen || !fails(w, lower))
        return;
    r->failed[id] = 1;
    if (r->probe)
        return;
    char place[112];
    describe_place(g, w, place, sizeof place);
    r->index[id] = r->count;
    r->where[id] = *w;
    add_issue(r, severity_of(check_rule[id], w->edge_only, 0), param, key, "%s = %.6g %s%s %s%s%s",
              what, w->v, lower ? "<= 0" : "> 1", place, eq, why ? ": " : "", why ? why : "");
}

/* The coefficient to blame when the value at the nominal point (dfz = 0, dpi = 0, gamma = 0,
 * no slip) already fails: the base coefficient when it has the wrong sign, else the scale
 * factor when it has, else -1 (a combination; the quantity is named instead). */
static int blame_positive(double base, int base_id, double scale, int scale_id)
{
    if (base * scale > 0)
        return -1;
    if (!(base > 0))
        return base_id;
    if (!(scale > 0))
        return scale_id;
    return -1;
}

static void judge_blamed(report *r, const grid *g, check_id id, const worst *w, int blame,
                         const char *quantity, const char *what, const char *eq, const char *why)
{
    judge(r, g, id, w, 1, blame, blame >= 0 ? key_name(blame) : quantity, what, eq, why);
}

/* --- the checks --------------------------------------------------------------------------- */

static void check_longitudinal(report *r, const grid *g)
{
    const mft_params *p = g->p;
    worst w;

    /* Cx > 0 (4.E11): one number. */
    const double Cx = p->PCX1 * p->LCX;
    if (!(Cx > 0)) {
        int blame = !(p->PCX1 > 0) ? MFT_P_PCX1 : MFT_P_LCX;
        ADD_KEY(r, blame, "Cx = PCX1*LCX = %.6g <= 0 (4.E11): the shape factor must be > 0", Cx);
    }

    /* Dx > 0 (4.E12): Dx = mux Fz, so mux > 0 over load, camber and pressure. */
    worst_init(&w, g);
    for (int i = 0; i < GRID_N; ++i)
        for (int k = 0; k < GRID_N; ++k)
            for (int m = 0; m < GRID_N; ++m)
                consider(&w, 1, mux_of(p, g->dfz[i], g->dpi[m], g->ax[AX_GAMMA].v[k]), i, -1, -1, k,
                         m, 0);
    judge_blamed(r, g, CK_DX, &w, blame_positive(p->PDX1, MFT_P_PDX1, p->LMUX, MFT_P_LMUX), "Dx",
                 "mux = Dx/Fz", "(4.E12, 4.E13)", "friction must be > 0");

    /* Ex <= 1 (4.E14) over load and slip (the sign of kappa_x selects PEX4). */
    worst_init(&w, g);
    for (int i = 0; i < GRID_N; ++i)
        for (int j = 0; j < GRID_N; ++j)
            consider(&w, 0, Ex_of(p, g->dfz[i], g->ax[AX_KAPPA].v[j]), i, j, -1, -1, -1, 0);
    judge(r, g, CK_EX, &w, 0, -1, "Ex", "Ex", "(4.E14)", "clipped to 1");
}

static void check_lateral(report *r, const grid *g)
{
    const mft_params *p = g->p;
    worst w;

    /* Cy > 0 (4.E21). */
    const double Cy = p->PCY1 * p->LCY;
    if (!(Cy > 0)) {
        int blame = !(p->PCY1 > 0) ? MFT_P_PCY1 : MFT_P_LCY;
        ADD_KEY(r, blame, "Cy = PCY1*LCY = %.6g <= 0 (4.E21): the shape factor must be > 0", Cy);
    }

    /* Dy > 0 (4.E22): muy > 0. MFeval only reports a negative muy as |muy|. */
    worst_init(&w, g);
    for (int i = 0; i < GRID_N; ++i)
        for (int k = 0; k < GRID_N; ++k)
            for (int m = 0; m < GRID_N; ++m)
                consider(&w, 1, muy_of(p, g->dfz[i], g->dpi[m], g->ax[AX_GAMMA].v[k]), i, -1, -1, k,
                         m, 0);
    judge_blamed(r, g, CK_DY, &w, blame_positive(p->PDY1, MFT_P_PDY1, p->LMUY, MFT_P_LMUY), "Dy",
                 "muy = Dy/Fz", "(4.E22, 4.E23)", "friction must be > 0");

    /* Ey <= 1 (4.E24) over load and camber, for both signs of alpha_y. */
    static const int signs[2] = {-1, 1};
    worst_init(&w, g);
    for (int i = 0; i < GRID_N; ++i)
        for (int k = 0; k < GRID_N; ++k)
            for (int s = 0; s < 2; ++s)
                consider(&w, 0, Ey_of(p, g->dfz[i], g->ax[AX_GAMMA].v[k], signs[s]), i, -1, -1, k,
                         -1, signs[s]);
    judge(r, g, CK_EY, &w, 0, -1, "Ey", "Ey", "(4.E24)", "clipped to 1");
}

static void check_aligning(report *r, const grid *g)
{
    const mft_params *p = g->p;
    worst w;

    /* Bt > 0 (4.E40) over load and camber. */
    worst_init(&w, g);
    for (int i = 0; i < GRID_N; ++i)
        for (int k = 0; k < GRID_N; ++k)
            consider(&w, 1, Bt_of(p, g->dfz[i], g->ax[AX_GAMMA].v[k]), i, -1, -1, k, -1, 0);
    int blame = -1;
    if (!(p->QBZ1 * p->LKY / p->LMUY > 0))
        blame = !(p->QBZ1 > 0) ? MFT_P_QBZ1 : !(p->LKY > 0) ? MFT_P_LKY : MFT_P_LMUY;
    judge_blamed(r, g, CK_BT, &w, blame, "Bt", "Bt", "(4.E40, A58)", "the trail slope must be > 0");

    /* Ct > 0 (4.E41). */
    if (!(p->QCZ1 > 0))
        ADD_KEY(r, MFT_P_QCZ1, "Ct = QCZ1 = %.6g <= 0 (4.E41): the trail shape factor must be > 0",
                p->QCZ1);

    /* Et <= 1 (4.E44) over load, camber and slip angle. */
    worst_init(&w, g);
    for (int i = 0; i < GRID_N; ++i)
        for (int k = 0; k < GRID_N; ++k)
            for (int a = 0; a < GRID_N; ++a)
                consider(&w, 0, Et_of(p, g->dfz[i], g->ax[AX_GAMMA].v[k], g->ax[AX_ALPHA].v[a]), i,
                         -1, a, k, -1, 0);
    judge(r, g, CK_ET, &w, 0, -1, "Et", "Et", "(4.E44)", "clipped to 1");
}

static void check_combined_x(report *r, const grid *g)
{
    const mft_params *p = g->p;
    worst w;

    /* Bxa > 0 (4.E54) over slip and camber. */
    worst_init(&w, g);
    for (int j = 0; j < GRID_N; ++j)
        for (int k = 0; k < GRID_N; ++k)
            consider(&w, 1, Bxa_of(p, g->ax[AX_KAPPA].v[j], g->ax[AX_GAMMA].v[k]), -1, j, -1, k, -1,
                     0);
    judge_blamed(r, g, CK_BXA, &w, blame_positive(p->RBX1, MFT_P_RBX1, p->LXAL, MFT_P_LXAL), "Bxa",
                 "Bxa", "(4.E54)", NULL);

    /* Exa <= 1 (4.E56) over load. */
    worst_init(&w, g);
    for (int i = 0; i < GRID_N; ++i)
        consider(&w, 0, Exa_of(p, g->dfz[i]), i, -1, -1, -1, -1, 0);
    judge(r, g, CK_EXA, &w, 0, -1, "Exa", "Exa", "(4.E56)", "clipped to 1");

    /* Gxa > 0 (4.E51) over load, slip, camber and slip angle: Fx must not reverse. Exa is
     * clipped to 1 as the evaluator does in its default (limit-checking) modes. */
    const double Cxa = p->RCX1, SHxa = p->RHX1; /* (4.E55), (4.E57) */
    worst_init(&w, g);
    for (int i = 0; i < GRID_N; ++i) {
        const double Exa = fmin(Exa_of(p, g->dfz[i]), 1);
        for (int j = 0; j < GRID_N; ++j)
            for (int k = 0; k < GRID_N; ++k) {
                const double Bxa = Bxa_of(p, g->ax[AX_KAPPA].v[j], g->ax[AX_GAMMA].v[k]);
                const double Gxa0 = weighting(Bxa, Cxa, Exa, SHxa); /* (4.E52) */
                for (int a = 0; a < GRID_N; ++a) {
                    const double alphas = g->ax[AX_ALPHA].v[a] + SHxa; /* (4.E53) */
                    consider(&w, 1, weighting(Bxa, Cxa, Exa, alphas) / Gxa0, i, j, a, k, -1, 0);
                }
            }
    }
    judge(r, g, CK_GXA, &w, 1, -1, "Gxa", "Gxa", "(4.E51)", "Fx reverses sign");
}

static void check_combined_y(report *r, const grid *g)
{
    const mft_params *p = g->p;
    worst w;

    /* Byk > 0 (4.E62) over slip angle and camber. */
    worst_init(&w, g);
    for (int a = 0; a < GRID_N; ++a)
        for (int k = 0; k < GRID_N; ++k)
            consider(&w, 1, Byk_of(p, g->ax[AX_ALPHA].v[a], g->ax[AX_GAMMA].v[k]), -1, -1, a, k, -1,
                     0);
    judge_blamed(r, g, CK_BYK, &w, blame_positive(p->RBY1, MFT_P_RBY1, p->LYKA, MFT_P_LYKA), "Byk",
                 "Byk", "(4.E62)", NULL);

    /* Eyk <= 1 (4.E64) over load. */
    worst_init(&w, g);
    for (int i = 0; i < GRID_N; ++i)
        consider(&w, 0, Eyk_of(p, g->dfz[i]), i, -1, -1, -1, -1, 0);
    judge(r, g, CK_EYK, &w, 0, -1, "Eyk", "Eyk", "(4.E64)", "clipped to 1");

    /* Gyk > 0 (4.E59) over load, slip, camber and slip angle: Fy must not reverse. */
    const double Cyk = p->RCY1; /* (4.E63) */
    worst_init(&w, g);
    for (int i = 0; i < GRID_N; ++i) {
        const double Eyk = fmin(Eyk_of(p, g->dfz[i]), 1);
        const double SHyk = p->RHY1 + p->RHY2 * g->dfz[i]; /* (4.E65) */
        for (int a = 0; a < GRID_N; ++a)
            for (int k = 0; k < GRID_N; ++k) {
                const double Byk = Byk_of(p, g->ax[AX_ALPHA].v[a], g->ax[AX_GAMMA].v[k]);
                const double Gyk0 = weighting(Byk, Cyk, Eyk, SHyk); /* (4.E60) */
                for (int j = 0; j < GRID_N; ++j) {
                    const double kappas = g->ax[AX_KAPPA].v[j] + SHyk; /* (4.E61) */
                    consider(&w, 1, weighting(Byk, Cyk, Eyk, kappas) / Gyk0, i, j, a, k, -1, 0);
                }
            }
    }
    judge(r, g, CK_GYK, &w, 1, -1, "Gyk", "Gyk", "(4.E59)", "Fy reverses sign");
}

/* --- structure ------------------------------------------------------------------------------ */

static void check_positive(report *r, const mft_params *p, int id, const char *why)
{
    double v = *mft_param_cptr(p, id);
    if (!(v > 0))
        ADD_KEY(r, id, "%s = %.6g <= 0: %s", key_name(id), v, why);
}

static void check_range(report *r, const mft_params *p, int lo_id, int hi_id)
{
    double lo = *mft_param_cptr(p, lo_id), hi = *mft_param_cptr(p, hi_id);
    if (lo > hi)
        ADD_KEY(r, lo_id,
                "%s = %.6g > %s = %.6g: the valid range is empty (the checks use the "
                "interval between them)",
                key_name(lo_id), lo, key_name(hi_id), hi);
}

/* One axis over lo..hi. nominal: the operating point that stands in for a bound the file did
 * not give (clamped into lo..hi); trusted: sample the trusted range instead of the full one. */
static void fill_axis(axis *ax, const mft_params *p, const char *name, const char *unit, int lo_id,
                      int hi_id, double lo, double hi, double nominal, int trusted)
{
    ax->name = name;
    ax->unit = unit;
    ax->lo_id = lo_id;
    ax->hi_id = hi_id;
    const double nom = fmin(fmax(nominal, lo), hi);
    ax->trusted_lo = p->given[lo_id] ? lo : nom;
    ax->trusted_hi = p->given[hi_id] ? hi : nom;
    if (trusted) {
        lo = ax->trusted_lo;
        hi = ax->trusted_hi;
    }
    for (int i = 0; i < GRID_N; ++i)
        ax->v[i] = lo + (hi - lo) * i / (GRID_N - 1); /* MATLAB linspace */
    ax->v[GRID_N - 1] = hi;
}

/* The grid over the file's ranges, or (trusted) over them with every bound the file did not
 * give replaced by the nominal point: Fz0', NOMPRES, no slip, no camber. Negative loads are
 * taken as 0 by the evaluator. */
static void fill_grid(grid *g, const mft_params *p, int mf52, double Fz0_prime, int trusted)
{
    g->p = p;
    g->mf52 = mf52;
    fill_axis(&g->ax[AX_FZ], p, "Fz", " N", MFT_P_FZMIN, MFT_P_FZMAX, fmax(p->FZMIN, 0),
              fmax(p->FZMAX, 0), Fz0_prime, trusted);
    fill_axis(&g->ax[AX_KAPPA], p, "kappa", "", MFT_P_KPUMIN, MFT_P_KPUMAX, p->KPUMIN, p->KPUMAX, 0,
              trusted);
    fill_axis(&g->ax[AX_ALPHA], p, "alpha", " rad", MFT_P_ALPMIN, MFT_P_ALPMAX, p->ALPMIN,
              p->ALPMAX, 0, trusted);
    fill_axis(&g->ax[AX_GAMMA], p, "gamma", " rad", MFT_P_CAMMIN, MFT_P_CAMMAX, p->CAMMIN,
              p->CAMMAX, 0, trusted);
    fill_axis(&g->ax[AX_P], p, "P", " Pa", MFT_P_PRESMIN, MFT_P_PRESMAX, p->PRESMIN, p->PRESMAX,
              p->NOMPRES, trusted);
    for (int i = 0; i < GRID_N; ++i) {
        g->dfz[i] = (g->ax[AX_FZ].v[i] - Fz0_prime) / Fz0_prime;  /* (4.E2a) */
        g->dpi[i] = (g->ax[AX_P].v[i] - p->NOMPRES) / p->NOMPRES; /* (4.E2b) */
    }
}

static void run_factor_checks(report *r, const grid *g)
{
    const mft_params *p = g->p;
    check_longitudinal(r, g);
    check_lateral(r, g);
    check_aligning(r, g);
    /* Files fitted without combined-slip data leave these coefficients zero; MFeval then skips
     * the combined checks, and so do we. */
    if (p->RBX1 != 0 || p->RBX3 != 0)
        check_combined_x(r, g);
    if (p->RBY1 != 0 || p->RBY3 != 0 || p->RBY4 != 0)
        check_combined_y(r, g);
}

/* Demotes to a warning each grid finding of the full pass that the trusted ranges do not
 * reproduce, and appends the defaulted bounds to its reason. */
static void mark_defaults_only(report *r, const grid *full, const grid *trusted)
{
    int any = 0;
    for (int id = 0; id < CK_COUNT; ++id)
        any |= r->failed[id];
    int same = 1;
    for (int a = 0; a < AX_COUNT; ++a)
        same &= full->ax[a].v[0] == trusted->ax[a].v[0] &&
                full->ax[a].v[GRID_N - 1] == trusted->ax[a].v[GRID_N - 1];
    if (!any || same)
        return;
    int failed_full[CK_COUNT];
    memcpy(failed_full, r->failed, sizeof failed_full);
    memset(r->failed, 0, sizeof r->failed);
    r->probe = 1;
    run_factor_checks(r, trusted);
    r->probe = 0;
    for (int id = 0; id < CK_COUNT; ++id) {
        const int i = r->index[id];
        if (!failed_full[id] || r->failed[id] || i < 0 || !r->issues || i >= r->max)
            continue;
        mft_check_issue *is = &r->issues[i];
        is->severity = severity_of(check_rule[id], r->where[id].edge_only, 1);
        char note[80];
        describe_defaults(full, &r->where[id], note, sizeof note);
        const size_t len = strlen(is->reason);
        snprintf(is->reason + len, sizeof is->reason - len, "%s", note);
    }
}

int mft_check_params(const mft_params *p, mft_check_issue *issues, int max)
{
    report rep;
    memset(&rep, 0, sizeof rep);
    rep.issues = issues;
    rep.max = max > 0 ? max : 0;
    for (int id = 0; id < CK_COUNT; ++id)
        rep.index[id] = -1;
    report *r = &rep;
    if (!p)
        return 0;
    /* The model: as finalized, else from FITTYP; the MF 6.1 equations when there is none. */
    mft_model model = p->model;
    if (model == MFT_MODEL_NONE) {
        const double f = p->FITTYP;
        model = f == 61               ? MFT_MODEL_MF61
                : f == 62             ? MFT_MODEL_MF62
                : (f == 6 || f == 21) ? MFT_MODEL_MF52
                                      : MFT_MODEL_NONE;
        if (model == MFT_MODEL_NONE) {
            ADD_KEY(r, MFT_P_FITTYP,
                    "FITTYP = %.6g is not a model mftyre evaluates (61, 62, 6 or 21); checked "
                    "with the MF 6.1 equations",
                    f);
            model = MFT_MODEL_MF61;
        }
    }

    /* Non-finite values of keys the model reads: nothing else can be judged. */
    int nonfinite = 0;
    for (int id = 0; id < MFT_PARAM_COUNT; ++id) {
        if (!mft_param_used(model, 1, id))
            continue;
        double v = *mft_param_cptr(p, id);
        if (!isfinite(v)) {
            ADD_KEY(r, id, "%s = %g is not a finite number", key_name(id), v);
            nonfinite = 1;
        }
    }
    if (nonfinite)
        return r->count;

    /* Structural values: the evaluator divides by these or needs them positive. */
    check_positive(r, p, MFT_P_FNOMIN, "Fz0 divides every load-dependent term (4.E2a)");
    check_positive(r, p, MFT_P_LFZO, "Fz0' = LFZO*FNOMIN divides every load-dependent term (4.E1)");
    check_positive(r, p, MFT_P_UNLOADED_RADIUS, "the free radius R0 must be > 0");
    check_positive(r, p, MFT_P_WIDTH, "the contact patch width is 0 or negative");
    check_positive(r, p, MFT_P_VERTICAL_STIFFNESS,
                   "the vertical stiffness Cz0 must be > 0 (deflection, loaded and effective "
                   "radius)");
    if (p->FNOMIN > 0 && p->VERTICAL_STIFFNESS > 0 && p->UNLOADED_RADIUS > 0) {
        /* Q_FZ1 = sqrt((Cz0 R0 / Fz0)^2 - 4 Q_FZ2), Besselink et al. (2010) eq. (4). (With
         * Cz0 or R0 not positive it is already reported above.) */
        const double disc =
            mf_sq(p->VERTICAL_STIFFNESS * p->UNLOADED_RADIUS / p->FNOMIN) - 4 * p->Q_FZ2;
        if (disc < 0)
            ADD_KEY(r, MFT_P_Q_FZ2,
                    "(Cz0*R0/Fz0)^2 - 4*Q_FZ2 = %.6g < 0: Q_FZ1 = sqrt of it is imaginary "
                    "(Q_FZ2 = %.6g too large for VERTICAL_STIFFNESS = %.6g)",
                    disc, p->Q_FZ2, p->VERTICAL_STIFFNESS);
    }
    check_positive(r, p, MFT_P_NOMPRES, "pi0 divides every pressure-dependent term (4.E2b)");
    check_positive(r, p, MFT_P_INFLPRES, "the pressure used when none is given must be > 0");
    check_positive(r, p, MFT_P_LONGVL, "the reference speed V0 divides speed terms");
    check_positive(r, p, MFT_P_VXLOW, "the low-speed blend divides by VXLOW (NaN at standstill)");
    check_range(r, p, MFT_P_FZMIN, MFT_P_FZMAX);
    if (!(p->FZMAX > 0))
        ADD_KEY(r, MFT_P_FZMAX, "FZMAX = %.6g <= 0: no positive load is valid", p->FZMAX);
    check_range(r, p, MFT_P_KPUMIN, MFT_P_KPUMAX);
    check_range(r, p, MFT_P_ALPMIN, MFT_P_ALPMAX);
    check_range(r, p, MFT_P_CAMMIN, MFT_P_CAMMAX);
    check_range(r, p, MFT_P_PRESMIN, MFT_P_PRESMAX);

    /* Without a positive Fz0' and pi0 the load and pressure terms are not numbers. */
    const double Fz0_prime = p->LFZO * p->FNOMIN; /* (4.E1) */
    if (!(Fz0_prime > 0) || !(p->NOMPRES > 0))
        return r->count;

    /* The factors over the file's ranges; then, for what fails there, over the trusted ranges
     * (the severity of a finding only MFeval's default bounds produce is a warning). */
    const int mf52 = model == MFT_MODEL_MF52;
    grid full, trusted;
    fill_grid(&full, p, mf52, Fz0_prime, 0);
    run_factor_checks(r, &full);
    fill_grid(&trusted, p, mf52, Fz0_prime, 1);
    mark_defaults_only(r, &full, &trusted);
    return r->count;
}
