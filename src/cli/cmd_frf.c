/* dva frf FILE [--from HZ] [--to HZ] [--points N] [--input J,...] [-o FILE]
 *              [--plot] [--set KEY=VALUE]... */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dva/io.h"
#include "dva/plot.h"

#define DEG (180.0 / M_PI)

void help_frf(FILE *out)
{
    fprintf(out,
        "usage: dva frf FILE [--from HZ] [--to HZ] [--points N]\n"
        "               [--input JOINT,...] [-o OUT.csv [--plot]]\n"
        "               [--set KEY=VALUE]...\n\n"
        "Frequency response (the data of Gebai 2016 Figure 6): the magnitude\n"
        "in degrees per N m of every joint of the arm alone and with the\n"
        "absorbers, and of every absorber's angle, to unit in-phase moments at\n"
        "the input joints, on an evenly spaced frequency grid. CSV columns:\n"
        "frequency_hz, then <joint>_arm_deg and <joint>_controlled_deg for\n"
        "each joint, then <absorber>_deg.\n\n"
        "  --from HZ        first frequency (default 1)\n"
        "  --to HZ          last frequency (default 15)\n"
        "  --points N       number of frequencies, >= 2 (default 1401)\n"
        "  --input J1,J2    input joints (default: every joint in excitation)\n"
        "  -o FILE          write the CSV to FILE (atomically) instead of stdout\n"
        "  --plot           also plot it (needs -o FILE.csv): FILE.gp, a gnuplot\n"
        "                   script to restyle, rendered to FILE.svg and FILE.png\n"
        "                   (one panel per joint, arm alone against with\n"
        "                   absorbers, the problem's excitation frequencies\n"
        "                   marked and its bands' half-power widths shaded);\n"
        "                   without gnuplot only the script is written\n"
        "  --set K=V        override a key of FILE (see dva analyze --help)\n");
}

typedef struct {
    dva_eval *ev;
    const dva_problem *p;
    double from, to;
    long points;
    double complex F[DVA_MAX_SEGMENTS];
} frf_job;

static dva_status write_frf(FILE *out, void *arg, dva_ctx *ctx)
{
    frf_job *job = arg;
    const dva_problem *p = job->p;
    int n = p->arm.n_segments, na = p->n_abs;
    fprintf(out, "frequency_hz");
    for (int j = 0; j < n; j++)
        fprintf(out, ",%s_arm_deg,%s_controlled_deg", p->arm.seg[j].joint,
                p->arm.seg[j].joint);
    for (int i = 0; i < na; i++)
        fprintf(out, ",%s_deg", p->abs[i].name);
    fputc('\n', out);
    for (long k = 0; k < job->points; k++) {
        double f = job->from + (job->to - job->from) * k / (job->points - 1);
        double complex x0[DVA_MAX_SEGMENTS], x[DVA_MAX_DOF];
        dva_status st = dva_eval_solve(job->ev, 2 * M_PI * f, job->F, x0, x, ctx);
        if (st)
            return st;
        char b[2][DVA_REAL_TEXT_MAX];
        fputs(dva_format_double(b[0], f, 0), out);
        for (int j = 0; j < n; j++)
            fprintf(out, ",%s,%s", dva_format_double(b[0], cabs(x0[j]) * DEG, 0),
                    dva_format_double(b[1], cabs(x[j]) * DEG, 0));
        for (int i = 0; i < na; i++)
            fprintf(out, ",%s", dva_format_double(b[0], cabs(x[n + i]) * DEG, 0));
        fputc('\n', out);
    }
    return DVA_OK;
}

/* FILE.gp beside the CSV, rendered when gnuplot is there; one note line.
 * The marks are the problem's own excitation (modeN resolved). */
static int plot_frf(const dva_problem *p, const char *csv)
{
    const char *joints[DVA_MAX_SEGMENTS], *abs[DVA_MAX_ABSORBERS];
    cli_plot_names(p, joints, abs);
    char title[256];
    snprintf(title, sizeof title, "Frequency response: %s", p->name);
    dva_plot_tone tones[DVA_MAX_FREQ];
    dva_plot_files files;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_system *sys = malloc(sizeof *sys);
    int rc = CLI_OK;
    if (!sys) {
        cli_error("out of memory");
        rc = CLI_FAIL;
    } else if (dva_problem_system(p, sys, &ctx))
        rc = cli_fail(&ctx);
    else {
        int n = dva_plot_excitation_tones(&sys->exc, tones, DVA_MAX_FREQ);
        if (dva_plot_frf(csv, p->arm.n_segments, joints, p->n_abs, abs, n,
                         tones, p->name[0] ? title : NULL, &files, &ctx))
            rc = cli_fail(&ctx);
        else
            cli_plot_note("frf", &files);
    }
    free(sys);
    return rc;
}

/* "shoulder,elbow" -> unit moments at those joints; at least one, as no
 * input would give an all-zero table. */
static int parse_inputs(const dva_problem *p, const char *list,
                        double complex *F)
{
    char buf[1024];
    int n = 0;
    snprintf(buf, sizeof buf, "%s", list);
    for (char *save, *tok = strtok_r(buf, ",", &save); tok;
         tok = strtok_r(NULL, ",", &save), n++) {
        int j = dva_problem_joint(p, tok);
        if (j < 0) {
            cli_error("frf: --input: no joint \"%s\" in %s", tok, p->path);
            return -1;
        }
        F[j] = 1.0;
    }
    if (n == 0)
        cli_error("frf: --input: expected JOINT[,JOINT...], found \"%s\"", list);
    return n ? 0 : -1;
}

typedef struct {
    const char *file, *out, *inputs;
    double from, to;
    long points;
    int plot, n_set;
    dva_override set[CLI_MAX_SET];
} frf_args;

static int parse_args(int argc, char **argv, frf_args *a)
{
    memset(a, 0, sizeof *a);
    a->from = 1.0;
    a->to = 15.0;
    a->points = 1401;
    for (int i = 1; i < argc; i++) {
        const char *v = NULL, *opt = argv[i];
        int bad = 0, set = cli_take_set(argc, argv, &i, a->set, &a->n_set);
        if (set < 0)
            return CLI_USAGE;
        if (set)
            continue;
        if (strcmp(opt, "--from") == 0 || strcmp(opt, "--to") == 0) {
            if (!(v = cli_optarg(argc, argv, &i)))
                return CLI_USAGE;
            bad = dva_parse_double(v, opt[2] == 'f' ? &a->from : &a->to) != 0;
        } else if (strcmp(opt, "--points") == 0) {
            if (!(v = cli_optarg(argc, argv, &i)))
                return CLI_USAGE;
            bad = dva_parse_int(v, 2, 10000000, &a->points) != 0;
        } else if (strcmp(opt, "--input") == 0) {
            if (!(a->inputs = cli_optarg(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(opt, "-o") == 0) {
            if (!(a->out = cli_optarg(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(opt, "--plot") == 0) {
            a->plot = 1;
        } else if (opt[0] == '-' || a->file) {
            cli_error("frf: unexpected argument \"%s\" (see dva frf --help)", opt);
            return CLI_USAGE;
        } else
            a->file = opt;
        if (bad) {
            cli_error("frf: %s: expected %s, found \"%s\"", opt,
                      strcmp(opt, "--points") == 0 ? "an integer >= 2"
                                                   : "a number of Hz", v);
            return CLI_USAGE;
        }
    }
    if (!a->file) {
        cli_error("frf: no problem file given (see dva frf --help)");
        return CLI_USAGE;
    }
    if (a->plot && !a->out) {
        cli_error("frf: --plot needs -o FILE.csv (the plot goes beside it)");
        return CLI_USAGE;
    }
    if (!(a->from > 0 && a->to > a->from)) {
        cli_error("frf: expected 0 < --from < --to, found %g and %g", a->from,
                  a->to);
        return CLI_USAGE;
    }
    return CLI_OK;
}

int cmd_frf(int argc, char **argv)
{
    frf_args a;
    int rc = parse_args(argc, argv, &a);
    if (rc)
        return rc;
    dva_problem *p = dva_problem_create();
    frf_job job = {NULL, p, a.from, a.to, a.points, {0}};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (!p) {
        cli_error("out of memory");
        rc = CLI_FAIL;
        goto done;
    }
    if ((rc = cli_load_with(a.file, a.set, a.n_set, p)))
        goto done;
    if (a.inputs) {
        if (parse_inputs(p, a.inputs, job.F)) {
            rc = CLI_USAGE;
            goto done;
        }
    } else
        dva_problem_unit_inputs(p, job.F);
    if (!(job.ev = dva_problem_evaluator(p, &ctx))) {
        rc = cli_fail(&ctx);
        goto done;
    }
    if (a.out && (rc = cli_output_file(a.out)))
        goto done;
    dva_status st = a.out ? dva_write_atomic(a.out, write_frf, &job, &ctx)
                          : write_frf(stdout, &job, &ctx);
    rc = st ? cli_fail(&ctx) : CLI_OK;
    if (!rc && a.plot)
        rc = plot_frf(p, a.out);
done:
    dva_eval_destroy(job.ev);
    dva_problem_destroy(p);
    return rc;
}
