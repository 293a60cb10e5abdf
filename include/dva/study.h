/* Studies over many optimisations or analyses: the epsilon-constraint
 * Pareto sweep of one limit, and parameter sweeps over problem keys. */
#ifndef DVA_STUDY_H
#define DVA_STUDY_H

#include <stdio.h>

#include "dva/optimise.h"

typedef enum {
    DVA_ROW_PENDING = 0, DVA_ROW_OPTIMAL, DVA_ROW_INFEASIBLE, DVA_ROW_FAILED
} dva_row_status;

/* One level of a Pareto sweep. */
typedef struct {
    double level;                       /* the swept limit, file units */
    dva_row_status status;
    double objective;                   /* percent */
    double reduction[DVA_MAX_SEGMENTS]; /* every joint, percent */
    double fatigue_sf, yield_sf;        /* smallest over the beam absorbers */
    double max_angle_deg;               /* largest absorber angle peak */
    double added_mass;                  /* kg */
    double x[DVA_MAX_VARIABLES];
    int non_dominated, knee;
    int same_as;                        /* the row whose point this optimal
                                           row repeats (DVA_PARETO_SAME_REL),
                                           or -1 */
    char message[256];                  /* why infeasible or failed */
} dva_pareto_row;

/* Two optimal rows whose objective and achieved safety measure both agree
 * to this relative tolerance (1e-9 absolute near zero) are one point of
 * the front: levels whose limit does not bind return the same design, up
 * to the optimiser's convergence (about 1e-7 relative in practice). */
#define DVA_PARETO_SAME_REL 1e-6

/* Called (serially) each time a row completes; a non-zero return stops
 * the sweep after the rows under way. */
typedef int (*dva_row_fn)(const dva_pareto_row *rows, int n, int done,
                          void *arg);

typedef struct {
    int threads;       /* 0: OpenMP's default */
    int max_new_rows;  /* start at most this many new rows (0: no limit);
                          with several threads, which ones is a matter of
                          timing, their contents are not */
    dva_row_fn on_row;
    void *arg;
} dva_pareto_options;

/* The levels of p->pareto: evenly spaced, both ends included. rows must
 * have p->pareto.points entries; sets level and leaves status pending
 * (rows already complete, e.g. loaded to resume, are kept as they are). */
void dva_pareto_levels(const dva_problem *p, dva_pareto_row *rows);

/* p with the swept limit set to level. */
void dva_pareto_level_problem(const dva_problem *p, double level,
                              dva_problem *out);

/* Solve every pending row: each level by the problem's multistart, then
 * polished from its neighbours' optima (warm starts); the better of the
 * two is the row. Levels run in parallel and the rows are identical to a
 * serial run. Then marks the non-dominated rows and the knee. DVA_ECOMPUTE
 * only when a workspace cannot be made; a level that fails is a row with
 * status failed. */
dva_status dva_pareto_run(const dva_problem *p, dva_pareto_row *rows,
                          const dva_pareto_options *o, dva_ctx *ctx);

/* Non-dominated rows (objective up, safety up: the achieved factor for
 * *_sf_min sweeps, less angle or mass for max_* sweeps, judged on the
 * achieved values, not the levels) and the knee: the non-dominated point
 * farthest from the chord between the front's ends in coordinates scaled
 * to [0, 1]. Optimal rows at one point (DVA_PARETO_SAME_REL) count once:
 * the strictest level among them (the highest for *_sf_min, the lowest for
 * max_*) stands for them, the others get same_as = its index and
 * non_dominated = 0. A difference within the tolerance neither dominates
 * nor is dominated. Cannot fail. */
void dva_pareto_mark(const dva_problem *p, dva_pareto_row *rows, int n);

/* The tables: CSV, Markdown and JSON (rows, with the sweep's definition),
 * complete rows only, in level order. */
dva_status dva_pareto_write_csv(FILE *f, const dva_problem *p,
                                const dva_pareto_row *rows, int n,
                                dva_ctx *ctx);
dva_status dva_pareto_write_md(FILE *f, const dva_problem *p,
                               const dva_pareto_row *rows, int n,
                               dva_ctx *ctx);
dva_status dva_pareto_write_json(FILE *f, const dva_problem *p,
                                 const dva_pareto_row *rows, int n,
                                 dva_ctx *ctx);

/* Read the complete rows of a pareto.json written for the same problem
 * and sweep back into rows (to resume). DVA_EINPUT when the file is for
 * another sweep; a missing file is not an error (*loaded = 0). */
dva_status dva_pareto_load_json(const char *path, const dva_problem *p,
                                dva_pareto_row *rows, int *loaded,
                                dva_ctx *ctx);

#define DVA_SWEEP_MAX_KEYS 4

/* One axis of a parameter sweep: KEY[,KEY...]=FROM:TO:N[:log]. All keys
 * take the same value at each point. */
typedef struct {
    int n_keys;
    char keys[DVA_SWEEP_MAX_KEYS][128];
    double from, to;
    int n, log;
} dva_sweep_axis;

/* Parse "KEY[,KEY]=FROM:TO:N[:log]"; returns 1 when arg has that form
 * (then *ax is set), 0 when it is a plain KEY=VALUE, -1 with a message
 * when it looks like a range but is malformed. */
int dva_sweep_parse_axis(const char *arg, dva_sweep_axis *ax, dva_ctx *ctx);

/* Value k of the axis (0 <= k < n), evenly or log-spaced. */
double dva_sweep_value(const dva_sweep_axis *ax, int k);

#endif
