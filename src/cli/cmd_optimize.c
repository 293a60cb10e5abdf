/* dva optimize FILE [-o DIR] [--json] [--threads N] [--quiet] */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <nlopt.h>

#include "cli.h"
#include "dva/io.h"
#include "dva/optimise.h"
#include "dva/report.h"
#include "dva/study.h"

#define DEG (180.0 / M_PI)

void help_optimize(FILE *out)
{
    fprintf(out,
        "usage: dva optimize FILE [-o DIR] [--json] [--threads N] [--quiet]\n"
        "                    [--progress auto|always|never] [--set KEY=VALUE]...\n\n"
        "Maximises the reduction at the objective joint (optimize.objective)\n"
        "over the design variables of FILE's optimize block, under its\n"
        "safety-factor, angle, mass, beam-mode and linearity limits, each\n"
        "absorber's clearance_m and the geometry (block on beam, beam on\n"
        "host), with NLopt from many starts (auto:\n"
        "Sobol starts, each polished by LD_SLSQP with analytic gradients, or\n"
        "central differences with optimize.gradient = \"fd\" and for band\n"
        "measures, random tremor and gravity; starts run in parallel, results\n"
        "identical for any thread count). Prints the best design (a variable\n"
        "marked free can move over the stretch shown, the others as found,\n"
        "with the objective unchanged to 1e-9 and every limit met: the model\n"
        "does not choose it; optimum.json gives each variable's free_range,\n"
        "[lo, hi] or null), the distinct\n"
        "local optima (finals within 0.1 %% of every variable's bound range,\n"
        "or whose objectives agree to 1e-7, are one; the best ten shown, every\n"
        "one kept in optimum.json), the\n"
        "evaluations, time and NLopt's stop reasons, and writes\n"
        "DIR/best.cfg (the optimum as a problem file), DIR/optimum.json and\n"
        "DIR/starts.csv (one row per start). Exit status 1 when no design meets\n"
        "every constraint (the least violated one is named); best.cfg is then\n"
        "not written, and one left by an earlier run is removed.\n\n"
        "  -o DIR         output directory (default results/<problem name>)\n"
        "  --json         print optimum.json on stdout instead of the report\n"
        "  --threads N    OpenMP threads (default: all cores)\n"
        "  --quiet        no progress line or notes (--progress never)\n"
        CLI_PROGRESS_HELP
        "  --set K=V      override a key of FILE (see dva analyze --help)\n");
}

static void progress(int done, int total, double best, void *arg)
{
    char extra[64];
    if (isfinite(best))
        snprintf(extra, sizeof extra, ", best %.4f %%", best);
    else
        snprintf(extra, sizeof extra, ", none feasible yet");
    cli_meter_report(arg, "optimize", done, total, done, "starts", extra);
}

int cli_optimize_args(int argc, char **argv, cli_opt_args *a, const char *cmd)
{
    memset(a, 0, sizeof *a);
    for (int i = 1; i < argc; i++) {
        const char *v;
        long n;
        int took = cli_take_set(argc, argv, &i, a->set, &a->n_set);
        if (took < 0)
            return CLI_USAGE;
        if (took)
            continue;
        if (strcmp(argv[i], "-o") == 0) {
            if (!(a->dir = cli_optarg(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(argv[i], "--threads") == 0) {
            if (!(v = cli_optarg(argc, argv, &i)))
                return CLI_USAGE;
            if (dva_parse_int(v, 1, 1024, &n)) {
                cli_error("%s: --threads: expected an integer from 1 to 1024, "
                          "found \"%s\"", cmd, v);
                return CLI_USAGE;
            }
            a->threads = (int)n;
        } else if (strcmp(argv[i], "--json") == 0 && strcmp(cmd, "optimize") == 0)
            a->json = 1;
        else if (strcmp(argv[i], "--quiet") == 0)
            a->quiet = cli_quiet = 1;
        else if (strcmp(argv[i], "--progress") == 0) {
            if (!(v = cli_optarg(argc, argv, &i))
                || (a->progress = cli_progress_mode(cmd, v)) < 0)
                return CLI_USAGE;
        }
        else if (strcmp(argv[i], "--resume") == 0
                 && strcmp(cmd, "optimize") != 0)
            a->resume = 1;
        else if (strcmp(argv[i], "--max-rows") == 0 && strcmp(cmd, "pareto") == 0) {
            if (!(v = cli_optarg(argc, argv, &i)))
                return CLI_USAGE;
            if (dva_parse_int(v, 1, 1000000, &n)) {
                cli_error("pareto: --max-rows: expected an integer >= 1, found "
                          "\"%s\"", v);
                return CLI_USAGE;
            }
            a->max_rows = (int)n;
        }
        else if (argv[i][0] == '-' || a->file) {
            cli_error("%s: unexpected argument \"%s\" (see dva %s --help)", cmd,
                      argv[i], cmd);
            return CLI_USAGE;
        } else
            a->file = argv[i];
    }
    if (!a->file) {
        cli_error("%s: no problem file given (see dva %s --help)", cmd, cmd);
        return CLI_USAGE;
    }
    return CLI_OK;
}

dva_opt_options cli_opt_options(const cli_opt_args *a)
{
    static cli_meter meter; /* one optimisation at a time */
    dva_opt_options o = {0};
    o.threads = a->threads;
    cli_meter_start(&meter, a->quiet ? CLI_PROGRESS_NEVER : a->progress);
    if (meter.mode != CLI_PROGRESS_NEVER) {
        o.progress = progress;
        o.progress_arg = &meter;
    }
    return o;
}

json_t *cli_fingerprint(const dva_problem *p)
{
    int ok = 0;
    char hash[32];
    dva_study_fingerprint(p, hash, sizeof hash);
    json_t *doc = json_object();
    dva_json_set(&ok, doc, "name", json_string(p->name));
    dva_json_set(&ok, doc, "problem_fnv1a", json_string(hash));
    return dva_json_finish(doc, ok);
}

static dva_status write_json(FILE *f, void *arg, dva_ctx *ctx)
{
    return dva_report_dump_json(arg, f, ctx);
}

dva_status cli_resume_write(const char *dir, const char *cmd, json_t *fp,
                            dva_ctx *ctx)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s.resume", dir, cmd);
    return dva_write_atomic(path, write_json, fp, ctx);
}

int cli_resume_check(const char *dir, const char *cmd, json_t *fp)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s.resume", dir, cmd);
    json_error_t err;
    json_t *old = json_load_file(path, 0, &err);
    int same = old && json_equal(old, fp);
    json_decref(old);
    if (old && !same) {
        cli_error("%s: %s: written for another problem or %s; refusing to "
                  "resume (remove it or use another -o DIR)", cmd, path, cmd);
        return -1;
    }
    return same;
}

/* Distinct local optima the report lists (optimum.json has every one). */
#define CLI_OPTIMA_SHOWN 10

/* The output directories this process holds (compare holds one per
 * configuration): released at exit, by the kernel if dva is killed. */
#define CLI_MAX_LOCKS 16
static dva_dir_lock_t held[CLI_MAX_LOCKS];
static int n_held;

static void release_locks(void)
{
    while (n_held > 0)
        dva_dir_unlock(&held[--n_held]);
}

/* Hold dir (existing) for this run and clear what a killed run left. */
static int hold_dir(const char *out)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (n_held == CLI_MAX_LOCKS) {
        cli_error("%s: too many output directories in one run", out);
        return CLI_FAIL;
    }
    if (n_held == 0)
        atexit(release_locks);
    if (dva_dir_lock(out, &held[n_held], &ctx))
        return cli_fail(&ctx);
    n_held++;
    int stale = dva_remove_stale_temps(out);
    if (stale)
        cli_note("%s: removed %d temporary file%s a killed run left", out,
                 stale, stale > 1 ? "s" : "");
    return CLI_OK;
}

int cli_output_dir(const dva_problem *p, const char *dir, char *out, size_t n)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dir)
        snprintf(out, n, "%s", dir);
    else
        snprintf(out, n, "results/%s", p->name);
    if (dva_mkdirs(out, &ctx))
        return cli_fail(&ctx);
    return hold_dir(out);
}

int cli_output_file(const char *file)
{
    char dir[4096];
    const char *slash = strrchr(file, '/');
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else
        snprintf(dir, sizeof dir, "%.*s", slash == file ? 1 : (int)(slash - file),
                 file);
    return hold_dir(dir);
}

/* ---- outputs --------------------------------------------------------- */

typedef struct {
    const dva_problem *p;
    const dva_opt_result *r;
} starts_job;

static dva_status write_starts(FILE *f, void *arg, dva_ctx *ctx)
{
    const starts_job *j = arg;
    (void)ctx;
    fprintf(f, "start,feasible,objective,violation,worst_constraint,evaluations,"
            "nlopt_result");
    for (int i = 0; i < j->p->opt.n_var; i++)
        fprintf(f, ",%s.%s", j->p->abs[j->p->opt.var[i].absorber].name,
                j->p->opt.var[i].key);
    fputc('\n', f);
    for (int s = 0; s < j->r->n_starts; s++) {
        const dva_start_result *r = &j->r->starts[s];
        char b[2][DVA_REAL_TEXT_MAX];
        fprintf(f, "%d,%d,%s,%s,%s,%ld,%s", r->start, r->feasible,
                dva_format_double(b[0], r->objective, 0),
                dva_format_double(b[1], r->violation, 0),
                r->worst >= 0 ? j->r->con_name[r->worst] : "", r->evaluations,
                nlopt_result_to_string((nlopt_result)r->nlopt_result));
        for (int i = 0; i < j->p->opt.n_var; i++)
            fprintf(f, ",%s", dva_format_double(b[0], r->x[i], 0));
        fputc('\n', f);
    }
    return DVA_OK;
}

static dva_status write_text(FILE *f, void *arg, dva_ctx *ctx)
{
    (void)ctx;
    fputs(arg, f); /* dva_write_atomic checks the stream */
    return DVA_OK;
}

static dva_status write_problem(FILE *f, void *arg, dva_ctx *ctx)
{
    return dva_problem_write(arg, f, ctx);
}

/* How many starts failed, and the first's reason (optimum.json's
 * start_errors has each): otherwise only the stop reasons would say. */
static void print_start_errors(const dva_opt_result *r)
{
    int n = 0, first = -1;
    for (int s = 0; s < r->n_starts; s++)
        if (r->starts[s].error[0]) {
            first = first < 0 ? s : first;
            n++;
        }
    if (n)
        printf("%d start%s failed at a design that could not be evaluated; "
               "the first, start %d: %s\n", n, n > 1 ? "s" : "",
               r->starts[first].start, r->starts[first].error);
}

static void print_report(const dva_problem *p, const dva_opt_result *r,
                         const dva_problem *bp, const dva_analysis *a,
                         const double *c, json_t *doc)
{
    const dva_start_result *b = &r->starts[r->best];
    printf("%s: %s design, objective %.6f %% (%s reduction at %s)\n", p->name,
           r->feasible ? "best" : "least infeasible", b->objective,
           (const char *[]){"peak", "rms", "band"}[p->opt.measure],
           p->arm.seg[p->opt.joint].joint);
    printf("\nvariables\n");
    int n_free = 0;
    for (int i = 0; i < p->opt.n_var; i++) {
        const dva_variable *v = &p->opt.var[i];
        const dva_free_range *f = &r->free[i];
        double tol = 1e-9 * (v->max - v->min);
        int is_free = r->has_free && f->free;
        char free[96] = "";
        if (is_free)
            snprintf(free, sizeof free, "  (free: %.4g to %.4g give the same)",
                     f->lo, f->hi);
        n_free += is_free;
        printf("  %-12s %-16s %.10g%s%s\n", p->abs[v->absorber].name, v->key,
               b->x[i], b->x[i] <= v->min + tol ? "  (at its minimum)"
               : b->x[i] >= v->max - tol ? "  (at its maximum)" : "", free);
    }
    if (n_free)
        printf("  (free: over that stretch, the others as found, the objective "
               "stays within %g and every\n   limit is met: the model does "
               "not choose the value, only the search's path did)\n",
               DVA_FREE_TOL);
    int rms = p->opt.measure == DVA_MEASURE_RMS;
    printf("\n  %-12s %14s %14s %11s\n", "joint", rms ? "unc. rms" : "uncontrolled",
           rms ? "contr. rms" : "controlled", rms ? "rms reduct." : "reduction");
    for (int j = 0; j < a->resp.n_arm; j++) {
        char a0[32], a1[32];
        printf("  %-12s %s deg %s deg %9.3f %%\n", bp->arm.seg[j].joint,
               dva_report_fixed(a0, sizeof a0, 10, 4,
                                (rms ? a->resp.rms0[j] : a->resp.peak0[j]) * DEG),
               dva_report_fixed(a1, sizeof a1, 10, 4,
                                (rms ? a->resp.rms[j] : a->resp.peak[j]) * DEG),
               dva_analysis_reduction(&a->resp, p->opt.measure, j));
    }
    printf("\n  %-12s %9s %9s %10s %10s %9s\n", "absorber", "fatigue", "yield",
           "angle deg", "env. min", "freq Hz");
    for (int i = 0; i < a->sys.n_abs; i++) {
        const dva_absorber_result *x = &a->abs[i];
        printf("  %-12s %9.4f %9.4f %10.3f %10.3f %9.4f\n", bp->abs[i].name,
               x->has_beam ? x->fatigue_sf : NAN, x->has_beam ? x->yield_sf : NAN,
               x->angle_peak * DEG, x->angle_envmin * DEG, x->frequency_hz);
    }
    printf("  added mass %.4f kg\n\nactive constraints:", dva_optimise_added_mass(bp));
    int any = 0;
    for (int k = 0; k < r->n_con; k++)
        if (dva_report_active(c[k])) {
            printf("%s %s", any ? "," : "", r->con_name[k]);
            any = 1;
        }
    printf("%s\n\n%d distinct local optima (designs more than %g of a bound "
           "range apart):\n", any ? "" : " none", r->n_optima, DVA_OPTIMA_TOL);
    for (int k = 0; k < r->n_optima && k < CLI_OPTIMA_SHOWN; k++)
        printf("  %.6f %%  (reached by %d start%s, first %d)\n",
               r->optima[k].objective, r->optima[k].count,
               r->optima[k].count > 1 ? "s" : "", r->optima[k].start);
    if (r->n_optima > CLI_OPTIMA_SHOWN)
        printf("  ... %d more not shown (optimum.json lists them)\n",
               r->n_optima - CLI_OPTIMA_SHOWN);
    if (r->n_optima_dropped)
        printf("  ... and up to %d more beyond the %d kept\n",
               r->n_optima_dropped, DVA_MAX_OPTIMA);
    printf("\n%d starts, %ld evaluations, %.3f s; stop reasons:", r->n_starts,
           r->evaluations, r->seconds);
    const char *why;
    json_t *count;
    json_object_foreach(json_object_get(doc, "stop_reasons"), why, count)
        printf(" %s %lld", why, (long long)json_integer_value(count));
    putchar('\n');
    print_start_errors(r);
}

/* DIR/starts.csv, optimum.json and, when feasible, best.cfg; an infeasible
 * run removes an older best.cfg, which would otherwise pass for its
 * result. optimize.manifest goes first and comes back last: a run killed
 * in between leaves none, so its mix of new and old files is not taken
 * for a result. */
static dva_status write_outputs(const dva_problem *p, const dva_opt_result *r,
                                const dva_problem *bp, const char *json,
                                const char *dir, dva_ctx *ctx)
{
    char path[4096];
    starts_job sj = {p, r};
    static const char *const set[] = {"starts.csv", "optimum.json", "best.cfg"};
    cli_path(path, sizeof path, dir, "starts.csv");
    dva_status st = dva_manifest_begin(dir, "optimize", ctx);
    if (!st)
        st = dva_write_atomic(path, write_starts, &sj, ctx);
    cli_path(path, sizeof path, dir, "optimum.json");
    if (!st)
        st = dva_write_atomic(path, write_text, (void *)json, ctx);
    cli_path(path, sizeof path, dir, "best.cfg");
    if (st)
        return st;
    if (r->feasible)
        st = dva_write_atomic(path, write_problem, (void *)bp, ctx);
    else if (remove(path) != 0 && errno != ENOENT)
        return dva_fail(ctx, DVA_EIO, "%s: cannot remove the stale file (%s)",
                        path, strerror(errno));
    /* last: the set is one run's (io.h) */
    return st ? st : dva_manifest_commit(dir, "optimize", set,
                                         r->feasible ? 3 : 2, ctx);
}

/* Best design, outputs and report of one optimisation; shared by
 * optimize and compare. */
int cli_optimize_one(const dva_problem *p, const cli_opt_args *a,
                     const char *dir, int print, cli_opt_outcome *res)
{
    if (cli_refuse_rainflow("optimize", p))
        return CLI_USAGE;
    dva_opt_options o = cli_opt_options(a);
    dva_opt_result *r = dva_opt_result_create();
    dva_problem *bp = dva_problem_create();
    dva_analysis *an = dva_analysis_create();
    double c[DVA_MAX_CONSTRAINTS] = {0};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    int rc = CLI_OK;
    json_t *doc = NULL;
    char *json = NULL;
    if (!r || !bp || !an) {
        cli_error("out of memory");
        rc = CLI_FAIL;
        goto done;
    }
    dva_status st = dva_optimise_run(p, &o, r, &ctx);
    cli_progress_end(); /* the run may stop before its last start */
    if (!st)
        st = dva_optimise_free(p, r, &ctx);
    if (st || dva_optimise_best(p, r, bp, an, c, &ctx)) {
        rc = cli_fail(&ctx);
        goto done;
    }
    if (!(json = dva_report_optimum_string(p, r, bp, an, c))) {
        /* before any file: none is written without its fields */
        dva_fail(&ctx, DVA_ENOMEM, "optimize: the optimum's JSON cannot be "
                 "built (out of memory, or text that is not UTF-8)");
        rc = cli_fail(&ctx);
        goto done;
    }
    if (write_outputs(p, r, bp, json, dir, &ctx)) {
        rc = cli_fail(&ctx);
        goto done;
    }
    if (print && a->json)
        rc = fputs(json, stdout) != EOF ? CLI_OK : CLI_FAIL;
    else if (print && (doc = json_loads(json, 0, NULL)))
        print_report(p, r, bp, an, c, doc);
    else if (print) {
        cli_error("out of memory");
        rc = CLI_FAIL;
    }
    if (print && r->feasible)
        cli_note("optimize: written: %s/best.cfg, %s/optimum.json, "
                 "%s/starts.csv", dir, dir, dir);
    else if (print)
        cli_note("optimize: written: %s/optimum.json, %s/starts.csv", dir, dir);
    if (res) {
        res->filled = 1;
        res->feasible = r->feasible;
        *res->best = *bp;
        *res->analysis = *an;
    }
    if (!r->feasible) {
        cli_error("%s: %s", p->name, r->least_violated);
        rc = CLI_FAIL;
    }
done:
    json_decref(doc);
    free(json);
    dva_opt_result_destroy(r);
    dva_analysis_destroy(an);
    dva_problem_destroy(bp);
    return rc;
}

int cmd_optimize(int argc, char **argv)
{
    cli_opt_args a;
    char dir[4096];
    int rc = cli_optimize_args(argc, argv, &a, "optimize");
    if (rc)
        return rc;
    dva_problem *p = malloc(sizeof *p);
    if (!p) {
        cli_error("out of memory");
        return CLI_FAIL;
    }
    if (!(rc = cli_load_with(a.file, a.set, a.n_set, p))) {
        if (!p->opt.present) {
            cli_error("optimize: %s has no optimize = { ... } block", a.file);
            rc = CLI_USAGE;
        } else if (!(rc = cli_output_dir(p, a.dir, dir, sizeof dir)))
            rc = cli_optimize_one(p, &a, dir, 1, NULL);
    }
    free(p);
    return rc;
}
