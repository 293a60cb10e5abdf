#include "dva/study.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "dva/io.h"
#include "dva/report.h"

#define DEG (180.0 / M_PI)


/* ---- levels ------------------------------------------------------------ */

void dva_pareto_levels(const dva_problem *p, dva_pareto_row *rows)
{
    const dva_pareto_spec *s = &p->pareto;
    for (int k = 0; k < s->points; k++) {
        double level = s->from + (s->to - s->from) * k / (s->points - 1);
        if (rows[k].status == DVA_ROW_PENDING || rows[k].level != level) {
            memset(&rows[k], 0, sizeof rows[k]);
            rows[k].level = level;
            rows[k].same_as = -1;
        }
    }
}

void dva_pareto_level_problem(const dva_problem *p, double level,
                              dva_problem *out)
{
    dva_limits *L = &out->opt.limits;
    dva_problem_copy(out, p);
    switch (p->pareto.limit) {
    case DVA_LIMIT_FATIGUE_SF:
        L->has_fatigue_sf_min = 1;
        L->fatigue_sf_min = level;
        break;
    case DVA_LIMIT_YIELD_SF:
        L->has_yield_sf_min = 1;
        L->yield_sf_min = level;
        break;
    case DVA_LIMIT_MAX_ANGLE:
        L->has_max_angle = 1;
        L->max_angle = level / DEG;
        break;
    case DVA_LIMIT_MAX_MASS:
        L->has_max_added_mass = 1;
        L->max_added_mass = level;
        break;
    }
}

/* ---- one level --------------------------------------------------------- */

/* The row of a finished optimisation r of level problem q. */
static void fill_row(const dva_problem *q, const dva_opt_result *r,
                     dva_pareto_row *row, dva_ctx *ctx)
{
    dva_problem *bp = malloc(sizeof *bp);
    dva_analysis *an = malloc(sizeof *an);
    if (!bp || !an || dva_optimise_best(q, r, bp, an, NULL, ctx)) {
        row->status = DVA_ROW_FAILED;
        dva_copy_text(row->message, sizeof row->message,
                    bp && an ? ctx->msg : "out of memory");
        goto done;
    }
    const dva_start_result *b = &r->starts[r->best];
    row->status = r->feasible ? DVA_ROW_OPTIMAL : DVA_ROW_INFEASIBLE;
    if (!r->feasible)
        dva_copy_text(row->message, sizeof row->message, r->least_violated);
    row->objective = b->objective;
    memcpy(row->x, b->x, sizeof row->x);
    for (int j = 0; j < an->resp.n_arm; j++) /* in the measure optimised */
        row->reduction[j] = dva_analysis_reduction(&an->resp, q->opt.measure, j);
    row->fatigue_sf = row->yield_sf = INFINITY;
    row->max_angle_deg = 0.0;
    for (int i = 0; i < an->sys.n_abs; i++) {
        const dva_absorber_result *x = &an->abs[i];
        row->max_angle_deg = fmax(row->max_angle_deg, x->angle_peak * DEG);
        if (x->has_beam) {
            row->fatigue_sf = fmin(row->fatigue_sf, x->fatigue_sf);
            row->yield_sf = fmin(row->yield_sf, x->yield_sf);
        }
    }
    row->added_mass = dva_optimise_added_mass(bp);
done:
    free(an);
    free(bp);
}

/* Optimise level problem q from its own multistart (warm = NULL) or from
 * the warm starts only; *r gets the result. */
static dva_status solve_level(const dva_problem *q, const double *warm,
                              int n_warm, dva_opt_result *r, dva_ctx *ctx)
{
    dva_problem *w = malloc(sizeof *w);
    if (!w)
        return dva_fail(ctx, DVA_ENOMEM, "out of memory");
    *w = *q;
    if (warm)
        w->opt.starts = 0;
    dva_opt_options o = {1, warm ? n_warm : 0, warm, NULL, NULL};
    dva_status st = dva_optimise_run(w, &o, r, ctx);
    free(w);
    return st;
}

/* Is a better than b (feasible first, then objective)? */
static int better(const dva_opt_result *a, const dva_opt_result *b)
{
    if (a->best < 0)
        return 0;
    if (b->best < 0)
        return 1;
    const dva_start_result *x = &a->starts[a->best], *y = &b->starts[b->best];
    if (x->feasible != y->feasible)
        return x->feasible;
    return x->feasible ? x->objective > y->objective : x->violation < y->violation;
}

/* ---- the sweep --------------------------------------------------------- */

typedef struct {
    dva_opt_result r1;  /* the level's own multistart */
    int need;
    char msg[256];      /* why it failed, if it did */
} level_work;


/* Pass 1: the multistart of every level a pending row needs (itself and
 * its neighbours, for their warm starts). */
static dva_status pass_one(const dva_problem *p, dva_pareto_row *rows,
                           level_work *lw, int threads, dva_ctx *ctx)
{
    int n = p->pareto.points;
    dva_status st = DVA_OK;
    for (int k = 0; k < n; k++)
        for (int d = -1; d <= 1; d++)
            if (k + d >= 0 && k + d < n && rows[k + d].status == DVA_ROW_PENDING)
                lw[k].need = 1;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int k = 0; k < n; k++) {
        if (!lw[k].need)
            continue;
        dva_problem *q = malloc(sizeof *q);
        dva_ctx c;
        dva_ctx_init(&c);
        dva_status s = q ? DVA_OK : DVA_ENOMEM;
        if (q) {
            dva_pareto_level_problem(p, rows[k].level, q);
            s = solve_level(q, NULL, 0, &lw[k].r1, &c);
        }
        if (s)
            dva_copy_text(lw[k].msg, sizeof lw[k].msg, q ? c.msg : "out of memory");
        if (s && s != DVA_ECOMPUTE) {
#pragma omp critical(dva_pareto)
            if (!st)
                st = dva_fail(ctx, s, "%s", lw[k].msg);
        }
        free(q);
    }
    return st;
}

/* The feasible pass-1 optima of level k's neighbours, as warm starts. */
static int neighbour_starts(const dva_problem *p, const level_work *lw, int k,
                            double *warm)
{
    int n = p->pareto.points, m = 0, nv = p->opt.n_var;
    for (int d = -1; d <= 1; d += 2) {
        const dva_opt_result *r = k + d >= 0 && k + d < n ? &lw[k + d].r1 : NULL;
        if (r && r->best >= 0 && r->feasible)
            memcpy(warm + nv * m++, r->starts[r->best].x, sizeof(double) * nv);
    }
    return m;
}

/* Pass 2: each pending level polished from its neighbours; the better of
 * that and its own multistart is its row. */
static void pass_two(const dva_problem *p, dva_pareto_row *rows,
                     level_work *lw, const dva_pareto_options *o, int threads)
{
    int n = p->pareto.points, done = 0, stop = 0, started = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int k = 0; k < n; k++) {
        int skip;
        /* claim the row before solving it, so that at most max_new_rows
         * rows are started whatever the thread count */
#pragma omp critical(dva_pareto)
        {
            skip = stop || rows[k].status != DVA_ROW_PENDING
                || (o->max_new_rows > 0 && started >= o->max_new_rows);
            started += !skip;
        }
        if (skip)
            continue;
        dva_problem *q = malloc(sizeof *q);
        double warm[2 * DVA_MAX_VARIABLES];
        dva_opt_result r2 = {.best = -1}; /* no polish yet */
        dva_pareto_row row = rows[k];
        dva_ctx c;
        dva_ctx_init(&c);
        if (!q) {
            row.status = DVA_ROW_FAILED;
            snprintf(row.message, sizeof row.message, "out of memory");
        } else {
            dva_pareto_level_problem(p, row.level, q);
            int m = neighbour_starts(p, lw, k, warm);
            dva_status s = m ? solve_level(q, warm, m, &r2, &c) : DVA_OK;
            const dva_opt_result *use = !s && better(&r2, &lw[k].r1) ? &r2 : &lw[k].r1;
            if (use->best < 0) {
                row.status = DVA_ROW_FAILED;
                dva_copy_text(row.message, sizeof row.message,
                            lw[k].msg[0] ? lw[k].msg : c.msg[0] ? c.msg
                            : "the optimisation failed");
            } else
                fill_row(q, use, &row, &c);
        }
        dva_opt_result_clear(&r2);
        free(q);
#pragma omp critical(dva_pareto)
        {
            rows[k] = row;
            done++;
            if (o->on_row && o->on_row(rows, n, done, o->arg))
                stop = 1;
        }
    }
}

dva_status dva_pareto_run(const dva_problem *p, dva_pareto_row *rows,
                          const dva_pareto_options *o, dva_ctx *ctx)
{
    static const dva_pareto_options none = {0};
    int n = p->pareto.points;
    if (!o)
        o = &none;
    if (!p->pareto.present || !p->opt.present)
        return dva_fail(ctx, DVA_EINPUT, "%s: needs pareto = { ... } and "
                        "optimize = { ... } blocks", p->path);
    level_work *lw = calloc(n, sizeof *lw);
    if (!lw)
        return dva_fail(ctx, DVA_ENOMEM, "out of memory");
    int threads = dva_optimise_threads(o->threads);
    dva_status st = pass_one(p, rows, lw, threads, ctx);
    if (!st)
        pass_two(p, rows, lw, o, threads);
    for (int k = 0; k < n; k++)
        dva_opt_result_clear(&lw[k].r1);
    free(lw);
    dva_pareto_mark(p, rows, n);
    return st;
}

/* ---- front ------------------------------------------------------------- */

/* The safety measure of a row, larger is safer. */
static double safety(const dva_problem *p, const dva_pareto_row *r)
{
    switch (p->pareto.limit) {
    case DVA_LIMIT_FATIGUE_SF: return r->fatigue_sf;
    case DVA_LIMIT_YIELD_SF: return r->yield_sf;
    case DVA_LIMIT_MAX_ANGLE: return -r->max_angle_deg;
    case DVA_LIMIT_MAX_MASS: return -r->added_mass;
    }
    return 0.0;
}

/* Equal to DVA_PARETO_SAME_REL of the larger magnitude (1e-9 near 0). */
static int close_to(double a, double b)
{
    return fabs(a - b) <= fmax(1e-9, DVA_PARETO_SAME_REL * fmax(fabs(a), fabs(b)));
}

static int same_point(const dva_problem *p, const dva_pareto_row *a,
                      const dva_pareto_row *b)
{
    return close_to(a->objective, b->objective)
        && close_to(safety(p, a), safety(p, b));
}

/* a at least as good in both, better beyond the tolerance in one. */
static int dominates(const dva_problem *p, const dva_pareto_row *a,
                     const dva_pareto_row *b)
{
    double sa = safety(p, a), sb = safety(p, b);
    int obj_ok = a->objective >= b->objective || close_to(a->objective, b->objective);
    int saf_ok = sa >= sb || close_to(sa, sb);
    return obj_ok && saf_ok && !same_point(p, a, b);
}

/* Larger is a stricter level: the highest factor, the least angle or mass. */
static double strictness(const dva_problem *p, const dva_pareto_row *r)
{
    int less = p->pareto.limit == DVA_LIMIT_MAX_ANGLE
            || p->pareto.limit == DVA_LIMIT_MAX_MASS;
    return less ? -r->level : r->level;
}

/* same_as of every optimal row: from the strictest level down, a row joins
 * the first representative at its point or becomes one. order is scratch
 * (n entries); returns the number of representatives, their indices first
 * in order. */
static int merge_same(const dva_problem *p, dva_pareto_row *rows, int n,
                      int *order)
{
    int m = 0;
    for (int k = 0; k < n; k++)
        if (rows[k].status == DVA_ROW_OPTIMAL)
            order[m++] = k;
    for (int a = 1; a < m; a++) /* strictest first, stable */
        for (int b = a; b > 0 && strictness(p, &rows[order[b]])
                                     > strictness(p, &rows[order[b - 1]]); b--) {
            int t = order[b];
            order[b] = order[b - 1];
            order[b - 1] = t;
        }
    int reps = 0;
    for (int i = 0; i < m; i++) {
        int k = order[i];
        for (int r = 0; r < reps && rows[k].same_as < 0; r++)
            if (same_point(p, &rows[order[r]], &rows[k]))
                rows[k].same_as = order[r];
        if (rows[k].same_as < 0)
            order[reps++] = k; /* reps <= i: nothing unread is overwritten */
    }
    return reps;
}

void dva_pareto_mark(const dva_problem *p, dva_pareto_row *rows, int n)
{
    int front[10000], reps[10000], m = 0;
    if (n > 10000)
        n = 10000;
    for (int k = 0; k < n; k++) {
        rows[k].non_dominated = rows[k].knee = 0;
        rows[k].same_as = -1;
    }
    int n_reps = merge_same(p, rows, n, reps);
    for (int i = 0; i < n_reps; i++) {
        int k = reps[i], dom = 0;
        for (int j = 0; j < n_reps && !dom; j++)
            dom = j != i && dominates(p, &rows[reps[j]], &rows[k]);
        rows[k].non_dominated = !dom;
        if (!dom)
            front[m++] = k;
    }
    if (m < 3)
        return;
    /* the front ordered by safety; its extreme points span the chord */
    for (int a = 1; a < m; a++)
        for (int b = a; b > 0 && safety(p, &rows[front[b]])
                                     < safety(p, &rows[front[b - 1]]); b--) {
            int t = front[b];
            front[b] = front[b - 1];
            front[b - 1] = t;
        }
    double s0 = safety(p, &rows[front[0]]), s1 = safety(p, &rows[front[m - 1]]);
    double f0 = rows[front[0]].objective, f1 = rows[front[m - 1]].objective;
    double ds = s1 - s0, df = f1 - f0, best = 0.0;
    if (ds == 0 || df == 0 || !isfinite(ds) || !isfinite(df))
        return;
    int knee = -1;
    for (int i = 1; i < m - 1; i++) {
        double u = (safety(p, &rows[front[i]]) - s0) / ds;
        double v = (rows[front[i]].objective - f0) / df;
        double d = fabs(u - v) / sqrt(2.0); /* distance to the line u = v */
        if (d > best) {
            best = d;
            knee = front[i];
        }
    }
    if (knee >= 0)
        rows[knee].knee = 1;
}

/* ---- tables ------------------------------------------------------------ */

static const char *status_name(dva_row_status s)
{
    static const char *const names[] = {"pending", "optimal", "infeasible",
                                        "failed"};
    return names[s];
}

static void csv_real(FILE *f, double v)
{
    char buf[DVA_REAL_TEXT_MAX];
    if (isfinite(v))
        fprintf(f, ",%s", dva_format_double(buf, v, 0));
    else
        fprintf(f, ",%s", isnan(v) ? "" : v > 0 ? "inf" : "-inf");
}

typedef struct {
    double *v;
    int *digits;
    int n, ok;
} row_cells;

/* One number of a row: NaN where the row has no design. */
static void cell(row_cells *c, double x, int digits)
{
    c->v[c->n] = c->ok ? x : NAN;
    c->digits[c->n++] = digits;
}

/* A row's numbers in table order (objective, every joint's reduction, the
 * factors, angle, mass, the variables); digits[] says how many decimals the
 * Markdown table shows. Returns the count. */
static int row_values(const dva_problem *p, const dva_pareto_row *r,
                      double *v, int *digits)
{
    row_cells c = {v, digits, 0,
                   r->status == DVA_ROW_OPTIMAL || r->status == DVA_ROW_INFEASIBLE};
    cell(&c, r->objective, 3);
    for (int j = 0; j < p->arm.n_segments; j++)
        cell(&c, r->reduction[j], 3);
    cell(&c, r->fatigue_sf, 4);
    cell(&c, r->yield_sf, 4);
    cell(&c, r->max_angle_deg, 3);
    cell(&c, r->added_mass, 4);
    for (int i = 0; i < p->opt.n_var; i++)
        cell(&c, r->x[i], 6);
    return c.n;
}

#define MAX_ROW_VALUES (6 + DVA_MAX_SEGMENTS + DVA_MAX_VARIABLES)

dva_status dva_pareto_write_csv(FILE *f, const dva_problem *p,
                                const dva_pareto_row *rows, int n,
                                dva_ctx *ctx)
{
    fprintf(f, "level,status,objective");
    for (int j = 0; j < p->arm.n_segments; j++)
        fprintf(f, ",%s_%sreduction_pct", p->arm.seg[j].joint,
                p->opt.measure == DVA_MEASURE_RMS ? "rms_" : "");
    fprintf(f, ",fatigue_sf,yield_sf,max_angle_deg,added_mass_kg");
    for (int i = 0; i < p->opt.n_var; i++)
        fprintf(f, ",%s.%s", p->abs[p->opt.var[i].absorber].name, p->opt.var[i].key);
    fprintf(f, ",non_dominated,knee,same_as_level\n");
    for (int k = 0; k < n; k++) {
        const dva_pareto_row *r = &rows[k];
        double v[MAX_ROW_VALUES];
        int digits[MAX_ROW_VALUES];
        if (r->status == DVA_ROW_PENDING)
            continue;
        char level[DVA_REAL_TEXT_MAX];
        fprintf(f, "%s,%s", dva_format_double(level, r->level, 0),
                status_name(r->status));
        for (int c = 0, m = row_values(p, r, v, digits); c < m; c++)
            csv_real(f, v[c]);
        fprintf(f, ",%d,%d,", r->non_dominated, r->knee);
        if (r->same_as >= 0)
            fputs(dva_format_double(level, rows[r->same_as].level, 0), f);
        fputc('\n', f);
    }
    return ferror(f) ? dva_fail(ctx, DVA_EIO, "cannot write the Pareto CSV") : DVA_OK;
}

static void md_real(FILE *f, double v, int digits)
{
    if (isfinite(v))
        fprintf(f, " %.*f |", digits, v);
    else
        fprintf(f, " %s |", isnan(v) ? "" : "inf");
}

dva_status dva_pareto_write_md(FILE *f, const dva_problem *p,
                               const dva_pareto_row *rows, int n,
                               dva_ctx *ctx)
{
    fprintf(f, "# %s: Pareto front of %s %sreduction against %s\n\n", p->name,
            p->arm.seg[p->opt.joint].joint, dva_measure_label(p->opt.measure),
            p->pareto.constraint);
    fprintf(f, "Epsilon-constraint sweep by `dva pareto`: at each level of %s "
            "the objective is maximised under it and every other constraint "
            "of the problem. `*` marks the non-dominated rows, `knee` the "
            "front's knee, `= L` a row at the same point as level L "
            "(objective and achieved limit within %g relative), which "
            "stands for it.\n\n", p->pareto.constraint, DVA_PARETO_SAME_REL);
    fprintf(f, "| level | status | objective %% |");
    for (int j = 0; j < p->arm.n_segments; j++)
        fprintf(f, " %s %sreduction %% |", p->arm.seg[j].joint,
                dva_measure_label(p->opt.measure));
    fprintf(f, " fatigue SF | yield SF | max angle deg | added mass kg |");
    for (int i = 0; i < p->opt.n_var; i++)
        fprintf(f, " %s.%s |", p->abs[p->opt.var[i].absorber].name, p->opt.var[i].key);
    fprintf(f, " front |\n|");
    for (int c = 0; c < 8 + p->arm.n_segments + p->opt.n_var; c++)
        fprintf(f, "---:|");
    fprintf(f, "\n");
    for (int k = 0; k < n; k++) {
        const dva_pareto_row *r = &rows[k];
        double v[MAX_ROW_VALUES];
        int digits[MAX_ROW_VALUES];
        if (r->status == DVA_ROW_PENDING)
            continue;
        fprintf(f, "| %.6g | %s |", r->level, status_name(r->status));
        for (int c = 0, m = row_values(p, r, v, digits); c < m; c++)
            md_real(f, v[c], digits[c]);
        fprintf(f, " %s%s", r->non_dominated ? "*" : "", r->knee ? " knee" : "");
        if (r->same_as >= 0)
            fprintf(f, "= %.6g", rows[r->same_as].level);
        fprintf(f, " |\n");
    }
    for (int k = 0; k < n; k++)
        if (rows[k].status == DVA_ROW_INFEASIBLE || rows[k].status == DVA_ROW_FAILED)
            fprintf(f, "\n- level %.6g, %s: %s", rows[k].level,
                    status_name(rows[k].status), rows[k].message);
    fprintf(f, "\n");
    return ferror(f) ? dva_fail(ctx, DVA_EIO, "cannot write the Pareto table") : DVA_OK;
}

/* same_as: the level of the row r repeats, NAN when none. */
static json_t *row_json(const dva_problem *p, const dva_pareto_row *r,
                        double same_as, int *bad)
{
    json_t *o = json_object(), *red = json_object(), *vars = json_array();
    int wrist = dva_problem_joint(p, "wrist");
    dva_json_set(bad, o, "level", json_real(r->level));
    dva_json_set(bad, o, "status", json_string(status_name(r->status)));
    dva_json_set(bad, o, "message", json_string(r->message));
    dva_json_set(bad, o, "objective", dva_report_real(r->objective));
    dva_json_set(bad, o, "wrist_reduction_pct",
                        wrist >= 0 ? dva_report_real(r->reduction[wrist]) : json_null());
    for (int j = 0; j < p->arm.n_segments; j++)
        dva_json_set(bad, red, p->arm.seg[j].joint, dva_report_real(r->reduction[j]));
    dva_json_set(bad, o, "reduction_pct", red);
    dva_json_set(bad, o, "fatigue_sf", dva_report_real(r->fatigue_sf));
    dva_json_set(bad, o, "yield_sf", dva_report_real(r->yield_sf));
    dva_json_set(bad, o, "max_angle_deg", dva_report_real(r->max_angle_deg));
    dva_json_set(bad, o, "added_mass_kg", dva_report_real(r->added_mass));
    for (int i = 0; i < p->opt.n_var; i++) {
        json_t *v = json_object();
        dva_json_set(bad, v, "absorber", json_string(p->abs[p->opt.var[i].absorber].name));
        dva_json_set(bad, v, "key", json_string(p->opt.var[i].key));
        dva_json_set(bad, v, "value", dva_report_real(r->x[i]));
        dva_json_append(bad, vars, v);
    }
    dva_json_set(bad, o, "variables", vars);
    dva_json_set(bad, o, "non_dominated", json_boolean(r->non_dominated));
    dva_json_set(bad, o, "knee", json_boolean(r->knee));
    dva_json_set(bad, o, "same_as_level", isnan(same_as) ? json_null() : json_real(same_as));
    return o;
}

void dva_study_fingerprint(const dva_problem *p, char *hex, size_t n)
{
    char *text = NULL;
    size_t len = 0;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    FILE *f = open_memstream(&text, &len);
    int ok = f && dva_problem_write(p, f, &ctx) == DVA_OK;
    if (f)
        fclose(f);
    unsigned long long h = 14695981039346656037ULL;
    const char *c = ok && text ? strchr(text, '\n') : NULL;
    for (; c && *c; c++)
        h = (h ^ (unsigned char)*c) * 1099511628211ULL;
    snprintf(hex, n, "%s", "");
    if (ok && text)
        snprintf(hex, n, "%016llx", h);
    free(text);
}

static json_t *sweep_json(const dva_problem *p, int *bad)
{
    json_t *o = json_object();
    char hash[32];
    dva_study_fingerprint(p, hash, sizeof hash);
    dva_json_set(bad, o, "problem_fnv1a", json_string(hash));
    dva_json_set(bad, o, "constraint", json_string(p->pareto.constraint));
    dva_json_set(bad, o, "from", json_real(p->pareto.from));
    dva_json_set(bad, o, "to", json_real(p->pareto.to));
    dva_json_set(bad, o, "points", json_integer(p->pareto.points));
    dva_json_set(bad, o, "n_variables", json_integer(p->opt.n_var));
    return o;
}

dva_status dva_pareto_write_json(FILE *f, const dva_problem *p,
                                 const dva_pareto_row *rows, int n,
                                 dva_ctx *ctx)
{
    int ok = 0, *bad = &ok;
    json_t *doc = json_object(), *arr = json_array();
    dva_json_set(bad, doc, "name", json_string(p->name));
    dva_json_set(bad, doc, "sweep", sweep_json(p, bad));
    for (int k = 0; k < n; k++)
        if (rows[k].status != DVA_ROW_PENDING)
            dva_json_append(bad, arr, row_json(p, &rows[k], rows[k].same_as >= 0
                                               ? rows[rows[k].same_as].level : NAN, bad));
    dva_json_set(bad, doc, "rows", arr);
    doc = dva_json_finish(doc, ok);
    if (!doc)
        return dva_fail(ctx, DVA_ENOMEM, "%s: the Pareto JSON cannot be built "
                        "(out of memory, or text that is not UTF-8)", p->path);
    dva_status st = dva_report_dump_json(doc, f, ctx);
    json_decref(doc);
    return st;
}

/* A JSON number, "infinite" or null (dva_report_real) back into a double. */
static double real_of(const json_t *v, double if_null)
{
    const char *s = json_string_value(v);
    if (s && (strcmp(s, "infinite") == 0 || strcmp(s, "-infinite") == 0))
        return s[0] == '-' ? -INFINITY : INFINITY;
    return json_is_number(v) ? json_number_value(v) : if_null;
}

static dva_status load_row(const dva_problem *p, json_t *o, dva_pareto_row *rows,
                           const char *path, dva_ctx *ctx)
{
    double level = real_of(json_object_get(o, "level"), NAN);
    const char *st = json_string_value(json_object_get(o, "status"));
    int k = -1;
    for (int i = 0; i < p->pareto.points; i++)
        if (rows[i].level == level)
            k = i;
    if (k < 0 || !st)
        return dva_fail(ctx, DVA_EINPUT, "%s: a row (level %.17g) is not of "
                        "this sweep", path, level);
    dva_pareto_row *r = &rows[k];
    r->status = strcmp(st, "optimal") == 0 ? DVA_ROW_OPTIMAL
              : strcmp(st, "infeasible") == 0 ? DVA_ROW_INFEASIBLE : DVA_ROW_FAILED;
    const char *msg = json_string_value(json_object_get(o, "message"));
    dva_copy_text(r->message, sizeof r->message, msg ? msg : "");
    r->objective = real_of(json_object_get(o, "objective"), NAN);
    json_t *red = json_object_get(o, "reduction_pct"), *vars = json_object_get(o, "variables");
    for (int j = 0; j < p->arm.n_segments; j++)
        r->reduction[j] = real_of(json_object_get(red, p->arm.seg[j].joint), NAN);
    r->fatigue_sf = real_of(json_object_get(o, "fatigue_sf"), INFINITY);
    r->yield_sf = real_of(json_object_get(o, "yield_sf"), INFINITY);
    r->max_angle_deg = real_of(json_object_get(o, "max_angle_deg"), NAN);
    r->added_mass = real_of(json_object_get(o, "added_mass_kg"), NAN);
    for (int i = 0; i < p->opt.n_var; i++)
        r->x[i] = real_of(json_object_get(json_array_get(vars, i), "value"), NAN);
    return DVA_OK;
}

dva_status dva_pareto_load_json(const char *path, const dva_problem *p,
                                dva_pareto_row *rows, int *loaded,
                                dva_ctx *ctx)
{
    json_error_t err;
    *loaded = 0;
    FILE *f = fopen(path, "r");
    if (!f)
        return DVA_OK;
    json_t *doc = json_loadf(f, 0, &err);
    fclose(f);
    if (!doc)
        return dva_fail(ctx, DVA_EINPUT, "%s:%d: not a Pareto JSON file (%s)",
                        path, err.line, err.text);
    int bad = 0;
    json_t *mine = dva_json_finish(sweep_json(p, &bad), bad);
    int same = json_equal(mine, json_object_get(doc, "sweep"))
        && json_is_string(json_object_get(doc, "name"))
        && strcmp(json_string_value(json_object_get(doc, "name")), p->name) == 0;
    json_decref(mine);
    dva_status st = same ? DVA_OK
        : dva_fail(ctx, DVA_EINPUT, "%s: written for another problem or sweep; "
                   "refusing to resume (remove it or use another -o DIR)", path);
    size_t i;
    json_t *o;
    json_array_foreach(json_object_get(doc, "rows"), i, o) {
        if (st)
            break;
        st = load_row(p, o, rows, path, ctx);
        *loaded += !st;
    }
    json_decref(doc);
    return st;
}

/* ---- parameter sweeps -------------------------------------------------- */

/* Split s at every sep in place, keeping empty fields (unlike strtok):
 * the first max fields go to out; returns how many there are. */
static int split(char *s, char sep, char **out, int max)
{
    int n = 0;
    for (char *f = s; f; n++) {
        char *next = strchr(f, sep);
        if (next)
            *next++ = '\0';
        if (n < max)
            out[n] = f;
        f = next;
    }
    return n;
}

int dva_sweep_parse_axis(const char *arg, dva_sweep_axis *ax, dva_ctx *ctx)
{
    char buf[1024], *eq, *parts[4], *keys[DVA_SWEEP_MAX_KEYS];
    snprintf(buf, sizeof buf, "%s", arg);
    if (!(eq = strchr(buf, '=')) || !strchr(eq, ':'))
        return 0;
    *eq = '\0';
    int np = split(eq + 1, ':', parts, 4);
    long n;
    memset(ax, 0, sizeof *ax);
    if ((np != 3 && np != 4) || dva_parse_double(parts[0], &ax->from)
        || dva_parse_double(parts[1], &ax->to)
        || dva_parse_int(parts[2], 2, 100000, &n)
        || (np == 4 && strcmp(parts[3], "log") != 0)) {
        dva_fail(ctx, DVA_EINPUT, "--set %s: expected KEY[,KEY]=FROM:TO:N[:log] "
                 "with 2 <= N <= 100000", arg);
        return -1;
    }
    ax->n = (int)n;
    ax->log = np == 4;
    if (ax->log && !(ax->from > 0 && ax->to > 0)) {
        dva_fail(ctx, DVA_EINPUT, "--set %s: a log axis needs FROM, TO > 0", arg);
        return -1;
    }
    int nk = split(buf, ',', keys, DVA_SWEEP_MAX_KEYS);
    for (int k = 0; k < nk; k++) {
        if (nk > DVA_SWEEP_MAX_KEYS || !keys[k][0]
            || strlen(keys[k]) >= sizeof ax->keys[0]) {
            dva_fail(ctx, DVA_EINPUT, "--set %s: expected 1 to %d non-empty "
                     "keys of < 128 characters before '='", arg,
                     DVA_SWEEP_MAX_KEYS);
            return -1;
        }
        strcpy(ax->keys[ax->n_keys++], keys[k]);
    }
    return 1;
}

double dva_sweep_value(const dva_sweep_axis *ax, int k)
{
    double t = (double)k / (ax->n - 1);
    if (k == ax->n - 1) /* the ends exactly as given: 0.0002, not ...985 */
        return ax->to;
    if (ax->log)
        return ax->from * pow(ax->to / ax->from, t);
    return ax->from + t * (ax->to - ax->from);
}
