/* Which design variables an optimum leaves free: a variable the objective
 * and every constraint ignore over a stretch around the optimum (a beam's
 * length under the closed-form stiffness 3EI/a^3, which enters only the
 * beam mode and the geometry) is not chosen by the model, only by where
 * the search stopped. */
#ifndef DVA_FREEDOM_H
#define DVA_FREEDOM_H

#include "dva/context.h"
#include "dva/problem.h"

/* The objective counts as unchanged within this of its value (relative to
 * max(1, |f|)), and a stretch as free when it spans more than
 * DVA_FREE_MIN of the variable's bound range. */
#define DVA_FREE_TOL 1e-9
#define DVA_FREE_MIN 1e-3

typedef struct {
    int free;      /* 1: [lo, hi] gives the same objective, every limit met */
    double lo, hi; /* design units (lo = hi = the value when not free) */
} dva_free_range;

/* For each design variable i of p at the feasible design x, the others held
 * at x: the stretch of x[i]'s values around x[i] over which the objective
 * stays within DVA_FREE_TOL of its value at x and every constraint is met
 * (one the optimum meets a hair outside, no worse than there), found in
 * 32 equal steps toward each bound and bisection at the ends (30 halvings
 * of a step). A variable with no such stretch wider than DVA_FREE_MIN of
 * its range gets free = 0 after two evaluations. out has p->opt.n_var entries. DVA_EINPUT without variables;
 * a design that cannot be evaluated ends a stretch (it is not an error). */
dva_status dva_free_ranges(const dva_problem *p, const double *x,
                           dva_free_range *out, dva_ctx *ctx);

struct dva_opt_result;

/* dva_free_ranges of r's best design into r->free (r->has_free = 1) when
 * r is feasible; nothing otherwise. For `dva optimize` (a few hundred
 * evaluations where a variable is free, two per variable elsewhere). */
dva_status dva_optimise_free(const dva_problem *p, struct dva_opt_result *r,
                             dva_ctx *ctx);

#endif
