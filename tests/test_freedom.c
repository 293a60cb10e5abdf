/* dva_free_ranges and dva_optimise_free: which variables an optimum
 * leaves free. Under the closed-form (Euler-Bernoulli, point mass)
 * stiffness 3EI/a^3 a beam's length enters neither the pendulum nor the
 * strength, only the beam mode and the geometry: at the design problem's
 * optimum each beam length is free from where the block reaches the beam's
 * tip (length = mass_position + tip_length / 2, the geometry constraint in
 * closed form) up to where the beam's own mode meets its limit; the
 * other variables move the objective. Under the beam as built ("fe") the
 * length sets the stiffness, so nothing is free. */
#include <math.h>
#include <stdio.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include <gsl/gsl_errno.h>

#include "dva/freedom.h"
#include "dva/optimise.h"

#include "testutil.h"

#define DESIGN DVA_SOURCE_ROOT "/problems/gebai2016-design.cfg"
#define DESIGN_FE DVA_SOURCE_ROOT "/problems/gebai2016-design-fe.cfg"

static dva_opt_result *optimise(const dva_problem *p)
{
    dva_opt_result *r = dva_opt_result_create();
    dva_opt_options o = {.threads = 1};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_non_null(r);
    if (dva_optimise_run(p, &o, r, &ctx) || dva_optimise_free(p, r, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    assert_true(r->feasible && r->has_free);
    return r;
}

static void eval(const dva_problem *p, const double *x, double *f, double *c)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_optimise_evaluate(p, x, f, c, NULL, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
}

/* Is x (variable i moved to v) another design: objective moved or a
 * constraint violated? */
static int differs(const dva_problem *p, const double *x, int i, double v,
                   double f0, int n_con)
{
    double y[DVA_MAX_VARIABLES], f, c[DVA_MAX_CONSTRAINTS];
    memcpy(y, x, sizeof y);
    y[i] = v;
    eval(p, y, &f, c);
    int bad = fabs(f - f0) > DVA_FREE_TOL * fmax(1.0, fabs(f0));
    for (int k = 0; k < n_con; k++)
        bad |= c[k] > 1e-12;
    return bad;
}

static void test_beam_lengths_free_under_closed_form(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    p->opt.starts = 4;
    dva_opt_result *r = optimise(p);
    const double *x = r->starts[r->best].x;
    double f0, c0[DVA_MAX_CONSTRAINTS];
    eval(p, x, &f0, c0);
    for (int i = 0; i < p->opt.n_var; i++) {
        const dva_variable *v = &p->opt.var[i];
        const dva_free_range *fr = &r->free[i];
        double span = v->max - v->min;
        if (strcmp(v->key, "beam.length") != 0) {
            assert_int_equal(fr->free, 0);
            assert_true(fr->lo == x[i] && fr->hi == x[i]);
            continue;
        }
        assert_int_equal(fr->free, 1);
        assert_true(fr->lo <= x[i] && x[i] <= fr->hi);
        assert_true(fr->hi - fr->lo > DVA_FREE_MIN * span);
        /* the low end: the block's far edge at the beam's tip */
        const dva_absorber *a = &p->abs[v->absorber];
        double mp = a->mass_position, half = a->tip_length / 2;
        for (int j = 0; j < p->opt.n_var; j++)
            if (p->opt.var[j].absorber == v->absorber
                && strcmp(p->opt.var[j].key, "mass_position") == 0)
                mp = x[j];
        tu_assert_rel(fr->lo, fmax(v->min, mp + half), 1e-8, "low end");
        /* both ends give the optimum's objective and meet every limit ... */
        double y[DVA_MAX_VARIABLES], f, c[DVA_MAX_CONSTRAINTS];
        for (int e = 0; e < 2; e++) {
            memcpy(y, x, sizeof y);
            y[i] = e ? fr->hi : fr->lo;
            eval(p, y, &f, c);
            assert_true(fabs(f - f0) <= DVA_FREE_TOL * fmax(1.0, fabs(f0)));
            for (int k = 0; k < r->n_con; k++)
                assert_true(c[k] <= fmax(c0[k], 0.0));
        }
        /* the high end, inside the bounds: where the beam's own mode (the
         * one figure here that the length moves) meets its limit */
        if (fr->hi < v->max) {
            char want[128];
            snprintf(want, sizeof want, "%s beam mode", a->name);
            memcpy(y, x, sizeof y);
            y[i] = fr->hi;
            eval(p, y, &f, c);
            int found = 0;
            for (int k = 0; k < r->n_con; k++)
                if (strstr(r->con_name[k], want)) {
                    found = 1;
                    assert_true(fabs(c[k]) <= 1e-6);
                }
            assert_true(found);
        }
        /* ... and just past an end inside the bounds the design differs */
        double past = 1e-6 * span;
        if (fr->lo - past > v->min)
            assert_true(differs(p, x, i, fr->lo - past, f0, r->n_con));
        if (fr->hi + past < v->max)
            assert_true(differs(p, x, i, fr->hi + past, f0, r->n_con));
    }
    dva_opt_result_destroy(r);
    free(p);
}

static void test_nothing_free_as_built(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN_FE);
    p->opt.starts = 2;
    dva_opt_result *r = optimise(p);
    for (int i = 0; i < p->opt.n_var; i++)
        assert_int_equal(r->free[i].free, 0);
    dva_opt_result_destroy(r);
    free(p);
}

/* An infeasible result gets no ranges; a problem without variables is
 * refused. */
static void test_edges(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    dva_opt_result *r = dva_opt_result_create();
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_non_null(r);
    r->best = -1;
    assert_int_equal(dva_optimise_free(p, r, &ctx), DVA_OK);
    assert_int_equal(r->has_free, 0);
    dva_free_range fr[DVA_MAX_VARIABLES];
    double x[DVA_MAX_VARIABLES] = {0};
    p->opt.n_var = 0;
    assert_int_equal(dva_free_ranges(p, x, fr, &ctx), DVA_EINPUT);
    tu_assert_contains(ctx.msg, "no design variables");
    dva_opt_result_destroy(r);
    free(p);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_beam_lengths_free_under_closed_form),
        cmocka_unit_test(test_nothing_free_as_built),
        cmocka_unit_test(test_edges),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
