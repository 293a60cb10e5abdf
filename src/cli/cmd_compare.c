/* dva compare FILE [-o DIR]: single against dual absorbers. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dva/io.h"
#include "dva/analysis.h"

#define DEG (180.0 / M_PI)

void help_compare(FILE *out)
{
    fprintf(out,
        "usage: dva compare FILE [-o DIR] [--resume] [--threads N] [--quiet]\n"
        "                   [--progress auto|always|never] [--set KEY=VALUE]...\n\n"
        "Optimises each absorber of FILE alone (the others removed, their\n"
        "variables dropped) and all of them together, under the same\n"
        "constraints, and prints a table in the spirit of Gebai 2016 Tables 5\n"
        "and 8: per configuration every joint's reduction, every absorber's\n"
        "fatigue and yield factors and angle, and the added mass. Writes\n"
        "DIR/compare.md and DIR/compare.csv, and each configuration's\n"
        "optimisation (best.cfg, optimum.json, starts.csv) under DIR/<config>/.\n"
        "Exit status 1 when a configuration has no feasible design (it is\n"
        "still tabulated, marked infeasible); a configuration that fails to\n"
        "compute or write stops the comparison with that error's status.\n"
        "In compare.csv an absorber missing from a configuration is an empty\n"
        "cell and an infinite factor \"inf\". The tables are rewritten as each\n"
        "configuration finishes, beside the run's fingerprint (compare.resume).\n\n"
        "  -o DIR       output directory (default results/<problem name>)\n"
        "  --resume     keep the configurations a killed run of the same\n"
        "               comparison finished (a whole, feasible DIR/<config>/\n"
        "               set), compute the rest (exit 2 when DIR holds another\n"
        "               problem's)\n"
        "  --threads N  OpenMP threads for the starts (default: all cores)\n"
        "  --quiet      no progress line or notes (--progress never)\n"
        CLI_PROGRESS_HELP
        "  --set K=V    override a key of FILE (see dva analyze --help)\n");
}

typedef struct {
    char name[DVA_NAME_MAX + 8];
    int feasible;
    dva_problem *best;
    dva_analysis *an;
} config_row;

typedef struct {
    const dva_problem *p;
    config_row *rows;
    int n;
} table;

/* Absorber i of the full problem inside row r's problem, or -1. */
static int row_absorber(const config_row *r, const dva_problem *p, int i)
{
    return dva_problem_absorber(r->best, p->abs[i].name);
}

/* NaN: no such figure ("-" in Markdown, empty in CSV); inf as in sweep.csv. */
/* A Markdown cell in fmt, or a CSV one in the shortest exact text. */
static void cell(FILE *f, int md, double v, const char *fmt)
{
    char buf[DVA_REAL_TEXT_MAX];
    fputs(md ? " | " : ",", f);
    if (isfinite(v) && md)
        fprintf(f, fmt, v);
    else if (isfinite(v))
        fputs(dva_format_double(buf, v, 0), f);
    else if (md)
        fputs(v > 0 ? "inf" : "-", f);
    else if (!isnan(v))
        fputs(v > 0 ? "inf" : "-inf", f);
}

static void write_header(FILE *f, int md, const dva_problem *p)
{
    fputs(md ? "| configuration | feasible" : "configuration,feasible", f);
    for (int j = 0; j < p->arm.n_segments; j++)
        fprintf(f, md ? " | %s %sreduction %%" : ",%s_%sreduction_pct",
                p->arm.seg[j].joint, md ? dva_measure_label(p->opt.measure)
                : p->opt.measure == DVA_MEASURE_RMS ? "rms_" : "");
    for (int i = 0; i < p->n_abs; i++)
        fprintf(f, md ? " | %s fatigue SF | %s yield SF | %s angle deg"
                      : ",%s_fatigue_sf,%s_yield_sf,%s_angle_deg",
                p->abs[i].name, p->abs[i].name, p->abs[i].name);
    fputs(md ? " | added mass kg |\n" : ",added_mass_kg\n", f);
    if (!md)
        return;
    fputs("|---|---", f);
    for (int k = 0; k < p->arm.n_segments + 3 * p->n_abs + 1; k++)
        fputs("|---:", f);
    fputs("|\n", f);
}

static dva_status write_table(FILE *f, void *arg, int md)
{
    const table *t = arg;
    const dva_problem *p = t->p;
    write_header(f, md, p);
    for (int k = 0; k < t->n; k++) {
        const config_row *r = &t->rows[k];
        if (md)
            fprintf(f, "| %s | %s", r->name, r->feasible ? "yes" : "**no**");
        else
            fprintf(f, "%s,%d", r->name, r->feasible);
        for (int j = 0; j < p->arm.n_segments; j++)
            cell(f, md, dva_analysis_reduction(&r->an->resp, p->opt.measure, j),
                 "%.2f");
        for (int i = 0; i < p->n_abs; i++) {
            int m = row_absorber(r, p, i);
            const dva_absorber_result *x = m >= 0 ? &r->an->abs[m] : NULL;
            int beam = x && x->has_beam;
            cell(f, md, beam ? x->fatigue_sf : -NAN, "%.3f");
            cell(f, md, beam ? x->yield_sf : -NAN, "%.3f");
            cell(f, md, x ? x->angle_peak * DEG : -NAN, "%.2f");
        }
        cell(f, md, dva_optimise_added_mass(r->best), "%.4f");
        fputs(md ? " |\n" : "\n", f);
    }
    return DVA_OK;
}

static dva_status write_md(FILE *f, void *arg, dva_ctx *ctx)
{
    const table *t = arg;
    (void)ctx;
    fprintf(f, "# %s: single against combined absorbers\n\n", t->p->name);
    fprintf(f, "Each configuration optimised by `dva compare` under the same "
            "constraints (fatigue method: %s). A cell \"-\": the absorber "
            "is not in that configuration.\n\n", t->p->fatigue_method);
    return write_table(f, arg, 1);
}

static dva_status write_csv(FILE *f, void *arg, dva_ctx *ctx)
{
    (void)ctx;
    return write_table(f, arg, 0);
}

/* Optimise configuration mask of p into row r, in DIR/<r->name>/; *filled
 * is 1 when r holds an outcome (feasible or not). */
static int run_config(const dva_problem *p, const int *mask, config_row *r,
                      const cli_opt_args *a, const char *dir, int *filled)
{
    char sub[4096], made[4096];
    dva_problem *q = malloc(sizeof *q);
    int rc;
    *filled = 0;
    if (!q) {
        cli_error("out of memory");
        return CLI_FAIL;
    }
    dva_optimise_subproblem(p, mask, q);
    cli_path(sub, sizeof sub, dir, r->name);
    if (!(rc = cli_output_dir(q, sub, made, sizeof made))) {
        cli_opt_outcome res = {0, 0, r->best, r->an};
        cli_note("compare: optimising %s", r->name);
        rc = cli_optimize_one(q, a, made, 0, &res);
        r->feasible = res.feasible;
        *filled = res.filled;
    }
    free(q);
    return rc;
}

/* compare.md and compare.csv with the rows so far, each replaced
 * atomically: a killed comparison leaves the configurations it finished. */
static dva_status write_tables(const char *dir, const table *t, dva_ctx *ctx)
{
    char path[4200];
    cli_path(path, sizeof path, dir, "compare.md");
    dva_status st = dva_write_atomic(path, write_md, (void *)t, ctx);
    cli_path(path, sizeof path, dir, "compare.csv");
    return st ? st : dva_write_atomic(path, write_csv, (void *)t, ctx);
}

/* A fresh comparison: no configuration of an older run passes for this
 * one's (their optimize.manifest go), then this run's fingerprint. */
static dva_status begin_fresh(const char *dir, const config_row *rows, int n,
                              json_t *fp, dva_ctx *ctx)
{
    char path[8192];
    for (int k = 0; k < n; k++) {
        snprintf(path, sizeof path, "%s/%s/optimize.manifest", dir, rows[k].name);
        if (remove(path) != 0 && errno != ENOENT)
            return dva_fail(ctx, DVA_EIO, "%s: cannot remove (%s)", path,
                            strerror(errno));
    }
    return cli_resume_write(dir, "compare", fp, ctx);
}

/* --resume: configuration r as a killed run of the same comparison left it
 * in DIR/<r->name>/ (a whole optimize set with a feasible best.cfg, which is
 * analysed again), or 0 when it must be computed. */
static int kept(const char *dir, config_row *r)
{
    char sub[4096 + sizeof r->name + 8], path[sizeof sub + 16];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    cli_path(sub, sizeof sub, dir, r->name);
    if (dva_manifest_check(sub, "optimize", &ctx))
        return 0;
    cli_path(path, sizeof path, sub, "optimum.json");
    json_error_t err;
    json_t *doc = json_load_file(path, 0, &err);
    int feasible = json_is_true(json_object_get(doc, "feasible"));
    json_decref(doc);
    cli_path(path, sizeof path, sub, "best.cfg");
    if (!feasible || dva_problem_load(path, r->best, &ctx)
        || dva_analysis_run(r->best, r->an, &ctx))
        return 0;
    r->feasible = 1;
    cli_note("compare: %s kept from the earlier run", r->name);
    return 1;
}

int cmd_compare(int argc, char **argv)
{
    cli_opt_args a;
    char dir[4096];
    int rc = cli_optimize_args(argc, argv, &a, "compare"), worst = CLI_OK;
    if (rc)
        return rc;
    dva_problem *p = malloc(sizeof *p);
    config_row rows[DVA_MAX_ABSORBERS + 1] = {0};
    table t = {p, rows, 0};
    json_t *fp = NULL;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (!p || (rc = cli_load_with(a.file, a.set, a.n_set, p)))
        goto done;
    if (!p->opt.present || p->n_abs < 1) {
        cli_error("compare: %s needs absorbers and an optimize = { ... } block",
                  a.file);
        rc = CLI_USAGE;
        goto done;
    }
    if ((rc = cli_output_dir(p, a.dir, dir, sizeof dir)))
        goto done;
    /* each absorber alone, then all together (when there are several) */
    int n_conf = p->n_abs > 1 ? p->n_abs + 1 : 1;
    for (int k = 0; k < n_conf; k++)
        snprintf(rows[k].name, sizeof rows[k].name, "%s",
                 k == p->n_abs ? "all" : p->abs[k].name);
    fp = cli_fingerprint(p);
    int resume = !fp ? 0 : a.resume ? cli_resume_check(dir, "compare", fp) : 0;
    if (resume < 0) {
        rc = CLI_USAGE;
        goto done;
    }
    if (!fp) {
        cli_error("out of memory");
        rc = CLI_FAIL;
        goto done;
    }
    if (!resume && begin_fresh(dir, rows, n_conf, fp, &ctx)) {
        rc = cli_fail(&ctx);
        goto done;
    }
    for (int k = 0; k < n_conf; k++) {
        int mask[DVA_MAX_ABSORBERS];
        config_row *r = &rows[t.n++];
        for (int i = 0; i < p->n_abs; i++)
            mask[i] = k == p->n_abs || i == k;
        r->best = malloc(sizeof *r->best);
        r->an = malloc(sizeof *r->an);
        if (!r->best || !r->an) {
            cli_error("out of memory");
            rc = CLI_FAIL;
            goto done;
        }
        int filled = 1;
        rc = resume && kept(dir, r) ? CLI_OK
           : run_config(p, mask, r, &a, dir, &filled);
        if (rc && !filled)
            goto done; /* an error, not an outcome: nothing to tabulate */
        if (rc)
            worst = rc; /* infeasible: tabulated all the same */
        if (write_tables(dir, &t, &ctx)) {
            rc = cli_fail(&ctx);
            goto done;
        }
    }
    write_md(stdout, &t, &ctx);
    cli_note("compare: written: %s/compare.md, %s/compare.csv", dir, dir);
    rc = worst;
done:
    json_decref(fp);
    for (int k = 0; k < t.n; k++) {
        free(rows[k].best);
        free(rows[k].an);
    }
    free(p);
    return rc;
}
