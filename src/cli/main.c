/* dva: size dynamic vibration absorbers for Parkinsonian tremor. */
#include <errno.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "cli.h"
#include "dva/plot.h"

#ifndef DVA_VERSION
#define DVA_VERSION "unknown"
#endif

#ifdef DVA_GOMP_STATIC
/* dva's runs are short (a design optimize takes about 20 ms): with
 * libgomp's default wait an idle thread spins 300,000 rounds before it
 * sleeps, and `dva optimize` took 10 % longer end to end than with
 * OMP_WAIT_POLICY=passive, never less (bench/README.md, "End to end").
 * libgomp reads the policy once, in a constructor of its own; with
 * libgomp.a linked in (meson.build), this one (priority 101) runs first.
 * A policy the user set is kept. */
__attribute__((constructor(101))) static void prefer_passive_wait(void)
{
    setenv("OMP_WAIT_POLICY", "passive", 0);
}
#endif

int cli_quiet = 0;
const char *cli_cmd = "dva";
static int progress_open; /* a progress line waits for its newline */

void cli_progress(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("\rdva: ", stderr);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    progress_open = 1;
}

void cli_progress_end(void)
{
    if (progress_open)
        fputc('\n', stderr);
    progress_open = 0;
}

int cli_progress_mode(const char *cmd, const char *arg)
{
    static const char *const names[] = {"auto", "always", "never"};
    for (int k = 0; k < 3; k++)
        if (strcmp(arg, names[k]) == 0)
            return k;
    cli_error("%s: --progress: expected auto, always or never, found \"%s\"",
              cmd, arg);
    return -1;
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void cli_meter_start(cli_meter *m, int mode)
{
    m->mode = cli_quiet ? CLI_PROGRESS_NEVER : mode;
    m->tty = mode == CLI_PROGRESS_AUTO && isatty(STDERR_FILENO);
    m->t0 = m->last = now_s();
    m->lines = 0;
}

/* A duration for people: seconds, then minutes, then hours. */
static const char *duration(char *buf, size_t n, double s)
{
    if (s < 10)
        snprintf(buf, n, "%.1f s", s);
    else if (s < 120)
        snprintf(buf, n, "%.0f s", s);
    else if (s < 7200)
        snprintf(buf, n, "%.1f min", s / 60);
    else
        snprintf(buf, n, "%.1f h", s / 3600);
    return buf;
}

void cli_meter_report(cli_meter *m, const char *cmd, int done, int total,
                      int done_here, const char *what, const char *extra)
{
    if (m->mode == CLI_PROGRESS_NEVER)
        return;
    double t = now_s(), el = t - m->t0;
    if (!m->tty && m->lines > 0 && done < total
        && t - m->last < CLI_PROGRESS_SECONDS)
        return;
    char e[32], left[48] = "";
    if (done_here > 0 && done < total) {
        char r[32];
        snprintf(left, sizeof left, ", about %s left",
                 duration(r, sizeof r, el / done_here * (total - done)));
    }
    if (m->tty) {
        cli_progress("%s: %d/%d %s%s, %s elapsed%s   ", cmd, done, total, what,
                     extra, duration(e, sizeof e, el), left);
        if (done == total)
            cli_progress_end();
        return;
    }
    cli_progress_end();
    fprintf(stderr, "dva: %s: %d/%d %s%s, %s elapsed%s\n", cmd, done, total,
            what, extra, duration(e, sizeof e, el), left);
    m->last = t;
    m->lines++;
}

static void vmessage(const char *kind, const char *fmt, va_list ap)
{
    cli_progress_end();
    fprintf(stderr, "dva: %s", kind);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

void cli_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmessage("error: ", fmt, ap);
    va_end(ap);
}

void cli_warn(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmessage("warning: ", fmt, ap);
    va_end(ap);
}

void cli_note(const char *fmt, ...)
{
    if (cli_quiet)
        return;
    va_list ap;
    va_start(ap, fmt);
    vmessage("", fmt, ap);
    va_end(ap);
}

void cli_plot_names(const dva_problem *p, const char **joints,
                    const char **absorbers)
{
    for (int j = 0; j < p->arm.n_segments; j++)
        joints[j] = p->arm.seg[j].joint;
    for (int i = 0; i < p->n_abs; i++)
        absorbers[i] = p->abs[i].name;
}

void cli_plot_note(const char *cmd, const dva_plot_files *files)
{
    char note[3 * DVA_PLOT_PATH_MAX];
    dva_plot_note(files, note, sizeof note);
    cli_note("%s: %s", cmd, note);
}

int cli_exit_status(dva_status st)
{
    switch (st) {
    case DVA_OK: return CLI_OK;
    case DVA_EINPUT: return CLI_USAGE;
    default: return CLI_FAIL;
    }
}

int cli_fail(const dva_ctx *ctx)
{
    cli_error("%s", dva_ctx_message(ctx));
    return cli_exit_status(ctx->status);
}

int cli_is_help(const char *arg)
{
    return strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0;
}

int cli_load_with(const char *path, const dva_override *ov, int n_ov,
                  dva_problem *p)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    return dva_problem_load_with(path, ov, n_ov, p, &ctx) ? cli_fail(&ctx) : 0;
}

int cli_load(const char *path, dva_problem *p)
{
    return cli_load_with(path, NULL, 0, p);
}

int cli_refuse_rainflow(const char *cmd, const dva_problem *p)
{
    if (!dva_problem_is_rainflow(p))
        return 0;
    cli_error("%s: fatigue.method = \"rainflow\" is a reference for dva analyze "
              "(a synthesised history per design), too slow for an optimiser: "
              "optimise with fully-reversed, gebai2016, dirlik or narrow-band "
              "and judge the result with --set fatigue.method=rainflow", cmd);
    return CLI_USAGE;
}

const char *cli_optarg(int argc, char **argv, int *i)
{
    if (*i + 1 >= argc) {
        cli_error("%s: %s needs a value (see dva %s --help)", cli_cmd,
                  argv[*i], cli_cmd);
        return NULL;
    }
    return argv[++*i];
}

void cli_path(char *out, size_t n, const char *dir, const char *file)
{
    if (snprintf(out, n, "%s/%s", dir, file) >= (int)n)
        out[n - 1] = '\0';
}

int cli_take_set(int argc, char **argv, int *i, dva_override *ov, int *n)
{
    if (strcmp(argv[*i], "--set") != 0)
        return 0;
    const char *kv = cli_optarg(argc, argv, i);
    if (!kv)
        return -1;
    const char *eq = strchr(kv, '=');
    if (!eq || eq == kv || !eq[1] || *n >= CLI_MAX_SET) {
        cli_error("%s: --set: expected KEY=VALUE (at most %d), found \"%s\"",
                  cli_cmd, CLI_MAX_SET, kv);
        return -1;
    }
    /* the key is cut off in place: argv strings are writable */
    argv[*i][eq - kv] = '\0';
    ov[*n].key = argv[*i];
    ov[*n].value = eq + 1;
    ++*n;
    return 1;
}

static const cli_command commands[] = {
    {"analyze", "evaluate a design: frequencies, tremor reduction, beam safety",
     cmd_analyze, help_analyze},
    {"frf", "frequency response of the arm alone and controlled, as CSV",
     cmd_frf, help_frf},
    {"tune", "solve a beam dimension that tunes an absorber to a frequency",
     cmd_tune, help_tune},
    {"optimize", "size the absorbers for the most tremor reduction (NLopt)",
     cmd_optimize, help_optimize},
    {"compare", "optimise each absorber alone and all together; a table",
     cmd_compare, help_compare},
    {"pareto", "Pareto front: reduction against a swept safety limit",
     cmd_pareto, help_pareto},
    {"sweep", "parameter study over problem keys (analyse or optimise)",
     cmd_sweep, help_sweep},
    {"spectrum", "tremor spectrum of a wrist recording: peaks, verdict, fit",
     cmd_spectrum, help_spectrum},
    {"simulate", "tremor switched on from rest: time histories, start-up peaks",
     cmd_simulate, help_simulate},
    {"help", "reference: problem-file keys, man pages, completion data",
     cmd_help, help_help},
};
#define N_COMMANDS (sizeof commands / sizeof *commands)

const cli_command *cli_commands(size_t *n)
{
    *n = N_COMMANDS;
    return commands;
}

void cli_help_main(FILE *out)
{
    fprintf(out,
        "usage: dva COMMAND [OPTIONS] FILE\n"
        "       dva --help | --version | COMMAND --help\n\n"
        "Sizes dynamic vibration absorbers worn on the forearm against\n"
        "Parkinsonian tremor (model of Gebai et al. 2016, Bioengineering 3:18).\n"
        "FILE is a problem file (libconfig syntax; every key: dva help\n"
        "problem); dva spectrum takes a recording instead.\n\ncommands:\n");
    for (size_t i = 0; i < N_COMMANDS; i++)
        fprintf(out, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "\nenvironment: OMP_NUM_THREADS caps the threads of "
            "optimize, compare,\npareto and sweep (their --threads "
            "overrides it)%s\n",
#ifdef DVA_GOMP_STATIC
            "; OMP_WAIT_POLICY is passive\nunless set (idle threads sleep: "
            "dva's runs are short)"
#else
            ""
#endif
            );
    fprintf(out, "\nexit status: 0 success, 1 failure while computing, "
            "2 bad usage or input\n");
}

/* Levenshtein distance of a and b, both shorter than 64 characters (else
 * 64): for "did you mean". */
static int edit_distance(const char *a, const char *b)
{
    size_t na = strlen(a), nb = strlen(b);
    int row[64];
    if (na >= 64 || nb >= 64)
        return 64;
    for (size_t j = 0; j <= nb; j++)
        row[j] = (int)j;
    for (size_t i = 1; i <= na; i++) {
        int diag = row[0]; /* d[i-1][j-1] */
        row[0] = (int)i;
        for (size_t j = 1; j <= nb; j++) {
            int up = row[j], best = diag + (a[i - 1] != b[j - 1]);
            if (up + 1 < best)
                best = up + 1;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            diag = up;
            row[j] = best;
        }
    }
    return row[nb];
}

/* The command nearest to name (at most 2 edits away), or NULL. */
static const char *nearest_command(const char *name)
{
    const char *best = NULL;
    int d_best = 3;
    for (size_t i = 0; i < N_COMMANDS; i++) {
        int d = edit_distance(name, commands[i].name);
        if (d < d_best) {
            d_best = d;
            best = commands[i].name;
        }
    }
    return best;
}

/* The command's exit status. */
static int dispatch(int argc, char **argv)
{
    if (argc < 2) {
        cli_help_main(stderr);
        return CLI_USAGE;
    }
    if (cli_is_help(argv[1])) {
        cli_help_main(stdout);
        return CLI_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("dva %s\n", DVA_VERSION);
        return CLI_OK;
    }
    for (size_t i = 0; i < N_COMMANDS; i++)
        if (strcmp(argv[1], commands[i].name) == 0) {
            cli_cmd = commands[i].name;
            for (int k = 2; k < argc; k++)
                if (cli_is_help(argv[k])) {
                    commands[i].help(stdout);
                    return CLI_OK;
                }
            return commands[i].run(argc - 1, argv + 1);
        }
    const char *near = nearest_command(argv[1]);
    if (near)
        cli_error("unknown command \"%s\"; did you mean \"%s\"? (see dva "
                  "--help)", argv[1], near);
    else
        cli_error("unknown command \"%s\" (see dva --help)", argv[1]);
    return CLI_USAGE;
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off(); /* errors are values: check every status */
#ifdef __GLIBC__
    /* sweeps and studies make an evaluator (~200 kB) per point: keep glibc
     * from handing the heap top back to the kernel after each */
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
#endif
    int rc = dispatch(argc, argv);
    cli_progress_end();
    /* a report lost to a full disk or a closed pipe is a failure too */
    errno = 0;
    if (fflush(stdout) != 0 || ferror(stdout)) {
        cli_error("%s: cannot write the standard output (%s)", cli_cmd,
                  errno ? strerror(errno) : "write error");
        return rc ? rc : CLI_FAIL;
    }
    return rc;
}
