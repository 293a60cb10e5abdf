/* The optimiser's objective: a design vector -> the objective (reduction,
 * percent), the constraints (c <= 0 when met) and their gradients, on a
 * workspace made once per thread (no allocation per evaluation).
 *
 * The workspace's fields are the optimiser's (optimise.c reads the counts,
 * the cache and the failure state); other callers use the functions. */
#ifndef DVA_OBJECTIVE_H
#define DVA_OBJECTIVE_H

#include "dva/optimise.h"
#include "dva/beam.h"
#include "dva/timedomain.h"

typedef enum {
    DVA_CON_FATIGUE, DVA_CON_YIELD, DVA_CON_ANGLE, DVA_CON_BEAM_MODE, DVA_CON_BLOCK_IN, DVA_CON_BLOCK_OUT,
    DVA_CON_BEAM_HOST, DVA_CON_MASS, DVA_CON_TRANSIENT_YIELD, DVA_CON_LINEARITY, DVA_CON_CLEARANCE
} dva_con_kind;

typedef struct {
    dva_con_kind kind;
    int absorber;
} dva_con;

/* One thread's workspace: a private problem copy and evaluator. */
typedef struct dva_objective {
    const dva_problem *p0;
    dva_eval *ev;
    dva_system *sys;
    dva_response r;
    dva_absorber_result ar[DVA_MAX_ABSORBERS];
    int n, n_con;
    dva_con cons[DVA_MAX_CONSTRAINTS];
    /* the constraints the local search is given (indices into cons): a
     * geometry limit that the variables' bounds keep everywhere is left
     * out, as each one costs the search's subproblem work per step */
    int n_search, search[DVA_MAX_CONSTRAINTS];
    double top_hz;
    /* band measure: uncontrolled |X| at each frequency offset */
    int n_band;
    double (*band_w)[64], (*band_x0)[64]; /* n_freq rows (band measure) */
    long evals;
    dva_status failed;
    dva_ctx ctx;
    /* cache of the last point evaluated with gradients */
    double cx[DVA_MAX_VARIABLES], cf, cg[DVA_MAX_VARIABLES];
    double cc[DVA_MAX_CONSTRAINTS];
    double *ccg; /* n_con x n */
    int cache_ok, cache_grad;
    double margin; /* the optimiser's constraint margin */
    double *field[DVA_MAX_VARIABLES]; /* each variable's place in p */
    /* the variable moves its absorber's damping alone: its constraints
     * move through the swing and the start-up only (analytic gradients) */
    int damping_only[DVA_MAX_VARIABLES];
    dva_timedomain *td; /* start-up peaks, only when a limit needs them */
    double td_time[DVA_MAX_ABSORBERS]; /* their times at the last design */
    /* the last design's start-up peaks, kept for a gradient asked at the
     * design a value just had (a line search's accepted step) */
    double td_x[DVA_MAX_VARIABLES], td_peak[DVA_MAX_ABSORBERS];
    int td_have;
    /* their slopes in the system's matrices there (analytic gradients):
     * one per absorber, with td (77 kB in place would double the
     * workspace's pages for every problem) */
    dva_td_sensitivity *td_sens;
    /* the entries of M, C, K a variable's step can move (every absorber's
     * own rows and its host's chain: dva_timedomain_peak_sensitivity) */
    unsigned char td_want[DVA_MAX_DOF * DVA_MAX_DOF];
    /* rows of A^-1 for the receptance's slopes (dva_eval_adjoint):
     * the objective joint's and each absorber's, per frequency */
    double complex *adj;
    dva_beam_workspace *beam; /* "fe", linearity and clearance (beam.h) */
    int as_built[DVA_MAX_ABSORBERS]; /* absorber needs the beam as built */
    /* its own constraints' slopes in the design take closed forms (a beam
     * on a closed-form stiffness, no clearance, a tone method), else
     * central differences of the solve-free chain */
    int chain[DVA_MAX_ABSORBERS];
    int envmin_read; /* a judgement reads the swing's envelope minimum */
    int analytic;    /* gradients through the receptance, else central
                        differences of whole evaluations */
    /* last: created by clearing what comes before and dva_problem_copy,
     * which leaves the PSD tables no one reads untouched */
    dva_problem p;
} dva_objective;

/* A workspace for p (kept by pointer: p must outlive it): its evaluator,
 * the constraints that apply and the band measure's references. NULL with
 * a message on ctx when the problem's system cannot be evaluated. */
dva_objective *dva_objective_create(const dva_problem *p, dva_ctx *ctx);

/* Free a workspace; accepts NULL. */
void dva_objective_destroy(dva_objective *w);

/* Forget the cached point and the time-domain warm start: what w computes
 * next is what a new workspace would, bit for bit (an optimiser's start
 * must not depend on the starts its thread ran before). Cannot fail. */
void dva_objective_forget(dva_objective *w);

/* Objective f (percent) and constraints c (w->n_con values, c may be NULL)
 * at design x (file units). No allocation; a failure's message is on
 * w->ctx. */
dva_status dva_objective_evaluate(dva_objective *w, const double *x, double *f,
                                  double *c);

/* Unit-scaled u in [0, 1] to design x. Cannot fail. */
void dva_objective_to_design(const dva_problem *p, const double *u, double *x);

/* f, c into w->cf, w->cc and, with grad, their gradients in u into w->cg,
 * w->ccg (row k: constraint k), cached per point. */
dva_status dva_objective_compute(dva_objective *w, const double *u, int grad);

/* The constraint's name for reports, into buf (n bytes). Cannot fail. */
void dva_objective_constraint_name(const dva_problem *p, dva_con c, char *buf,
                                   size_t n);

#endif
