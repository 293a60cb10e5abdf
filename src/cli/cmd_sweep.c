/* dva sweep FILE --set KEY=V1:V2:N [--set ...] [--optimize] [-o DIR] */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "dva/io.h"
#include "dva/plot.h"
#include "dva/study.h"

#define DEG (180.0 / M_PI)
#define MAX_AXES 4
#define MAX_COLS 256

void help_sweep(FILE *out)
{
    fprintf(out,
        "usage: dva sweep FILE --set KEY[,KEY]=FROM:TO:N[:log] [--set ...]\n"
        "                 [--optimize] [-o DIR] [--threads N] [--quiet]\n\n"
        "Parameter study over numeric keys of FILE (dotted paths as for\n"
        "--set: absorbers.absorber1.beta, arm.muscles.elbow.stiffness,\n"
        "excitation.0.frequency): every point of the grid of the ranged keys\n"
        "(N values from FROM to TO, evenly or log-spaced; keys joined by a\n"
        "comma take the same value) is analysed, or with --optimize optimised,\n"
        "and DIR/sweep.csv and sweep.md list the inputs and every figure\n"
        "`dva analyze` reports (per joint the reduction and peaks, per absorber\n"
        "its frequency, angle, stresses, safety factors and life). A plain\n"
        "--set KEY=VALUE fixes a key for the whole study. With gnuplot, a\n"
        "one-axis study is also drawn (sweep.gp, sweep.svg, sweep.png).\n\n"
        "  --optimize    optimise at every point (FILE's optimize block)\n"
        "  -o DIR        output directory (default results/<problem name>)\n"
        "  --threads N   threads for --optimize's starts\n"
        "  --quiet       no progress line\n");
}

typedef struct {
    int n_axes, n_fixed, optimize;
    dva_sweep_axis axes[MAX_AXES];
    dva_override fixed[CLI_MAX_SET];
    cli_opt_args opt;
} sweep_args;

/* One table: named columns, one row per grid point. */
typedef struct {
    char title[512];
    int n_cols, n_rows;
    char names[MAX_COLS][160];
    double *v; /* n_rows x MAX_COLS */
} sweep_table;

/* Ranged --set become axes, plain ones fixed overrides, --optimize a
 * flag; the rest are optimize's options. */
static int parse_args(int argc, char **argv, sweep_args *s)
{
    char *rest[256];
    int n = 0;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    memset(s, 0, sizeof *s);
    rest[n++] = argv[0];
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--optimize") == 0) {
            s->optimize = 1;
            continue;
        }
        if (strcmp(argv[i], "--set") != 0) {
            if (n < 255)
                rest[n++] = argv[i];
            continue;
        }
        if (i + 1 >= argc) {
            cli_error("sweep: --set needs KEY=VALUE or KEY=FROM:TO:N");
            return CLI_USAGE;
        }
        int r = s->n_axes < MAX_AXES
            ? dva_sweep_parse_axis(argv[i + 1], &s->axes[s->n_axes], &ctx) : -1;
        if (r < 0) {
            cli_error("sweep: %s", ctx.msg[0] ? ctx.msg : "at most 4 ranged --set");
            return CLI_USAGE;
        }
        if (r) {
            s->n_axes++;
            i++;
        } else if (cli_take_set(argc, argv, &i, s->fixed, &s->n_fixed) < 0)
            return CLI_USAGE;
    }
    int rc = cli_optimize_args(n, rest, &s->opt, "sweep");
    if (!rc && s->n_axes == 0) {
        cli_error("sweep: no ranged --set KEY=FROM:TO:N (see dva sweep --help)");
        rc = CLI_USAGE;
    }
    return rc;
}

static void col(sweep_table *t, const char *fmt, const char *a, const char *b)
{
    if (t->n_cols < MAX_COLS)
        snprintf(t->names[t->n_cols++], sizeof t->names[0], fmt, a, b);
}

/* Column names from the first point's problem. */
static void make_columns(sweep_table *t, const sweep_args *s, const dva_problem *p,
                         const dva_analysis *a)
{
    for (int k = 0; k < s->n_axes; k++) {
        char name[160] = "";
        for (int j = 0; j < s->axes[k].n_keys; j++) {
            strncat(name, j ? "+" : "", sizeof name - strlen(name) - 1);
            strncat(name, s->axes[k].keys[j], sizeof name - strlen(name) - 1);
        }
        col(t, "%s%s", name, "");
    }
    for (int j = 0; j < p->arm.n_segments; j++) {
        const char *jn = p->arm.seg[j].joint;
        col(t, "%s_%s", jn, "reduction_pct");
        col(t, "%s_%s", jn, "uncontrolled_peak_deg");
        col(t, "%s_%s", jn, "controlled_peak_deg");
        col(t, "%s_%s", jn, "controlled_rms_deg");
    }
    for (int i = 0; i < p->n_abs; i++) {
        static const char *const figs[] = {"frequency_hz", "angle_peak_deg",
            "angle_envelope_min_deg", "stiffness_nm_per_rad", "damping_nms_per_rad"};
        static const char *const beam[] = {"stress_max_mpa", "fatigue_sf",
                                           "yield_sf", "life_hours"};
        for (size_t f = 0; f < sizeof figs / sizeof *figs; f++)
            col(t, "%s_%s", p->abs[i].name, figs[f]);
        for (size_t f = 0; a->abs[i].has_beam && f < sizeof beam / sizeof *beam; f++)
            col(t, "%s_%s", p->abs[i].name, beam[f]);
    }
    if (s->optimize) {
        col(t, "%s%s", "feasible", "");
        col(t, "%s%s", "objective", "");
        for (int i = 0; i < p->opt.n_var; i++)
            col(t, "%s.%s", p->abs[p->opt.var[i].absorber].name, p->opt.var[i].key);
    }
}

/* One row of figures, in make_columns' order after the inputs. */
static void fill_row(double *v, const sweep_args *s, const dva_problem *p,
                     const dva_analysis *a, int feasible, const double *x,
                     double objective)
{
    const dva_response *r = &a->resp;
    int c = s->n_axes;
    for (int j = 0; j < p->arm.n_segments; j++) {
        v[c++] = r->reduction[j];
        v[c++] = r->peak0[j] * DEG;
        v[c++] = r->peak[j] * DEG;
        v[c++] = r->rms[j] * DEG;
    }
    for (int i = 0; i < p->n_abs; i++) {
        const dva_absorber_result *b = &a->abs[i];
        v[c++] = b->frequency_hz;
        v[c++] = b->angle_peak * DEG;
        v[c++] = b->angle_envmin * DEG;
        v[c++] = b->pend.stiffness;
        v[c++] = b->pend.damping;
        if (b->has_beam) {
            v[c++] = b->stress_max / 1e6;
            v[c++] = b->fatigue_sf;
            v[c++] = b->yield_sf;
            v[c++] = b->life_hours;
        }
    }
    if (s->optimize) {
        v[c++] = feasible;
        v[c++] = objective;
        for (int i = 0; i < p->opt.n_var; i++)
            v[c++] = x[i];
    }
}

/* Analyse (or optimise) one grid point given its overrides. */
static int run_point(const sweep_args *s, const dva_override *ov, int n_ov,
                     sweep_table *t, int row, dva_problem *p, dva_analysis *a)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    int rc = cli_load_with(s->opt.file, ov, n_ov, p), feasible = 1;
    double x[DVA_MAX_VARIABLES] = {0}, objective = NAN;
    if (rc)
        return rc;
    if (s->optimize) {
        dva_opt_options o = {s->opt.threads, 0, NULL, NULL, NULL};
        dva_opt_result r = {0};
        dva_problem *q = malloc(sizeof *q);
        double c[DVA_MAX_CONSTRAINTS];
        dva_status st = !q ? dva_fail(&ctx, DVA_ENOMEM, "out of memory")
            : !p->opt.present ? dva_fail(&ctx, DVA_EINPUT, "%s: no optimize block", p->path)
            : dva_optimise_run(p, &o, &r, &ctx);
        if (!st)
            st = dva_optimise_best(p, &r, q, a, c, &ctx);
        if (!st) {
            feasible = r.feasible;
            objective = r.starts[r.best].objective;
            memcpy(x, r.starts[r.best].x, sizeof x);
        }
        dva_opt_result_clear(&r);
        free(q);
        if (st)
            return cli_fail(&ctx);
    } else if (dva_analysis_run(p, a, &ctx))
        return cli_fail(&ctx);
    if (row == 0)
        make_columns(t, s, p, a);
    fill_row(t->v + (size_t)row * MAX_COLS, s, p, a, feasible, x, objective);
    return CLI_OK;
}

static dva_status write_csv(FILE *f, void *arg, dva_ctx *ctx)
{
    const sweep_table *t = arg;
    (void)ctx;
    for (int c = 0; c < t->n_cols; c++)
        fprintf(f, "%s%s", c ? "," : "", t->names[c]);
    fputc('\n', f);
    for (int r = 0; r < t->n_rows; r++) {
        for (int c = 0; c < t->n_cols; c++) {
            double v = t->v[(size_t)r * MAX_COLS + c];
            fprintf(f, c ? "," : "");
            if (isfinite(v))
                fprintf(f, "%.17g", v);
            else if (!isnan(v))
                fprintf(f, v > 0 ? "inf" : "-inf");
        }
        fputc('\n', f);
    }
    return DVA_OK;
}

static dva_status write_md(FILE *f, void *arg, dva_ctx *ctx)
{
    const sweep_table *t = arg;
    (void)ctx;
    fprintf(f, "# %s\n\n`dva sweep`: every figure of `dva analyze` (or, with "
            "--optimize, of the optimum) at each point; angles in degrees, "
            "stresses in MPa, life in hours.\n\n|", t->title);
    for (int c = 0; c < t->n_cols; c++)
        fprintf(f, " %s |", t->names[c]);
    fprintf(f, "\n|");
    for (int c = 0; c < t->n_cols; c++)
        fprintf(f, "---:|");
    fputc('\n', f);
    for (int r = 0; r < t->n_rows; r++) {
        fputc('|', f);
        for (int c = 0; c < t->n_cols; c++) {
            double v = t->v[(size_t)r * MAX_COLS + c];
            if (isfinite(v))
                fprintf(f, " %.6g |", v);
            else
                fprintf(f, " %s |", isnan(v) ? "" : "inf");
        }
        fputc('\n', f);
    }
    return DVA_OK;
}

static void plot_sweep(const sweep_table *t, const dva_problem *p, const char *dir)
{
    char path[4096];
    const char *ys[DVA_MAX_SEGMENTS];
    int n = 0;
    dva_plot_files files;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    for (int j = 0; j < p->arm.n_segments; j++)
        ys[n++] = t->names[1 + 4 * j]; /* <joint>_reduction_pct */
    cli_path(path, sizeof path, dir, "sweep.csv");
    if (dva_plot_sweep(path, t->names[0], n, ys, p->name, &files, &ctx)) {
        cli_warn("sweep: %s", ctx.msg);
        return;
    }
    cli_plot_note("sweep", &files);
}

int cmd_sweep(int argc, char **argv)
{
    sweep_args s;
    char dir[4096], path[4096], vals[MAX_AXES][40];
    int rc = parse_args(argc, argv, &s), total = 1;
    if (rc)
        return rc;
    for (int k = 0; k < s.n_axes; k++)
        total *= s.axes[k].n;
    sweep_table *t = calloc(1, sizeof *t);
    dva_problem *p = malloc(sizeof *p);
    dva_analysis *a = malloc(sizeof *a);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (!t || !p || !a || total > 1000000
        || !(t->v = malloc(sizeof(double) * MAX_COLS * (size_t)total))) {
        cli_error("sweep: out of memory (%d points)", total);
        rc = CLI_FAIL;
        goto done;
    }
    for (int g = 0; g < total && !rc; g++) {
        dva_override ov[CLI_MAX_SET + MAX_AXES * DVA_SWEEP_MAX_KEYS];
        int n_ov = s.n_fixed, rest = g;
        memcpy(ov, s.fixed, sizeof(dva_override) * s.n_fixed);
        for (int k = s.n_axes - 1; k >= 0; k--) { /* last axis fastest */
            double v = dva_sweep_value(&s.axes[k], rest % s.axes[k].n);
            rest /= s.axes[k].n;
            snprintf(vals[k], sizeof vals[k], "%.17g", v);
            t->v[(size_t)g * MAX_COLS + k] = v;
            for (int j = 0; j < s.axes[k].n_keys; j++)
                ov[n_ov++] = (dva_override){s.axes[k].keys[j], vals[k]};
        }
        rc = run_point(&s, ov, n_ov, t, g, p, a);
        t->n_rows = g + 1;
        if (!s.opt.quiet && isatty(STDERR_FILENO))
            fprintf(stderr, "\rdva: sweep: %d/%d points   %s", g + 1, total,
                    g + 1 == total ? "\n" : "");
    }
    if (rc || (rc = cli_output_dir(p, s.opt.dir, dir, sizeof dir)))
        goto done;
    snprintf(t->title, sizeof t->title, "%s: %s over %s", p->name,
             s.optimize ? "optimum" : "analysis", t->names[0]);
    cli_path(path, sizeof path, dir, "sweep.csv");
    dva_status st = dva_write_atomic(path, write_csv, t, &ctx);
    cli_path(path, sizeof path, dir, "sweep.md");
    if (!st)
        st = dva_write_atomic(path, write_md, t, &ctx);
    if (st) {
        rc = cli_fail(&ctx);
        goto done;
    }
    write_md(stdout, t, &ctx);
    printf("\nwritten: %s/sweep.csv, %s/sweep.md\n", dir, dir);
    if (s.n_axes == 1)
        plot_sweep(t, p, dir);
done:
    if (t)
        free(t->v);
    free(t);
    free(a);
    free(p);
    return rc;
}
