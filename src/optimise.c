#include "dva/optimise.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_qrng.h>
#include <gsl/gsl_rng.h>
#include <nlopt.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* Constraint tolerance on the scaled values c (c = limit/achieved - 1). */
#define FEAS_TOL 1e-6
/* Central-difference step in the unit-scaled variables. */
#define FD_STEP 1e-6

typedef enum {
    C_FATIGUE, C_YIELD, C_ANGLE, C_BEAM_MODE, C_BLOCK_IN, C_BLOCK_OUT,
    C_BEAM_HOST, C_MASS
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
        if (L->has_max_angle)
            w->cons[w->n_con++] = (con){C_ANGLE, i};
        if (beam && L->has_beam_mode_ratio_min)
            w->cons[w->n_con++] = (con){C_BEAM_MODE, i};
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
        m += dva_absorber_tip_mass(a, p->mat) + p->mat[a->beam_material].density
           * a->beam_length * a->beam_width * a->beam_thickness;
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
        return (a->tip_length / 2 - a->mass_position) / a->beam_length;
    case C_BLOCK_OUT:
        return (a->mass_position + a->tip_length / 2 - a->beam_length)
             / a->beam_length;
    case C_BEAM_HOST: {
        double host = w->p.arm.seg[a->segment].length;
        return (a->position + a->beam_length - host) / host;
    }
    case C_MASS: return dva_optimise_added_mass(&w->p) / L->max_added_mass - 1.0;
    }
    return 0.0;
}

/* ---- workspace ------------------------------------------------------- */

static void ws_destroy(ws *w)
{
    if (!w)
        return;
    dva_eval_destroy(w->ev);
    free(w);
}

/* Uncontrolled |X| of the objective joint around each excitation frequency
 * (the band measure compares like with like at every offset). */
static dva_status band_setup(ws *w)
{
    const dva_optimize_spec *o = &w->p0->opt;
    int j = o->joint;
    w->n_band = o->measure == DVA_MEASURE_BAND ? o->band_points : 0;
    if (w->n_band > 64)
        return dva_fail(&w->ctx, DVA_EINPUT, "optimize.band.points: at most 64");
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

/* Objective (percent) and constraints at design x. No allocation. */
static dva_status evaluate(ws *w, const double *x, double *f, double *c)
{
    dva_problem *p = &w->p;
    int j = p->opt.joint;
    set_design(p, x);
    for (int i = 0; i < p->n_abs; i++)
        dva_absorber_pendulum(&p->abs[i], p->mat, &w->sys->pend[i]);
    w->evals++;
    dva_status st = dva_eval_run(w->ev, &w->r, &w->ctx);
    if (st)
        return st;
    for (int i = 0; i < p->n_abs; i++)
        dva_analysis_absorber(p, i, &w->sys->pend[i], &w->r, &w->sys->exc,
                              &w->ar[i]);
    switch (p->opt.measure) {
    case DVA_MEASURE_PEAK: *f = w->r.reduction[j]; break;
    case DVA_MEASURE_RMS: *f = 100.0 * (1.0 - w->r.rms[j] / w->r.rms0[j]); break;
    case DVA_MEASURE_BAND: st = band_objective(w, f); break;
    }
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
    memcpy(result, j->w->cc, sizeof(double) * m);
    if (grad)
        memcpy(grad, j->w->ccg, sizeof(double) * m * n);
}

/* ---- one start -------------------------------------------------------- */

static int is_global(nlopt_algorithm a)
{
    const char *name = nlopt_algorithm_to_string(a);
    return name && strncmp(nlopt_algorithm_name(a), "", 0) == 0
        && (strstr(nlopt_algorithm_to_string(a), "GN_") == nlopt_algorithm_to_string(a)
            || strstr(nlopt_algorithm_to_string(a), "GD_") == nlopt_algorithm_to_string(a));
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
    out->feasible = !st && out->violation <= FEAS_TOL && isfinite(out->objective);
    return st;
}

static dva_status run_start(ws *w, nlopt_algorithm alg, long maxeval,
                            const double *u0, dva_start_result *out,
                            dva_ctx *ctx)
{
    int n = w->n;
    double u[DVA_MAX_VARIABLES], tol[DVA_MAX_CONSTRAINTS], f;
    dva_status st = DVA_OK;
    nl_job job = {w, nlopt_create(alg, (unsigned)n)};
    if (!job.opt)
        return dva_fail(ctx, DVA_ENOMEM, "NLopt: cannot create %s",
                        nlopt_algorithm_to_string(alg));
    for (int k = 0; k < w->n_con; k++)
        tol[k] = FEAS_TOL / 10;
    memcpy(u, u0, sizeof(double) * n);
    w->cache_ok = 0;
    w->failed = DVA_OK;
    long e0 = w->evals;
    nlopt_result r = nlopt_set_lower_bounds1(job.opt, 0.0);
    if (r > 0) r = nlopt_set_upper_bounds1(job.opt, 1.0);
    if (r > 0) r = nlopt_set_min_objective(job.opt, nl_objective, &job);
    if (r > 0 && w->n_con)
        r = nlopt_add_inequality_mconstraint(job.opt, (unsigned)w->n_con,
                                             nl_constraints, &job, tol);
    if (r > 0) r = nlopt_set_xtol_rel(job.opt, w->p0->opt.xtol_rel);
    if (r > 0) r = nlopt_set_maxeval(job.opt, (int)maxeval);
    if (r <= 0) {
        st = dva_fail(ctx, DVA_EINPUT, "NLopt %s refused the problem (%s): "
                      "does it take bound and inequality constraints? (LD_SLSQP, "
                      "LN_COBYLA, LD_MMA, GN_ISRES do)",
                      nlopt_algorithm_to_string(alg), nlopt_result_to_string(r));
        goto done;
    }
    out->nlopt_result = nlopt_optimize(job.opt, u, &f);
    if (w->failed) {
        st = dva_fail(ctx, w->failed, "%s", w->ctx.msg);
        goto done;
    }
    if ((st = finish_start(w, u, out)))
        dva_fail(ctx, st, "%s", w->ctx.msg);
done:
    out->evaluations = w->evals - e0;
    nlopt_destroy(job.opt);
    return st;
}
