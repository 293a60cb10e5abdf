#include "dva/freedom.h"

#include <math.h>

#include "dva/objective.h"
#include "dva/optimise.h"

/* Steps outward, then the bisections that place each end. */
#define FREE_STEPS 32
#define FREE_BISECT 30

/* The design x with variable i moved, judged against its values there. */
typedef struct {
    dva_objective *w;
    double x[DVA_MAX_VARIABLES];
    double f0, c0[DVA_MAX_CONSTRAINTS];
} probe;

/* Does x[i] = v give the optimum's objective, every constraint met and
 * none worse than at the optimum? A design that cannot be evaluated does
 * not (st stays DVA_OK); any other failure goes to st. */
static int same(probe *pr, int i, double v, dva_status *st)
{
    double f, c[DVA_MAX_CONSTRAINTS], keep = pr->x[i];
    pr->x[i] = v;
    dva_status s = dva_objective_evaluate(pr->w, pr->x, &f, c);
    pr->x[i] = keep;
    if (s) {
        if (s != DVA_ECOMPUTE)
            *st = s;
        return 0;
    }
    if (!(fabs(f - pr->f0) <= DVA_FREE_TOL * fmax(1.0, fabs(pr->f0))))
        return 0;
    for (int k = 0; k < pr->w->n_con; k++)
        if (!(c[k] <= fmax(pr->c0[k], 0.0)))
            return 0;
    return 1;
}

/* The end of variable i's stretch from x[i] toward bound `end` (one of its
 * bounds): FREE_STEPS equal steps while the design stays the same, then
 * bisection between the last same value and the first other. */
static double stretch_end(probe *pr, int i, double end, dva_status *st)
{
    double from = pr->x[i], in = from, step = (end - from) / FREE_STEPS;
    if (step == 0.0)
        return in;
    for (int k = 1; k <= FREE_STEPS; k++) {
        double v = k == FREE_STEPS ? end : from + k * step;
        if (!same(pr, i, v, st)) {
            double out = v;
            for (int b = 0; b < FREE_BISECT && !*st; b++) {
                double mid = 0.5 * (in + out);
                if (same(pr, i, mid, st))
                    in = mid;
                else
                    out = mid;
            }
            return in;
        }
        in = v;
    }
    return end;
}

/* Variable i's stretch into *r: a first look DVA_FREE_MIN of the range to
 * each side (most variables move the objective at once), the walk only
 * where that stays the same. */
static void one_range(probe *pr, const dva_variable *v, int i,
                      dva_free_range *r, dva_status *st)
{
    double x = pr->x[i], span = v->max - v->min, h = DVA_FREE_MIN * span;
    double lo = fmax(v->min, x - h), hi = fmin(v->max, x + h);
    int down = lo < x && same(pr, i, lo, st);
    int up = !*st && hi > x && same(pr, i, hi, st);
    r->lo = r->hi = x;
    if (down && !*st)
        r->lo = stretch_end(pr, i, v->min, st);
    if (up && !*st)
        r->hi = stretch_end(pr, i, v->max, st);
    r->free = !*st && r->hi - r->lo > h;
    if (!r->free)
        r->lo = r->hi = x;
}

dva_status dva_free_ranges(const dva_problem *p, const double *x,
                           dva_free_range *out, dva_ctx *ctx)
{
    int n = p->opt.n_var;
    if (!p->opt.present || n < 1)
        return dva_fail(ctx, DVA_EINPUT, "%s: no design variables", p->path);
    probe pr;
    if (!(pr.w = dva_objective_create(p, ctx)))
        return ctx->status;
    for (int i = 0; i < n; i++)
        pr.x[i] = x[i];
    dva_status st = dva_objective_evaluate(pr.w, pr.x, &pr.f0, pr.c0);
    for (int i = 0; !st && i < n; i++)
        one_range(&pr, &p->opt.var[i], i, &out[i], &st);
    if (st)
        dva_fail(ctx, st, "%s", pr.w->ctx.msg);
    dva_objective_destroy(pr.w);
    return st;
}

dva_status dva_optimise_free(const dva_problem *p, dva_opt_result *r,
                             dva_ctx *ctx)
{
    r->has_free = 0;
    if (r->best < 0 || !r->feasible)
        return DVA_OK;
    dva_status st = dva_free_ranges(p, r->starts[r->best].x, r->free, ctx);
    r->has_free = !st;
    return st;
}
