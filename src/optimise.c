#include "dva/optimise.h"
#include "dva/objective.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_qrng.h>
#include <gsl/gsl_rng.h>
#include <nlopt.h>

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

typedef dva_objective ws;

/* The calling thread's number in its OpenMP team (0 without OpenMP). */
static int team_thread(void)
{
#ifdef _OPENMP
    return omp_get_thread_num();
#else
    return 0;
#endif
}

static void set_design(dva_problem *p, const double *x)
{
    for (int i = 0; i < p->opt.n_var; i++) {
        const dva_variable *v = &p->opt.var[i];
        *dva_absorber_field(&p->abs[v->absorber], v->key) = x[i];
    }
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
/* ---- NLopt callbacks -------------------------------------------------- */

typedef struct {
    ws *w;
    nlopt_opt opt;
} nl_job;

/* Minimise -reduction/100 (NLopt minimises). */
static double nl_objective(unsigned n, const double *u, double *grad, void *arg)
{
    nl_job *j = arg;
    if (dva_objective_compute(j->w, u, grad != NULL)) {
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
    if (dva_objective_compute(j->w, u, grad != NULL)) {
        j->w->failed = j->w->ctx.status;
        nlopt_force_stop(j->opt);
        for (unsigned k = 0; k < m; k++)
            result[k] = HUGE_VAL;
        return;
    }
    for (unsigned k = 0; k < m; k++) {
        int c = j->w->search[k];
        result[k] = j->w->cc[c] + j->w->margin;
        if (grad)
            memcpy(grad + k * n, j->w->ccg + c * n, sizeof(double) * n);
    }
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
    dva_objective_to_design(&w->p, u, out->x);
    dva_status st = dva_objective_evaluate(w, out->x, &out->objective, c);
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
    for (int k = 0; k < w->n_search; k++)
        tol[k] = margin / 10;
    w->cache_ok = 0;
    w->failed = DVA_OK;
    w->margin = margin;
    nlopt_result r = nlopt_set_lower_bounds1(job.opt, 0.0);
    if (r > 0) r = nlopt_set_upper_bounds1(job.opt, 1.0);
    if (r > 0) r = nlopt_set_min_objective(job.opt, nl_objective, &job);
    if (r > 0 && w->n_search)
        r = nlopt_add_inequality_mconstraint(job.opt, (unsigned)w->n_search,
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
    dva_objective_to_design(&w->p, u0, out->x);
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
    /* the start from u0 alone, whatever its thread ran before */
    dva_objective_forget(w);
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
    dva_objective_forget(w);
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
    for (; k < o->n_warm && k < total; k++)
        clamp_unit(p, o->warm + k * n, U + k * n);
    if (k < total) {
        double x[DVA_MAX_VARIABLES];
        for (int i = 0; i < n; i++) {
            dva_absorber a = p->abs[p->opt.var[i].absorber];
            x[i] = *dva_absorber_field(&a, p->opt.var[i].key);
        }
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

/* Start s on workspace w, then its share of the run's bookkeeping. */
static void one_start(run_job *J, ws *w, int s, dva_ctx *tctx)
{
    dva_start_result *r = &J->out->starts[s];
    r->start = s;
    dva_status st = w ? run_start(w, J->alg, J->maxeval,
                                  J->U + s * J->p->opt.n_var, r, tctx)
                      : tctx->status;
#pragma omp critical(dva_optimise)
    {
        if (st && !J->st) {
            J->st = st;
            dva_fail(J->ctx, st, "%s", tctx->msg);
        }
        J->done++;
        if (r->feasible && r->objective > J->best)
            J->best = r->objective;
        if (J->o->progress)
            J->o->progress(J->done, J->out->n_starts, J->best,
                           J->o->progress_arg);
    }
}

/* The parallel part: a workspace per thread (the team's first thread
 * takes the run's w0), starts shared dynamically; each start's result
 * depends on its start point only (run_start forgets what its workspace
 * ran before), so the outcome is the same for any thread count. On one
 * thread (a Pareto level's run inside the sweep's own team) the starts
 * run on w0 alone, with no team (creating a workspace is 0.3-1 ms of page
 * faults here). */
static void run_starts(run_job *J, ws *w0)
{
    int total = J->out->n_starts, threads = dva_optimise_threads(J->o->threads);
    if (threads == 1) {
        dva_ctx tctx;
        dva_ctx_init(&tctx);
        for (int s = 0; s < total; s++)
            one_start(J, w0, s, &tctx);
        return;
    }
#pragma omp parallel num_threads(threads)
    {
        dva_ctx tctx;
        dva_ctx_init(&tctx);
        /* the team's first thread runs on w0: one workspace fewer */
        ws *w = team_thread() == 0 ? w0 : dva_objective_create(J->p, &tctx);
#pragma omp for schedule(dynamic, 1)
        for (int s = 0; s < total; s++)
            one_start(J, w, s, &tctx);
        if (w != w0)
            dva_objective_destroy(w);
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
     * gradient costs 2n + 1 evaluations per NLopt call, and the analytic
     * route is budgeted alike, so that both take the same NLopt steps */
    long per_call = is_global(alg) || alg == NLOPT_LN_COBYLA ? 1 : 2 * p->opt.n_var + 1;
    J.maxeval = p->opt.max_evaluations / total / per_call;
    if (J.maxeval < 1)
        J.maxeval = 1;
    double *U = malloc(sizeof(double) * total * p->opt.n_var);
    out->starts = calloc(total, sizeof *out->starts);
    ws *w0 = dva_objective_create(p, ctx);
    dva_status st = !U || !out->starts ? dva_fail(ctx, DVA_ENOMEM, "out of memory")
                  : !w0 ? ctx->status : DVA_OK;
    if (!st) {
        out->n_starts = total;
        out->n_con = w0->n_con;
        for (int k = 0; k < w0->n_con; k++)
            dva_objective_constraint_name(p, w0->cons[k], out->con_name[k], sizeof out->con_name[0]);
        st = make_starts(p, o, total, U, ctx);
    }
    if (!st) {
        J.U = U;
        run_starts(&J, w0);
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
    dva_objective_destroy(w0);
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
    dva_problem_copy(out, p);
    set_design(out, x);
}

void dva_optimise_subproblem(const dva_problem *p, const int *mask,
                             dva_problem *out)
{
    int map[DVA_MAX_ABSORBERS], n = 0;
    dva_problem_copy(out, p);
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
    ws *w = dva_objective_create(p, ctx);
    if (!w)
        return ctx->status;
    double cc[DVA_MAX_CONSTRAINTS];
    dva_status st = dva_objective_evaluate(w, x, objective, cc);
    if (st)
        dva_fail(ctx, st, "%s", w->ctx.msg);
    if (c)
        memcpy(c, cc, sizeof(double) * w->n_con);
    if (n_con)
        *n_con = w->n_con;
    dva_objective_destroy(w);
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
    return st || !c ? st : dva_optimise_evaluate(p, x, &f, c, NULL, ctx);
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
