/* dva sweep FILE --set KEY=V1:V2:N [--set ...] [--optimize] [-o DIR] */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <jansson.h>

#include "cli.h"
#include "dva/io.h"
#include "dva/plot.h"
#include "dva/report.h"
#include "dva/study.h"

#define DEG (180.0 / M_PI)
#define MAX_AXES 4
#define MAX_COLS 256
#define MAX_POINTS 1000000

void help_sweep(FILE *out)
{
    fprintf(out,
        "usage: dva sweep FILE --set KEY[,KEY]=FROM:TO:N[:log] [--set ...]\n"
        "                 [--optimize] [-o DIR] [--resume] [--threads N]\n"
        "                 [--quiet] [--progress auto|always|never]\n\n"
        "Parameter study over numeric keys of FILE (dotted paths as for\n"
        "--set: absorbers.absorber1.pendulum.beta, arm.muscles.elbow.stiffness,\n"
        "excitation.0.frequency): every point of the grid of the ranged keys\n"
        "(N values from FROM to TO, evenly or log-spaced; keys joined by a\n"
        "comma take the same value) is analysed, or with --optimize optimised,\n"
        "and DIR/sweep.csv and sweep.md list the inputs and every figure\n"
        "`dva analyze` reports (per joint the reduction and peaks, per absorber\n"
        "its frequency, angle, stresses, safety factors and life). A plain\n"
        "--set KEY=VALUE fixes a key for the whole study. With gnuplot, a\n"
        "one-axis study is also drawn (sweep.gp, sweep.svg, sweep.png: the\nreductions, absorber angles, safety factors, stresses and life against\nthe key), a two-axis one as heat maps of the reductions and fatigue\nfactors.\n"
        "At most 1000000 points. With --optimize a ranged key may not be one\n"
        "of the design variables (the optimiser would overwrite it), and the\n"
        "exit status is 1 when no point has a feasible design (the tables are\n"
        "written all the same). Each row is added to sweep.csv as its point\n"
        "finishes (whole rows only), beside the run's fingerprint\n"
        "(sweep.resume: the problem, --set values included, the axes and\n"
        "--optimize), so a killed run keeps its finished points.\n\n"
        "  --optimize    optimise at every point (FILE's optimize block)\n"
        "  -o DIR        output directory (default results/<problem name>)\n"
        "  --resume      keep the rows a killed run of the same sweep left in\n"
        "                DIR/sweep.csv and compute only the missing points\n"
        "                (exit 2 when DIR holds another sweep's)\n"
        "  --threads N   threads for the starts (only with --optimize)\n"
        "  --quiet       no progress line or notes (--progress never)\n"
        CLI_PROGRESS_HELP);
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
    int n_feasible; /* points with a feasible optimum (--optimize) */
    double *v;      /* n_rows x MAX_COLS */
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
    if (!rc && s->opt.threads && !s->optimize) {
        cli_error("sweep: --threads applies only with --optimize");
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
        /* named by the problem's measure (issue 12: rms is not the peak) */
        col(t, "%s_%s", jn, p->opt.measure == DVA_MEASURE_RMS
                ? "rms_reduction_pct" : "reduction_pct");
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
        v[c++] = dva_analysis_reduction(r, p->opt.measure, j);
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
        dva_status st = !q ? dva_fail(&ctx, DVA_ENOMEM, "out of memory")
            : !p->opt.present ? dva_fail(&ctx, DVA_EINPUT, "%s: no optimize block", p->path)
            : dva_optimise_run(p, &o, &r, &ctx);
        if (!st)
            st = dva_optimise_best(p, &r, q, a, NULL, &ctx);
        if (!st) {
            feasible = r.feasible;
            t->n_feasible += feasible;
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

/* Row r of t as a CSV line: the shortest text that reads back exactly,
 * NaN (not applicable) as an empty cell. */
static void csv_row(FILE *f, const sweep_table *t, int r)
{
    for (int c = 0; c < t->n_cols; c++) {
        double v = t->v[(size_t)r * MAX_COLS + c];
        char buf[DVA_REAL_TEXT_MAX];
        fprintf(f, c ? "," : "");
        if (!isnan(v))
            fputs(dva_format_double(buf, v, 0), f);
    }
    fputc('\n', f);
}

static dva_status write_csv(FILE *f, void *arg, dva_ctx *ctx)
{
    const sweep_table *t = arg;
    (void)ctx;
    for (int c = 0; c < t->n_cols; c++)
        fprintf(f, "%s%s", c ? "," : "", t->names[c]);
    fputc('\n', f);
    for (int r = 0; r < t->n_rows; r++)
        csv_row(f, t, r);
    return DVA_OK;
}

/* ---- rows streamed as they finish, and --resume ------------------------ */

/* What a resumed run must share with the killed one: the problem at point
 * 0 (the fixed --set and the axes' first values in it), the axes and
 * --optimize. Written to DIR/sweep.resume before the first row. */
static json_t *fingerprint(const sweep_args *s, const dva_problem *p0, int total)
{
    int ok = 0, *bad = &ok;
    json_t *doc = cli_fingerprint(p0), *axes = json_array();
    for (int k = 0; k < s->n_axes; k++) {
        const dva_sweep_axis *ax = &s->axes[k];
        json_t *a = json_object(), *keys = json_array();
        for (int j = 0; j < ax->n_keys; j++)
            dva_json_append(bad, keys, json_string(ax->keys[j]));
        dva_json_set(bad, a, "keys", keys);
        dva_json_set(bad, a, "from", json_real(ax->from));
        dva_json_set(bad, a, "to", json_real(ax->to));
        dva_json_set(bad, a, "n", json_integer(ax->n));
        dva_json_set(bad, a, "log", json_boolean(ax->log));
        dva_json_append(bad, axes, a);
    }
    dva_json_set(bad, doc, "axes", axes);
    dva_json_set(bad, doc, "optimize", json_boolean(s->optimize));
    dva_json_set(bad, doc, "points", json_integer(total));
    return dva_json_finish(doc, ok);
}

/* A fresh run: no sweep.csv of another run left beside this run's
 * fingerprint, then the fingerprint. */
static dva_status stream_start(const char *dir, json_t *fp, dva_ctx *ctx)
{
    char path[4200];
    cli_path(path, sizeof path, dir, "sweep.csv");
    if (unlink(path) != 0 && errno != ENOENT)
        return dva_fail(ctx, DVA_EIO, "%s: cannot remove (%s)", path,
                        strerror(errno));
    return cli_resume_write(dir, "sweep", fp, ctx);
}

/* Rows from..n_rows-1 of t onto DIR/sweep.csv: the whole table (header
 * included) replaced atomically when from is 0, else appended in one
 * write(2), which a kill does not split: the file holds whole rows. */
static dva_status stream_rows(const char *dir, const sweep_table *t, int from,
                              dva_ctx *ctx)
{
    char path[4200], *text = NULL;
    size_t len = 0;
    cli_path(path, sizeof path, dir, "sweep.csv");
    if (from == 0)
        return dva_write_atomic(path, write_csv, (void *)t, ctx);
    FILE *m = open_memstream(&text, &len);
    if (!m)
        return dva_fail(ctx, DVA_ENOMEM, "out of memory");
    for (int r = from; r < t->n_rows; r++)
        csv_row(m, t, r);
    int bad = fclose(m) != 0;
    errno = 0;
    int fd = bad ? -1 : open(path, O_WRONLY | O_APPEND);
    ssize_t w = fd < 0 ? -1 : write(fd, text, len);
    dva_status st = fd < 0 || w != (ssize_t)len || close(fd) != 0
        ? dva_fail(ctx, DVA_EIO, "%s: cannot append a row (%s)", path,
                   errno ? strerror(errno) : "short write")
        : DVA_OK;
    if (fd >= 0 && st)
        close(fd);
    free(text);
    return st;
}

/* Split line (cut at its end) at commas into at most max cells. */
static int cells(char *line, char **cell, int max)
{
    int n = 0;
    for (char *c = line; n < max; c++) {
        cell[n++] = c;
        if (!(c = strchr(c, ',')))
            break;
        *c = '\0';
    }
    return n;
}

/* The whole rows of DIR/sweep.csv into t (a last line without its newline
 * is a row the kill cut short, and dropped); its header is the columns. */
static void read_rows(const char *dir, sweep_table *t, int total)
{
    char path[4200], *cell[MAX_COLS];
    cli_path(path, sizeof path, dir, "sweep.csv");
    FILE *f = fopen(path, "r");
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    for (int r = -1; f && (len = getline(&line, &cap, f)) > 0
         && line[len - 1] == '\n' && r < total; r++) {
        line[len - 1] = '\0';
        int n = cells(line, cell, MAX_COLS);
        if (r < 0) {
            for (int c = 0; c < n; c++)
                snprintf(t->names[c], sizeof t->names[0], "%s", cell[c]);
            t->n_cols = n;
            continue;
        }
        if (n != t->n_cols)
            break;
        double *v = t->v + (size_t)r * MAX_COLS;
        for (int c = 0; c < n; c++)
            v[c] = *cell[c] ? strtod(cell[c], NULL) : NAN;
        t->n_rows = r + 1;
    }
    free(line);
    if (f)
        fclose(f);
    for (int c = 0; c < t->n_cols; c++)
        for (int r = 0; strcmp(t->names[c], "feasible") == 0 && r < t->n_rows; r++)
            t->n_feasible += t->v[(size_t)r * MAX_COLS + c] == 1;
}

/* --resume: the rows a killed run of the same sweep left (none when it
 * left no fingerprint); CLI_USAGE when DIR holds another sweep's. */
static int resume_rows(const char *dir, json_t *fp, sweep_table *t, int total)
{
    int same = cli_resume_check(dir, "sweep", fp);
    if (same < 0)
        return CLI_USAGE;
    if (same)
        read_rows(dir, t, total);
    cli_note("sweep: resuming with %d of %d points done", t->n_rows, total);
    return CLI_OK;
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

/* One or two swept keys: curves or heat maps (plot.h). */
static void plot_sweep(const sweep_table *t, const sweep_args *s,
                       const dva_problem *p, const char *dir)
{
    char path[4096], labels[2][512], title[1536];
    dva_plot_files files;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_plot_sweep_spec spec = {s->n_axes, {t->names[0], t->names[1]},
                                {labels[0], labels[1]},
                                {s->axes[0].log, s->n_axes > 1 && s->axes[1].log},
                                title, p->opt.measure == DVA_MEASURE_RMS
                                ? "rms tremor reduction (%)" : NULL};
    for (int k = 0; k < s->n_axes; k++)
        dva_plot_key_label(t->names[k], labels[k], sizeof labels[k]);
    if (s->n_axes == 1)
        snprintf(title, sizeof title, "%s: %s against %s", p->name,
                 s->optimize ? "the optimum" : "analysis", labels[0]);
    else /* the axes name the keys */
        snprintf(title, sizeof title, "%s: %s over the grid of two keys",
                 p->name, s->optimize ? "the optimum" : "analysis");
    cli_path(path, sizeof path, dir, "sweep.csv");
    if (dva_plot_sweep(path, &spec, &files, &ctx)) {
        cli_warn("sweep: %s", ctx.msg);
        return;
    }
    cli_plot_note("sweep", &files);
}

/* Points of the grid, or -1 after a message when above MAX_POINTS. In 64
 * bits and stopped past the limit: four axes of 100000 overflow even that. */
static int64_t grid_points(const sweep_args *s)
{
    int64_t total = 1;
    for (int k = 0; k < s->n_axes && total <= MAX_POINTS; k++)
        total *= s->axes[k].n;
    if (total <= MAX_POINTS)
        return total;
    char dims[MAX_AXES * 12] = "";
    for (int k = 0; k < s->n_axes; k++)
        snprintf(dims + strlen(dims), sizeof dims - strlen(dims), "%s%d",
                 k ? " x " : "", s->axes[k].n);
    cli_error("sweep: the grid of %s values has more than %d points; use "
              "fewer values", dims, MAX_POINTS);
    return -1;
}

/* Overrides of grid point g (fixed ones, then the axes' values, the last
 * axis fastest) into ov; the axis values also into row. vals holds the
 * value strings ov points to. */
static int point_overrides(const sweep_args *s, int g, dva_override *ov,
                           char vals[][40], double *row)
{
    int n_ov = s->n_fixed, rest = g;
    memcpy(ov, s->fixed, sizeof(dva_override) * s->n_fixed);
    for (int k = s->n_axes - 1; k >= 0; k--) {
        double v = dva_sweep_value(&s->axes[k], rest % s->axes[k].n);
        rest /= s->axes[k].n;
        dva_format_double(vals[k], v, 0);
        row[k] = v;
        for (int j = 0; j < s->axes[k].n_keys; j++)
            ov[n_ov++] = (dva_override){s->axes[k].keys[j], vals[k]};
    }
    return n_ov;
}

/* Index of the design variable that key ("absorbers.NAME.KEY", NAME or a
 * list index) sets, or -1. */
static int variable_of(const dva_problem *p, const char *key)
{
    static const char prefix[] = "absorbers.";
    const char *name = key + sizeof prefix - 1, *dot;
    char buf[DVA_NAME_MAX];
    long idx;
    if (strncmp(key, prefix, sizeof prefix - 1) != 0 || !(dot = strchr(name, '.'))
        || (size_t)(dot - name) >= sizeof buf)
        return -1;
    snprintf(buf, sizeof buf, "%.*s", (int)(dot - name), name);
    int a = dva_parse_int(buf, 0, p->n_abs - 1, &idx) == 0
        ? (int)idx : dva_problem_absorber(p, buf);
    for (int i = 0; a >= 0 && i < p->opt.n_var; i++)
        if (p->opt.var[i].absorber == a && strcmp(p->opt.var[i].key, dot + 1) == 0)
            return i;
    return -1;
}

/* --optimize needs an optimize block and ranged keys that are not design
 * variables: the optimiser would overwrite the swept value. */
static int check_optimize(const sweep_args *s, const dva_problem *p)
{
    if (!p->opt.present) {
        cli_error("sweep: --optimize: %s has no optimize = { ... } block",
                  s->opt.file);
        return CLI_USAGE;
    }
    for (int k = 0; k < s->n_axes; k++)
        for (int j = 0; j < s->axes[k].n_keys; j++)
            if (variable_of(p, s->axes[k].keys[j]) >= 0) {
                cli_error("sweep: --optimize: %s is a design variable of %s "
                          "(optimize.variables), which the optimiser sets; "
                          "sweep another key or drop --optimize",
                          s->axes[k].keys[j], s->opt.file);
                return CLI_USAGE;
            }
    return CLI_OK;
}

#define MAX_OVERRIDES (CLI_MAX_SET + MAX_AXES * DVA_SWEEP_MAX_KEYS)

/* Every point after t's rows into t, each streamed onto DIR/sweep.csv as
 * it finishes; the problem of the last in p. */
static int run_grid(const sweep_args *s, int total, sweep_table *t,
                    dva_problem *p, dva_analysis *a, const char *dir)
{
    dva_override ov[MAX_OVERRIDES];
    char vals[MAX_AXES][40];
    int rc = CLI_OK, first = t->n_rows;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    cli_meter meter;
    cli_meter_start(&meter, s->opt.quiet ? CLI_PROGRESS_NEVER : s->opt.progress);
    for (int g = first; g < total && !rc; g++) {
        double *row = t->v + (size_t)g * MAX_COLS;
        int n_ov = point_overrides(s, g, ov, vals, row);
        rc = run_point(s, ov, n_ov, t, g, p, a);
        if (!rc)
            t->n_rows = g + 1;
        if (!rc && stream_rows(dir, t, g, &ctx))
            rc = cli_fail(&ctx);
        if (!rc)
            cli_meter_report(&meter, "sweep", g + 1, total, g + 1 - first,
                             "points", "");
    }
    cli_progress_end();
    return rc;
}

/* Point 0's problem into p (it names the output directory), DIR locked,
 * and the streamed table begun: a fresh one, or with --resume the rows a
 * killed run of the same sweep left (rewritten whole, so that a row the
 * kill cut short goes). */
static int begin(const sweep_args *s, int total, sweep_table *t, dva_problem *p,
                 char *dir, size_t n)
{
    dva_override ov[MAX_OVERRIDES];
    char vals[MAX_AXES][40];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    int n_ov = point_overrides(s, 0, ov, vals, t->v);
    int rc = cli_load_with(s->opt.file, ov, n_ov, p);
    if (!rc && s->optimize)
        rc = check_optimize(s, p);
    if (!rc)
        rc = cli_output_dir(p, s->opt.dir, dir, n);
    json_t *fp = rc ? NULL : fingerprint(s, p, total);
    if (!rc && !fp) {
        cli_error("out of memory");
        rc = CLI_FAIL;
    }
    dva_status st = rc ? DVA_OK : dva_manifest_begin(dir, "sweep", &ctx);
    if (!rc && !st && s->opt.resume)
        rc = resume_rows(dir, fp, t, total);
    if (!rc && !st)
        st = t->n_rows > 0 ? stream_rows(dir, t, 0, &ctx)
                           : stream_start(dir, fp, &ctx);
    if (!rc && st)
        rc = cli_fail(&ctx);
    json_decref(fp);
    return rc;
}

int cmd_sweep(int argc, char **argv)
{
    sweep_args s;
    char dir[4096], path[4096];
    int rc = parse_args(argc, argv, &s);
    if (rc)
        return rc;
    int64_t total = grid_points(&s);
    if (total < 0)
        return CLI_USAGE;
    sweep_table *t = calloc(1, sizeof *t);
    dva_problem *p = malloc(sizeof *p);
    dva_analysis *a = malloc(sizeof *a);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (!t || !p || !a
        || !(t->v = malloc(sizeof(double) * MAX_COLS * (size_t)total))) {
        cli_error("sweep: out of memory (%d points)", (int)total);
        rc = CLI_FAIL;
        goto done;
    }
    if ((rc = begin(&s, (int)total, t, p, dir, sizeof dir))
        || (rc = run_grid(&s, (int)total, t, p, a, dir)))
        goto done;
    snprintf(t->title, sizeof t->title, "%s: %s over %s", p->name,
             s.optimize ? "optimum" : "analysis", t->names[0]);
    static const char *const set[] = {"sweep.csv", "sweep.md"};
    cli_path(path, sizeof path, dir, "sweep.csv");
    dva_status st = dva_write_atomic(path, write_csv, t, &ctx);
    cli_path(path, sizeof path, dir, "sweep.md");
    if (!st)
        st = dva_write_atomic(path, write_md, t, &ctx);
    if (!st) /* last: the set is one run's (io.h) */
        st = dva_manifest_commit(dir, "sweep", set, 2, &ctx);
    if (st) {
        rc = cli_fail(&ctx);
        goto done;
    }
    write_md(stdout, t, &ctx);
    cli_note("sweep: written: %s/sweep.csv, %s/sweep.md", dir, dir);
    if (s.n_axes <= 2)
        plot_sweep(t, &s, p, dir);
    if (s.optimize && t->n_feasible == 0) {
        cli_error("sweep: %s: no point has a feasible design", p->name);
        rc = CLI_FAIL;
    }
done:
    if (t)
        free(t->v);
    free(t);
    free(a);
    free(p);
    return rc;
}
