/* Design optimisation with NLopt: maximise the reduction at a joint over a
 * problem's design variables under safety-factor and geometry constraints
 * (NLopt inequality constraints, not penalties), from many starts.
 *
 * Every objective and constraint value comes from the same evaluator as
 * `dva analyze` (dva_eval_run + dva_analysis_absorber) with a workspace made
 * once per thread: an evaluation touches no allocator. */
#ifndef DVA_OPTIMISE_H
#define DVA_OPTIMISE_H

#include "dva/analysis.h"
#include "dva/freedom.h"
#include "dva/problem.h"

#define DVA_MAX_OPTIMA 64
#define DVA_MAX_CONSTRAINTS (10 * DVA_MAX_ABSORBERS + 1)

/* The end of one local search. */
typedef struct {
    int start;
    double x[DVA_MAX_VARIABLES]; /* design values (file units: SI) */
    double objective;            /* reduction in percent, maximised */
    double violation;            /* largest constraint value (<= 0: feasible) */
    int worst;                   /* index of that constraint */
    int feasible;
    int nlopt_result;            /* nlopt_result */
    long evaluations;
    char error[256];             /* why the start failed, if it did: a
                                    design it could not evaluate */
} dva_start_result;

/* Two feasible finals are one local optimum when their designs agree to
 * DVA_OPTIMA_TOL in unit-scaled design space (each variable divided by its
 * bound range max - min; the largest difference counts), or when their
 * objectives agree to 1e-7 (relative: flat directions leave many equally
 * good designs). An optimum is reached `count` times. */
#define DVA_OPTIMA_TOL 1e-3
typedef struct {
    double x[DVA_MAX_VARIABLES];
    double objective;
    int count;
    int start; /* the best start that reached it */
} dva_local_optimum;

typedef struct dva_opt_result {
    int n_starts;
    dva_start_result *starts; /* n_starts entries, owned by the result */
    int best;                 /* index into starts, or -1 (none) */
    int feasible;
    int n_optima;
    dva_local_optimum optima[DVA_MAX_OPTIMA]; /* best first */
    int n_optima_dropped; /* distinct past DVA_MAX_OPTIMA, not kept (at most:
                             they are not compared with one another) */
    long evaluations;
    double seconds;
    int n_con;
    char con_name[DVA_MAX_CONSTRAINTS][96];
    char least_violated[320]; /* when no start is feasible */
    /* the variables the best design leaves free (dva_optimise_free) */
    int has_free;
    dva_free_range free[DVA_MAX_VARIABLES];
} dva_opt_result;

/* Called (serially) after each start; done of total. */
typedef void (*dva_progress_fn)(int done, int total, double best, void *arg);

typedef struct {
    int threads;          /* 0: OpenMP's default */
    int n_warm;           /* extra starts tried first (e.g. a neighbour) */
    const double *warm;   /* n_warm x n_var design values */
    dva_progress_fn progress;
    void *progress_arg;
} dva_opt_options;

/* Threads to use: requested when > 0, else OpenMP's default (1 without
 * OpenMP). Cannot fail. */
int dva_optimise_threads(int requested);

/* Optimise p (p->opt must be present). On return *out holds every start and
 * the best; out->feasible tells whether any start met every constraint (a
 * run with none is not an error here: the caller reports it). DVA_EINPUT for
 * a problem that cannot be optimised, DVA_ECOMPUTE when NLopt or the
 * evaluator fails outright. Free with dva_opt_result_clear. */
dva_status dva_optimise_run(const dva_problem *p, const dva_opt_options *o,
                            dva_opt_result *out, dva_ctx *ctx);

/* Free what a result owns; accepts a zeroed result. */
void dva_opt_result_clear(dva_opt_result *r);

/* A zeroed result on the heap; NULL when out of memory. destroy clears it
 * and frees it; accepts NULL. */
dva_opt_result *dva_opt_result_create(void);
void dva_opt_result_destroy(dva_opt_result *r);

/* The best design of r: bp = p with the best variables, analysed into a
 * (exactly as `dva analyze` would analyse bp), and its constraint values c
 * (r->n_con entries; c NULL: not evaluated, which saves a workspace and
 * an evaluation). DVA_EINPUT when r has no start. */
dva_status dva_optimise_best(const dva_problem *p, const dva_opt_result *r,
                             dva_problem *bp, dva_analysis *a, double *c,
                             dva_ctx *ctx);

/* 1 when designs x and y of p (objectives fx, fy) are one local optimum
 * (DVA_OPTIMA_TOL above), else 0. Cannot fail. */
int dva_optimise_same_optimum(const dva_problem *p, const double *x, double fx,
                              const double *y, double fy);

/* Copy p into out with the design variables set to x. */
void dva_optimise_apply(const dva_problem *p, const double *x, dva_problem *out);

/* The problem with only the absorbers whose mask entry is non-zero
 * (variables of the others dropped). */
void dva_optimise_subproblem(const dva_problem *p, const int *mask,
                             dva_problem *out);

/* Total added mass: absorbers (tip + beam) and the device, kg. */
double dva_optimise_added_mass(const dva_problem *p);

/* Objective (percent) and constraint values (c <= 0 is feasible; NULL to
 * skip) of p at design x, by the optimiser's own evaluator. *n_con gets the
 * number of constraints when non-NULL. */
dva_status dva_optimise_evaluate(const dva_problem *p, const double *x,
                                 double *objective, double *c, int *n_con,
                                 dva_ctx *ctx);

#endif
