/* Unit tests for dva/optimise.h. Every expected value is derived in the test
 * itself: a fine grid search over the design box, a re-analysis of the
 * reported design after a file round trip (every field of the problem
 * compared with the one written), a brute-force frequency loop, constraint
 * values from dva_analysis_run and the dimensions by hand, or a hand
 * computation of masses. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <complex.h>
#include <malloc.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>
#include <jansson.h>

#include "dva/analysis.h"
#include "dva/optimise.h"
#include "dva/report.h"
#include "dva/problem.h"
#include "dva/response.h"

#include "dva/timedomain.h"

#include "testutil.h"

#define SINGLE DVA_SOURCE_ROOT "/tests/data/single-absorber.cfg"
#define DESIGN DVA_SOURCE_ROOT "/problems/gebai2016-design.cfg"

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("got %.15g, want %.15g (tol %.3g)", got, want, tol);
}

static dva_opt_result *run(const dva_problem *p, int threads)
{
    dva_opt_result *r = calloc(1, sizeof *r);
    dva_opt_options o = {.threads = threads};
    dva_ctx ctx;
    assert_non_null(r);
    dva_ctx_init(&ctx);
    if (dva_optimise_run(p, &o, r, &ctx) != DVA_OK)
        fail_msg("dva_optimise_run: %s", dva_ctx_message(&ctx));
    assert_int_equal(r->n_starts, p->opt.starts);
    assert_in_range(r->best, 0, r->n_starts - 1);
    return r;
}

static void result_free(dva_opt_result *r)
{
    dva_opt_result_clear(r);
    free(r);
}

/* run(p, 0), its best design into *bp analysed into *a (constraint values
 * into c); the caller frees the result. Without c (NULL: no constraints
 * evaluated) the design and its analysis are the same, bit for bit. */
static dva_opt_result *run_best(const dva_problem *p, dva_problem *bp,
                                dva_analysis *a, double *c)
{
    dva_opt_result *r = run(p, 0);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_optimise_best(p, r, bp, a, c, &ctx) != DVA_OK)
        fail_msg("dva_optimise_best: %s", dva_ctx_message(&ctx));
    dva_problem *bq = malloc(sizeof *bq);
    dva_analysis *b = dva_analysis_create();
    assert_true(bq && b);
    assert_int_equal(dva_optimise_best(p, r, bq, b, NULL, &ctx), DVA_OK);
    for (int i = 0; i < a->sys.n_abs; i++) {
        assert_memory_equal(&bq->abs[i], &bp->abs[i], sizeof bp->abs[i]);
        assert_memory_equal(&b->abs[i].fatigue_sf, &a->abs[i].fatigue_sf,
                            sizeof(double));
    }
    assert_memory_equal(b->resp.reduction, a->resp.reduction,
                        sizeof a->resp.reduction);
    dva_analysis_destroy(b);
    free(bq);
    return r;
}

/* Objective and feasibility (every c <= 0) at x. */
static int eval_at(const dva_problem *p, const double *x, double *f, double *c,
                   int *n_con)
{
    double cc[DVA_MAX_CONSTRAINTS];
    int n = 0;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (!c)
        c = cc;
    if (dva_optimise_evaluate(p, x, f, c, &n, &ctx) != DVA_OK)
        fail_msg("dva_optimise_evaluate: %s", dva_ctx_message(&ctx));
    if (n_con)
        *n_con = n;
    for (int k = 0; k < n; k++)
        if (!(c[k] <= 0.0))
            return 0;
    return 1;
}

/* ---- 1. two variables: the optimiser against a fine grid ------------- */

typedef struct {
    double lo[2], hi[2], h[2];
    int n;
    double best, x[2];
    int found;
} grid2;

/* Best feasible point of an n x n grid over [lo, hi] (bounds included). */
static void grid_search(const dva_problem *p, grid2 *g)
{
    g->found = 0;
    g->best = -INFINITY;
    for (int d = 0; d < 2; d++)
        g->h[d] = (g->hi[d] - g->lo[d]) / (g->n - 1);
    for (int i = 0; i < g->n; i++)
        for (int j = 0; j < g->n; j++) {
            double x[2] = {i == g->n - 1 ? g->hi[0] : g->lo[0] + i * g->h[0],
                           j == g->n - 1 ? g->hi[1] : g->lo[1] + j * g->h[1]};
            double f;
            if (eval_at(p, x, &f, NULL, NULL) && f > g->best) {
                g->best = f;
                g->x[0] = x[0];
                g->x[1] = x[1];
                g->found = 1;
            }
        }
}

/* A finer grid over +-2 cells of g's best, clipped to the variable bounds. */
static void refine(const dva_problem *p, const grid2 *g, grid2 *fine, int n)
{
    for (int d = 0; d < 2; d++) {
        fine->lo[d] = fmax(p->opt.var[d].min, g->x[d] - 2 * g->h[d]);
        fine->hi[d] = fmin(p->opt.var[d].max, g->x[d] + 2 * g->h[d]);
    }
    fine->n = n;
    grid_search(p, fine);
}

/* The single-absorber problem (block position and beta free, fatigue
 * factor >= 1.5): the optimum has the fatigue limit and beta's upper bound
 * both active, a vertex of the feasible set, so it is unique. */
static void test_matches_fine_grid(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(SINGLE);
    assert_int_equal(p->opt.n_var, 2);
    grid2 g0 = {.lo = {p->opt.var[0].min, p->opt.var[1].min},
                .hi = {p->opt.var[0].max, p->opt.var[1].max}, .n = 400};
    grid2 g1, g2;
    grid_search(p, &g0);
    assert_true(g0.found);
    refine(p, &g0, &g1, 101);
    refine(p, &g1, &g2, 101);
    assert_true(g2.found);
    assert_true(g2.best >= g1.best && g1.best >= g0.best);
    print_message("grid stages: %.10g (%.8g, %.8g); %.10g (%.8g, %.8g)\n",
                  g0.best, g0.x[0], g0.x[1], g1.best, g1.x[0], g1.x[1]);
    print_message("grid: %.10g at (%.8g, %.8g), cell (%.2g, %.2g)\n", g2.best,
                  g2.x[0], g2.x[1], g2.h[0], g2.h[1]);

    /* Local slope of the objective around the grid optimum (its feasible
     * or not neighbours one final cell away): how much better than the
     * grid's best a point within one cell may be. */
    double slack = 0.0;
    for (int d = 0; d < 2; d++)
        for (int s = -1; s <= 1; s += 2) {
            double x[2] = {g2.x[0], g2.x[1]}, f;
            x[d] = fmin(p->opt.var[d].max, fmax(p->opt.var[d].min,
                                                x[d] + s * g2.h[d]));
            eval_at(p, x, &f, NULL, NULL);
            slack = fmax(slack, fabs(f - g2.best));
        }

    dva_opt_result *r = run(p, 1);
    const dva_start_result *b = &r->starts[r->best];
    print_message("optimiser: %.10g at (%.8g, %.8g), %d optima, slack %.2g\n",
                  b->objective, b->x[0], b->x[1], r->n_optima, slack);
    assert_true(r->feasible);
    assert_true(b->feasible);
    /* no worse than any feasible grid point (the optimiser's safety margin
     * of at most 1e-7 on the scaled constraint costs some 1e-6 percent) */
    assert_true(b->objective >= g2.best - 1e-5);
    /* and no better than the grid's best allows within one fine cell */
    assert_true(b->objective <= g2.best + 2 * slack + 1e-9);
    /* the same design to 1e-4 of each variable's range (the final grid's
     * cells are some 1e-6 of the range; along the active fatigue limit the
     * best grid point may sit a few cells off the vertex) */
    for (int d = 0; d < 2; d++)
        assert_close(b->x[d], g2.x[d], 1e-4 * (p->opt.var[d].max - p->opt.var[d].min));
    /* the reported objective is the evaluator's at the reported x */
    double f;
    assert_true(eval_at(p, b->x, &f, NULL, NULL));
    assert_true(f == b->objective);
    /* the best optimum is the best start's */
    assert_true(r->n_optima >= 1);
    assert_true(r->optima[0].objective == b->objective);

    /* the vertex: the fatigue limit of the file (1.5) active in the
     * re-analysed design, beta on its upper bound */
    dva_problem *bp = malloc(sizeof *bp);
    dva_analysis *a = malloc(sizeof *a);
    double c[DVA_MAX_CONSTRAINTS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_true(bp && a);
    if (dva_optimise_best(p, r, bp, a, c, &ctx) != DVA_OK)
        fail_msg("dva_optimise_best: %s", dva_ctx_message(&ctx));
    assert_true(a->abs[0].has_beam);
    tu_assert_rel(a->abs[0].fatigue_sf, 1.5, 1e-6, "fatigue limit active");
    assert_true(a->abs[0].fatigue_sf >= 1.5 * (1 - 1e-9));
    assert_close(b->x[1], p->opt.var[1].max,
                 1e-6 * (p->opt.var[1].max - p->opt.var[1].min));
    free(a);
    free(bp);
    result_free(r);
    free(p);
}

/* ---- 2. the reported optimum is feasible when re-analysed -------------- */

/* Issue 12: local optima are told apart in unit-scaled design space. Two
 * designs within DVA_OPTIMA_TOL of every variable's bound range are one
 * optimum whatever their objectives (the 8th digit); twice that apart in
 * one variable they are two, unless their objectives agree to 1e-7. After
 * a run, no two listed optima are one, and every feasible start is counted
 * in exactly one. */
static void test_optima_clustered(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    int n = p->opt.n_var;
    double x[DVA_MAX_VARIABLES], y[DVA_MAX_VARIABLES];
    for (int i = 0; i < n; i++)
        x[i] = y[i] = 0.5 * (p->opt.var[i].min + p->opt.var[i].max);
    double range = p->opt.var[n - 1].max - p->opt.var[n - 1].min;
    y[n - 1] += 0.5 * DVA_OPTIMA_TOL * range;
    assert_true(dva_optimise_same_optimum(p, x, 60.0, y, 60.000001));
    y[n - 1] = x[n - 1] + 2 * DVA_OPTIMA_TOL * range;
    assert_false(dva_optimise_same_optimum(p, x, 60.0, y, 60.001));
    assert_true(dva_optimise_same_optimum(p, x, 60.0, y, 60.0 * (1 + 1e-9)));

    p->opt.starts = 16;
    dva_opt_result *r = run(p, 0);
    int feasible = 0, counted = r->n_optima_dropped;
    for (int s = 0; s < r->n_starts; s++)
        feasible += r->starts[s].feasible;
    for (int k = 0; k < r->n_optima; k++) {
        counted += r->optima[k].count;
        for (int l = 0; l < k; l++)
            assert_false(dva_optimise_same_optimum(p, r->optima[k].x,
                r->optima[k].objective, r->optima[l].x, r->optima[l].objective));
        if (k > 0)
            assert_true(r->optima[k].objective <= r->optima[k - 1].objective);
    }
    assert_int_equal(counted, feasible);
    result_free(r);
    free(p);
}

static void test_best_feasible_reanalysed(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    p->opt.starts = 8;
    dva_opt_result *r = run(p, 0);
    assert_true(r->feasible);
    const dva_start_result *b = &r->starts[r->best];

    dva_problem *bp = malloc(sizeof *bp), *q = malloc(sizeof *q);
    dva_analysis *a = malloc(sizeof *a), *a2 = malloc(sizeof *a2);
    double c[DVA_MAX_CONSTRAINTS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_true(bp && q && a && a2);
    if (dva_optimise_best(p, r, bp, a, c, &ctx) != DVA_OK)
        fail_msg("dva_optimise_best: %s", dva_ctx_message(&ctx));
    for (int k = 0; k < r->n_con; k++)
        if (!(c[k] <= 0.0))
            fail_msg("constraint %s: %g", r->con_name[k], c[k]);

    /* write the best design, load it back, analyse it afresh */
    tu_read_back(bp, q);
    if (dva_analysis_run(q, a2, &ctx) != DVA_OK)
        fail_msg("analysis: %s", dva_ctx_message(&ctx));

    /* the file holds the reported design exactly, and every other field
     * of the problem written */
    for (int k = 0; k < p->opt.n_var; k++) {
        const dva_variable *v = &p->opt.var[k];
        double got = *dva_absorber_field(&q->abs[v->absorber], v->key);
        if (got != b->x[k])
            fail_msg("%s: %.17g written, %.17g reported", v->key, got, b->x[k]);
    }
    tu_assert_same_problem(bp, q);
    /* the limits the design must meet are the original problem's, not
     * whatever the file says */
    const dva_limits *L = &p->opt.limits;
    assert_true(L->has_fatigue_sf_min && L->has_yield_sf_min);
    for (int i = 0; i < q->n_abs; i++) {
        const dva_absorber *ab = &q->abs[i];
        const dva_absorber_result *ar = &a2->abs[i];
        assert_true(ar->has_beam);
        if (!(ar->fatigue_sf >= L->fatigue_sf_min))
            fail_msg("%s fatigue_sf %.17g < %g", ab->name, ar->fatigue_sf,
                     L->fatigue_sf_min);
        if (!(ar->yield_sf >= L->yield_sf_min))
            fail_msg("%s yield_sf %.17g < %g", ab->name, ar->yield_sf,
                     L->yield_sf_min);
        /* the block lies on the beam, the beam on its host */
        assert_true(ab->mass_position - ab->tip_length / 2 >= 0.0);
        assert_true(ab->mass_position + ab->tip_length / 2 <= ab->beam_length);
        assert_true(ab->position + ab->beam_length
                    <= q->arm.seg[ab->segment].length);
        /* the same figures as dva_optimise_best's own analysis */
        assert_true(ar->fatigue_sf == a->abs[i].fatigue_sf);
    }
    double red = a2->resp.reduction[q->opt.joint];
    if (red != b->objective)
        fail_msg("re-analysed reduction %.17g, reported %.17g", red, b->objective);
    assert_true(a->resp.reduction[p->opt.joint] == b->objective);

    free(bp);
    free(q);
    free(a);
    free(a2);
    result_free(r);
    free(p);
}

/* ---- 3. the same outcome for any thread count ------------------------ */

/* p's multistart with 2 and 3 threads is bit for bit the serial one's;
 * returns the serial result. */
static dva_opt_result *assert_thread_free(const dva_problem *p)
{
    dva_opt_result *r1 = run(p, 1);
    for (int t = 2; t <= 3; t++) {
        dva_opt_result *rt = run(p, t);
        assert_int_equal(rt->n_starts, r1->n_starts);
        assert_memory_equal(rt->starts, r1->starts,
                            sizeof(dva_start_result) * r1->n_starts);
        assert_int_equal(rt->best, r1->best);
        assert_int_equal(rt->feasible, r1->feasible);
        assert_int_equal(rt->evaluations, r1->evaluations);
        assert_int_equal(rt->n_optima, r1->n_optima);
        assert_memory_equal(rt->optima, r1->optima,
                            sizeof(dva_local_optimum) * r1->n_optima);
        result_free(rt);
    }
    return r1;
}

static void test_threads_deterministic(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    dva_opt_result *r1 = assert_thread_free(p);
    /* the starts do not all end alike, or the comparison says little */
    int differ = 0;
    for (int s = 1; s < r1->n_starts; s++)
        differ += r1->starts[s].evaluations != r1->starts[0].evaluations;
    assert_true(differ > 0);
    result_free(r1);
    free(p);
}

/* The same where the start-up limit binds (above the free optimum's
 * start-up yield factors, 3.45 and 3.49 in results/gebai2016-design): the
 * time-domain modes are warm-started from a workspace's last design, so
 * each start must begin cold, or its last bits depend on which start its
 * thread ran before. */
static void test_threads_deterministic_startup(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    p->opt.starts = 6;
    p->opt.limits.transient_yield_sf_min = 3.8;
    dva_opt_result *r1 = assert_thread_free(p);
    double f, c[DVA_MAX_CONSTRAINTS];
    int n_con, bound = 0;
    assert_true(r1->feasible);
    eval_at(p, r1->starts[r1->best].x, &f, c, &n_con);
    for (int k = 0; k < n_con; k++)
        bound += strstr(r1->con_name[k], "transient_yield_sf") && c[k] > -1e-6;
    assert_true(bound > 0);
    result_free(r1);
    free(p);
}

/* ---- 4. contradictory constraints ------------------------------------ */

static void check_infeasible(const dva_problem *p, const char *name)
{
    dva_opt_result *r = run(p, 1);
    const dva_start_result *b = &r->starts[r->best];
    assert_int_equal(r->feasible, 0);
    for (int s = 0; s < r->n_starts; s++)
        assert_int_equal(r->starts[s].feasible, 0);
    assert_in_range(b->worst, 0, r->n_con - 1);
    assert_true(b->violation > 0.0);
    if (!strstr(r->con_name[b->worst], name) || !strstr(r->least_violated, name))
        fail_msg("least violated \"%s\" (%s), want \"%s\"", r->least_violated,
                 r->con_name[b->worst], name);
    /* re-evaluated: that constraint is the worst and is violated */
    double f, c[DVA_MAX_CONSTRAINTS];
    int n;
    assert_false(eval_at(p, b->x, &f, c, &n));
    assert_int_equal(n, r->n_con);
    assert_true(c[b->worst] == b->violation);
    print_message("%s\n", r->least_violated);
    for (int k = 0; k < n; k++)
        assert_true(c[k] <= c[b->worst]);
    result_free(r);
}

static void test_infeasible_yield(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(SINGLE);
    p->opt.limits.has_yield_sf_min = 1;
    p->opt.limits.yield_sf_min = 1e6;
    /* no point of a 40 x 40 grid meets it */
    for (int i = 0; i < 40; i++)
        for (int j = 0; j < 40; j++) {
            double x[2], f;
            for (int d = 0; d < 2; d++)
                x[d] = p->opt.var[d].min
                     + (p->opt.var[d].max - p->opt.var[d].min) * (d ? j : i) / 39;
            assert_false(eval_at(p, x, &f, NULL, NULL));
        }
    check_infeasible(p, "yield_sf");
    free(p);
}

static void test_infeasible_mass(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(SINGLE);
    /* device + copper block + steel beam, none of them a variable here */
    double fixed = 0.052 + 8900.0 * 0.0224 * 0.023 * 0.023
                 + 7800.0 * 0.090 * 0.024 * 0.0003;
    assert_close(dva_optimise_added_mass(p), fixed, 1e-12);
    p->opt.limits.has_max_added_mass = 1;
    p->opt.limits.max_added_mass = 0.1;
    check_infeasible(p, "added mass");
    free(p);
}

/* ---- 5. seeds --------------------------------------------------------- */

static void test_seed(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(SINGLE);
    /* same seed, same run */
    dva_opt_result *a = run(p, 1), *a2 = run(p, 1);
    assert_memory_equal(a->starts, a2->starts, sizeof(dva_start_result) * a->n_starts);
    result_free(a2);
    /* other seeds: the same best design */
    for (unsigned long seed = 2; seed <= 3; seed++) {
        p->opt.seed = seed;
        dva_opt_result *b = run(p, 1);
        assert_true(b->feasible);
        assert_close(b->starts[b->best].objective, a->starts[a->best].objective,
                     1e-7 * fabs(a->starts[a->best].objective));
        for (int k = 0; k < 2; k++)
            assert_close(b->starts[b->best].x[k], a->starts[a->best].x[k],
                         1e-6 * (p->opt.var[k].max - p->opt.var[k].min));
        result_free(b);
    }
    result_free(a);

    /* Start points: a local search cut short at 20 evaluations ends near
     * where it began. Start 0 is the file's design under any seed; the
     * others move with the seed, and repeat with it. */
    strcpy(p->opt.algorithm, "LN_COBYLA");
    p->opt.max_evaluations = 20L * p->opt.starts;
    dva_opt_result *s[3];
    for (int k = 0; k < 3; k++) {
        p->opt.seed = k == 2 ? 1 : (unsigned long)k + 1;
        s[k] = run(p, 1);
    }
    assert_memory_equal(s[0]->starts, s[2]->starts,
                        sizeof(dva_start_result) * s[0]->n_starts);
    assert_memory_equal(&s[0]->starts[0], &s[1]->starts[0], sizeof(dva_start_result));
    for (int i = 1; i < s[0]->n_starts; i++)
        if (s[0]->starts[i].x[0] == s[1]->starts[i].x[0]
            && s[0]->starts[i].x[1] == s[1]->starts[i].x[1])
            fail_msg("start %d ends at the same point under seeds 1 and 2", i);
    for (int k = 0; k < 3; k++)
        result_free(s[k]);
    free(p);
}

/* ---- 6. subproblems --------------------------------------------------- */

static void test_subproblem(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN), *sub = malloc(sizeof *sub);
    dva_analysis *an = malloc(sizeof *an);
    assert_true(sub && an);
    assert_int_equal(p->n_abs, 2);
    assert_int_equal(p->opt.n_var, 8);
    for (int keep = 0; keep < 2; keep++) {
        int mask[2] = {keep == 0, keep == 1};
        dva_optimise_subproblem(p, mask, sub);
        assert_int_equal(sub->n_abs, 1);
        assert_memory_equal(&sub->abs[0], &p->abs[keep], sizeof(dva_absorber));
        assert_int_equal(sub->opt.n_var, 4);
        for (int k = 0; k < 4; k++) {
            const dva_variable *v = &sub->opt.var[k], *w = &p->opt.var[4 * keep + k];
            assert_int_equal(w->absorber, keep);
            assert_int_equal(v->absorber, 0);
            assert_string_equal(v->key, w->key);
            assert_true(v->min == w->min && v->max == w->max);
        }
        /* it evaluates as a one-absorber problem: the file's 5 limits
         * (fatigue, yield, start-up yield, beam mode, linearity) + 3
         * geometry constraints, the objective that of its own analysis */
        double x[4], f;
        int n;
        for (int k = 0; k < 4; k++)
            x[k] = *dva_absorber_field(&sub->abs[0], sub->opt.var[k].key);
        eval_at(sub, x, &f, NULL, &n);
        assert_int_equal(n, 8);
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        assert_int_equal(dva_analysis_run(sub, an, &ctx), DVA_OK);
        assert_close(f, an->resp.reduction[sub->opt.joint], 1e-9);
    }
    free(an);
    free(sub);
    free(p);
}

/* ---- 7. added mass ---------------------------------------------------- */

static void test_added_mass(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN), *q = malloc(sizeof *q);
    assert_non_null(q);
    double blocks = 8900.0 * (0.0224 * 0.023 * 0.023 + 0.024 * 0.020 * 0.020);
    double beams = 7800.0 * (0.090 * 0.024 * 0.0003 + 0.075 * 0.018 * 0.0003);
    assert_close(dva_optimise_added_mass(p), 0.052 + blocks + beams, 1e-12);
    /* a design moves the beams' mass only */
    double x[8] = {0.1, 0.03, 0.05, 0.01, 0.05, 0.01, 0.03, 0.01};
    dva_optimise_apply(p, x, q);
    beams = 7800.0 * (0.1 * 0.03 * 0.0003 + 0.05 * 0.01 * 0.0003);
    assert_close(dva_optimise_added_mass(q), 0.052 + blocks + beams, 1e-12);
    /* no absorber, no device */
    q->n_abs = 0;
    assert_close(dva_optimise_added_mass(q), 0.0, 0.0);
    free(q);
    free(p);
}

/* ---- 7b. a round trip of every field ---------------------------------- */

/* DESIGN with every optional key set to something other than its default
 * (and no angle: see the next test), written and read back. */
static void test_write_round_trip_every_field(void **state)
{
    (void)state;
    static const dva_override ov[] = {
        {"description", "round trip: \"quotes\" and \\ backslash"},
        {"excitation.1.frequency", "4.321"},
        {"excitation.2.amplitude", "0.6180339887498949"},
        {"materials.steel301.temperature_c", "35.5"},
        {"materials.steel301.reliability", "0.95"},
        {"materials.steel301.endurance_limit", "401.3e6"},
        {"materials.steel301.surface", "ground"},
        {"fatigue.method", "gebai2016"},
        {"absorbers.absorber2.stiffness_model", "gebai2016"},
        {"optimize.objective.measure", "band"},
        {"optimize.objective.joint", "elbow"},
        {"optimize.constraints.max_added_mass", "0.654321"},
        {"optimize.algorithm", "LN_COBYLA"},
        {"optimize.starts", "3"},
        {"optimize.seed", "12345"},
        {"optimize.max_evaluations", "777"},
        {"optimize.xtol_rel", "3.3e-7"},
        {"pareto.constraint", "max_added_mass"},
        {"pareto.from", "0.25"},
        {"pareto.to", "0.4"},
        {"pareto.points", "4"},
    };
    /* what --set cannot do, by editing the text: elbow damping instead of
     * beta, a band block */
    char *text = tu_read_file(DESIGN, NULL);
    const char *from = "stiffness = 70.0;  beta = 0.002;";
    char *at = strstr(text, from);
    assert_non_null(at);
    memcpy(at, "stiffness = 70.0;  damping=0.37;", strlen(from));
    const char *obj = "measure = \"peak\"; };\n";
    at = strstr(text, obj);
    assert_non_null(at);
    at += strlen(obj);
    char in[] = "/tmp/dva-test-rt-in-XXXXXX";
    FILE *f = tu_temp_file(in);
    fprintf(f, "%.*s  band = { half_width_hz = 0.123456789; points = 7; };\n%s",
            (int)(at - text), text, at);
    assert_int_equal(fclose(f), 0);
    free(text);

    dva_problem *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    assert_true(a && b);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_load_with(in, ov, sizeof ov / sizeof *ov, a, &ctx) != DVA_OK)
        fail_msg("load: %s", dva_ctx_message(&ctx));
    unlink(in);
    /* the premises: the values took */
    assert_false(a->arm.mus[1].use_beta);
    assert_true(a->arm.mus[1].damping == 0.37);
    assert_int_equal(a->exc[1].mode, 0);
    assert_true(a->exc[1].freq_hz == 4.321);
    assert_true(a->mat[0].endurance_limit == 401.3e6);
    assert_string_equal(a->fatigue_method, "gebai2016");
    assert_int_equal(a->opt.measure, DVA_MEASURE_BAND);
    assert_true(a->opt.limits.has_max_added_mass);
    assert_true(a->opt.band_points == 7 && a->opt.band_half_width_hz == 0.123456789);
    assert_int_equal(a->opt.joint, 1);
    assert_int_equal(a->pareto.limit, DVA_LIMIT_MAX_MASS);
    /* tip given by mass on absorber 1 */
    a->abs[0].tip_material = -1;
    a->abs[0].tip_mass = 0.1003;
    a->abs[0].tip_width = a->abs[0].tip_height = 0.0; /* as the parser leaves them */
    /* and a design: the variables moved off the file's values */
    double x[DVA_MAX_VARIABLES];
    for (int k = 0; k < a->opt.n_var; k++)
        x[k] = a->opt.var[k].min + (a->opt.var[k].max - a->opt.var[k].min) / 3.0;
    dva_problem *d = malloc(sizeof *d);
    assert_non_null(d);
    dva_optimise_apply(a, x, d);

    char out[] = "/tmp/dva-test-rt-out-XXXXXX";
    f = tu_temp_file(out);
    assert_int_equal(dva_problem_write(d, f, &ctx), DVA_OK);
    assert_int_equal(fclose(f), 0);
    if (dva_problem_load(out, b, &ctx) != DVA_OK)
        fail_msg("reload: %s", dva_ctx_message(&ctx));
    unlink(out);
    tu_assert_same_problem(d, b);
    free(d);
    free(b);
    free(a);
}

/* The angles a file gives in degrees (posture_deg, phase_deg,
 * max_angle_deg) read back to the same radians: values whose
 * deg -> rad -> deg -> rad trip is not the identity in double arithmetic
 * (75 and 150 deg, 69 deg, 17.3 deg among them). */
static void test_write_round_trip_angles(void **state)
{
    (void)state;
    static const double deg[] = {75.0, 150.0, 69.0, 17.3, 30.0, 90.0};
    int bad = 0;
    for (size_t k = 0; k < sizeof deg / sizeof *deg; k++) {
        char v[32];
        snprintf(v, sizeof v, "%.17g", deg[k]);
        const dva_override ov[] = {
            {"arm.posture_deg.1", v},
            {"excitation.1.phase_deg", v},
            {"optimize.constraints.max_angle_deg", v},
        };
        dva_problem *a = malloc(sizeof *a), *b = malloc(sizeof *b);
        assert_true(a && b);
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        if (dva_problem_load_with(DESIGN, ov, 3, a, &ctx) != DVA_OK)
            fail_msg("load: %s", dva_ctx_message(&ctx));
        /* the parser's own conversion */
        assert_true(a->arm.posture[1] == deg[k] * M_PI / 180.0);
        assert_true(a->opt.limits.has_max_angle);
        tu_read_back(a, b);
        const double got[3] = {b->arm.posture[1], b->exc[1].phase,
                               b->opt.limits.max_angle},
                     want[3] = {a->arm.posture[1], a->exc[1].phase,
                                a->opt.limits.max_angle};
        static const char *const what[3] = {"posture_deg", "phase_deg",
                                            "max_angle_deg"};
        for (int m = 0; m < 3; m++)
            if (got[m] != want[m]) {
                print_message("%s = %g: written %.17g rad, read back %.17g\n",
                              what[m], deg[k], want[m], got[m]);
                bad++;
            }
        /* everything else the same too */
        b->arm.posture[1] = a->arm.posture[1];
        b->exc[1].phase = a->exc[1].phase;
        b->opt.limits.max_angle = a->opt.limits.max_angle;
        tu_assert_same_problem(a, b);
        free(b);
        free(a);
    }
    if (bad)
        fail_msg("%d angles do not read back to the radians written", bad);
}

/* ---- 7c. constraint values by hand ----------------------------------- */

/* The constraint names of p (a one-start run cut at 2 evaluations). */
static void constraint_names(const dva_problem *p, dva_opt_result *r)
{
    dva_problem *q = malloc(sizeof *q);
    assert_non_null(q);
    *q = *p;
    q->opt.starts = 1;
    q->opt.max_evaluations = 2;
    strcpy(q->opt.algorithm, "LN_COBYLA");
    dva_opt_options o = {.threads = 1};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_optimise_run(q, &o, r, &ctx) != DVA_OK)
        fail_msg("dva_optimise_run: %s", dva_ctx_message(&ctx));
    free(q);
}

/* Each value dva_optimise_evaluate returns against limit/achieved - 1 (and
 * achieved/limit - 1 for the upper limits) from dva_analysis_run of the
 * same design, the beam mode and the geometry and mass from the
 * dimensions by hand. */
static void check_constraints_at(const dva_problem *p, const double *x,
                                 const dva_opt_result *names)
{
    dva_problem *d = malloc(sizeof *d);
    dva_analysis *a = malloc(sizeof *a);
    assert_true(d && a);
    dva_optimise_apply(p, x, d);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_analysis_run(d, a, &ctx) != DVA_OK)
        fail_msg("analysis: %s", dva_ctx_message(&ctx));
    double f, c[DVA_MAX_CONSTRAINTS];
    int n = -1;
    if (dva_optimise_evaluate(p, x, &f, c, &n, &ctx) != DVA_OK)
        fail_msg("evaluate: %s", dva_ctx_message(&ctx));
    const dva_limits *L = &p->opt.limits;
    assert_true(L->has_fatigue_sf_min && L->has_yield_sf_min && L->has_max_angle
                && L->has_max_added_mass && L->has_beam_mode_ratio_min
                && L->has_transient_yield_sf_min && L->has_linearity_error_max_pct);
    /* 9 per beam absorber, and the mass */
    assert_int_equal(n, 9 * d->n_abs + 1);
    assert_int_equal(names->n_con, n);
    tu_assert_close(f, a->resp.reduction[p->opt.joint], 1e-9, "objective");
    double top = 0;
    for (int k = 0; k < a->sys.exc.n_freq; k++)
        top = fmax(top, a->exc_hz[k]);
    double mass = 0.052;
    int matched[DVA_MAX_CONSTRAINTS] = {0};
    for (int i = 0; i < d->n_abs; i++) {
        const dva_absorber *ab = &d->abs[i];
        const dva_absorber_result *ar = &a->abs[i];
        assert_true(ar->has_beam);
        double L_b = ab->beam_length, w = ab->beam_width, t = ab->beam_thickness;
        double mb = 7800.0 * L_b * w * t;
        double tip = 8900.0 * ab->tip_length * ab->tip_width * ab->tip_height;
        mass += mb + tip;
        double fb = 3.5160 * sqrt(189.6e9 * w * t * t * t / 12 / (mb * L_b * L_b * L_b))
                  / (2 * M_PI);
        tu_assert_rel(ar->beam_frequency_hz, fb, 1e-12, "beam mode by hand");
        double host = d->arm.seg[ab->segment].length, h = ab->tip_length / 2;
        struct {
            const char *kind;
            double want;
        } want[9] = {
            {"fatigue_sf", L->fatigue_sf_min / ar->fatigue_sf - 1},
            {" yield_sf", L->yield_sf_min / ar->yield_sf - 1},
            {"transient_yield_sf",
             L->transient_yield_sf_min / ar->transient_yield_sf - 1},
            {"angle_peak_deg", ar->angle_peak / L->max_angle - 1},
            {"beam mode", L->beam_mode_ratio_min * top / fb - 1},
            {"clamp end", (h - ab->mass_position) / L_b},
            {"free end", (ab->mass_position + h - L_b) / L_b},
            {"fits on its host", (ab->position + L_b - host) / host},
            /* the elastica's, by dva_analysis_absorber_beam (test_beam.c
             * checks the elastica itself) */
            {"linearity", isfinite(ar->linearity_error_pct)
                              ? fabs(ar->linearity_error_pct)
                                    / L->linearity_error_max_pct - 1
                              : 100.0},
        };
        for (int m = 0; m < 9; m++) {
            int hit = -1;
            for (int k = 0; k < n; k++)
                if (strncmp(names->con_name[k], ab->name, strlen(ab->name)) == 0
                    && names->con_name[k][strlen(ab->name)] == ' '
                    && strstr(names->con_name[k], want[m].kind)) {
                    if (hit >= 0)
                        fail_msg("two constraints match %s %s", ab->name,
                                 want[m].kind);
                    hit = k;
                }
            if (hit < 0)
                fail_msg("no constraint %s %s", ab->name, want[m].kind);
            matched[hit]++;
            char what[160];
            snprintf(what, sizeof what, "%s", names->con_name[hit]);
            tu_assert_close(c[hit], want[m].want, 1e-9, what);
        }
    }
    tu_assert_rel(dva_optimise_added_mass(d), mass, 1e-12, "added mass by hand");
    for (int k = 0; k < n; k++)
        if (!matched[k]) {
            assert_non_null(strstr(names->con_name[k], "added mass"));
            tu_assert_close(c[k], mass / L->max_added_mass - 1, 1e-12,
                            names->con_name[k]);
            matched[k] = 1;
        }
    free(a);
    free(d);
}

static void test_constraint_values_by_hand(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    p->opt.limits.has_max_angle = 1;
    p->opt.limits.max_angle = 40.0 * M_PI / 180.0;
    p->opt.limits.has_linearity_error_max_pct = 1;
    p->opt.limits.linearity_error_max_pct = 5.0;
    p->opt.limits.has_max_added_mass = 1;
    p->opt.limits.max_added_mass = 0.25;
    dva_opt_result *names = calloc(1, sizeof *names);
    assert_non_null(names);
    constraint_names(p, names);
    double x[DVA_MAX_VARIABLES];
    /* the file's design, the box centre and a point near the low corner */
    for (int k = 0; k < p->opt.n_var; k++)
        x[k] = *dva_absorber_field(&p->abs[p->opt.var[k].absorber],
                                   p->opt.var[k].key);
    check_constraints_at(p, x, names);
    for (int k = 0; k < p->opt.n_var; k++)
        x[k] = 0.5 * (p->opt.var[k].min + p->opt.var[k].max);
    check_constraints_at(p, x, names);
    for (int k = 0; k < p->opt.n_var; k++)
        x[k] = p->opt.var[k].min + 0.1 * (p->opt.var[k].max - p->opt.var[k].min);
    check_constraints_at(p, x, names);
    result_free(names);
    free(p);
}

/* ---- 7d. the angle limit, the rms measure ----------------------------- */

/* SINGLE without its fatigue limit and with max_angle_deg = 20: the
 * unconstrained optimum swings wider (checked), so the limit binds and the
 * optimum's re-analysed angle peak sits on it. */
static void test_max_angle_binds(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(SINGLE);
    p->opt.limits.has_fatigue_sf_min = 0;
    const double limit = 20.0 * M_PI / 180.0;
    dva_problem *bp = malloc(sizeof *bp);
    dva_analysis *a = malloc(sizeof *a);
    double c[DVA_MAX_CONSTRAINTS];
    assert_true(bp && a);

    dva_opt_result *r0 = run_best(p, bp, a, c);
    assert_true(r0->feasible);
    double free_angle = a->abs[0].angle_peak, free_obj = r0->starts[r0->best].objective;
    if (!(free_angle > 1.2 * limit))
        fail_msg("premise: the free optimum swings %g deg", free_angle * 180 / M_PI);
    result_free(r0);

    p->opt.limits.has_max_angle = 1;
    p->opt.limits.max_angle = limit;
    dva_opt_result *r = run_best(p, bp, a, c);
    assert_true(r->feasible);
    tu_assert_rel(a->abs[0].angle_peak, limit, 1e-6, "angle peak on the limit");
    assert_true(a->abs[0].angle_peak <= limit * (1 + 1e-9));
    /* the reported objective is the design's reduction, and the limit costs */
    const dva_start_result *b = &r->starts[r->best];
    tu_assert_close(b->objective, a->resp.reduction[p->opt.joint], 1e-9,
                    "objective = reduction");
    assert_true(b->objective < free_obj);
    result_free(r);
    free(a);
    free(bp);
    free(p);
}

/* transient_yield_sf_min binds: above the free optimum's start-up yield
 * factors, the optimum sits on the limit, judged again by a dense (5 kHz)
 * simulation from rest and the clamp stress by hand, and costs reduction. */
static void test_transient_yield_binds(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    dva_problem *bp = malloc(sizeof *bp);
    dva_analysis *a = malloc(sizeof *a);
    double c[DVA_MAX_CONSTRAINTS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_true(bp && a);
    p->opt.starts = 4;
    dva_opt_result *r0 = run_best(p, bp, a, c);
    double free_obj = r0->starts[r0->best].objective, lowest = INFINITY;
    for (int i = 0; i < bp->n_abs; i++)
        lowest = fmin(lowest, a->abs[i].transient_yield_sf);
    result_free(r0);
    const double limit = 1.1 * lowest;
    p->opt.limits.transient_yield_sf_min = limit;
    dva_opt_result *r = run_best(p, bp, a, c);
    assert_true(r->feasible);
    dva_system *sys = tu_problem_system(bp);
    dva_td_options o = {DVA_TD_EXACT, 30.0, 5000.0, 0.0, 0.0, 1};
    dva_td_run run_;
    assert_int_equal(dva_timedomain_simulate(sys, &o, &run_, &ctx), DVA_OK);
    double worst = INFINITY;
    for (int i = 0; i < bp->n_abs; i++) {
        const dva_absorber *ab = &bp->abs[i];
        double top = 0.0, w = ab->beam_width, t = ab->beam_thickness;
        for (int k = 0; k < run_.n_t; k++)
            top = fmax(top, fabs(run_.q[k * run_.n_dof + run_.n_arm + i]));
        double sigma = sys->pend[i].stiffness * top * (t / 2) / (w * t * t * t / 12);
        double sf = bp->mat[ab->beam_material].Sy / sigma;
        assert_true(sf >= limit * (1 - 1e-3));
        worst = fmin(worst, sf);
    }
    tu_assert_rel(worst, limit, 1e-3, "lowest start-up yield factor on the limit");
    assert_true(r->starts[r->best].objective < free_obj);
    dva_td_run_free(&run_);
    free(sys);
    result_free(r);
    free(a);
    free(bp);
    free(p);
}

/* The rms measure: the objective is 100 (1 - rms/rms0) at the objective
 * joint in dva_analysis_run of the best design, and no worse there than
 * the peak-optimal design scored the rms way. */
static void test_rms_measure(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(SINGLE);
    dva_problem *bp = malloc(sizeof *bp);
    dva_analysis *a = malloc(sizeof *a);
    double c[DVA_MAX_CONSTRAINTS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_true(bp && a);
    int j = p->opt.joint;

    dva_opt_result *rp = run(p, 0); /* peak, as in the file */
    assert_int_equal(p->opt.measure, DVA_MEASURE_PEAK);
    double xpeak[DVA_MAX_VARIABLES];
    memcpy(xpeak, rp->starts[rp->best].x, sizeof xpeak);
    result_free(rp);

    p->opt.measure = DVA_MEASURE_RMS;
    dva_opt_result *r = run(p, 0);
    assert_true(r->feasible);
    const dva_start_result *b = &r->starts[r->best];
    if (dva_optimise_best(p, r, bp, a, c, &ctx) != DVA_OK)
        fail_msg("dva_optimise_best: %s", dva_ctx_message(&ctx));
    double want = 100.0 * (1.0 - a->resp.rms[j] / a->resp.rms0[j]);
    tu_assert_close(b->objective, want, 1e-9 * fabs(want), "rms objective");
    /* it is not the peak reduction */
    assert_true(fabs(b->objective - a->resp.reduction[j]) > 1e-6);
    double fpk;
    assert_true(eval_at(p, xpeak, &fpk, NULL, NULL));
    assert_true(b->objective >= fpk - 1e-6);
    result_free(r);
    free(a);
    free(bp);
    free(p);
}

/* ---- 8. the band measure ---------------------------------------------- */

/* Worst reduction over the band, by brute force with dva_eval_solve. */
static double band_brute(const dva_problem *p, const dva_system *sys)
{
    dva_eval *ev = tu_make_eval(sys);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    int j = p->opt.joint, n = p->opt.band_points;
    double hw = p->opt.band_half_width_hz, worst = INFINITY;
    for (int k = 0; k < sys->exc.n_freq; k++)
        for (int m = 0; m < n; m++) {
            double w = sys->exc.omega[k] + 2 * M_PI * hw * (2.0 * m / (n - 1) - 1.0);
            double complex x0[DVA_MAX_SEGMENTS], x[DVA_MAX_DOF];
            assert_int_equal(dva_eval_solve(ev, w, sys->exc.force[k], x0, x, &ctx),
                             DVA_OK);
            worst = fmin(worst, 100.0 * (1.0 - cabs(x[j]) / cabs(x0[j])));
        }
    dva_eval_destroy(ev);
    return worst;
}

static void check_band(const char *path)
{
    dva_problem *p = tu_load_problem(path);
    dva_system *sys = malloc(sizeof *sys);
    dva_analysis *an = malloc(sizeof *an);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_true(sys && an);
    double x[DVA_MAX_VARIABLES], fb;
    for (int k = 0; k < p->opt.n_var; k++)
        x[k] = *dva_absorber_field(&p->abs[p->opt.var[k].absorber],
                                   p->opt.var[k].key);
    assert_int_equal(dva_problem_system(p, sys, &ctx), DVA_OK);
    assert_int_equal(dva_analysis_run(p, an, &ctx), DVA_OK);
    assert_true(sys->exc.n_freq >= 2);
    int j = p->opt.joint;

    p->opt.measure = DVA_MEASURE_BAND;
    assert_int_equal(p->opt.band_points % 2, 1);
    eval_at(p, x, &fb, NULL, NULL);
    /* the band holds each excitation frequency: no better than the
     * reduction there (from the analysis's own response) */
    for (int k = 0; k < an->resp.n_freq; k++) {
        double single = 100.0 * (1.0 - cabs(an->resp.X[k][j])
                                 / cabs(an->resp.X0[k][j]));
        if (!(fb <= single + 1e-9))
            fail_msg("%s: band %.12g > %.12g at %g Hz", path, fb, single,
                     an->exc_hz[k]);
    }
    assert_close(fb, band_brute(p, sys), 1e-9);
    print_message("%s: band %.10g, at the excitation frequencies %.10g, %.10g\n",
                  path, fb, 100.0 * (1.0 - cabs(an->resp.X[0][j]) / cabs(an->resp.X0[0][j])),
                  100.0 * (1.0 - cabs(an->resp.X[1][j]) / cabs(an->resp.X0[1][j])));

    /* an even band (centre left out), wider */
    p->opt.band_points = 4;
    p->opt.band_half_width_hz = 0.5;
    eval_at(p, x, &fb, NULL, NULL);
    assert_close(fb, band_brute(p, sys), 1e-9);
    free(an);
    free(sys);
    free(p);
}

static void test_band_measure(void **state)
{
    (void)state;
    check_band(SINGLE);
    check_band(DESIGN);
}

/* report.h: a constraint is active within 1e-5 of its limit. A fatigue
 * limit of 1.5 met with 1.5 + 1e-6 is active; with 1.51 it is not. */
static void test_active_threshold(void **state)
{
    (void)state;
    assert_true(dva_report_active(1.5 / (1.5 + 1e-6) - 1.0));
    assert_true(dva_report_active(0.0));
    assert_false(dva_report_active(1.5 / 1.51 - 1.0));
    assert_false(dva_report_active(-2e-5));
}


/* ---- random tremor ------------------------------------------------------ */

#define RANDOM DVA_SOURCE_ROOT "/problems/gebai2016-random.cfg"

/* Issue 8's independent SciPy multistart (geometry limits only): designed
 * for the 0.5 Hz bands, the dual keeps about 61 % wrist rms reduction under
 * them, where the tone-optimal design keeps 39 %. The best random design
 * also meets its Dirlik and yield limits when re-analysed. */
static void test_random_optimum(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(RANDOM);
    p->opt.limits.has_fatigue_sf_min = p->opt.limits.has_yield_sf_min = 0;
    p->opt.limits.has_linearity_error_max_pct = 0;
    dva_opt_result *r = run(p, 0);
    assert_true(r->feasible);
    tu_assert_close(r->starts[r->best].objective, 61.0, 1.0, "band optimum");
    dva_opt_result_clear(r);
    free(r);

    dva_problem *t = tu_load_problem(DESIGN);
    t->opt.limits.has_fatigue_sf_min = t->opt.limits.has_yield_sf_min = 0;
    t->opt.limits.has_transient_yield_sf_min = 0;
    t->opt.limits.has_linearity_error_max_pct = 0;
    r = run(t, 0);
    dva_problem *bt = malloc(sizeof *bt);
    dva_optimise_apply(t, r->starts[r->best].x, bt);
    for (int i = 0; i < bt->n_exc; i++) { /* the tone optimum under bands */
        bt->exc[i].shape = DVA_SHAPE_GAUSSIAN;
        bt->exc[i].bandwidth_hz = 0.5;
    }
    dva_analysis *a = tu_analyse(bt);
    int w = dva_problem_joint(bt, "wrist");
    tu_assert_close(dva_analysis_reduction(&a->resp, DVA_MEASURE_RMS, w), 39.0,
                    1.0, "tone optimum under bands");
    dva_opt_result_clear(r);
    free(r);
    free(a);
    free(bt);
    free(t);

    /* with the limits: feasible, every constraint met afresh */
    free(p);
    p = tu_load_problem(RANDOM);
    p->opt.starts = 8;
    r = run(p, 0);
    assert_true(r->feasible);
    double c[DVA_MAX_CONSTRAINTS];
    dva_problem *bp = malloc(sizeof *bp);
    a = malloc(sizeof *a);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_optimise_best(p, r, bp, a, c, &ctx), DVA_OK);
    for (int k = 0; k < r->n_con; k++)
        if (!(c[k] <= 0.0))
            fail_msg("constraint %s: %g", r->con_name[k], c[k]);
    for (int i = 0; i < a->sys.n_abs; i++) {
        assert_true(a->abs[i].random);
        assert_true(a->abs[i].fatigue_sf >= 1.5 - 1e-9);
        assert_true(a->abs[i].life_hours > p->design_life_hours);
    }
    dva_opt_result_clear(r);
    free(r);
    free(a);
    free(bp);
    free(p);
}

/* A start-up limit needs tones: under bands the optimiser refuses it. */
/* optimum.json lists the starts that failed and why (start_errors),
 * which the stop reasons alone do not say: a run whose start 2 is marked
 * failed as fail_start leaves it. */
static void test_failed_starts_reported(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN), *bp = malloc(sizeof *bp);
    dva_analysis *a = malloc(sizeof *a);
    double c[DVA_MAX_CONSTRAINTS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_true(bp && a);
    p->opt.limits.has_transient_yield_sf_min = 0;
    p->opt.starts = 4;
    dva_opt_result *r = run(p, 0);
    assert_int_equal(dva_optimise_best(p, r, bp, a, c, &ctx), DVA_OK);
    json_t *doc = dva_report_optimum_json(p, r, bp, a, c);
    assert_int_equal(json_array_size(json_object_get(doc, "start_errors")), 0);
    json_decref(doc);
    dva_start_result *f = &r->starts[2];
    f->objective = NAN;
    f->violation = INFINITY;
    f->worst = -1;
    f->feasible = 0;
    snprintf(f->error, sizeof f->error, "absorber 1: a design it could not "
             "evaluate");
    doc = dva_report_optimum_json(p, r, bp, a, c);
    json_t *e = json_object_get(doc, "start_errors");
    assert_int_equal(json_array_size(e), 1);
    assert_int_equal(json_integer_value(json_object_get(json_array_get(e, 0),
                                                        "start")), 2);
    assert_string_equal(json_string_value(json_object_get(json_array_get(e, 0),
                                                          "error")), f->error);
    json_decref(doc);
    result_free(r);
    free(a);
    free(bp);
    free(p);
}

static void test_random_refuses_startup_limit(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    assert_true(p->opt.limits.has_transient_yield_sf_min);
    p->exc[0].shape = DVA_SHAPE_GAUSSIAN;
    p->exc[0].bandwidth_hz = 0.5;
    dva_opt_result *r = calloc(1, sizeof *r);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_optimise_run(p, NULL, r, &ctx), DVA_EINPUT);
    tu_assert_contains(ctx.msg, "transient_yield_sf_min");
    dva_opt_result_clear(r);
    free(r);
    free(p);
}

int main(void)
{
    gsl_set_error_handler_off();
#ifdef __GLIBC__
    /* the grid searches make some 200,000 one-off evaluators (a
     * dva_optimise_evaluate each, ~200 kB): keep glibc from returning the
     * heap top to the kernel after each (brk and page faults, not the
     * code under test, would dominate the run) */
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
#endif
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matches_fine_grid),
        cmocka_unit_test(test_best_feasible_reanalysed),
        cmocka_unit_test(test_optima_clustered),
        cmocka_unit_test(test_threads_deterministic),
        cmocka_unit_test(test_threads_deterministic_startup),
        cmocka_unit_test(test_infeasible_yield),
        cmocka_unit_test(test_infeasible_mass),
        cmocka_unit_test(test_seed),
        cmocka_unit_test(test_subproblem),
        cmocka_unit_test(test_added_mass),
        cmocka_unit_test(test_write_round_trip_every_field),
        cmocka_unit_test(test_write_round_trip_angles),
        cmocka_unit_test(test_constraint_values_by_hand),
        cmocka_unit_test(test_transient_yield_binds),
        cmocka_unit_test(test_max_angle_binds),
        cmocka_unit_test(test_rms_measure),
        cmocka_unit_test(test_band_measure),
        cmocka_unit_test(test_active_threshold),
        cmocka_unit_test(test_random_optimum),
        cmocka_unit_test(test_random_refuses_startup_limit),
        cmocka_unit_test(test_failed_starts_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
