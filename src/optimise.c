#include "dva/optimise.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_qrng.h>
#include <gsl/gsl_rng.h>
#include <nlopt.h>

#include "dva/timedomain.h"
#ifdef _OPENMP
#include <omp.h>
#endif

int dva_optimise_threads(int requested)
{
#ifdef _OPENMP
    return requested > 0 ? requested : omp_get_max_threads();
#else
    (void)requested;
    return 1;
#endif
}

/* NLopt sees every scaled constraint (c = limit/achieved - 1 <= 0) shifted
 * by a margin, so that its final point, which may overshoot by its own
 * tolerance, still meets the true constraint c <= 0; a start that ends a
 * hair outside is repaired from there with the wider margin. */
#define FEAS_MARGIN 1e-9
#define REPAIR_MARGIN 1e-7
/* The best start is polished once more with this margin, kept only when it
 * stays feasible and gains: the active limits are met to ~1e-12. */
#define POLISH_MARGIN 1e-12
/* Finals whose objectives agree to this (relative) are one local optimum:
 * flat directions (a beam's length under Euler-Bernoulli stiffness, which
 * enters only the beam mode and the geometry) leave many equal designs. */
#define SAME_OPTIMUM 1e-7
/* Central-difference step in the unit-scaled variables. */
#define FD_STEP 1e-6

typedef enum {
    C_FATIGUE, C_YIELD, C_ANGLE, C_BEAM_MODE, C_BLOCK_IN, C_BLOCK_OUT,
    C_BEAM_HOST, C_MASS, C_TRANSIENT_YIELD, C_LINEARITY, C_CLEARANCE
} con_kind;

typedef struct {
    con_kind kind;
    int absorber;
} con;

/* One thread's workspace: a private problem copy and evaluator. */
typedef struct {
    const dva_problem *p0;
    dva_problem p;
    dva_eval *ev;
    dva_system *sys;
    dva_response r;
    dva_absorber_result ar[DVA_MAX_ABSORBERS];
    int n, n_con;
    con cons[DVA_MAX_CONSTRAINTS];
    double top_hz;
    /* band measure: uncontrolled |X| at each frequency offset */
    int n_band;
    double band_w[DVA_MAX_FREQ][64], band_x0[DVA_MAX_FREQ][64];
    long evals;
    dva_status failed;
    dva_ctx ctx;
    /* cache of the last point evaluated with gradients */
    double cx[DVA_MAX_VARIABLES], cf, cg[DVA_MAX_VARIABLES];
    double cc[DVA_MAX_CONSTRAINTS], ccg[DVA_MAX_CONSTRAINTS * DVA_MAX_VARIABLES];
    int cache_ok, cache_grad;
    double margin; /* FEAS_MARGIN or REPAIR_MARGIN */
    double *field[DVA_MAX_VARIABLES]; /* each variable's place in p */
    dva_timedomain *td; /* start-up peaks, only when a limit needs them */
    dva_beam_workspace *beam; /* "fe", linearity and clearance (beam.h) */
    int as_built[DVA_MAX_ABSORBERS]; /* absorber needs the beam as built */
} ws;

/* ---- constraints ----------------------------------------------------- */

static int absorber_has_beam(const dva_problem *p, int i)
{
    return p->abs[i].form == DVA_ABSORBER_BEAM;
}

/* Which constraints apply: per absorber the limits set, and geometry for
 * beam-form absorbers; then the added mass. */
static void list_constraints(ws *w)
{
    const dva_limits *L = &w->p0->opt.limits;
    w->n_con = 0;
    for (int i = 0; i < w->p0->n_abs; i++) {
        int beam = absorber_has_beam(w->p0, i);
        if (beam && L->has_fatigue_sf_min)
            w->cons[w->n_con++] = (con){C_FATIGUE, i};
        if (beam && L->has_yield_sf_min)
            w->cons[w->n_con++] = (con){C_YIELD, i};
        if (beam && L->has_transient_yield_sf_min)
            w->cons[w->n_con++] = (con){C_TRANSIENT_YIELD, i};
        if (L->has_max_angle)
            w->cons[w->n_con++] = (con){C_ANGLE, i};
        if (beam && L->has_beam_mode_ratio_min)
            w->cons[w->n_con++] = (con){C_BEAM_MODE, i};
        if (beam && L->has_linearity_error_max_pct)
            w->cons[w->n_con++] = (con){C_LINEARITY, i};
        if (beam && w->p0->abs[i].clearance > 0)
            w->cons[w->n_con++] = (con){C_CLEARANCE, i};
        w->as_built[i] = beam && (L->has_linearity_error_max_pct
                                  || w->p0->abs[i].clearance > 0
                                  || dva_absorber_is_fe(&w->p0->abs[i]));
        if (beam) {
            w->cons[w->n_con++] = (con){C_BLOCK_IN, i};
            w->cons[w->n_con++] = (con){C_BLOCK_OUT, i};
            w->cons[w->n_con++] = (con){C_BEAM_HOST, i};
        }
    }
    if (L->has_max_added_mass)
        w->cons[w->n_con++] = (con){C_MASS, -1};
}

static void constraint_name(const dva_problem *p, con c, char *buf, size_t n)
{
    const dva_limits *L = &p->opt.limits;
    const char *a = c.absorber >= 0 ? p->abs[c.absorber].name : "";
    switch (c.kind) {
    case C_FATIGUE: snprintf(buf, n, "%s fatigue_sf >= %g", a, L->fatigue_sf_min); break;
    case C_YIELD: snprintf(buf, n, "%s yield_sf >= %g", a, L->yield_sf_min); break;
    case C_ANGLE: snprintf(buf, n, "%s angle_peak_deg <= %g", a, L->max_angle * 180 / M_PI); break;
    case C_BEAM_MODE: snprintf(buf, n, "%s beam mode >= %g x top excitation", a, L->beam_mode_ratio_min); break;
    case C_BLOCK_IN: snprintf(buf, n, "%s block on beam (clamp end)", a); break;
    case C_BLOCK_OUT: snprintf(buf, n, "%s block on beam (free end)", a); break;
    case C_BEAM_HOST: snprintf(buf, n, "%s beam fits on its host", a); break;
    case C_MASS: snprintf(buf, n, "added mass <= %g kg", L->max_added_mass); break;
    case C_TRANSIENT_YIELD: snprintf(buf, n, "%s transient_yield_sf >= %g", a, L->transient_yield_sf_min); break;
    case C_LINEARITY: snprintf(buf, n, "%s linearity error <= %g %%", a, L->linearity_error_max_pct); break;
    case C_CLEARANCE: snprintf(buf, n, "%s block envelope <= %g mm", a, p->abs[c.absorber].clearance * 1e3); break;
    }
}

double dva_optimise_added_mass(const dva_problem *p)
{
    double m = p->n_abs > 0 && p->device.present ? p->device.mass : 0.0;
    for (int i = 0; i < p->n_abs; i++) {
        const dva_absorber *a = &p->abs[i];
        if (a->form == DVA_ABSORBER_PENDULUM) {
            m += a->mass;
            continue;
        }
        m += dva_absorber_tip_mass(a, p->mat) + dva_absorber_beam_mass(a, p->mat);
    }
    return m;
}

/* c <= 0 when met; limits on safety factors as limit/achieved - 1 (linear
 * in the stress, smooth where the stress vanishes). */
static double constraint_value(const ws *w, con c)
{
    const dva_limits *L = &w->p.opt.limits;
    const dva_absorber *a = c.absorber >= 0 ? &w->p.abs[c.absorber] : NULL;
    const dva_absorber_result *r = c.absorber >= 0 ? &w->ar[c.absorber] : NULL;
    switch (c.kind) {
    case C_FATIGUE: return L->fatigue_sf_min / r->fatigue_sf - 1.0;
    case C_YIELD: return L->yield_sf_min / r->yield_sf - 1.0;
    case C_ANGLE: return r->angle_peak / L->max_angle - 1.0;
    case C_BEAM_MODE:
        return L->beam_mode_ratio_min * w->top_hz / r->beam_frequency_hz - 1.0;
    case C_BLOCK_IN:
    case C_BLOCK_OUT:
    case C_BEAM_HOST: {
        double g[3];
        dva_absorber_geometry(a, w->p.arm.seg[a->segment].length, g);
        return g[c.kind - C_BLOCK_IN];
    }
    case C_MASS: return dva_optimise_added_mass(&w->p) / L->max_added_mass - 1.0;
    case C_TRANSIENT_YIELD:
        return L->transient_yield_sf_min / r->transient_yield_sf - 1.0;
    case C_LINEARITY: /* beyond the elastica (NaN): far outside */
        return isfinite(r->linearity_error_pct)
            ? fabs(r->linearity_error_pct) / L->linearity_error_max_pct - 1.0
            : 100.0;
    case C_CLEARANCE: return r->envelope / a->clearance - 1.0;
    }
    return 0.0;
}

/* ---- workspace ------------------------------------------------------- */

static void ws_destroy(ws *w)
{
    if (!w)
        return;
    dva_eval_destroy(w->ev);
    dva_timedomain_destroy(w->td);
    dva_beam_free(w->beam);
    free(w);
}

/* Uncontrolled |X| of the objective joint around each excitation frequency
 * (the band measure compares like with like at every offset). */
static dva_status band_setup(ws *w)
{
    const dva_optimize_spec *o = &w->p0->opt;
    int j = o->joint;
    w->n_band = o->measure == DVA_MEASURE_BAND ? o->band_points : 0; /* <= 64 */
    for (int k = 0; k < w->sys->exc.n_freq; k++)
        for (int m = 0; m < w->n_band; m++) {
            double d = -o->band_half_width_hz
                     + 2 * o->band_half_width_hz * m / (w->n_band - 1);
            double complex x0[DVA_MAX_SEGMENTS];
            w->band_w[k][m] = w->sys->exc.omega[k] + 2 * M_PI * d;
            if (w->band_w[k][m] <= 0)
                return dva_fail(&w->ctx, DVA_EINPUT, "optimize.band: the band "
                                "reaches 0 Hz or below");
            dva_status st = dva_eval_solve(w->ev, w->band_w[k][m],
                                           w->sys->exc.force[k], x0, NULL, &w->ctx);
            if (st)
                return st;
            w->band_x0[k][m] = cabs(x0[j]);
        }
    return DVA_OK;
}

static ws *ws_create(const dva_problem *p, dva_ctx *ctx)
{
    ws *w = calloc(1, sizeof *w);
    dva_system *sys = malloc(sizeof *sys);
    if (!w || !sys) {
        free(sys);
        free(w);
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        return NULL;
    }
    w->p0 = p;
    w->p = *p;
    w->n = p->opt.n_var;
    for (int i = 0; i < w->n; i++)
        w->field[i] = dva_absorber_field(&w->p.abs[p->opt.var[i].absorber],
                                         p->opt.var[i].key);
    dva_ctx_init(&w->ctx);
    dva_status st = dva_problem_system(p, sys, ctx);
    if (!st && !(w->ev = dva_eval_create(sys, ctx)))
        st = ctx->status;
    free(sys);
    if (st) {
        ws_destroy(w);
        return NULL;
    }
    w->sys = dva_eval_system(w->ev);
    if (p->opt.limits.has_transient_yield_sf_min && p->n_abs > 0
        && !(w->td = dva_timedomain_create(p->arm.n_segments + p->n_abs, ctx))) {
        ws_destroy(w);
        return NULL;
    }
    if (!(w->beam = dva_beam_alloc(DVA_BEAM_ELEMENTS,
                                   DVA_BEAM_OVERHANG_ELEMENTS))) {
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        ws_destroy(w);
        return NULL;
    }
    for (int k = 0; k < w->sys->exc.n_freq; k++)
        w->top_hz = fmax(w->top_hz, w->sys->exc.omega[k] / (2 * M_PI));
    list_constraints(w);
    if (band_setup(w)) {
        dva_fail(ctx, w->ctx.status, "%s", w->ctx.msg);
        ws_destroy(w);
        return NULL;
    }
    return w;
}

/* ---- one evaluation --------------------------------------------------- */

static void set_design(dva_problem *p, const double *x)
{
    for (int i = 0; i < p->opt.n_var; i++) {
        const dva_variable *v = &p->opt.var[i];
        *dva_absorber_field(&p->abs[v->absorber], v->key) = x[i];
    }
}

/* set_design for the workspace's own copy, through its cached places. */
static void ws_set_design(ws *w, const double *x)
{
    for (int i = 0; i < w->n; i++)
        *w->field[i] = x[i];
}

/* Worst reduction over the band around each excitation frequency. */
static dva_status band_objective(ws *w, double *f)
{
    int j = w->p.opt.joint;
    double worst = INFINITY;
    for (int k = 0; k < w->sys->exc.n_freq; k++)
        for (int m = 0; m < w->n_band; m++) {
            double complex x[DVA_MAX_DOF];
            dva_status st = dva_eval_solve_last(w->ev, w->band_w[k][m],
                                                w->sys->exc.force[k], x, &w->ctx);
            if (st)
                return st;
            worst = fmin(worst, 100.0 * (1.0 - cabs(x[j]) / w->band_x0[k][m]));
        }
    *f = worst;
    return DVA_OK;
}

/* Start-up peaks from rest and their yield factors (only when a limit
 * asks: they cost about as much as the rest of an evaluation). */
static dva_status transient_figures(ws *w)
{
    double peak[DVA_MAX_ABSORBERS], time[DVA_MAX_ABSORBERS];
    dva_status st = dva_timedomain_absorber_peaks(w->td, w->sys, peak, time,
                                                  &w->ctx);
    for (int i = 0; !st && i < w->p.n_abs; i++)
        dva_analysis_transient(&w->p, i, peak[i], &w->ar[i]);
    return st;
}

/* Objective (percent) and constraints at design x. No allocation. */
static dva_status evaluate(ws *w, const double *x, double *f, double *c)
{
    dva_problem *p = &w->p;
    int j = p->opt.joint;
    ws_set_design(w, x);
    dva_status st = DVA_OK;
    for (int i = 0; !st && i < p->n_abs; i++)
        st = dva_absorber_equivalent(&p->abs[i], p->mat, w->beam,
                                     &w->sys->pend[i], &w->ctx);
    w->evals++;
    if (!st)
        st = dva_eval_run(w->ev, &w->r, &w->ctx);
    if (st)
        return st;
    for (int i = 0; !st && i < p->n_abs; i++) {
        dva_analysis_absorber_figures(p, i, &w->sys->pend[i], &w->r,
                                      &w->sys->exc, &w->ar[i]);
        if (w->as_built[i])
            st = dva_analysis_absorber_beam(p, i, w->beam, 0, w->top_hz,
                                            &w->ar[i], &w->ctx);
    }
    if (st)
        return st;
    if (w->td && (st = transient_figures(w)))
        return st;
    if (p->opt.measure == DVA_MEASURE_BAND)
        st = band_objective(w, f);
    else
        *f = dva_analysis_reduction(&w->r, p->opt.measure, j);
    for (int k = 0; c && k < w->n_con; k++)
        c[k] = constraint_value(w, w->cons[k]);
    return st;
}

/* Unit-scaled u in [0, 1] to design x. */
static void to_design(const dva_problem *p, const double *u, double *x)
{
    for (int i = 0; i < p->opt.n_var; i++) {
        const dva_variable *v = &p->opt.var[i];
        x[i] = v->min + u[i] * (v->max - v->min);
    }
}

/* f, c and (with grad) their central differences in u, cached per point. */
static dva_status compute_all(ws *w, const double *u, int grad)
{
    int n = w->n;
    if (w->cache_ok && (w->cache_grad || !grad)
        && memcmp(u, w->cx, sizeof(double) * n) == 0)
        return DVA_OK;
    for (int i = 0; i < n; i++)
        if (!isfinite(u[i]))
            return dva_fail(&w->ctx, DVA_ECOMPUTE, "the local search proposed "
                            "a non-finite design");
    double x[DVA_MAX_VARIABLES], up[DVA_MAX_VARIABLES];
    double fp, fm, cp[DVA_MAX_CONSTRAINTS], cm[DVA_MAX_CONSTRAINTS];
    w->cache_ok = 0;
    to_design(&w->p, u, x);
    dva_status st = evaluate(w, x, &w->cf, w->cc);
    memcpy(up, u, sizeof(double) * n);
    for (int i = 0; !st && grad && i < n; i++) {
        double hi = fmin(1.0, u[i] + FD_STEP), lo = fmax(0.0, u[i] - FD_STEP);
        up[i] = hi;
        to_design(&w->p, up, x);
        st = evaluate(w, x, &fp, cp);
        up[i] = lo;
        to_design(&w->p, up, x);
        if (!st)
            st = evaluate(w, x, &fm, cm);
        up[i] = u[i];
        w->cg[i] = (fp - fm) / (hi - lo);
        for (int k = 0; k < w->n_con; k++)
            w->ccg[k * n + i] = (cp[k] - cm[k]) / (hi - lo);
    }
    if (st)
        return st;
    memcpy(w->cx, u, sizeof(double) * n);
    w->cache_ok = 1;
    w->cache_grad = grad;
    return DVA_OK;
}

/* ---- NLopt callbacks -------------------------------------------------- */

typedef struct {
    ws *w;
    nlopt_opt opt;
} nl_job;

/* Minimise -reduction/100 (NLopt minimises). */
static double nl_objective(unsigned n, const double *u, double *grad, void *arg)
{
    nl_job *j = arg;
    if (compute_all(j->w, u, grad != NULL)) {
        j->w->failed = j->w->ctx.status;
        nlopt_force_stop(j->opt);
        return HUGE_VAL;
    }
    for (unsigned i = 0; grad && i < n; i++)
        grad[i] = -j->w->cg[i] / 100.0;
    return -j->w->cf / 100.0;
}

static void nl_constraints(unsigned m, double *result, unsigned n,
                           const double *u, double *grad, void *arg)
{
    nl_job *j = arg;
    if (compute_all(j->w, u, grad != NULL)) {
        j->w->failed = j->w->ctx.status;
        nlopt_force_stop(j->opt);
        for (unsigned k = 0; k < m; k++)
            result[k] = HUGE_VAL;
        return;
    }
    for (unsigned k = 0; k < m; k++)
        result[k] = j->w->cc[k] + j->w->margin;
    if (grad)
        memcpy(grad, j->w->ccg, sizeof(double) * m * n);
}

/* ---- one start -------------------------------------------------------- */

/* NLopt's global algorithms (GN_*, GD_*) run once, not per start. */
static int is_global(nlopt_algorithm a)
{
    const char *name = nlopt_algorithm_to_string(a);
    return name && name[0] == 'G';
}

/* Settle the final point: objective, worst constraint, feasibility. */
static dva_status finish_start(ws *w, const double *u, dva_start_result *out)
{
    double c[DVA_MAX_CONSTRAINTS];
    to_design(&w->p, u, out->x);
    dva_status st = evaluate(w, out->x, &out->objective, c);
    out->violation = -INFINITY;
    out->worst = -1;
    for (int k = 0; k < w->n_con; k++)
        if (c[k] > out->violation) {
            out->violation = c[k];
            out->worst = k;
        }
    if (w->n_con == 0)
        out->violation = 0.0;
    out->feasible = !st && out->violation <= 0.0 && isfinite(out->objective);
    return st;
}

/* One NLopt run from u (updated in place) with constraint margin `margin`;
 * returns NLopt's result code, or 0 after an error set on ctx. */
static int optimise_once(ws *w, nlopt_algorithm alg, long maxeval, double *u,
                         double margin, dva_status *st, dva_ctx *ctx)
{
    double tol[DVA_MAX_CONSTRAINTS], f;
    nl_job job = {w, nlopt_create(alg, (unsigned)w->n)};
    if (!job.opt) {
        *st = dva_fail(ctx, DVA_ENOMEM, "NLopt: cannot create %s",
                       nlopt_algorithm_to_string(alg));
        return 0;
    }
    for (int k = 0; k < w->n_con; k++)
        tol[k] = margin / 10;
    w->cache_ok = 0;
    w->failed = DVA_OK;
    w->margin = margin;
    nlopt_result r = nlopt_set_lower_bounds1(job.opt, 0.0);
    if (r > 0) r = nlopt_set_upper_bounds1(job.opt, 1.0);
    if (r > 0) r = nlopt_set_min_objective(job.opt, nl_objective, &job);
    if (r > 0 && w->n_con)
        r = nlopt_add_inequality_mconstraint(job.opt, (unsigned)w->n_con,
                                             nl_constraints, &job, tol);
    if (r > 0) r = nlopt_set_xtol_rel(job.opt, w->p0->opt.xtol_rel);
    if (r > 0) r = nlopt_set_maxeval(job.opt, (int)maxeval);
    if (r <= 0)
        *st = dva_fail(ctx, DVA_EINPUT, "NLopt %s refused the problem (%s): "
                       "does it take bound and inequality constraints? "
                       "(LD_SLSQP, LN_COBYLA, LD_MMA, GN_ISRES do)",
                       nlopt_algorithm_to_string(alg), nlopt_result_to_string(r));
    else
        r = nlopt_optimize(job.opt, u, &f);
    /* an evaluation that failed (w->failed) ends this start, not the run;
     * FAILURE and ROUNDOFF_LIMITED still leave a point: a start's outcome */
    if (!*st && (r == NLOPT_INVALID_ARGS || r == NLOPT_OUT_OF_MEMORY))
        *st = dva_fail(ctx, DVA_ECOMPUTE, "NLopt %s failed: %s",
                       nlopt_algorithm_to_string(alg), nlopt_result_to_string(r));
    nlopt_destroy(job.opt);
    return (int)r;
}

/* A start whose search met a design it could not evaluate (a singular
 * system, a non-finite proposal): infinitely infeasible, with the reason. */
static void fail_start(ws *w, const double *u0, dva_start_result *out)
{
    to_design(&w->p, u0, out->x);
    out->objective = NAN;
    out->violation = INFINITY;
    out->worst = -1;
    out->feasible = 0;
    dva_copy_text(out->error, sizeof out->error, w->ctx.msg);
}

/* One local search and its settling; DVA_OK when the start merely failed. */
static dva_status search(ws *w, nlopt_algorithm alg, long maxeval, double *u,
                         double margin, const double *u0,
                         dva_start_result *out, dva_ctx *ctx)
{
    dva_status st = DVA_OK;
    out->nlopt_result = optimise_once(w, alg, maxeval, u, margin, &st, ctx);
    /* after a proposal it could not evaluate, the search ends where it
     * last stood (SLSQP proposes NaN on some hopeless subproblems) */
    if (!st && w->failed && w->cache_ok)
        memcpy(u, w->cx, sizeof(double) * w->n);
    if (!st && ((w->failed && !w->cache_ok) || finish_start(w, u, out)))
        fail_start(w, u0, out);
    return st;
}

static dva_status run_start(ws *w, nlopt_algorithm alg, long maxeval,
                            const double *u0, dva_start_result *out,
                            dva_ctx *ctx)
{
    double u[DVA_MAX_VARIABLES];
    long e0 = w->evals;
    memcpy(u, u0, sizeof(double) * w->n);
    /* NLopt's random generator is per thread: seed it here, per start */
    nlopt_srand(w->p0->opt.seed + (unsigned long)out->start);
    dva_status st = search(w, alg, maxeval, u, FEAS_MARGIN, u0, out, ctx);
    if (!st && !out->feasible && out->violation < 1e-5)
        st = search(w, alg, maxeval, u, REPAIR_MARGIN, u0, out, ctx);
    out->evaluations = w->evals - e0;
    return st;
}

/* ---- the multistart -------------------------------------------------- */

static void clamp_unit(const dva_problem *p, const double *x, double *u);

/* One more local run from the best start's end with the tightest margin;
 * serial, so the result does not depend on the thread count. */
static dva_status polish_best(ws *w, nlopt_algorithm alg, long maxeval,
                              dva_opt_result *out, dva_ctx *ctx)
{
    dva_start_result *b = &out->starts[out->best], trial = *b;
    double u[DVA_MAX_VARIABLES];
    dva_status st = DVA_OK;
    if (!b->feasible || is_global(alg))
        return DVA_OK;
    clamp_unit(w->p0, b->x, u);
    long e0 = w->evals;
    trial.nlopt_result = optimise_once(w, alg, maxeval, u, POLISH_MARGIN, &st, ctx);
    int ok = !st && !w->failed && finish_start(w, u, &trial) == DVA_OK;
    out->evaluations += w->evals - e0;
    trial.evaluations = b->evaluations + (w->evals - e0);
    if (ok && trial.feasible && trial.objective > b->objective)
        *b = trial;
    else
        b->evaluations = trial.evaluations;
    return st;
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void clamp_unit(const dva_problem *p, const double *x, double *u)
{
    for (int i = 0; i < p->opt.n_var; i++) {
        const dva_variable *v = &p->opt.var[i];
        u[i] = fmin(1.0, fmax(0.0, (x[i] - v->min) / (v->max - v->min)));
    }
}

/* Start points in the unit cube: the warm starts, the file's own design,
 * then a Sobol sequence shifted by a seeded random vector (Cranley-Patterson
 * rotation), so the same seed gives the same starts. */
static dva_status make_starts(const dva_problem *p, const dva_opt_options *o,
                              int total, double *U, dva_ctx *ctx)
{
    int n = p->opt.n_var, k = 0;
    dva_problem tmp = *p;
    for (; k < o->n_warm && k < total; k++)
        clamp_unit(p, o->warm + k * n, U + k * n);
    if (k < total) {
        double x[DVA_MAX_VARIABLES];
        for (int i = 0; i < n; i++)
            x[i] = *dva_absorber_field(&tmp.abs[p->opt.var[i].absorber],
                                       p->opt.var[i].key);
        clamp_unit(p, x, U + k++ * n);
    }
    gsl_qrng *q = gsl_qrng_alloc(gsl_qrng_sobol, (unsigned)n);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (!q || !r) {
        gsl_qrng_free(q);
        gsl_rng_free(r);
        return dva_fail(ctx, DVA_ENOMEM, "out of memory (start points)");
    }
    gsl_rng_set(r, p->opt.seed);
    double shift[DVA_MAX_VARIABLES], pt[DVA_MAX_VARIABLES];
    for (int i = 0; i < n; i++)
        shift[i] = gsl_rng_uniform(r);
    int gs = GSL_SUCCESS;
    for (; k < total && gs == GSL_SUCCESS; k++) {
        gs = gsl_qrng_get(q, pt);
        for (int i = 0; i < n; i++)
            U[k * n + i] = fmod(pt[i] + shift[i], 1.0);
    }
    gsl_qrng_free(q);
    gsl_rng_free(r);
    return gs == GSL_SUCCESS ? DVA_OK
        : dva_fail(ctx, DVA_ECOMPUTE, "Sobol start points: %s", gsl_strerror(gs));
}

int dva_optimise_same_optimum(const dva_problem *p, const double *x, double fx,
                              const double *y, double fy)
{
    if (fabs(fx - fy) <= SAME_OPTIMUM * fmax(1.0, fabs(fx)))
        return 1;
    for (int i = 0; i < p->opt.n_var; i++) {
        const dva_variable *v = &p->opt.var[i];
        if (fabs(x[i] - y[i]) > DVA_OPTIMA_TOL * (v->max - v->min))
            return 0;
    }
    return 1;
}

/* Feasible finals that are one optimum (dva_optimise_same_optimum) are
 * counted together under the best of them. */
static void cluster(const dva_problem *p, dva_opt_result *out, int *order)
{
    int m = 0;
    for (int s = 0; s < out->n_starts; s++)
        if (out->starts[s].feasible)
            order[m++] = s;
    /* best first; ties by start index (stable insertion sort) */
    for (int a = 1; a < m; a++)
        for (int b = a; b > 0 && out->starts[order[b]].objective
                                     > out->starts[order[b - 1]].objective; b--) {
            int t = order[b];
            order[b] = order[b - 1];
            order[b - 1] = t;
        }
    out->n_optima = out->n_optima_dropped = 0;
    for (int a = 0; a < m; a++) {
        const dva_start_result *s = &out->starts[order[a]];
        int found = -1;
        for (int k = 0; k < out->n_optima && found < 0; k++)
            if (dva_optimise_same_optimum(p, s->x, s->objective, out->optima[k].x,
                                          out->optima[k].objective))
                found = k;
        if (found >= 0) {
            out->optima[found].count++;
        } else if (out->n_optima == DVA_MAX_OPTIMA) {
            out->n_optima_dropped++;
        } else {
            dva_local_optimum *o = &out->optima[out->n_optima++];
            memcpy(o->x, s->x, sizeof o->x);
            o->objective = s->objective;
            o->count = 1;
            o->start = s->start;
        }
    }
}

/* The best start: feasible with the highest objective, else the least
 * violation; ties go to the lower start index. */
static void pick_best(dva_opt_result *out)
{
    out->best = -1;
    out->feasible = 0;
    for (int s = 0; s < out->n_starts; s++) {
        const dva_start_result *r = &out->starts[s];
        if (out->best < 0) {
            out->best = s;
            out->feasible = r->feasible;
            continue;
        }
        const dva_start_result *b = &out->starts[out->best];
        int better = r->feasible
            ? (!b->feasible || r->objective > b->objective)
            : (!b->feasible && r->violation < b->violation);
        if (better) {
            out->best = s;
            out->feasible = r->feasible;
        }
    }
}

static void describe_infeasible(dva_opt_result *out)
{
    const dva_start_result *b = &out->starts[out->best];
    if (out->feasible)
        return;
    if (b->worst < 0) {
        snprintf(out->least_violated, sizeof out->least_violated,
                 "every start failed; the first: %s", b->error);
        return;
    }
    snprintf(out->least_violated, sizeof out->least_violated,
             "no start met every constraint; the least violated design misses "
             "\"%s\" (scaled violation %.3g)", out->con_name[b->worst],
             b->violation);
}

typedef struct {
    const dva_problem *p;
    const dva_opt_options *o;
    nlopt_algorithm alg;
    long maxeval;
    const double *U;
    dva_opt_result *out;
    dva_status st;
    dva_ctx *ctx;
    int done;
    double best;
} run_job;

/* The parallel part: a workspace per thread, starts shared dynamically;
 * each start's result depends on its start point only, so the outcome is
 * the same for any thread count. */
static void run_starts(run_job *J)
{
    int total = J->out->n_starts;
#pragma omp parallel num_threads(dva_optimise_threads(J->o->threads))
    {
        dva_ctx tctx;
        dva_ctx_init(&tctx);
        ws *w = ws_create(J->p, &tctx);
#pragma omp for schedule(dynamic, 1)
        for (int s = 0; s < total; s++) {
            dva_start_result *r = &J->out->starts[s];
            r->start = s;
            dva_status st = w ? run_start(w, J->alg, J->maxeval,
                                          J->U + s * J->p->opt.n_var, r, &tctx)
                              : tctx.status;
#pragma omp critical(dva_optimise)
            {
                if (st && !J->st) {
                    J->st = st;
                    dva_fail(J->ctx, st, "%s", tctx.msg);
                }
                J->done++;
                if (r->feasible && r->objective > J->best)
                    J->best = r->objective;
                if (J->o->progress)
                    J->o->progress(J->done, total, J->best, J->o->progress_arg);
            }
        }
        ws_destroy(w);
    }
}

dva_status dva_optimise_run(const dva_problem *p, const dva_opt_options *o,
                            dva_opt_result *out, dva_ctx *ctx)
{
    static const dva_opt_options defaults = {0};
    double t0 = now_s();
    if (!o)
        o = &defaults;
    memset(out, 0, sizeof *out);
    out->best = -1;
    if (!p->opt.present || p->opt.n_var < 1)
        return dva_fail(ctx, DVA_EINPUT, "%s: no optimize = { ... } block with "
                        "variables", p->path);
    /* a random tremor's start-up is a realisation, not a closed form */
    if (p->opt.limits.has_transient_yield_sf_min && dva_problem_is_random(p))
        return dva_fail(ctx, DVA_EINPUT, "%s: optimize.constraints."
                        "transient_yield_sf_min: expected tone excitation for "
                        "a start-up limit, found random tremor (bands): judge "
                        "its onsets with dva simulate", p->path);
    nlopt_algorithm alg = strcmp(p->opt.algorithm, "auto") == 0
        ? NLOPT_LD_SLSQP : nlopt_algorithm_from_string(p->opt.algorithm);
    int total = is_global(alg) ? 1 : o->n_warm + p->opt.starts;
    run_job J = {p, o, alg, 0, NULL, out, DVA_OK, ctx, 0, -INFINITY};
    /* the evaluation budget is shared by the starts; a central-difference
     * gradient costs 2n + 1 evaluations per NLopt call */
    long per_call = is_global(alg) || alg == NLOPT_LN_COBYLA ? 1 : 2 * p->opt.n_var + 1;
    J.maxeval = p->opt.max_evaluations / total / per_call;
    if (J.maxeval < 1)
        J.maxeval = 1;
    double *U = malloc(sizeof(double) * total * p->opt.n_var);
    out->starts = calloc(total, sizeof *out->starts);
    ws *w0 = ws_create(p, ctx);
    dva_status st = !U || !out->starts ? dva_fail(ctx, DVA_ENOMEM, "out of memory")
                  : !w0 ? ctx->status : DVA_OK;
    if (!st) {
        out->n_starts = total;
        out->n_con = w0->n_con;
        for (int k = 0; k < w0->n_con; k++)
            constraint_name(p, w0->cons[k], out->con_name[k], sizeof out->con_name[0]);
        st = make_starts(p, o, total, U, ctx);
    }
    if (!st) {
        J.U = U;
        run_starts(&J);
        st = J.st;
    }
    if (!st) {
        for (int s = 0; s < total; s++)
            out->evaluations += out->starts[s].evaluations;
        pick_best(out);
        st = polish_best(w0, alg, J.maxeval, out, ctx);
    }
    if (!st) {
        int *order = malloc(sizeof(int) * total);
        if (order)
            cluster(p, out, order);
        else
            st = dva_fail(ctx, DVA_ENOMEM, "out of memory");
        free(order);
        describe_infeasible(out);
    }
    ws_destroy(w0);
    free(U);
    out->seconds = now_s() - t0;
    return st;
}

void dva_opt_result_clear(dva_opt_result *r)
{
    free(r->starts);
    r->starts = NULL;
    r->n_starts = 0;
}

void dva_optimise_apply(const dva_problem *p, const double *x, dva_problem *out)
{
    *out = *p;
    set_design(out, x);
}

void dva_optimise_subproblem(const dva_problem *p, const int *mask,
                             dva_problem *out)
{
    int map[DVA_MAX_ABSORBERS], n = 0;
    *out = *p;
    for (int i = 0; i < p->n_abs; i++) {
        map[i] = mask[i] ? n : -1;
        if (mask[i])
            out->abs[n++] = p->abs[i];
    }
    out->n_abs = n;
    out->opt.n_var = 0;
    for (int k = 0; k < p->opt.n_var; k++) {
        dva_variable v = p->opt.var[k];
        if (map[v.absorber] < 0)
            continue;
        v.absorber = map[v.absorber];
        out->opt.var[out->opt.n_var++] = v;
    }
}

dva_status dva_optimise_evaluate(const dva_problem *p, const double *x,
                                 double *objective, double *c, int *n_con,
                                 dva_ctx *ctx)
{
    ws *w = ws_create(p, ctx);
    if (!w)
        return ctx->status;
    double cc[DVA_MAX_CONSTRAINTS];
    dva_status st = evaluate(w, x, objective, cc);
    if (st)
        dva_fail(ctx, st, "%s", w->ctx.msg);
    if (c)
        memcpy(c, cc, sizeof(double) * w->n_con);
    if (n_con)
        *n_con = w->n_con;
    ws_destroy(w);
    return st;
}

dva_status dva_optimise_best(const dva_problem *p, const dva_opt_result *r,
                             dva_problem *bp, dva_analysis *a, double *c,
                             dva_ctx *ctx)
{
    if (r->best < 0)
        return dva_fail(ctx, DVA_EINPUT, "no optimisation result");
    const double *x = r->starts[r->best].x;
    double f;
    dva_optimise_apply(p, x, bp);
    dva_status st = dva_analysis_run(bp, a, ctx);
    return st ? st : dva_optimise_evaluate(p, x, &f, c, NULL, ctx);
}

dva_opt_result *dva_opt_result_create(void)
{
    return calloc(1, sizeof(dva_opt_result));
}

void dva_opt_result_destroy(dva_opt_result *r)
{
    if (r)
        dva_opt_result_clear(r);
    free(r);
}
