/* dva pareto FILE [-o DIR] [--resume]: epsilon-constraint front. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "dva/io.h"
#include "dva/plot.h"
#include "dva/study.h"

void help_pareto(FILE *out)
{
    fprintf(out,
        "usage: dva pareto FILE [-o DIR] [--resume] [--threads N] [--quiet]\n"
        "                  [--max-rows N] [--progress auto|always|never]\n"
        "                  [--set KEY=VALUE]...\n\n"
        "Epsilon-constraint sweep of the limit named in FILE's pareto block\n"
        "(fatigue_sf_min, yield_sf_min, max_angle_deg or max_added_mass) at\n"
        "evenly spaced levels from `from` to `to`: at each level the objective\n"
        "is maximised under it and every other constraint, by the problem's\n"
        "multistart and then from the neighbouring levels' optima. Writes\n"
        "DIR/pareto.csv, pareto.md and pareto.json (status optimal, infeasible\n"
        "or failed per level, every joint's reduction, the achieved factors,\n"
        "added mass, the design variables, the non-dominated rows and the knee)\n"
        "and, with gnuplot installed, pareto.svg and pareto.png from pareto.gp;\n"
        "each optimal level's design as a problem file DIR/levels/<level>.cfg\n"
        "(dva analyze DIR/levels/2.cfg reports the table's reduction).\n"
        "Each row is saved in DIR/pareto.json as it completes, so an interrupted\n"
        "run keeps them for --resume; the tables and plots come at the end.\n"
        "Exit status 1 when a level failed, or when every level is done and\n"
        "none is optimal (the tables are written all the same).\n\n"
        "  -o DIR        output directory (default results/<problem name>)\n"
        "  --resume      keep the rows of DIR/pareto.json, compute the rest\n"
        "  --max-rows N  compute at most N new rows, then stop (resume later)\n"
        "  --threads N   OpenMP threads (levels run in parallel; rows do not\n"
        "                depend on the thread count)\n"
        "  --quiet       no progress line or notes (--progress never)\n"
        CLI_PROGRESS_HELP
        "  --set K=V     override a key of FILE (see dva analyze --help)\n");
}

typedef struct {
    const dva_problem *p;
    const char *dir;
    cli_meter meter;
    dva_ctx ctx;
    dva_status st;
    dva_problem *level; /* 2 scratch problems: a level's, its design */
    int begun; /* the set's manifest withdrawn (dva_manifest_begin) */
} pareto_out;

typedef struct {
    const dva_problem *p;
    const dva_pareto_row *rows;
    int n;
} rows_ref;

static dva_status w_csv(FILE *f, void *a, dva_ctx *c)
{
    rows_ref *r = a;
    return dva_pareto_write_csv(f, r->p, r->rows, r->n, c);
}

static dva_status w_md(FILE *f, void *a, dva_ctx *c)
{
    rows_ref *r = a;
    return dva_pareto_write_md(f, r->p, r->rows, r->n, c);
}

static dva_status w_json(FILE *f, void *a, dva_ctx *c)
{
    rows_ref *r = a;
    return dva_pareto_write_json(f, r->p, r->rows, r->n, c);
}

/* All three tables, each replaced atomically, and pareto.manifest after
 * them (io.h). --resume reads pareto.json alone, which is whole at any
 * kill and fingerprinted by problem, and rewrites the rest. */
static dva_status write_tables(const dva_problem *p, const char *dir,
                               dva_pareto_row *rows, int n, dva_ctx *ctx)
{
    char path[4096];
    rows_ref r = {p, rows, n};
    static const char *const set[] = {"pareto.csv", "pareto.md", "pareto.json"};
    dva_pareto_mark(p, rows, n);
    cli_path(path, sizeof path, dir, "pareto.csv");
    dva_status st = dva_manifest_begin(dir, "pareto", ctx);
    if (!st)
        st = dva_write_atomic(path, w_csv, &r, ctx);
    cli_path(path, sizeof path, dir, "pareto.md");
    if (!st)
        st = dva_write_atomic(path, w_md, &r, ctx);
    cli_path(path, sizeof path, dir, "pareto.json");
    if (!st)
        st = dva_write_atomic(path, w_json, &r, ctx);
    return st ? st : dva_manifest_commit(dir, "pareto", set, 3, ctx);
}

static dva_status w_problem(FILE *f, void *a, dva_ctx *c)
{
    return dva_problem_write(a, f, c);
}

/* DIR/levels/<level>.cfg: each optimal level's design as a problem file
 * (the level's limit set, the design variables at the row's optimum), for
 * `dva analyze` and the rest; written atomically once the front is done. */
static dva_status write_levels(pareto_out *o, const dva_pareto_row *rows,
                               int n, dva_ctx *ctx)
{
    char dir[4096], path[4200], v[DVA_REAL_TEXT_MAX];
    cli_path(dir, sizeof dir, o->dir, "levels");
    dva_status st = DVA_OK;
    int made = 0; /* levels/ exists: made at the first optimal row */
    for (int k = 0; k < n && !st; k++) {
        if (rows[k].status != DVA_ROW_OPTIMAL)
            continue;
        dva_pareto_level_problem(o->p, rows[k].level, &o->level[0]);
        dva_optimise_apply(&o->level[0], rows[k].x, &o->level[1]);
        snprintf(path, sizeof path, "%s/%s.cfg", dir,
                 dva_format_double(v, rows[k].level, 0));
        if (!made)
            st = dva_mkdirs(dir, ctx);
        made = !st;
        if (!st)
            st = dva_write_atomic(path, w_problem, &o->level[1], ctx);
    }
    return st;
}


/* pareto.json alone, replaced atomically: the state --resume reads. The
 * set's manifest is withdrawn before the first row, so the csv and md
 * tables, written once at the end (write_tables), are known to lag until
 * then. */
static dva_status write_state(pareto_out *o, dva_pareto_row *rows, int n)
{
    char path[4096];
    rows_ref r = {o->p, rows, n};
    dva_status st = DVA_OK;
    if (!o->begun && !(st = dva_manifest_begin(o->dir, "pareto", &o->ctx)))
        o->begun = 1;
    dva_pareto_mark(o->p, rows, n);
    cli_path(path, sizeof path, o->dir, "pareto.json");
    return st ? st : dva_write_atomic(path, w_json, &r, &o->ctx);
}

/* After each row (inside the sweep's critical section): the resume state
 * only, one small file, not every table. */
static int on_row(const dva_pareto_row *rows, int n, int done, void *arg)
{
    pareto_out *o = arg;
    int complete = 0;
    for (int k = 0; k < n; k++)
        complete += rows[k].status != DVA_ROW_PENDING;
    if (!o->st)
        o->st = write_state(o, (dva_pareto_row *)rows, n);
    char extra[48];
    snprintf(extra, sizeof extra, " (%d this run)", done);
    cli_meter_report(&o->meter, "pareto", complete, n, done, "levels", extra);
    return o->st != DVA_OK;
}

/* The CSV column of the swept quantity as the optimum achieves it. */
static const char *achieved_column(dva_limit l)
{
    switch (l) {
    case DVA_LIMIT_FATIGUE_SF: return "fatigue_sf";
    case DVA_LIMIT_YIELD_SF: return "yield_sf";
    case DVA_LIMIT_MAX_ANGLE: return "max_angle_deg";
    case DVA_LIMIT_MAX_MASS: return "added_mass_kg";
    }
    return "level";
}

static void plot_front(const dva_problem *p, const char *dir)
{
    char path[4096], xlabel[256], ylabel[160], title[256];
    dva_plot_files files;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    cli_path(path, sizeof path, dir, "pareto.csv");
    dva_plot_key_label(p->pareto.constraint, xlabel, sizeof xlabel);
    snprintf(ylabel, sizeof ylabel, "%s %sreduction (%%)",
             p->arm.seg[p->opt.joint].joint, dva_measure_label(p->opt.measure));
    snprintf(title, sizeof title, "%s: Pareto front", p->name); /* the axes say of what */
    dva_plot_pareto_spec spec = {achieved_column(p->pareto.limit), xlabel,
                                 ylabel, title};
    if (dva_plot_pareto(path, &spec, &files, &ctx)) {
        cli_warn("pareto: %s", ctx.msg);
        return;
    }
    cli_plot_note("pareto", &files);
}

/* The plot (or how many levels are left) and the exit status: 1 when a
 * level failed or a complete sweep has no optimal level. */
static int finish(const dva_problem *p, const dva_pareto_row *rows,
                  const char *dir)
{
    int pending = 0, failed = 0, optimal = 0;
    for (int k = 0; k < p->pareto.points; k++) {
        pending += rows[k].status == DVA_ROW_PENDING;
        failed += rows[k].status == DVA_ROW_FAILED;
        optimal += rows[k].status == DVA_ROW_OPTIMAL;
    }
    if (pending) {
        cli_note("pareto: %d levels left; continue with --resume", pending);
        return failed ? CLI_FAIL : CLI_OK;
    }
    plot_front(p, dir);
    if (!optimal) {
        cli_error("pareto: %s: no level has a feasible design", p->name);
        return CLI_FAIL;
    }
    return failed ? CLI_FAIL : CLI_OK;
}

int cmd_pareto(int argc, char **argv)
{
    cli_opt_args a;
    char dir[4096], path[4096];
    int rc = cli_optimize_args(argc, argv, &a, "pareto"), loaded = 0;
    if (rc)
        return rc;
    dva_problem *p = malloc(sizeof *p);
    dva_pareto_row *rows = NULL;
    pareto_out out = {p, dir, {0}, {0}, DVA_OK, malloc(2 * sizeof *p), 0};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_ctx_init(&out.ctx);
    if (!p || (rc = cli_load_with(a.file, a.set, a.n_set, p))
        || (rc = cli_refuse_rainflow("pareto", p)))
        goto done;
    if (!p->pareto.present || !p->opt.present) {
        cli_error("pareto: %s needs pareto = { ... } and optimize = { ... } "
                  "blocks", a.file);
        rc = CLI_USAGE;
        goto done;
    }
    if ((rc = cli_output_dir(p, a.dir, dir, sizeof dir)))
        goto done;
    rows = calloc(p->pareto.points, sizeof *rows);
    if (!rows || !out.level) {
        cli_error("out of memory");
        rc = CLI_FAIL;
        goto done;
    }
    dva_pareto_levels(p, rows);
    cli_path(path, sizeof path, dir, "pareto.json");
    if (a.resume && dva_pareto_load_json(path, p, rows, &loaded, &ctx)) {
        rc = cli_fail(&ctx);
        goto done;
    }
    if (a.resume)
        cli_note("pareto: resuming with %d of %d levels done", loaded,
                 p->pareto.points);
    /* pareto.json is whole at any kill and fingerprinted, so it is the
     * state to resume from; a set without its manifest says only that the
     * tables beside it lag behind, and they are rewritten below */
    if (a.resume && loaded > 0 && dva_manifest_check(dir, "pareto", &ctx))
        cli_note("pareto: the last run stopped while writing its tables (%s); "
                 "resuming from pareto.json", ctx.msg);
    dva_ctx_init(&ctx);
    cli_meter_start(&out.meter, a.quiet ? CLI_PROGRESS_NEVER : a.progress);
    dva_pareto_options o = {a.threads, a.max_rows, on_row, &out};
    dva_status st = dva_pareto_run(p, rows, &o, &ctx);
    cli_progress_end(); /* --max-rows stops before the last level */
    if (st) {
        rc = cli_fail(&ctx);
        goto done;
    }
    if (out.st || write_tables(p, dir, rows, p->pareto.points, &out.ctx)
        || write_levels(&out, rows, p->pareto.points, &out.ctx)) {
        rc = cli_fail(&out.ctx);
        goto done;
    }
    dva_pareto_write_md(stdout, p, rows, p->pareto.points, &ctx);
    cli_note("pareto: written: %s/pareto.csv, pareto.md, pareto.json and "
             "levels/<level>.cfg", dir);
    rc = finish(p, rows, dir);
done:
    free(out.level);
    free(rows);
    free(p);
    return rc;
}
