/* End-to-end tests of the dva command: the binary is run with fork/execv,
 * its stdout and stderr captured to files in a scratch directory, its exit
 * status checked, and its outputs (JSON with jansson, CSV by hand) checked
 * against identities, closed forms, the library called from the test
 * (the same problem loaded, solved, tuned or optimised in-process) and a
 * second command (an analysis of the written best.cfg, an uninterrupted run
 * against a resumed one). */
#define _XOPEN_SOURCE 700 /* posix_openpt, ptsname */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <jansson.h>

#include "dva/io.h"
#include "dva/calibrate.h"
#include "dva/optimise.h"
#include "dva/plot.h"
#include "dva/recording.h"
#include "dva/spectrum.h"
#include "testutil.h"

#define DVA DVA_BUILD_ROOT "/src/cli/dva"
#define DUAL DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg"
#define PHYS DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual.cfg"
#define DESIGN DVA_SOURCE_ROOT "/problems/gebai2016-design.cfg"
#define RANDOM_CFG DVA_SOURCE_ROOT "/problems/gebai2016-random.cfg"

static char scratch[] = "/tmp/dva-cli-XXXXXX";

/* ---- helpers ------------------------------------------------------------ */

static void path_in(char *out, size_t n, const char *a, const char *b)
{
    if (snprintf(out, n, "%s/%s", a, b) >= (int)n)
        fail_msg("path too long: %s/%s", a, b);
}

/* A fresh directory scratch/name; its path in out. */
static void subdir(char *out, size_t n, const char *name)
{
    path_in(out, n, scratch, name);
    if (mkdir(out, 0777) != 0)
        fail_msg("mkdir %s: %s", out, strerror(errno));
}

typedef struct {
    long fsize;   /* > 0: RLIMIT_FSIZE for the child, SIGXFSZ ignored */
    int wait;     /* 0: return the pid at once (run in the background) */
    const char *err_tty; /* non-NULL: stderr is this terminal, err unused */
    const char *cwd;     /* non-NULL: the child's working directory */
} run_opts;

/* Run dva with argv (argv[0] = "dva", NULL-terminated), stdout to out and
 * stderr to err; the exit status (128 + signal when killed), or the pid. */
static int run_with(const run_opts *o, const char *out, const char *err,
                    char *const argv[])
{
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int fo = open(out, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        int fe = o->err_tty ? open(o->err_tty, O_RDWR | O_NOCTTY)
                            : open(err, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        int fi = open("/dev/null", O_RDONLY);
        if (fo < 0 || fe < 0 || fi < 0 || dup2(fo, 1) < 0 || dup2(fe, 2) < 0
            || dup2(fi, 0) < 0 || (o->cwd && chdir(o->cwd) != 0))
            _exit(126);
        if (o->fsize > 0) {
            struct rlimit rl = {(rlim_t)o->fsize, (rlim_t)o->fsize};
            signal(SIGXFSZ, SIG_IGN); /* writes fail with EFBIG instead */
            if (setrlimit(RLIMIT_FSIZE, &rl) != 0)
                _exit(126);
        }
        execv(DVA, argv);
        _exit(127);
    }
    if (!o->wait)
        return (int)pid;
    int ws = 0;
    assert_int_equal(waitpid(pid, &ws, 0), pid);
    return WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
}

#define MAX_ARGS 32

/* run("name", "arg", ..., NULL): output in scratch/name.out, .err. */
static int run(const char *name, ...)
{
    char *argv[MAX_ARGS], out[512], err[512];
    int n = 0;
    va_list ap;
    argv[n++] = "dva";
    va_start(ap, name);
    for (char *a; (a = va_arg(ap, char *)) && n < MAX_ARGS - 1;)
        argv[n++] = a;
    va_end(ap);
    argv[n] = NULL;
    snprintf(out, sizeof out, "%s/%s.out", scratch, name);
    snprintf(err, sizeof err, "%s/%s.err", scratch, name);
    run_opts o = {0, 1, NULL, NULL};
    return run_with(&o, out, err, argv);
}

/* scratch/name.out or .err */
static char *output(const char *name, const char *ext)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s.%s", scratch, name, ext);
    return tu_read_file(path, NULL);
}

/* Exit status want, else fail showing the command's stderr. */
static void assert_status(int got, int want, const char *name)
{
    if (got != want) {
        char *e = output(name, "err");
        fail_msg("%s: exit status %d, want %d; stderr:\n%s", name, got, want, e);
    }
}

static json_t *json_file(const char *path)
{
    json_error_t e;
    json_t *j = json_load_file(path, 0, &e);
    if (!j)
        fail_msg("%s:%d: %s", path, e.line, e.text);
    return j;
}

static json_t *json_output(const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s.out", scratch, name);
    return json_file(path);
}

static json_t *get(json_t *o, const char *key)
{
    json_t *v = json_object_get(o, key);
    if (!v)
        fail_msg("no key \"%s\"", key);
    return v;
}

static double num(json_t *o, const char *key)
{
    json_t *v = get(o, key);
    if (!json_is_number(v))
        fail_msg("key \"%s\" is not a number", key);
    return json_number_value(v);
}

/* ---- CSV: a header and rows of comma-separated fields ------------------- */

#define CSV_MAX_COLS 128
#define CSV_MAX_ROWS 4096

typedef struct {
    char *text;
    int n_cols, n_rows;
    char *head[CSV_MAX_COLS];
    char **cell; /* n_rows x CSV_MAX_COLS */
} csv;

/* Fields of line, cut in place; empty fields are kept. */
static int split(char *line, char **out)
{
    int n = 0;
    for (;;) {
        char *comma = strchr(line, ',');
        out[n++] = line;
        if (!comma || n == CSV_MAX_COLS)
            return n;
        *comma = '\0';
        line = comma + 1;
    }
}

static csv *csv_read(const char *path)
{
    csv *c = calloc(1, sizeof *c);
    assert_non_null(c);
    c->text = tu_read_file(path, NULL);
    c->cell = calloc((size_t)CSV_MAX_ROWS * CSV_MAX_COLS, sizeof *c->cell);
    assert_non_null(c->cell);
    char *save, *line = strtok_r(c->text, "\n", &save);
    assert_non_null(line);
    c->n_cols = split(line, c->head);
    while ((line = strtok_r(NULL, "\n", &save)) && c->n_rows < CSV_MAX_ROWS) {
        int n = split(line, c->cell + (size_t)c->n_rows * CSV_MAX_COLS);
        if (n != c->n_cols)
            fail_msg("%s: row %d has %d fields, the header %d", path,
                     c->n_rows + 1, n, c->n_cols);
        c->n_rows++;
    }
    return c;
}

static void csv_free(csv *c)
{
    free(c->cell);
    free(c->text);
    free(c);
}

static int csv_col(const csv *c, const char *name)
{
    for (int j = 0; j < c->n_cols; j++)
        if (strcmp(c->head[j], name) == 0)
            return j;
    fail_msg("no column \"%s\"", name);
    return -1;
}

static const char *csv_str(const csv *c, int row, int col)
{
    return c->cell[(size_t)row * CSV_MAX_COLS + col];
}

static double csv_num(const csv *c, int row, int col)
{
    const char *s = csv_str(c, row, col);
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end)
        fail_msg("row %d column %s: \"%s\" is not a number", row, c->head[col], s);
    return v;
}

/* Data rows of a CSV file (lines after the header). */
static int csv_rows(const char *path)
{
    csv *c = csv_read(path);
    int n = c->n_rows;
    csv_free(c);
    return n;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Copy of src in dst with every occurrence of from replaced by to. */
static void copy_replacing(const char *src, const char *dst, const char *from,
                           const char *to)
{
    char *s = tu_read_file(src, NULL);
    assert_non_null(s);
    char *at = strstr(s, from);
    assert_non_null(at);
    FILE *f = fopen(dst, "w");
    assert_non_null(f);
    fwrite(s, 1, (size_t)(at - s), f);
    fputs(to, f);
    fputs(at + strlen(from), f);
    assert_int_equal(fclose(f), 0);
    free(s);
}

/* path loaded with the overrides key=value ... (NULL-terminated pairs) by
 * the library, as dva's --set would apply them; malloc'd. */
static dva_problem *load_with(const char *path, ...)
{
    dva_override ov[16];
    int n = 0;
    va_list ap;
    va_start(ap, path);
    for (const char *k; n < 16 && (k = va_arg(ap, const char *));) {
        ov[n].key = k;
        ov[n++].value = va_arg(ap, const char *);
    }
    va_end(ap);
    dva_problem *p = malloc(sizeof *p);
    assert_non_null(p);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_load_with(path, ov, n, p, &ctx) != DVA_OK)
        fail_msg("loading %s: %s", path, dva_ctx_message(&ctx));
    return p;
}

/* Digits after the decimal point of a printed number. */
static int decimals(const char *s)
{
    const char *dot = strchr(s, '.');
    return dot ? (int)strspn(dot + 1, "0123456789") : 0;
}

/* printed is v rounded to printed's own number of decimals. */
static void assert_printed(const char *printed, double v, const char *what)
{
    char want[64];
    snprintf(want, sizeof want, "%.*f", decimals(printed), v);
    if (strcmp(printed, want) != 0)
        fail_msg("%s: printed %s, the JSON's %.17g rounds to %s", what, printed,
                 v, want);
}

/* Some entry of the JSON array of strings list is s. */
static int json_list_has(json_t *list, const char *s)
{
    for (size_t i = 0; i < json_array_size(list); i++)
        if (strcmp(json_string_value(json_array_get(list, i)), s) == 0)
            return 1;
    return 0;
}

static int setup(void **state)
{
    (void)state;
    return mkdtemp(scratch) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    return tu_remove_tree(scratch);
}

/* ---- 1. usage ------------------------------------------------------------ */

static void test_usage(void **state)
{
    (void)state;
    static const char *const cmds[] = {"analyze", "frf", "tune", "optimize",
                                       "compare", "pareto", "sweep"};
    assert_status(run("help", "--help", NULL), 0, "help");
    char *o = output("help", "out");
    tu_assert_contains(o, "usage: dva COMMAND");
    for (size_t i = 0; i < sizeof cmds / sizeof *cmds; i++) {
        char needle[64];
        snprintf(needle, sizeof needle, "  %s ", cmds[i]);
        tu_assert_contains(o, needle);
    }
    free(o);

    assert_status(run("version", "--version", NULL), 0, "version");
    o = output("version", "out");
    if (strncmp(o, "dva ", 4) != 0 || !(o[4] >= '0' && o[4] <= '9')
        || o[strlen(o) - 1] != '\n' || strchr(o, '\n') != o + strlen(o) - 1)
        fail_msg("--version printed \"%s\"", o);
    free(o);

    for (size_t i = 0; i < sizeof cmds / sizeof *cmds; i++) {
        char want[64];
        assert_status(run("cmdhelp", cmds[i], "--help", NULL), 0, "cmdhelp");
        o = output("cmdhelp", "out");
        snprintf(want, sizeof want, "usage: dva %s FILE", cmds[i]);
        tu_assert_contains(o, want);
        free(o);
    }

    /* no command: usage on stderr, status 2 */
    assert_status(run("none", NULL), 2, "none");
    o = output("none", "err");
    tu_assert_contains(o, "usage: dva");
    free(o);

    assert_status(run("unknown", "frobnicate", DUAL, NULL), 2, "unknown");
    o = output("unknown", "err");
    tu_assert_contains(o, "unknown command \"frobnicate\"");
    if (strstr(o, "did you mean"))
        fail_msg("a suggestion for a word far from every command: %s", o);
    free(o);
    /* issue 12: the nearest command by edit distance; a real where an
     * integer is expected shown as a real; why a file cannot be read */
    static const struct {
        const char *argv[5]; /* NULL-padded */
        const char *want;
    } says[] = {
        {{"analyse", DUAL}, "unknown command \"analyse\"; did you mean \"analyze\"?"},
        {{"analyze", DESIGN, "--set", "optimize.starts=20000.0"},
         "--set optimize.starts=20000.0: expected an integer in [1, 100000], "
         "found 20000.0"},
        {{"analyze", DVA_SOURCE_ROOT "/problems"},
         "problems: cannot read the file (Is a directory)"},
    };
    for (size_t i = 0; i < sizeof says / sizeof *says; i++) {
        const char *const *a = says[i].argv;
        assert_status(run("says", a[0], a[1], a[2], a[3], a[4], NULL), 2, a[0]);
        o = output("says", "err");
        tu_assert_contains(o, says[i].want);
        free(o);
    }

    for (size_t i = 0; i < sizeof cmds / sizeof *cmds; i++) {
        assert_status(run("nofile", cmds[i], NULL), 2, "nofile");
        o = output("nofile", "err");
        if (!strstr(o, "no problem file given") && !strstr(o, "expected FILE"))
            fail_msg("dva %s without a file: stderr \"%s\"", cmds[i], o);
        free(o);
    }

    assert_status(run("missing", "analyze", "/nonexistent/dir/none.cfg", NULL), 2,
                  "missing");
    o = output("missing", "err");
    tu_assert_contains(o, "/nonexistent/dir/none.cfg: cannot read the file (No "
                          "such file or directory)");
    free(o);
    assert_status(run("badopt", "analyze", DUAL, "--bogus", NULL), 2, "badopt");

    /* a missing option value names the command */
    assert_status(run("noval", "optimize", DESIGN, "--threads", NULL), 2, "noval");
    o = output("noval", "err");
    tu_assert_contains(o, "dva: error: optimize: --threads needs a value");
    free(o);
    /* --json is optimize's (and analyze's) only */
    static const char *const no_json[] = {"compare", "pareto", "sweep"};
    for (size_t i = 0; i < sizeof no_json / sizeof *no_json; i++) {
        assert_status(run("nojson", no_json[i], DESIGN, "--json", "--set",
                          "absorbers.absorber1.beta=0.001:0.002:2", NULL), 2,
                      "nojson");
        o = output("nojson", "err");
        tu_assert_contains(o, "unexpected argument \"--json\"");
        free(o);
    }
}

/* A report lost on the way to stdout is a failure, not a success. */
static void test_stdout_full(void **state)
{
    (void)state;
    char *argv[] = {"dva", "analyze", DUAL, NULL};
    char err[600];
    path_in(err, sizeof err, scratch, "full.err");
    run_opts o = {0, 1, NULL, NULL};
    if (!exists("/dev/full"))
        skip();
    assert_int_equal(run_with(&o, "/dev/full", err, argv), 1);
    char *e = tu_read_file(err, NULL);
    assert_non_null(e);
    tu_assert_contains(e, "standard output");
    free(e);
}

/* ---- 2. analyze --json --------------------------------------------------- */

static const char *const BEAM_KEYS[] = {"beam_frequency_hz",
    "dunkerley_frequency_hz", "stress_max_mpa", "stress_alt_mpa",
    "stress_mean_mpa", "endurance_limit_mpa", "fatigue_sf", "yield_sf",
    "life_cycles", "life_hours", "transient_yield_sf"};
#define N_BEAM_KEYS (sizeof BEAM_KEYS / sizeof *BEAM_KEYS)

static void check_joints(json_t *doc)
{
    static const char *const names[] = {"shoulder", "elbow", "wrist"};
    json_t *joints = get(doc, "joints");
    assert_true(json_is_array(joints));
    assert_int_equal(json_array_size(joints), 3);
    for (size_t j = 0; j < 3; j++) {
        json_t *o = json_array_get(joints, j);
        assert_string_equal(json_string_value(get(o, "name")), names[j]);
        double unc = num(o, "uncontrolled_peak_deg"), ctl = num(o, "controlled_peak_deg");
        tu_assert_rel(num(o, "reduction_pct"), 100.0 * (unc - ctl) / unc, 1e-12,
                      "reduction_pct = 100 (unc - ctl) / unc");
        assert_true(num(o, "uncontrolled_rms_deg") > 0);
        assert_true(num(o, "controlled_rms_deg") > 0);
        /* an rms is at most the peak (sum of amplitudes) */
        assert_true(num(o, "controlled_rms_deg") <= ctl);
        assert_true(num(o, "uncontrolled_rms_deg") <= unc);
        double env = num(o, "controlled_envelope_min_deg");
        assert_true(env >= 0 && env <= ctl);
    }
}

static void check_absorber(json_t *a, int beam)
{
    double m = num(a, "mass_kg"), arm = num(a, "arm_m");
    double k = num(a, "stiffness_nm_per_rad"), c = num(a, "damping_nms_per_rad");
    tu_assert_rel(num(a, "frequency_hz"), sqrt(k / (m * arm * arm)) / (2 * M_PI),
                  1e-12, "frequency_hz = sqrt(k / (m a^2)) / 2 pi");
    tu_assert_rel(c, 0.0002 * k, 1e-12, "damping = 0.0002 stiffness");
    double peak = num(a, "angle_peak_deg"), env = num(a, "angle_envelope_min_deg");
    assert_true(peak > 0 && env >= 0 && env <= peak);
    for (size_t i = 0; i < N_BEAM_KEYS; i++) {
        json_t *v = get(a, BEAM_KEYS[i]);
        int life = strncmp(BEAM_KEYS[i], "life_", 5) == 0;
        if (!beam) {
            if (!json_is_null(v))
                fail_msg("pendulum absorber: %s is not null", BEAM_KEYS[i]);
        } else if (life) {
            /* finite life exactly when the fatigue factor is below 1, and
             * an infinite one is the string "infinite", never null (null
             * is "not applicable", issue 12) */
            const char *sv = json_string_value(v);
            int infinite = sv && strcmp(sv, "infinite") == 0;
            if (num(a, "fatigue_sf") < 1.0 ? !json_is_number(v) : !infinite)
                fail_msg("%s: %s is %s with fatigue_sf %g", json_string_value(
                         get(a, "name")), BEAM_KEYS[i], json_is_null(v) ? "null"
                         : sv ? sv : "a number", num(a, "fatigue_sf"));
        } else if (!json_is_number(v))
            fail_msg("beam absorber: %s is not a number", BEAM_KEYS[i]);
    }
    assert_true(json_is_array(get(a, "warnings")));
    if (beam) {
        /* fully reversed (mean stress 0): SF = Se / alternating stress */
        tu_assert_rel(num(a, "stress_mean_mpa") + 1.0, 1.0, 1e-15, "mean stress 0");
        tu_assert_rel(num(a, "fatigue_sf"),
                      num(a, "endurance_limit_mpa") / num(a, "stress_alt_mpa"), 1e-12,
                      "fatigue_sf = Se / stress_alt");
        /* Dunkerley (eq. 21): 1/f^2 = 1/f_beam^2 + 1/f_pendulum^2, from the
         * report's own two frequencies */
        double fb = num(a, "beam_frequency_hz"), fp = num(a, "frequency_hz");
        tu_assert_rel(num(a, "dunkerley_frequency_hz"),
                      1.0 / sqrt(1.0 / (fb * fb) + 1.0 / (fp * fp)), 1e-12,
                      "dunkerley = 1 / sqrt(1/f_beam^2 + 1/f_pendulum^2)");
    }
}

static void test_analyze_json(void **state)
{
    (void)state;
    assert_status(run("an", "analyze", DUAL, "--json", NULL), 0, "an");
    json_t *doc = json_output("an");
    assert_string_equal(json_string_value(get(doc, "name")), "gebai2016-dual");
    assert_string_equal(json_string_value(get(doc, "formulation")), "gebai2016");
    json_t *exc = get(doc, "excitation_hz"), *nf = get(doc, "natural_frequencies_hz");
    assert_int_equal(json_array_size(exc), 2);
    json_t *arm = get(nf, "arm"), *ctl = get(nf, "controlled");
    assert_int_equal(json_array_size(arm), 3);
    assert_int_equal(json_array_size(ctl), 5);
    /* the excitation is at mode1 and mode2 of the arm alone */
    for (size_t k = 0; k < 2; k++)
        assert_true(json_number_value(json_array_get(exc, k))
                    == json_number_value(json_array_get(arm, k)));
    for (size_t k = 1; k < 5; k++)
        assert_true(json_number_value(json_array_get(ctl, k))
                    > json_number_value(json_array_get(ctl, k - 1)));
    check_joints(doc);
    json_t *abs = get(doc, "absorbers");
    assert_int_equal(json_array_size(abs), 2);
    assert_string_equal(json_string_value(get(json_array_get(abs, 0), "name")), "absorber1");
    assert_string_equal(json_string_value(get(json_array_get(abs, 1), "name")), "absorber2");
    for (size_t i = 0; i < 2; i++)
        check_absorber(json_array_get(abs, i), 0);
    /* Table 3 of the paper, as in the file */
    tu_assert_rel(num(json_array_get(abs, 0), "mass_kg"), 0.105239, 1e-15, "absorber1 mass");
    tu_assert_rel(num(json_array_get(abs, 0), "arm_m"), 0.0776, 1e-15, "absorber1 arm");
    json_decref(doc);

    /* the closed form, whose Dunkerley figure uses the reported beam mode
     * (under "fe" that is the FE second mode, not eq. 22's) */
    assert_status(run("phys", "analyze", PHYS, "--json", "--set",
                      "absorbers.absorber1.stiffness_model=euler-bernoulli",
                      "--set", "absorbers.absorber2.stiffness_model=euler-bernoulli",
                      NULL), 0, "phys");
    doc = json_output("phys");
    check_joints(doc);
    abs = get(doc, "absorbers");
    assert_int_equal(json_array_size(abs), 2);
    for (size_t i = 0; i < 2; i++)
        check_absorber(json_array_get(abs, i), 1);
    json_decref(doc);
}

/* The text report's joint table: each line's reduction is 100 (unc - ctl) /
 * unc of its own printed peaks (to what the rounding allows), and every
 * figure is the JSON's rounded to the printed digits. */
static void check_text_joints(const char *file, const char *name)
{
    char jname[64];
    snprintf(jname, sizeof jname, "%s-json", name);
    assert_status(run(name, "analyze", file, NULL), 0, name);
    assert_status(run(jname, "analyze", file, "--json", NULL), 0, jname);
    char *text = output(name, "out");
    json_t *doc = json_output(jname), *joints = get(doc, "joints");
    char *at = strstr(text, "\n  joint ");
    if (!at)
        fail_msg("%s: no joint table in:\n%s", file, text);
    at = strchr(at + 1, '\n') + 1; /* the first line below the header */
    size_t j = 0;
    for (char *line = at; *line && *line != '\n'; j++) {
        char *end = strchr(line, '\n');
        assert_non_null(end);
        *end = '\0';
        char jn[64], su[64], sc[64], sr[64], rest[8] = "";
        if (sscanf(line, " %63s %63s deg %63s deg %63s %7s", jn, su, sc, sr, rest)
                != 5 || strcmp(rest, "%") != 0)
            fail_msg("%s: joint line \"%s\"", file, line);
        if (j >= json_array_size(joints))
            fail_msg("%s: more joint lines than the JSON's %zu joints", file,
                     json_array_size(joints));
        json_t *o = json_array_get(joints, j);
        assert_string_equal(jn, json_string_value(get(o, "name")));
        double u = strtod(su, NULL), c = strtod(sc, NULL), r = strtod(sr, NULL);
        /* half a unit of the last printed digit of each figure */
        double eu = 0.5 * pow(10, -decimals(su)), ec = 0.5 * pow(10, -decimals(sc));
        double er = 0.5 * pow(10, -decimals(sr));
        double want = 100.0 * (u - c) / u;
        /* |d(c/u)| <= (ec + (c/u) eu) / (u - eu) for the rounded peaks */
        double tol = er + 100.0 * (ec + fabs(c / u) * eu) / (u - eu) + 1e-12;
        if (!(fabs(r - want) <= tol))
            fail_msg("%s %s: reduction %s %%, 100 (%s - %s) / %s = %.6f (tol %.3g)",
                     file, jn, sr, su, sc, su, want, tol);
        assert_printed(su, num(o, "uncontrolled_peak_deg"), "uncontrolled peak");
        assert_printed(sc, num(o, "controlled_peak_deg"), "controlled peak");
        assert_printed(sr, num(o, "reduction_pct"), "reduction");
        line = end + 1;
    }
    assert_int_equal(j, json_array_size(joints));
    assert_int_equal(j, 3);
    json_decref(doc);
    free(text);
}

static void test_analyze_text(void **state)
{
    (void)state;
    check_text_joints(DUAL, "an-text-dual");
    check_text_joints(PHYS, "an-text-phys");
}

/* --set reaches the analysis: a stiffer elbow muscle moves the arm's modes
 * to those of the library on the same override, and the excitation (mode1,
 * mode2) follows them. */
static void test_analyze_set(void **state)
{
    (void)state;
    /* issue 12: a unit slip warns in the JSON's warnings, the report and on
     * stderr; the plausible problem has no such warning */
    assert_status(run("an-slip", "analyze", DUAL, "--json", "--set",
                      "arm.segments.forearm.length=450", NULL), 0, "an-slip");
    json_t *slip = json_output("an-slip");
    json_t *w = get(slip, "warnings");
    assert_int_equal(json_array_size(w), 1);
    tu_assert_contains(json_string_value(json_array_get(w, 0)),
                       "arm.segments.forearm.length = 450 m is outside");
    json_decref(slip);
    char *e = output("an-slip", "err");
    tu_assert_contains(e, "forearm.length = 450 m is outside");
    free(e);
    assert_status(run("an-slip-t", "analyze", DUAL, "--set",
                      "arm.segments.forearm.length=450", NULL), 0, "an-slip-t");
    char *o = output("an-slip-t", "out");
    tu_assert_contains(o, "warning: arm.segments.forearm.length = 450 m");
    free(o);
    assert_status(run("an-plain", "analyze", DUAL, "--json", NULL), 0, "an-plain");
    slip = json_output("an-plain");
    assert_int_equal(json_array_size(get(slip, "warnings")), 0);
    json_decref(slip);
    assert_status(run("an-set", "analyze", DUAL, "--json", "--set",
                      "arm.muscles.elbow.stiffness=80", NULL), 0, "an-set");
    json_t *doc = json_output("an-set");
    json_t *arm = get(get(doc, "natural_frequencies_hz"), "arm");
    json_t *exc = get(doc, "excitation_hz");
    dva_problem *p = load_with(DUAL, "arm.muscles.elbow.stiffness", "80", NULL);
    dva_problem *p0 = tu_load_problem(DUAL);
    /* the override is the one the library applied */
    int m = 0;
    while (m < p->arm.n_muscles && strcmp(p->arm.mus[m].name, "elbow") != 0)
        m++;
    assert_true(m < p->arm.n_muscles);
    assert_true(p->arm.mus[m].stiffness == 80.0 && p0->arm.mus[m].stiffness != 80.0);
    double f[DVA_MAX_SEGMENTS], f0[DVA_MAX_SEGMENTS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_arm_frequencies(p, f, &ctx)
        || dva_problem_arm_frequencies(p0, f0, &ctx))
        fail_msg("arm frequencies: %s", dva_ctx_message(&ctx));
    assert_int_equal(json_array_size(arm), 3);
    double moved = 0;
    for (size_t k = 0; k < 3; k++) {
        double got = json_number_value(json_array_get(arm, k));
        tu_assert_rel(got, f[k], 1e-12, "arm mode with the stiffer elbow");
        moved = fmax(moved, fabs(got - f0[k]) / f0[k]);
    }
    if (!(moved > 1e-3))
        fail_msg("--set arm.muscles.elbow.stiffness=80 moved the modes by %g", moved);
    for (size_t k = 0; k < 2; k++)
        tu_assert_rel(json_number_value(json_array_get(exc, k)), f[k], 1e-12,
                      "excitation at the modified modes");
    json_decref(doc);
    free(p);
    free(p0);
}

/* ---- 3. bad input -------------------------------------------------------- */

static void test_bad_input(void **state)
{
    (void)state;
    char typo[512];
    path_in(typo, sizeof typo, scratch, "typo.cfg");
    /* line 30 of the dual problem is the device */
    copy_replacing(DUAL, typo, "device = { segment =", "device = { segmnt =");
    char *text = tu_read_file(typo, NULL);
    int line = 1;
    for (char *p = text; p < strstr(text, "segmnt"); p++)
        line += *p == '\n';
    free(text);
    char want[600];
    snprintf(want, sizeof want, "%s:%d: device.segmnt", typo, line);
    assert_status(run("typo", "analyze", typo, NULL), 2, "typo");
    char *e = output("typo", "err");
    tu_assert_contains(e, want);
    tu_assert_contains(e, "unknown key");
    free(e);
    char *o = output("typo", "out");
    assert_string_equal(o, "");
    free(o);

    assert_status(run("neg", "analyze", DUAL, "--set",
                      "absorbers.absorber1.pendulum.mass=-1", NULL), 2, "neg");
    e = output("neg", "err");
    tu_assert_contains(e, "pendulum.mass");
    tu_assert_contains(e, "-1");
    free(e);

    assert_status(run("nokey", "analyze", DUAL, "--set",
                      "absorbers.absorber9.pendulum.mass=0.1", NULL), 2, "nokey");
    e = output("nokey", "err");
    tu_assert_contains(e, "absorber9");
    free(e);
    assert_status(run("nokey2", "analyze", DUAL, "--set", "nothing.here=1", NULL), 2,
                  "nokey2");
    e = output("nokey2", "err");
    tu_assert_contains(e, "nothing");
    free(e);
    /* a misspelt last component is an unknown key of that group */
    assert_status(run("nokey3", "analyze", DUAL, "--set",
                      "absorbers.absorber1.pendulum.mas=0.1", NULL), 2, "nokey3");
    e = output("nokey3", "err");
    tu_assert_contains(e, "pendulum.mas");
    free(e);
    assert_status(run("noeq", "analyze", DUAL, "--set", "novalue", NULL), 2, "noeq");
}

/* dva help: the key reference, the completion's questions, and exit 2
 * for a topic it does not know. */
static void test_help(void **state)
{
    (void)state;
    assert_status(run("hp", "help", "problem", NULL), 0, "hp");
    char *o = output("hp", "out");
    /* a group of each form and its keys, as README's example has them */
    tu_assert_contains(o, "absorbers[].tip: the block on the beam");
    tu_assert_contains(o, "mass_position");
    tu_assert_contains(o, "default: 20000");
    free(o);
    assert_status(run("hman", "help", "problem", "--man", NULL), 0, "hman");
    o = output("hman", "out");
    tu_assert_contains(o, ".TH DVA\\-PROBLEM 5");
    free(o);
    assert_status(run("hopt", "help", "options", "analyze", NULL), 0, "hopt");
    o = output("hopt", "out");
    assert_string_equal(o, "--json\n--set\n--angles\n--help\n");
    free(o);
    /* keys of a file that does not load: the generic paths, no message */
    assert_status(run("hkeys", "help", "keys", "no-such.cfg", NULL), 0, "hkeys");
    o = output("hkeys", "out");
    tu_assert_contains(o, "\nabsorbers.0.pendulum.beta\n");
    free(o);
    o = output("hkeys", "err");
    assert_string_equal(o, "");
    free(o);
    assert_status(run("hbad", "help", "problme", NULL), 2, "hbad");
    o = output("hbad", "err");
    tu_assert_contains(o, "expected problem, man, commands");
    free(o);
    assert_status(run("hbad2", "help", "options", "analyse", NULL), 2, "hbad2");
    assert_status(run("hbad3", "help", "problem", "--html", NULL), 2, "hbad3");
}

/* dva's own OpenMP wait is passive (main.c), a policy the user set is
 * kept: libgomp's verbose display gives the spin count each implies (its
 * manual: 0 under PASSIVE, 30 billion under ACTIVE, 300,000 unset). */
static void test_wait_policy(void **state)
{
    (void)state;
#ifndef DVA_GOMP_STATIC
    skip(); /* libgomp shared: its constructor reads the environment first */
#else
    const char *was = getenv("OMP_WAIT_POLICY");
    char *saved = was ? strdup(was) : NULL;
    unsetenv("OMP_WAIT_POLICY");
    setenv("OMP_DISPLAY_ENV", "verbose", 1);
    assert_status(run("wpdef", "--version", NULL), 0, "wpdef");
    setenv("OMP_WAIT_POLICY", "active", 1);
    assert_status(run("wpact", "--version", NULL), 0, "wpact");
    unsetenv("OMP_DISPLAY_ENV");
    if (saved)
        setenv("OMP_WAIT_POLICY", saved, 1);
    else
        unsetenv("OMP_WAIT_POLICY");
    free(saved);
    char *e = output("wpdef", "err");
    tu_assert_contains(e, "GOMP_SPINCOUNT = '0'");
    free(e);
    e = output("wpact", "err");
    tu_assert_contains(e, "GOMP_SPINCOUNT = '30000000000'");
    free(e);
#endif
}

/* Integer keys take --set values like the file's integer literals. */
static void test_set_integer_key(void **state)
{
    (void)state;
    assert_status(run("setint", "analyze", DESIGN, "--set", "optimize.starts=8",
                      "--set", "pareto.points=9", NULL), 0, "setint");
    /* and a non-integer there is still refused */
    assert_status(run("setint2", "analyze", DESIGN, "--set", "optimize.starts=8.5",
                      NULL), 2, "setint2");
    char *e = output("setint2", "err");
    tu_assert_contains(e, "optimize.starts");
    free(e);
}

/* ---- 4. frf -------------------------------------------------------------- */

static void test_frf(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "frf");
    path_in(path, sizeof path, dir, "frf.csv");
    assert_status(run("frf", "frf", DUAL, "--points", "50", "-o", path, NULL), 0, "frf");
    char *text = tu_read_file(path, NULL);
    assert_non_null(text);
    const char *header = "frequency_hz,shoulder_arm_deg,shoulder_controlled_deg,"
        "elbow_arm_deg,elbow_controlled_deg,wrist_arm_deg,wrist_controlled_deg,"
        "absorber1_deg,absorber2_deg\n";
    if (strncmp(text, header, strlen(header)) != 0)
        fail_msg("header:\n%.*s", (int)strcspn(text, "\n") + 1, text);
    free(text);
    csv *c = csv_read(path);
    assert_int_equal(c->n_rows, 50);
    assert_int_equal(c->n_cols, 9);
    assert_true(csv_num(c, 0, 0) == 1.0);
    assert_true(csv_num(c, 49, 0) == 15.0);
    for (int k = 0; k < 50; k++)
        tu_assert_rel(csv_num(c, k, 0), 1.0 + 14.0 * k / 49, 1e-15, "grid");

    /* mode 1 of the arm alone, from analyze */
    assert_status(run("frf-an", "analyze", DUAL, "--json", NULL), 0, "frf-an");
    json_t *doc = json_output("frf-an");
    double f1 = json_number_value(json_array_get(
        get(get(doc, "natural_frequencies_hz"), "arm"), 0));
    json_decref(doc);
    int near = 0;
    for (int k = 1; k < 50; k++)
        if (fabs(csv_num(c, k, 0) - f1) < fabs(csv_num(c, near, 0) - f1))
            near = k;
    assert_true(near > 0 && near < 49);
    static const char *const arm_cols[] = {"shoulder_arm_deg", "elbow_arm_deg",
                                           "wrist_arm_deg"};
    for (int j = 0; j < 3; j++) {
        int col = csv_col(c, arm_cols[j]);
        double m = csv_num(c, near, col);
        if (!(m > csv_num(c, near - 1, col) && m > csv_num(c, near + 1, col)))
            fail_msg("%s at %g Hz (mode 1 %g Hz): %g, neighbours %g %g",
                     arm_cols[j], csv_num(c, near, 0), f1, m,
                     csv_num(c, near - 1, col), csv_num(c, near + 1, col));
    }
    /* every column at a few rows, against the library's receptance to unit
     * in-phase moments at the excitation joints (|x| in degrees) */
    dva_problem *p = tu_load_problem(DUAL);
    dva_system *sys = tu_problem_system(p);
    dva_eval *ev = tu_make_eval(sys);
    double complex F[DVA_MAX_SEGMENTS] = {0};
    for (int i = 0; i < p->n_exc; i++)
        F[p->exc[i].joint] = 1.0;
    int n = p->arm.n_segments;
    assert_int_equal(c->n_cols, 1 + 2 * n + p->n_abs);
    const int rows[] = {0, near - 1, near, 24, 49};
    for (size_t r = 0; r < sizeof rows / sizeof *rows; r++) {
        int k = rows[r];
        double complex x0[DVA_MAX_SEGMENTS], x[DVA_MAX_DOF];
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        if (dva_eval_solve(ev, 2 * M_PI * csv_num(c, k, 0), F, x0, x, &ctx))
            fail_msg("dva_eval_solve: %s", dva_ctx_message(&ctx));
        char col[128];
        for (int j = 0; j < n; j++) {
            snprintf(col, sizeof col, "%s_arm_deg", p->arm.seg[j].joint);
            tu_assert_rel(csv_num(c, k, csv_col(c, col)), cabs(x0[j]) * 180 / M_PI,
                          1e-12, col);
            snprintf(col, sizeof col, "%s_controlled_deg", p->arm.seg[j].joint);
            tu_assert_rel(csv_num(c, k, csv_col(c, col)), cabs(x[j]) * 180 / M_PI,
                          1e-12, col);
        }
        for (int i = 0; i < p->n_abs; i++) {
            snprintf(col, sizeof col, "%s_deg", p->abs[i].name);
            tu_assert_rel(csv_num(c, k, csv_col(c, col)),
                          cabs(x[n + i]) * 180 / M_PI, 1e-12, col);
        }
    }
    dva_eval_destroy(ev);
    free(sys);
    free(p);
    csv_free(c);
    tu_assert_no_temporaries(dir);

    /* stdout without -o: the same table */
    assert_status(run("frf-stdout", "frf", DUAL, "--points", "50", NULL), 0, "frf-stdout");
    char *o = output("frf-stdout", "out");
    text = tu_read_file(path, NULL);
    assert_string_equal(o, text);
    free(o);
    free(text);

    assert_status(run("frf-bad", "frf", DUAL, "--points", "1", NULL), 2, "frf-bad");
    assert_status(run("frf-bad2", "frf", DUAL, "--from", "5", "--to", "2", NULL), 2,
                  "frf-bad2");
    /* no input joint would be an all-zero table */
    assert_status(run("frf-noin", "frf", DUAL, "--input", "", NULL), 2, "frf-noin");
    assert_status(run("frf-noin2", "frf", DUAL, "--input", ",", NULL), 2, "frf-noin2");
    o = output("frf-noin", "out");
    assert_string_equal(o, "");
    free(o);
}

/* The first "set object" band and "set arrow" frequency of the FRF script
 * text whose arrow is at about want_hz (Hz): 1 when found. */
static int frf_mark(const char *gp, double want_hz, double *lo, double *hi)
{
    for (const char *p = gp; (p = strstr(p, "set arrow ")); p++) {
        int n;
        double f, g;
        if (sscanf(p, "set arrow %d from %lf, graph 0 to %lf", &n, &f, &g) != 3
            || fabs(f - want_hz) > 1e-9)
            continue;
        char obj[64];
        snprintf(obj, sizeof obj, "set object %d rect from ", n);
        const char *q = strstr(gp, obj);
        *lo = *hi = f;
        return !q || sscanf(q + strlen(obj), "%lf, graph 0 to %lf", lo, hi) == 2;
    }
    return 0;
}

/* frf --plot marks the problem's own excitation: its modes (modeN
 * resolved, from analyze) and, under 0.5 Hz Gaussian bands, a band of
 * +-0.25 Hz around each; --set reaches the table and the marks. */
static void test_frf_plot_marks(void **state)
{
    (void)state;
    char dir[512], path[600], gp[600];
    subdir(dir, sizeof dir, "frf-marks");
    path_in(path, sizeof path, dir, "frf.csv");
    path_in(gp, sizeof gp, dir, "frf.gp");
    assert_status(run("frfm-an", "analyze", RANDOM_CFG, "--json", NULL), 0, "frfm-an");
    json_t *doc = json_output("frfm-an");
    double f1 = json_number_value(json_array_get(
        get(get(doc, "natural_frequencies_hz"), "arm"), 0));
    double f2 = json_number_value(json_array_get(
        get(get(doc, "natural_frequencies_hz"), "arm"), 1));
    json_decref(doc);
    assert_status(run("frfm", "frf", RANDOM_CFG, "--points", "60", "-o", path,
                      "--plot", NULL), 0, "frfm");
    char *text = tu_read_file(gp, NULL), label[32];
    double lo, hi;
    for (int m = 0; m < 2; m++) {
        double f = m ? f2 : f1;
        if (!frf_mark(text, f, &lo, &hi))
            fail_msg("no mark at %.17g Hz in\n%s", f, text);
        tu_assert_rel(lo, f - 0.25, 1e-9, "band lo");
        tu_assert_rel(hi, f + 0.25, 1e-9, "band hi");
        snprintf(label, sizeof label, "'%.2f Hz'", f);
        tu_assert_contains(text, label);
    }
    tu_assert_contains(text, "title 'band FWHM'");
    assert_null(strstr(text, "3-7 Hz"));
    free(text);

    /* --set: a tone at 4.2 Hz (no band), and a damper that changes the
     * controlled response, not the arm alone */
    assert_status(run("frfm-set", "frf", DUAL, "--points", "60", "-o", path,
                      "--plot", "--set", "excitation.0.frequency=4.2", "--set",
                      "absorbers.absorber1.pendulum.beta=0.02", NULL), 0, "frfm-set");
    text = tu_read_file(gp, NULL);
    assert_true(frf_mark(text, 4.2, &lo, &hi));
    assert_true(lo == 4.2 && hi == 4.2);
    tu_assert_contains(text, "'4.20 Hz'");
    assert_null(strstr(text, "band FWHM"));
    free(text);
    path_in(gp, sizeof gp, dir, "plain.csv");
    assert_status(run("frfm-plain", "frf", DUAL, "--points", "60", "-o", gp, NULL),
                  0, "frfm-plain");
    csv *plain = csv_read(gp), *set = csv_read(path);
    int arm = csv_col(set, "wrist_arm_deg"), ctl = csv_col(set, "wrist_controlled_deg");
    double most = 0;
    for (int k = 0; k < 60; k++) {
        tu_assert_rel(csv_num(set, k, arm), csv_num(plain, k, arm), 1e-12, "arm alone");
        most = fmax(most, fabs(csv_num(set, k, ctl) / csv_num(plain, k, ctl) - 1));
    }
    assert_true(most > 0.1); /* 100 times the damping, near its tuning */
    csv_free(plain);
    csv_free(set);
    /* a bad --set is a usage error */
    assert_status(run("frfm-bad", "frf", DUAL, "--set", "nope.key=1", NULL), 2,
                  "frfm-bad");
    assert_status(run("frfm-bad2", "frf", DUAL, "--set", "noequals", NULL), 2,
                  "frfm-bad2");
}

/* ---- 4b. tune ------------------------------------------------------------ */

/* dva simulate end to end: the files, the JSON keys, the Table 3 dual's
 * start-up overshoot (1.50 times the steady swing at 1.84 s, an
 * independent simulation from rest) and the CSV's own maximum. */
static void test_simulate(void **state)
{
    (void)state;
    char dir[512], path[600], js[600];
    subdir(dir, sizeof dir, "simulate");
    path_in(path, sizeof path, dir, "simulate.csv");
    path_in(js, sizeof js, dir, "summary.json");
    assert_status(run("sim", "simulate", DUAL, "--duration", "4", "--rate", "500",
                      "--window", "1:3", "--json", "-o", dir, NULL), 0, "sim");
    char *text = tu_read_file(path, NULL);
    const char *header = "time_s,shoulder_uncontrolled_deg,elbow_uncontrolled_deg,"
        "wrist_uncontrolled_deg,shoulder_controlled_deg,elbow_controlled_deg,"
        "wrist_controlled_deg,absorber1_deg,absorber2_deg\n";
    if (strncmp(text, header, strlen(header)) != 0)
        fail_msg("header:\n%.*s", (int)strcspn(text, "\n") + 1, text);
    free(text);
    csv *c = csv_read(path);
    assert_int_equal(c->n_rows, 2001);
    tu_assert_close(csv_num(c, 2000, 0), 4.0, 1e-12, "last time");
    double top = 0.0;
    for (int k = 0; k < c->n_rows; k++) {
        tu_assert_close(csv_num(c, k, 0), k / 500.0, 1e-9, "time grid");
        top = fmax(top, fabs(csv_num(c, k, csv_col(c, "absorber1_deg"))));
    }
    tu_assert_close(csv_num(c, 0, csv_col(c, "absorber1_deg")), 0.0, 1e-9, "rest");
    json_t *doc = json_output("sim"), *file = json_file(js);
    json_t *a1 = json_array_get(get(doc, "absorbers"), 0);
    tu_assert_rel(num(a1, "transient_ratio"), 1.50, 0.01, "start-up ratio");
    tu_assert_close(num(a1, "transient_peak_time_s"), 1.84, 0.02, "its time");
    /* the samples at 500 Hz miss the top by at most (w h)^2 / 8 ~ 1e-3 */
    tu_assert_rel(num(a1, "transient_peak_deg"), top, 2e-3, "CSV maximum");
    assert_true(num(a1, "local_peak_min_deg") <= num(a1, "local_peak_max_deg"));
    assert_true(num(a1, "local_peak_max_deg") <= num(a1, "angle_peak_deg"));
    tu_assert_rel(num(json_array_get(get(file, "absorbers"), 0), "transient_ratio"),
                  num(a1, "transient_ratio"), 0, "summary.json = stdout");
    json_t *w = get(doc, "window_s");
    assert_true(json_number_value(json_array_get(w, 0)) == 1.0
                && json_number_value(json_array_get(w, 1)) == 3.0);
    json_t *j0 = json_array_get(get(doc, "joints"), 0);
    tu_assert_rel(num(j0, "reduction_pct"),
                  100 * (1 - num(j0, "controlled_peak_deg")
                         / num(j0, "uncontrolled_peak_deg")), 1e-12, "eq. (39)");
    json_decref(doc);
    json_decref(file);
    csv_free(c);
    /* the adaptive ODE tells the same story */
    assert_status(run("sim-ode", "simulate", DUAL, "--duration", "4", "--method",
                      "ode", "--json", "-o", dir, NULL), 0, "sim-ode");
    doc = json_output("sim-ode");
    tu_assert_rel(num(json_array_get(get(doc, "absorbers"), 0), "transient_ratio"),
                  1.50, 0.01, "ode start-up ratio");
    json_decref(doc);
    static const char *const bad[][2] = {{"--window", "3:1"}, {"--method", "euler"},
        {"--duration", "-1"}, {"--window", "9:"}, {"--rate", "x"}};
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++)
        assert_status(run("sim-bad", "simulate", DUAL, "--duration", "4", bad[k][0],
                          bad[k][1], "-o", dir, NULL), 2, "sim-bad");
}

/* simulate under random tremor: the seed in the summary, the run from
 * rest, one seed one history and another seed another; the ODE and a ramp
 * refused. */
static void test_simulate_random(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "simulate-random");
    path_in(path, sizeof path, dir, "simulate.csv");
    double last[3];
    const char *seeds[] = {"5", "5", "6"};
    for (int s = 0; s < 3; s++) {
        assert_status(run("simr", "simulate", RANDOM_CFG, "--duration", "2",
                          "--rate", "200", "--seed", seeds[s], "--json", "-o",
                          dir, NULL), 0, "simr");
        json_t *doc = json_output("simr");
        assert_int_equal(json_integer_value(get(doc, "realisation_seed")),
                         atoi(seeds[s]));
        json_decref(doc);
        csv *c = csv_read(path);
        int col = csv_col(c, "wrist_controlled_deg");
        tu_assert_close(csv_num(c, 0, col), 0.0, 1e-9, "rest");
        last[s] = csv_num(c, c->n_rows - 1, col);
        csv_free(c);
    }
    assert_true(last[0] == last[1]);
    assert_true(last[0] != last[2]);
    assert_status(run("simr-ode", "simulate", RANDOM_CFG, "--duration", "2",
                      "--method", "ode", "-o", dir, NULL), 2, "simr-ode");
    assert_status(run("simr-seed", "simulate", RANDOM_CFG, "--seed", "-3", "-o",
                      dir, NULL), 2, "simr-seed");
    /* analyze judges by rainflow; the optimiser refuses it */
    assert_status(run("rf", "analyze", PHYS, "--set", "fatigue.method=rainflow",
                      "--json", NULL), 0, "rf");
    json_t *doc = json_output("rf");
    tu_assert_close(num(doc, "fatigue_duration_s"), 600.0, 0, "history s");
    json_t *a1 = json_array_get(get(doc, "absorbers"), 0);
    tu_assert_rel(num(a1, "damage_per_hour") * num(a1, "life_hours"), 1.0, 1e-12,
                  "life = 1 / damage rate");
    json_decref(doc);
    assert_status(run("rf-opt", "optimize", DESIGN, "--set",
                      "fatigue.method=rainflow", "-o", dir, NULL), 2, "rf-opt");
    char *e = output("rf-opt", "err");
    tu_assert_contains(e, "too slow for an optimiser");
    free(e);
}

static void test_tune(void **state)
{
    (void)state;
    /* a target the geometry cannot reach: a failure to compute, status 1 */
    assert_status(run("tune-far", "tune", PHYS, "--absorber", "absorber1",
                      "--target", "100", NULL), 1, "tune-far");
    char *e = output("tune-far", "err");
    tu_assert_contains(e, "not the target");
    free(e);
    /* a malformed target is bad usage */
    assert_status(run("tune-bad", "tune", PHYS, "--absorber", "absorber1",
                      "--target", "mode9", NULL), 2, "tune-bad");
}

/* tune -o keeps the file: the written text has the input's lines, each
 * byte of them, but for n lines that hold the rewritten values (issue 12). */
static void assert_same_but_lines(const char *in, const char *out, int n)
{
    char *a = tu_read_file(in, NULL), *b = tu_read_file(out, NULL);
    assert_true(a && b);
    int differ = 0, lines_a = 0, lines_b = 0;
    char *sa, *sb, *la = strtok_r(a, "\n", &sa), *lb = strtok_r(b, "\n", &sb);
    for (; la && lb; la = strtok_r(NULL, "\n", &sa), lb = strtok_r(NULL, "\n", &sb)) {
        differ += strcmp(la, lb) != 0;
        lines_a++;
        lines_b++;
    }
    assert_null(la);
    assert_null(lb);
    assert_int_equal(lines_a, lines_b);
    assert_int_equal(differ, n);
    free(a);
    free(b);
}

/* The value `dva tune` prints: "NAME KEY = VALUE m". */
static double tuned_value(const char *name, const char *absorber, const char *key)
{
    char *o = output(name, "out"), want[160];
    snprintf(want, sizeof want, "%s %s = %%lf m", absorber, key);
    double v = NAN;
    if (sscanf(o, want, &v) != 1)
        fail_msg("%s: no \"%s %s = VALUE m\" in:\n%s", name, absorber, key, o);
    free(o);
    return v;
}

/* Successful tunings: the printed value against the library's own tuning
 * and a closed form, and the written file analysed again. */
static void test_tune_success(void **state)
{
    (void)state;
    char out1[600], out2[600], in1[600], in2[600];
    path_in(out1, sizeof out1, scratch, "tuned1.cfg");
    path_in(out2, sizeof out2, scratch, "tuned2.cfg");
    /* the physical dual with absorber1's model written out (the bundled file
     * leaves it to the default), so that --set rewrites it in place */
    path_in(in1, sizeof in1, scratch, "tune-in1.cfg");
    copy_replacing(PHYS, in1, "mass_position = 0.0776; beta = 0.0002; }",
                   "mass_position = 0.0776; beta = 0.0002; stiffness_model = \"fe\"; }");
    path_in(in2, sizeof in2, scratch, "tune-in2.cfg");
    copy_replacing(PHYS, in2, "mass_position = 0.0531; beta = 0.0002; }",
                   "mass_position = 0.0531; beta = 0.0002; stiffness_model = \"fe\"; }");

    /* mass_position (the default) on Dunkerley's frequency, paper stiffness */
    assert_status(run("tune-dk", "tune", in1, "--absorber", "absorber1",
                      "--frequency", "dunkerley", "--set",
                      "absorbers.absorber1.stiffness_model=gebai2016", "-o", out1,
                      NULL), 0, "tune-dk");
    double a1 = tuned_value("tune-dk", "absorber1", "mass_position");
    /* the library on the same problem: the default target is the arm mode
     * nearest the present Dunkerley frequency (mode 1 here), the bracket
     * keeps the block on the beam */
    dva_problem *p = load_with(PHYS, "absorbers.absorber1.stiffness_model",
                               "gebai2016", NULL);
    dva_absorber *ab = &p->abs[dva_problem_absorber(p, "absorber1")];
    double arm[DVA_MAX_SEGMENTS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_arm_frequencies(p, arm, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    double now = dva_absorber_frequency_hz(ab, p->mat, DVA_TUNE_DUNKERLEY);
    int mode = 0;
    for (int j = 1; j < p->arm.n_segments; j++)
        if (fabs(arm[j] - now) < fabs(arm[mode] - now))
            mode = j;
    assert_int_equal(mode, 0);
    double half = ab->tip_length / 2;
    if (dva_absorber_tune(ab, p->mat, "mass_position", half, ab->beam_length - half,
                          arm[0], DVA_TUNE_DUNKERLEY, &ctx))
        fail_msg("dva_absorber_tune: %s", dva_ctx_message(&ctx));
    tu_assert_rel(a1, ab->mass_position, 1e-12, "tuned mass_position = library's");
    free(p);
    /* the written problem: its Dunkerley frequency is the arm's mode 1 */
    assert_status(run("tune-dk-an", "analyze", out1, "--json", NULL), 0, "tune-dk-an");
    json_t *doc = json_output("tune-dk-an");
    double f1 = json_number_value(json_array_get(
        get(get(doc, "natural_frequencies_hz"), "arm"), 0));
    json_t *j1 = json_array_get(get(doc, "absorbers"), 0);
    assert_string_equal(json_string_value(get(j1, "name")), "absorber1");
    tu_assert_rel(num(j1, "arm_m"), a1, 1e-15, "written mass_position");
    tu_assert_rel(num(j1, "dunkerley_frequency_hz"), f1, 1e-9,
                  "tuned Dunkerley frequency = arm mode 1");
    /* the printed factors are the written design's (issue 12) */
    char *o = output("tune-dk", "out"), want[160];
    snprintf(want, sizeof want, "# absorber1: fatigue SF %.3f", num(j1, "fatigue_sf"));
    tu_assert_contains(o, want);
    free(o);
    json_decref(doc);
    assert_same_but_lines(in1, out1, 1);

    /* beam.width on the pendulum frequency (the default), Euler-Bernoulli:
     * k_a = k_x a^2 = 3 E I / a with I = w t^3 / 12 equals m a^2 omega^2 at
     * the target, so w = 4 m a^3 omega^2 / (E t^3); absorber2 (6.75 Hz)
     * goes to the nearest arm mode, mode 2 */
    assert_status(run("tune-w", "tune", in2, "--absorber", "absorber2", "--vary",
                      "beam.width", "--set",
                      "absorbers.absorber2.stiffness_model=euler-bernoulli", "-o",
                      out2, NULL), 0, "tune-w");
    double w = tuned_value("tune-w", "absorber2", "beam.width");
    assert_status(run("tune-w-an0", "analyze", PHYS, "--json", NULL), 0, "tune-w-an0");
    doc = json_output("tune-w-an0");
    double f2 = json_number_value(json_array_get(
        get(get(doc, "natural_frequencies_hz"), "arm"), 1));
    json_decref(doc);
    p = load_with(PHYS, "absorbers.absorber2.stiffness_model", "euler-bernoulli",
                  NULL);
    ab = &p->abs[dva_problem_absorber(p, "absorber2")];
    assert_string_equal(ab->stiffness_model->name, "euler-bernoulli");
    const dva_material *tip = &p->mat[ab->tip_material], *beam = &p->mat[ab->beam_material];
    double m = tip->density * ab->tip_length * ab->tip_width * ab->tip_height;
    double a = ab->mass_position, t = ab->beam_thickness, om = 2 * M_PI * f2;
    tu_assert_rel(w, 4 * m * a * a * a * om * om / (beam->E * t * t * t), 1e-12,
                  "tuned width = 4 m a^3 omega^2 / (E t^3)");
    free(p);
    assert_status(run("tune-w-an", "analyze", out2, "--json", NULL), 0, "tune-w-an");
    doc = json_output("tune-w-an");
    json_t *j2 = json_array_get(get(doc, "absorbers"), 1);
    assert_string_equal(json_string_value(get(j2, "name")), "absorber2");
    tu_assert_rel(num(j2, "frequency_hz"), f2, 1e-9, "tuned frequency = arm mode 2");
    /* the narrower beam's yield factor falls below 1: a warning names it */
    if (num(j2, "yield_sf") < 1) {
        char *e = output("tune-w", "err");
        tu_assert_contains(e, "absorber2 of the tuned design has a");
        tu_assert_contains(e, "(below 1)");
        free(e);
    } else
        fail_msg("expected absorber2's tuned yield factor below 1, found %g",
                 num(j2, "yield_sf"));
    json_decref(doc);
    assert_same_but_lines(in2, out2, 2);
}

/* ---- 5. nothing half-written -------------------------------------------- */

static void test_atomic_outputs(void **state)
{
    (void)state;
    char dir[512], path[600], sentinel[600];
    subdir(dir, sizeof dir, "atomic");

    /* into a directory that does not exist: failure, no file */
    path_in(path, sizeof path, dir, "nodir/frf.csv");
    int st = run("atomic-nodir", "frf", DUAL, "--points", "20", "-o", path, NULL);
    assert_true(st != 0 && st < 128);
    assert_false(exists(path));
    path_in(path, sizeof path, dir, "nodir");
    assert_false(exists(path));

    /* a write that fails half way (file size limit): the existing file is
     * kept as it was and the temporary removed */
    path_in(sentinel, sizeof sentinel, dir, "frf.csv");
    FILE *f = fopen(sentinel, "w");
    assert_non_null(f);
    fputs("sentinel\n", f);
    assert_int_equal(fclose(f), 0);
    char *argv[] = {"dva", "frf", DUAL, "--points", "2000", "-o", sentinel, NULL};
    char out[600], err[600];
    path_in(out, sizeof out, scratch, "atomic-fsize.out");
    path_in(err, sizeof err, scratch, "atomic-fsize.err");
    run_opts o = {8192, 1, NULL, NULL};
    st = run_with(&o, out, err, argv);
    if (st != 1)
        fail_msg("write past the file size limit: exit status %d, want 1", st);
    char *text = tu_read_file(sentinel, NULL), *e = tu_read_file(err, NULL);
    assert_string_equal(text, "sentinel\n");
    assert_non_null(e);
    tu_assert_contains(e, "frf.csv");
    free(text);
    free(e);
    tu_assert_no_temporaries(dir);

    /* the same run without the limit replaces it, leaving no temporary */
    assert_status(run("atomic-ok", "frf", DUAL, "--points", "2000", "-o", sentinel,
                      NULL), 0, "atomic-ok");
    assert_int_equal(csv_rows(sentinel), 2000);
    tu_assert_no_temporaries(dir);

    /* an output directory that is a file: failure, the file untouched */
    assert_status(run("atomic-dirfile", "sweep", DUAL, "--set",
                      "absorbers.absorber1.pendulum.beta=0.001:0.002:2", "-o",
                      sentinel, "--quiet", NULL), 1, "atomic-dirfile");
    assert_int_equal(csv_rows(sentinel), 2000);
}

/* ---- 6. optimize --------------------------------------------------------- */

static void test_optimize(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "opt");
    assert_status(run("opt", "optimize", DESIGN, "-o", dir, "--quiet", "--json",
                      "--set", "optimize.starts=8", NULL), 0, "opt");
    json_t *doc = json_output("opt");
    assert_true(json_is_true(get(doc, "feasible")));
    json_t *best = get(doc, "best");
    double wrist = num(best, "wrist_reduction_pct"), objective = num(best, "objective");
    /* the objective is the wrist peak reduction */
    assert_true(objective == wrist);
    assert_true(wrist > 0 && wrist < 100);
    json_t *vars = get(best, "variables");
    assert_int_equal(json_array_size(vars), 8);
    for (size_t i = 0; i < 8; i++) {
        json_t *v = json_array_get(vars, i);
        assert_true(json_is_string(get(v, "absorber")));
        assert_true(json_is_string(get(v, "key")));
        assert_true(json_is_number(get(v, "value")));
    }
    assert_string_equal(json_string_value(get(json_array_get(vars, 0), "absorber")),
                        "absorber1");
    assert_string_equal(json_string_value(get(json_array_get(vars, 0), "key")),
                        "beam.length");
    json_t *lo = get(doc, "local_optima");
    assert_true(json_is_array(lo) && json_array_size(lo) >= 1);
    /* the best local optimum is the best design */
    assert_true(num(json_array_get(lo, 0), "objective") == objective);
    assert_true(json_integer_value(get(doc, "evaluations")) > 8);
    assert_true(num(doc, "seconds") >= 0);
    assert_int_equal(json_integer_value(get(doc, "starts")), 8);

    /* the written design, analysed again */
    path_in(path, sizeof path, dir, "best.cfg");
    assert_true(exists(path));
    assert_status(run("opt-an", "analyze", path, "--json", NULL), 0, "opt-an");
    json_t *an = json_output("opt-an");
    json_t *wj = json_array_get(get(an, "joints"), 2);
    assert_string_equal(json_string_value(get(wj, "name")), "wrist");
    if (num(wj, "reduction_pct") != wrist)
        fail_msg("analyze best.cfg: wrist %.17g, optimize %.17g",
                 num(wj, "reduction_pct"), wrist);
    /* both absorbers: the fatigue limit is what holds the design back (met
     * to 1e-6), the yield factor is Sy / stress_max (Sy of the file's
     * steel), far above its limit since Sy / Se = 2.8 */
    json_t *abs = get(an, "absorbers");
    assert_int_equal(json_array_size(abs), 2);
    dva_problem *p = tu_load_problem(DESIGN);
    double fs[2], ys[2];
    for (size_t i = 0; i < 2; i++) {
        json_t *ai = json_array_get(abs, i);
        const dva_absorber *ab = &p->abs[i];
        assert_string_equal(json_string_value(get(ai, "name")), ab->name);
        fs[i] = num(ai, "fatigue_sf");
        ys[i] = num(ai, "yield_sf");
        tu_assert_close(fs[i], 1.5, 1e-6 * 1.5, "best design: fatigue_sf on its limit");
        tu_assert_rel(ys[i], p->mat[ab->beam_material].Sy / 1e6
                      / num(ai, "stress_max_mpa"), 1e-12, "yield_sf = Sy / stress_max");
        tu_assert_rel(fs[i], num(ai, "endurance_limit_mpa") / num(ai, "stress_alt_mpa"),
                      1e-12, "fatigue_sf = Se / stress_alt");
        if (!(ys[i] > 1.5 * 1.5))
            fail_msg("%s: yield_sf %g not well above its limit 1.5", ab->name, ys[i]);
    }
    json_decref(an);

    path_in(path, sizeof path, dir, "starts.csv");
    assert_int_equal(csv_rows(path), 8);
    path_in(path, sizeof path, dir, "optimum.json");
    json_t *oj = json_file(path);
    assert_true(num(get(oj, "best"), "objective") == objective);
    /* active constraints: both fatigue limits, neither yield limit; a
     * limit is listed exactly when the re-analysed design meets it within
     * the reported 1e-5 (limit / factor - 1 > -1e-5) */
    json_t *act = get(get(oj, "best"), "active_constraints");
    assert_true(json_is_array(act));
    assert_true(json_equal(act, get(best, "active_constraints")));
    for (size_t i = 0; i < 2; i++) {
        char name[128];
        snprintf(name, sizeof name, "%s fatigue_sf >= 1.5", p->abs[i].name);
        if (!json_list_has(act, name))
            fail_msg("active_constraints lacks \"%s\" (fatigue_sf %.17g)", name, fs[i]);
        assert_true(1.5 / fs[i] - 1 > -1e-5);
        snprintf(name, sizeof name, "%s yield_sf >= 1.5", p->abs[i].name);
        if (json_list_has(act, name))
            fail_msg("active_constraints has \"%s\" (yield_sf %.17g)", name, ys[i]);
        assert_false(1.5 / ys[i] - 1 > -1e-5);
    }
    for (size_t k = 0; k < json_array_size(act); k++)
        if (strstr(json_string_value(json_array_get(act, k)), "yield"))
            fail_msg("active constraint \"%s\"",
                     json_string_value(json_array_get(act, k)));
    json_decref(oj);
    json_decref(doc);
    free(p);
    tu_assert_no_temporaries(dir);
}

static void test_optimize_infeasible(void **state)
{
    (void)state;
    char dir[512], stale[600], want[1400];
    subdir(dir, sizeof dir, "opt-inf");
    /* a best.cfg of an earlier run would pass for this run's result */
    path_in(stale, sizeof stale, dir, "best.cfg");
    FILE *f = fopen(stale, "w");
    assert_non_null(f);
    fputs("name = \"stale\";\n", f);
    assert_int_equal(fclose(f), 0);
    assert_status(run("opt-inf", "optimize", DESIGN, "-o", dir, "--json",
                      "--set", "optimize.constraints.yield_sf_min=1e6", NULL),
                  1, "opt-inf");
    assert_false(exists(stale));
    char *e = output("opt-inf", "err");
    tu_assert_contains(e, "yield_sf >= 1e+06");
    snprintf(want, sizeof want, "written: %s/optimum.json, %s/starts.csv\n", dir,
             dir);
    tu_assert_contains(e, want);
    assert_null(strstr(e, "best.cfg"));
    free(e);
    json_t *doc = json_output("opt-inf");
    assert_true(json_is_false(get(doc, "feasible")));
    tu_assert_contains(json_string_value(get(doc, "least_violated")), "yield_sf");
    json_decref(doc);
}

/* ---- 7. pareto: interrupted and resumed --------------------------------- */

static int pareto_json_rows(const char *path, int *ok)
{
    json_error_t e;
    json_t *j = json_load_file(path, 0, &e);
    *ok = j != NULL;
    if (!j)
        return 0;
    int n = (int)json_array_size(json_object_get(j, "rows"));
    json_decref(j);
    return n;
}

static void assert_same_file(const char *a, const char *b)
{
    char *x = tu_read_file(a, NULL), *y = tu_read_file(b, NULL);
    if (strcmp(x, y) != 0)
        fail_msg("%s and %s differ:\n%s\n----\n%s", a, b, x, y);
    free(x);
    free(y);
}

#define PARETO_SET "--set", "optimize.starts=4", "--set", "pareto.points=9"

/* Every optimal row of a fatigue_sf_min sweep of DESIGN re-analysed by the
 * library from its design variables: on the non-dominated rows the swept
 * limit is active (the smallest factor is the level to 1e-6) unless the
 * linearity limit binds instead (an absorber at 5 %); a dominated row is a
 * poorer local optimum (at level 1 with 4 starts, since the linearity limit
 * came, one with a block at its beam's end); every absorber meets it, the
 * row's fatigue_sf is the smallest of the absorbers' and its objective the
 * wrist reduction. */
static void check_pareto_rows(const csv *c)
{
    dva_problem *p = tu_load_problem(DESIGN), *q = malloc(sizeof *q);
    assert_non_null(q);
    int st = csv_col(c, "status"), lv = csv_col(c, "level"), fs = csv_col(c, "fatigue_sf");
    int ob = csv_col(c, "objective"), wrist = dva_problem_joint(p, "wrist");
    int nd = csv_col(c, "non_dominated");
    for (int k = 0; k < c->n_rows; k++) {
        if (strcmp(csv_str(c, k, st), "optimal") != 0)
            continue;
        double level = csv_num(c, k, lv), x[DVA_MAX_VARIABLES];
        for (int v = 0; v < p->opt.n_var; v++) {
            char col[160];
            snprintf(col, sizeof col, "%s.%s", p->abs[p->opt.var[v].absorber].name,
                     p->opt.var[v].key);
            x[v] = csv_num(c, k, csv_col(c, col));
        }
        dva_optimise_apply(p, x, q);
        dva_analysis *a = tu_analyse(q);
        double least = INFINITY;
        int linear_bound = 0;
        for (int i = 0; i < q->n_abs; i++) {
            double f = a->abs[i].fatigue_sf;
            if (!(f >= level * (1 - 1e-9)))
                fail_msg("level %g: %s fatigue_sf %.17g below the level", level,
                         q->abs[i].name, f);
            linear_bound |= fabs(fabs(a->abs[i].linearity_error_pct)
                                 - p->opt.limits.linearity_error_max_pct) < 1e-5;
            least = fmin(least, f);
        }
        if (!linear_bound && csv_num(c, k, nd) == 1)
            tu_assert_close(csv_num(c, k, fs), level, 1e-6 * level,
                            "the swept limit is active: fatigue_sf = level");
        tu_assert_rel(csv_num(c, k, fs), least, 1e-12, "fatigue_sf = smallest absorber's");
        tu_assert_rel(csv_num(c, k, ob), a->resp.reduction[wrist], 1e-12,
                      "objective = wrist reduction of the row's design");
        free(a);
    }
    free(q);
    free(p);
}

static void test_pareto_resume(void **state)
{
    (void)state;
    char t1[512], t2[512], t3[512], csv1[600], path[600];
    subdir(t1, sizeof t1, "pareto1");
    subdir(t2, sizeof t2, "pareto2");
    subdir(t3, sizeof t3, "pareto3");

    assert_status(run("p1", "pareto", DESIGN, "-o", t1, "--quiet", PARETO_SET, NULL),
                  0, "p1");
    path_in(csv1, sizeof csv1, t1, "pareto.csv");
    csv *c = csv_read(csv1);
    assert_int_equal(c->n_rows, 9);
    int st = csv_col(c, "status"), lv = csv_col(c, "level"), fs = csv_col(c, "fatigue_sf");
    int kn = csv_col(c, "knee"), nd = csv_col(c, "non_dominated");
    int knees = 0;
    for (int k = 0; k < 9; k++) {
        assert_string_equal(csv_str(c, k, st), "optimal");
        tu_assert_rel(csv_num(c, k, lv), 1.0 + 0.25 * k, 1e-15, "level");
        /* each optimum meets its level, with the limit active on the
         * non-dominated rows (check_pareto_rows says why not on the others) */
        assert_true(csv_num(c, k, fs) >= csv_num(c, k, lv) * (1 - 1e-9));
        if (csv_num(c, k, nd) == 1)
            tu_assert_close(csv_num(c, k, fs), csv_num(c, k, lv),
                            1e-6 * csv_num(c, k, lv), "fatigue_sf = level");
        knees += (int)csv_num(c, k, kn);
        assert_true(csv_num(c, k, kn) == 0 || csv_num(c, k, nd) == 1);
    }
    assert_true(knees <= 1);
    /* issue 12: each level's design as a problem file; analysing it gives
     * the row's reductions and the achieved fatigue factor (the design and
     * its limit went through the writer and the parser) */
    int wr = csv_col(c, "wrist_reduction_pct");
    for (int k = 0; k < 9; k += 4) {
        char cfg[700], name[32], level[32];
        snprintf(level, sizeof level, "levels/%s.cfg", csv_str(c, k, lv));
        path_in(cfg, sizeof cfg, t1, level);
        snprintf(name, sizeof name, "p1-level%d", k);
        assert_status(run(name, "analyze", cfg, "--json", NULL), 0, name);
        json_t *doc = json_output(name);
        json_t *j = json_array_get(get(doc, "joints"), 2);
        assert_string_equal(json_string_value(get(j, "name")), "wrist");
        tu_assert_rel(num(j, "reduction_pct"), csv_num(c, k, wr), 1e-9,
                      "level file's wrist reduction = the table's");
        json_t *a = get(doc, "absorbers");
        double sf = INFINITY;
        for (size_t i = 0; i < json_array_size(a); i++)
            sf = fmin(sf, num(json_array_get(a, i), "fatigue_sf"));
        tu_assert_rel(sf, csv_num(c, k, fs), 1e-9, "level file's fatigue_sf");
        json_decref(doc);
    }
    check_pareto_rows(c);
    csv_free(c);
    path_in(path, sizeof path, t1, "pareto.json");
    int ok;
    assert_int_equal(pareto_json_rows(path, &ok), 9);
    tu_assert_no_temporaries(t1);

    /* T2: three rows, then the rest */
    assert_status(run("p2a", "pareto", DESIGN, "-o", t2, "--quiet", "--max-rows", "3",
                      "--threads", "1", PARETO_SET, NULL), 0, "p2a");
    path_in(path, sizeof path, t2, "pareto.csv");
    assert_int_equal(csv_rows(path), 3);
    assert_status(run("p2b", "pareto", DESIGN, "-o", t2, "--quiet", "--resume",
                      PARETO_SET, NULL), 0, "p2b");
    assert_same_file(path, csv1);

    /* T3: killed once pareto.json has a row, then resumed. This run is left
     * to timing: the whole sweep takes tens of milliseconds, so the kill
     * may land after the last row ("finished before the kill"); both
     * outcomes must resume to T1's table. That a kill mid-run is resumed is
     * guaranteed by test_pareto_kill_stopped, which freezes dva after its
     * first row. */
    char *argv[] = {"dva", "pareto", DESIGN, "-o", t3, "--quiet", PARETO_SET, NULL};
    char out[600], err[600], json3[600];
    path_in(out, sizeof out, scratch, "p3a.out");
    path_in(err, sizeof err, scratch, "p3a.err");
    path_in(json3, sizeof json3, t3, "pareto.json");
    run_opts bg = {0, 0, NULL, NULL};
    pid_t pid = (pid_t)run_with(&bg, out, err, argv);
    int ws = 0, finished = 0;
    struct timespec t0, now, nap = {0, 200000};
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (;;) {
        pid_t w = waitpid(pid, &ws, WNOHANG);
        assert_true(w >= 0);
        if (w == pid) {
            finished = 1;
            break;
        }
        if (exists(json3)) {
            int rows = pareto_json_rows(json3, &ok);
            if (!ok)
                fail_msg("%s: a reader saw an incomplete file", json3);
            if (rows >= 1) {
                kill(pid, SIGKILL);
                assert_int_equal(waitpid(pid, &ws, 0), pid);
                finished = WIFEXITED(ws);
                break;
            }
        }
        clock_gettime(CLOCK_MONOTONIC, &now);
        if (now.tv_sec - t0.tv_sec > 120) {
            kill(pid, SIGKILL);
            waitpid(pid, &ws, 0);
            fail_msg("pareto wrote no row in 120 s");
        }
        nanosleep(&nap, NULL);
    }
    if (finished)
        assert_int_equal(WEXITSTATUS(ws), 0);
    print_message("pareto %s\n", finished ? "finished before the kill"
                                          : "killed mid-run");
    int rows_before = pareto_json_rows(json3, &ok);
    assert_true(ok && rows_before >= 1 && rows_before <= 9);
    char *json_before = tu_read_file(json3, NULL);
    assert_status(run("p3b", "pareto", DESIGN, "-o", t3, "--quiet", "--resume",
                      PARETO_SET, NULL), 0, "p3b");
    path_in(path, sizeof path, t3, "pareto.csv");
    assert_same_file(path, csv1);
    if (rows_before == 9) {
        /* nothing left to compute: the file is kept as it was */
        char *json_after = tu_read_file(json3, NULL);
        assert_string_equal(json_after, json_before);
        free(json_after);
    }
    free(json_before);
    /* a resume of a complete sweep changes nothing */
    assert_status(run("p1b", "pareto", DESIGN, "-o", t1, "--quiet", "--resume",
                      PARETO_SET, NULL), 0, "p1b");
    assert_same_file(csv1, path);
}

/* Killed mid-run, deterministically: dva's stderr is a terminal whose
 * output is stopped (tcflow TCOOFF, as ^S would), so the progress line it
 * writes after saving the first row blocks it there, inside the sweep's
 * row callback; the other rows wait for that callback. The kill then
 * always lands with exactly one row saved and the rest to do, and the
 * resumed sweep must equal an uninterrupted one. */
static void test_pareto_kill_stopped(void **state)
{
    (void)state;
    char t1[512], t2[512], ref[600], json2[600], path[600], out[600], err[600];
    subdir(t1, sizeof t1, "pareto-ref");
    subdir(t2, sizeof t2, "pareto-stopped");
    assert_status(run("pk1", "pareto", DESIGN, "-o", t1, "--quiet", PARETO_SET, NULL),
                  0, "pk1");
    path_in(ref, sizeof ref, t1, "pareto.csv");

    int master = posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0)
        fail_msg("no pseudo-terminal: %s", strerror(errno));
    char tty[256];
    snprintf(tty, sizeof tty, "%s", ptsname(master));
    int slave = open(tty, O_RDWR | O_NOCTTY);
    assert_true(slave >= 0);
    assert_true(isatty(slave));
    assert_int_equal(tcflow(slave, TCOOFF), 0);

    /* not --quiet: the progress line is what blocks */
    char *argv[] = {"dva", "pareto", DESIGN, "-o", t2, PARETO_SET, NULL};
    path_in(out, sizeof out, scratch, "pk2.out");
    path_in(err, sizeof err, scratch, "pk2.err");
    path_in(json2, sizeof json2, t2, "pareto.json");
    run_opts bg = {0, 0, tty, NULL};
    pid_t pid = (pid_t)run_with(&bg, out, err, argv);
    struct timespec t0, now, nap = {0, 1000000};
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int ok = 0, rows = 0, ws = 0;
    for (;;) {
        pid_t w = waitpid(pid, &ws, WNOHANG);
        assert_true(w >= 0);
        if (w == pid)
            fail_msg("pareto ended (status %d) on a stopped terminal", ws);
        if (exists(json2) && (rows = pareto_json_rows(json2, &ok)) >= 1)
            break;
        clock_gettime(CLOCK_MONOTONIC, &now);
        if (now.tv_sec - t0.tv_sec > 120) {
            kill(pid, SIGKILL);
            waitpid(pid, &ws, 0);
            fail_msg("pareto wrote no row in 120 s");
        }
        nanosleep(&nap, NULL);
    }
    /* blocked, not finishing: still one row a little later */
    struct timespec settle = {0, 100000000};
    nanosleep(&settle, NULL);
    assert_int_equal(waitpid(pid, &ws, WNOHANG), 0);
    assert_int_equal(pareto_json_rows(json2, &ok), 1);
    assert_true(ok);
    assert_int_equal(kill(pid, SIGKILL), 0);
    assert_int_equal(waitpid(pid, &ws, 0), pid);
    assert_true(WIFSIGNALED(ws) && WTERMSIG(ws) == SIGKILL);
    close(slave);
    close(master);
    print_message("pareto killed mid-run with 1 of 9 rows saved\n");
    /* the tables beside pareto.json come at the end: none yet, and no
     * manifest vouches for a set */
    path_in(path, sizeof path, t2, "pareto.csv");
    assert_false(exists(path));
    dva_ctx mc;
    dva_ctx_init(&mc);
    assert_int_not_equal(dva_manifest_check(t2, "pareto", &mc), DVA_OK);

    assert_status(run("pk3", "pareto", DESIGN, "-o", t2, "--quiet", "--resume",
                      PARETO_SET, NULL), 0, "pk3");
    char *e = output("pk3", "err");
    assert_string_equal(e, "");
    free(e);
    assert_same_file(path, ref);
    tu_assert_no_temporaries(t2);
}

/* --max-rows N: at most N new rows whatever the thread count */
static void test_pareto_max_rows_threads(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "pareto5");
    path_in(path, sizeof path, dir, "pareto.csv");
    /* deterministic: one thread solves the levels in order, so --max-rows 2
     * is exactly the first two levels */
    assert_status(run("p5s", "pareto", DESIGN, "-o", dir, "--quiet", "--max-rows",
                      "2", "--threads", "1", PARETO_SET, NULL), 0, "p5s");
    csv *c = csv_read(path);
    assert_int_equal(c->n_rows, 2);
    for (int k = 0; k < 2; k++)
        tu_assert_rel(csv_num(c, k, csv_col(c, "level")), 1.0 + 0.25 * k, 1e-15,
                      "level of the first rows");
    csv_free(c);
    char *e = output("p5s", "err");
    assert_string_equal(e, ""); /* --quiet: not even the levels-left note */
    free(e);
    /* with two threads which rows is a matter of timing, how many is not;
     * repeated to give a wrong count a chance to show */
    for (int t = 0; t < 5; t++) {
        remove(path);
        assert_status(run("p5", "pareto", DESIGN, "-o", dir, "--quiet", "--max-rows",
                          "3", "--threads", "2", PARETO_SET, NULL), 0, "p5");
        int rows = csv_rows(path);
        if (rows != 3)
            fail_msg("--max-rows 3 --threads 2 (try %d): %d rows", t + 1, rows);
    }
}

static void test_pareto_resume_other_sweep(void **state)
{
    (void)state;
    char t4[512], src[600];
    subdir(t4, sizeof t4, "pareto4");
    assert_status(run("p4a", "pareto", DESIGN, "-o", t4, "--quiet", "--max-rows", "2",
                      "--threads", "1", PARETO_SET, NULL), 0, "p4a");
    path_in(src, sizeof src, t4, "pareto.json");
    char *before = tu_read_file(src, NULL);
    assert_non_null(before);
    assert_status(run("p4b", "pareto", DESIGN, "-o", t4, "--quiet", "--resume",
                      PARETO_SET, "--set", "pareto.to=2.5", NULL), 2, "p4b");
    char *e = output("p4b", "err");
    tu_assert_contains(e, "refusing to resume");
    free(e);
    /* the file is left alone */
    char *after = tu_read_file(src, NULL);
    assert_string_equal(after, before);
    free(after);
    free(before);
    /* another problem's file is refused too */
    assert_status(run("p4c", "pareto", DESIGN, "-o", t4, "--quiet", "--resume",
                      PARETO_SET, "--set", "name=another", NULL), 2, "p4c");
}

/* No level optimal: the tables all the same, and status 1. */
static void test_pareto_none_optimal(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "pareto-none");
    assert_status(run("p6", "pareto", DESIGN, "-o", dir, "--quiet", "--set",
                      "optimize.starts=2", "--set", "pareto.points=2", "--set",
                      "optimize.constraints.yield_sf_min=1e6", NULL), 1, "p6");
    char *e = output("p6", "err");
    tu_assert_contains(e, "no level has a feasible design");
    free(e);
    path_in(path, sizeof path, dir, "pareto.csv");
    csv *c = csv_read(path);
    assert_int_equal(c->n_rows, 2);
    for (int k = 0; k < 2; k++)
        assert_string_equal(csv_str(c, k, csv_col(c, "status")), "infeasible");
    csv_free(c);
    tu_assert_no_temporaries(dir);
}

/* ---- 8. sweep ------------------------------------------------------------ */

/* Issue 12: --progress on a long command when stderr is not a terminal
 * (here a file): always and auto print a line at the first item and at the
 * last, with done/total, the elapsed time and (before the last) an estimate
 * of the rest; never and --quiet print none; a bad mode is bad usage. */
static void test_progress_lines(void **state)
{
    (void)state;
    char dir[512];
    subdir(dir, sizeof dir, "progress");
    static const char *const modes[] = {"always", "auto", "never", "quiet"};
    for (int k = 0; k < 4; k++) {
        char name[32];
        snprintf(name, sizeof name, "progress-%s", modes[k]);
        int quiet = k == 3;
        assert_status(run(name, "sweep", DUAL, "--set",
                          "absorbers.absorber1.pendulum.beta=0.0002:0.002:4",
                          "-o", dir, quiet ? "--quiet" : "--progress",
                          quiet ? NULL : modes[k], NULL), 0, name);
        char *e = output(name, "err");
        const char *first = strstr(e, "dva: sweep: 1/4 points, ");
        const char *last = strstr(e, "dva: sweep: 4/4 points, ");
        if (k < 2) {
            assert_non_null(first);
            assert_non_null(last);
            assert_true(first < last);
            const char *nl = strchr(first, '\n');
            assert_non_null(nl);
            assert_true(strstr(first, " elapsed, about ") < nl);
            assert_true(strstr(first, " left") < nl);
            assert_null(strstr(last, "left"));
        } else
            assert_null(strstr(e, "points, "));
        free(e);
    }
    assert_status(run("progress-bad", "optimize", DESIGN, "--progress", "often",
                      "-o", dir, NULL), 2, "progress-bad");
    char *e = output("progress-bad", "err");
    tu_assert_contains(e, "--progress: expected auto, always or never, found \"often\"");
    free(e);
}

static void test_sweep(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "sweep");
    assert_status(run("sweep", "sweep", DUAL, "--set",
                      "absorbers.absorber1.pendulum.beta,absorbers.absorber2.pendulum.beta"
                      "=0.0002:0.02:3:log", "-o", dir, "--quiet", NULL), 0, "sweep");
    path_in(path, sizeof path, dir, "sweep.csv");
    csv *c = csv_read(path);
    assert_int_equal(c->n_rows, 3);
    assert_string_equal(c->head[0], "absorbers.absorber1.pendulum.beta+"
                                    "absorbers.absorber2.pendulum.beta");
    static const double beta[] = {0.0002, 0.002, 0.02};
    int w = csv_col(c, "wrist_reduction_pct");
    int d1 = csv_col(c, "absorber1_damping_nms_per_rad");
    int k1 = csv_col(c, "absorber1_stiffness_nm_per_rad");
    /* issue 12: the ends as given, in the shortest text that reads back
     * (not 0.00019999999999999985) */
    assert_string_equal(csv_str(c, 0, 0), "0.0002");
    assert_string_equal(csv_str(c, 2, 0), "0.02");
    for (int r = 0; r < 3; r++) {
        tu_assert_rel(csv_num(c, r, 0), beta[r], 1e-15, "axis value");
        /* damping = beta * stiffness at every point */
        tu_assert_rel(csv_num(c, r, d1), beta[r] * csv_num(c, r, k1), 1e-12, "damping");
        if (r > 0 && !(csv_num(c, r, w) < csv_num(c, r - 1, w)))
            fail_msg("wrist reduction not decreasing: %g then %g",
                     csv_num(c, r - 1, w), csv_num(c, r, w));
    }
    assert_status(run("sweep-an", "analyze", DUAL, "--json", NULL), 0, "sweep-an");
    json_t *doc = json_output("sweep-an");
    double wrist = num(json_array_get(get(doc, "joints"), 2), "reduction_pct");
    json_decref(doc);
    tu_assert_rel(csv_num(c, 0, w), wrist, 1e-12, "first point = the file's design");
    csv_free(c);
    path_in(path, sizeof path, dir, "sweep.md");
    assert_true(exists(path));
    tu_assert_no_temporaries(dir);

    /* under measure = "rms" the column says so and holds the rms reduction,
     * 100 (1 - rms / rms0) of analyze's own rms figures (issue 12) */
    static const char *random = DVA_SOURCE_ROOT "/problems/gebai2016-random.cfg";
    subdir(dir, sizeof dir, "sweep-rms");
    assert_status(run("sweep-rms", "sweep", random, "--set",
                      "absorbers.absorber1.beta=0.0002:0.0004:2", "-o", dir,
                      "--quiet", NULL), 0, "sweep-rms");
    path_in(path, sizeof path, dir, "sweep.csv");
    c = csv_read(path);
    int wr = csv_col(c, "wrist_rms_reduction_pct");
    assert_true(wr > 0);
    assert_status(run("sweep-rms-an", "analyze", random, "--json", NULL), 0,
                  "sweep-rms-an");
    doc = json_output("sweep-rms-an");
    json_t *wj = json_array_get(get(doc, "joints"), 2);
    double rms_red = 100 * (1 - num(wj, "controlled_rms_deg")
                                / num(wj, "uncontrolled_rms_deg"));
    json_decref(doc);
    tu_assert_rel(csv_num(c, 0, wr), rms_red, 1e-9, "rms reduction column");
    csv_free(c);

    /* a malformed range and no range at all are usage errors */
    assert_status(run("sweep-bad", "sweep", DUAL, "--set",
                      "absorbers.absorber1.pendulum.beta=0.1:0.2:1", "-o", dir, NULL),
                  2, "sweep-bad");
    assert_status(run("sweep-none", "sweep", DUAL, "--set",
                      "absorbers.absorber1.pendulum.beta=0.1", "-o", dir, NULL),
                  2, "sweep-none");
    /* --threads is for --optimize's starts */
    assert_status(run("sweep-thr", "sweep", DUAL, "--set",
                      "absorbers.absorber1.pendulum.beta=0.001:0.002:2", "--threads",
                      "2", "-o", dir, NULL), 2, "sweep-thr");
    /* a grid beyond int: refused with its size, not a negative count */
    assert_status(run("sweep-big", "sweep", DUAL,
                      "--set", "absorbers.absorber1.pendulum.beta=0.001:0.002:100000",
                      "--set", "absorbers.absorber2.pendulum.beta=0.001:0.002:100000",
                      "--set", "absorbers.absorber1.pendulum.mass=0.1:0.2:100000",
                      "-o", dir, NULL), 2, "sweep-big");
    char *e = output("sweep-big", "err");
    tu_assert_contains(e, "more than 1000000 points");
    assert_null(strstr(e, " -")); /* no negative count */
    free(e);
}

static void test_sweep_optimize(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "sweep-opt");
    /* a design variable as the swept key: the optimiser would overwrite it */
    static const char *const keys[] = {"absorbers.absorber1.beta=0.001:0.002:2",
                                       "absorbers.1.beam.width=0.01:0.02:2"};
    for (int k = 0; k < 2; k++) {
        assert_status(run("sweep-var", "sweep", DESIGN, "--optimize", "--set",
                          keys[k], "-o", dir, NULL), 2, "sweep-var");
        char *e = output("sweep-var", "err");
        tu_assert_contains(e, "design variable");
        free(e);
    }
    /* no feasible point: the tables, and status 1 */
    assert_status(run("sweep-inf", "sweep", DESIGN, "--optimize", "--set",
                      "optimize.constraints.yield_sf_min=1e6:2e6:2", "--set",
                      "optimize.starts=2", "-o", dir, "--quiet", NULL), 1,
                  "sweep-inf");
    path_in(path, sizeof path, dir, "sweep.csv");
    assert_int_equal(csv_rows(path), 2);
    tu_assert_no_temporaries(dir);

    /* a key that is not a design variable: each point is the optimum of a
     * separate `dva optimize` with that value set */
    char dir2[512];
    subdir(dir2, sizeof dir2, "sweep-opt2");
    assert_status(run("sweep-ok", "sweep", DESIGN, "--optimize", "--set",
                      "device.mass=0.04:0.06:2", "--set", "optimize.starts=4", "-o",
                      dir2, "--quiet", NULL), 0, "sweep-ok");
    path_in(path, sizeof path, dir2, "sweep.csv");
    csv *c = csv_read(path);
    assert_int_equal(c->n_rows, 2);
    assert_string_equal(c->head[0], "device.mass");
    int fe = csv_col(c, "feasible"), ob = csv_col(c, "objective");
    int w = csv_col(c, "wrist_reduction_pct");
    static const double mass[] = {0.04, 0.06};
    for (int r = 0; r < 2; r++) {
        tu_assert_rel(csv_num(c, r, 0), mass[r], 1e-15, "axis value");
        assert_string_equal(csv_str(c, r, fe), "1");
        char set[128], odir[600], name[32];
        /* the axis value as the CSV printed it (%.17g: the same double) */
        snprintf(set, sizeof set, "device.mass=%s", csv_str(c, r, 0));
        snprintf(name, sizeof name, "sweep-ok-opt%d", r);
        path_in(odir, sizeof odir, dir2, name);
        assert_status(run(name, "optimize", DESIGN, "--set", set, "--set",
                          "optimize.starts=4", "--json", "-o", odir, "--quiet",
                          NULL), 0, name);
        json_t *doc = json_output(name);
        double want = num(get(doc, "best"), "objective");
        tu_assert_rel(csv_num(c, r, ob), want, 1e-12, "sweep optimum = dva optimize's");
        tu_assert_rel(csv_num(c, r, w), want, 1e-12, "wrist reduction = objective");
        json_decref(doc);
    }
    /* a heavier device changes the optimum: the rows are not one result */
    assert_true(csv_num(c, 0, ob) != csv_num(c, 1, ob));
    csv_free(c);
    tu_assert_no_temporaries(dir2);
}

/* ---- 9. compare ---------------------------------------------------------- */

static void test_compare(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "compare");
    assert_status(run("cmp", "compare", DESIGN, "-o", dir, "--set",
                      "optimize.starts=4", NULL), 0, "cmp");
    /* stdout is the Markdown table alone; what was written goes to stderr */
    char *o = output("cmp", "out"), *e = output("cmp", "err");
    path_in(path, sizeof path, dir, "compare.md");
    char *md = tu_read_file(path, NULL);
    assert_non_null(md);
    assert_string_equal(o, md);
    tu_assert_contains(e, "compare: written: ");
    free(md);
    free(o);
    free(e);
    path_in(path, sizeof path, dir, "compare.csv");
    csv *c = csv_read(path);
    assert_int_equal(c->n_rows, 3);
    static const char *const names[] = {"absorber1", "absorber2", "all"};
    int w = csv_col(c, "wrist_reduction_pct"), fe = csv_col(c, "feasible");
    for (int r = 0; r < 3; r++) {
        assert_string_equal(csv_str(c, r, 0), names[r]);
        assert_string_equal(csv_str(c, r, fe), "1");
    }
    double all = csv_num(c, 2, w);
    for (int r = 0; r < 2; r++)
        if (!(all >= csv_num(c, r, w)))
            fail_msg("all %g < %s %g", all, names[r], csv_num(c, r, w));
    /* an absorber not in a configuration has empty cells */
    assert_string_equal(csv_str(c, 0, csv_col(c, "absorber2_fatigue_sf")), "");
    assert_string_equal(csv_str(c, 1, csv_col(c, "absorber1_fatigue_sf")), "");
    /* each single-absorber row is the optimum of its subproblem, by the
     * library (same starts, one thread) and in DIR/<config>/optimum.json */
    dva_problem *p = load_with(DESIGN, "optimize.starts", "4", NULL);
    dva_problem *q = malloc(sizeof *q), *bp = malloc(sizeof *bp);
    dva_analysis *an = malloc(sizeof *an);
    assert_true(q && bp && an);
    int wrist = dva_problem_joint(p, "wrist");
    for (int r = 0; r < 2; r++) {
        int mask[DVA_MAX_ABSORBERS] = {0};
        mask[r] = 1;
        dva_optimise_subproblem(p, mask, q);
        assert_int_equal(q->n_abs, 1);
        assert_string_equal(q->abs[0].name, names[r]);
        dva_opt_options oo = {1, 0, NULL, NULL, NULL};
        dva_opt_result res = {0};
        double cv[DVA_MAX_CONSTRAINTS];
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        if (dva_optimise_run(q, &oo, &res, &ctx) != DVA_OK || !res.feasible
            || dva_optimise_best(q, &res, bp, an, cv, &ctx) != DVA_OK)
            fail_msg("optimising %s alone: %s", names[r], dva_ctx_message(&ctx));
        tu_assert_rel(csv_num(c, r, w), an->resp.reduction[wrist], 1e-12,
                      "compare row = the subproblem's optimum (library)");
        dva_opt_result_clear(&res);
        char sub[700];
        snprintf(sub, sizeof sub, "%s/%s/optimum.json", dir, names[r]);
        json_t *oj = json_file(sub);
        tu_assert_rel(csv_num(c, r, w), num(get(oj, "best"), "wrist_reduction_pct"),
                      1e-12, "compare row = its optimum.json");
        json_decref(oj);
    }
    free(an);
    free(bp);
    free(q);
    free(p);
    /* the "all" row is its best.cfg, analysed again */
    path_in(path, sizeof path, dir, "all/best.cfg");
    assert_status(run("cmp-an", "analyze", path, "--json", NULL), 0, "cmp-an");
    json_t *doc = json_output("cmp-an");
    tu_assert_rel(num(json_array_get(get(doc, "joints"), 2), "reduction_pct"), all,
                  1e-12, "all: analyze best.cfg");
    json_decref(doc);
    csv_free(c);
    path_in(path, sizeof path, dir, "compare.md");
    assert_true(exists(path));
    tu_assert_no_temporaries(dir);
}

/* A configuration that fails to write (not one merely infeasible) stops
 * the comparison: no table built from an outcome never computed. */
static void test_compare_error(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "compare-err");
    path_in(path, sizeof path, dir, "absorber2");
    FILE *f = fopen(path, "w"); /* where absorber2's directory would go */
    assert_non_null(f);
    assert_int_equal(fclose(f), 0);
    assert_status(run("cmp-err", "compare", DESIGN, "-o", dir, "--quiet", "--set",
                      "optimize.starts=2", NULL), 1, "cmp-err");
    char *e = output("cmp-err", "err");
    tu_assert_contains(e, "absorber2");
    free(e);
    path_in(path, sizeof path, dir, "compare.csv");
    assert_false(exists(path));
    path_in(path, sizeof path, dir, "compare.md");
    assert_false(exists(path));
}

/* ---- dva spectrum ---------------------------------------------------------- */

#define RECORDING DVA_SOURCE_ROOT "/tests/data/wrist-gyro-100-200s.csv"

/* The PSD of the recording cut to [from, to), computed in-process. */
static dva_psd *library_psd(double from, double to)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_recording_options o = dva_recording_defaults();
    o.from_s = from;
    o.to_s = to;
    dva_recording *r = NULL;
    dva_psd *s = NULL;
    if (dva_recording_read(RECORDING, &o, &r, &ctx)
        || dva_spectrum_welch(r->data, r->n_columns, r->n_samples, r->rate_hz,
                              DVA_SPECTRUM_AUTO, &s, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    dva_recording_destroy(r);
    return s;
}

/* spectrum.csv: exactly frequency_hz,psd, increasing frequencies, the
 * library's numbers. */
static void check_spectrum_csv(const char *dir, const dva_psd *s)
{
    char path[600];
    path_in(path, sizeof path, dir, "spectrum.csv");
    char *text = tu_read_file(path, NULL);
    assert_int_equal(strncmp(text, "frequency_hz,psd\n", 17), 0);
    free(text);
    csv *c = csv_read(path);
    assert_int_equal(c->n_cols, 2);
    assert_int_equal(c->n_rows, (int)s->n_freq);
    for (int i = 0; i < c->n_rows; i++) {
        if (i > 0)
            assert_true(csv_num(c, i, 0) > csv_num(c, i - 1, 0));
        assert_true(csv_num(c, i, 0) == s->freq_hz[i]); /* %.17g round trip */
        assert_true(csv_num(c, i, 1) == s->psd[i]);
    }
    csv_free(c);
}

static void test_spectrum_tremor_window(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "spectrum");
    assert_status(run("spec", "spectrum", RECORDING, "--from", "148", "--to",
                      "164", "--fit", "gaussian", "--calibrate", DUAL,
                      "--segment", "palm", "-o", dir, NULL), 0, "spec");
    dva_psd *s = library_psd(148, 164);
    check_spectrum_csv(dir, s);
    path_in(path, sizeof path, dir, "spectrum.json");
    json_t *j = json_file(path);
    tu_assert_rel(num(j, "segment_s"), s->segment / s->rate_hz, 1e-12,
                  "segment_s");
    tu_assert_rel(num(j, "rate_hz"), s->rate_hz, 1e-12, "rate");
    assert_int_equal(json_array_size(get(j, "columns")), 3);
    assert_true(json_number_value(json_array_get(get(j, "band_hz"), 1)) == 12);
    json_t *peaks = get(j, "peaks"), *v = get(j, "verdict");
    assert_true(json_array_size(peaks) >= 1);
    json_t *p0 = json_array_get(peaks, 0);
    assert_true(num(p0, "half_power_bandwidth_hz") > 0);
    assert_true(num(p0, "band_rms") > 0 && num(p0, "prominence") > 1);
    /* the notice: ParaDigMa's tremor windows, peaks 4.3-6.8 Hz */
    assert_string_equal(json_string_value(get(v, "class")), "clear");
    assert_true(num(p0, "frequency_hz") > 4.3 && num(p0, "frequency_hz") < 6.8);
    assert_true(json_is_array(get(j, "warnings")));
    json_t *fit = get(j, "fit");
    tu_assert_contains(json_string_value(get(fit, "excitation")),
                       "spectrum = \"gaussian\";");
    /* the calibrated problem, read back, moves the palm at the target:
     * the recording's band rms in rad/s */
    json_t *cal = get(j, "calibration");
    double target = num(cal, "target_rms_rad_s");
    tu_assert_rel(target, num(j, "band_rms") * M_PI / 180, 1e-12, "deg/s");
    path_in(path, sizeof path, dir, "calibrated.cfg");
    dva_problem *q = tu_load_problem(path);
    double rms;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_calibrate_rate_rms(q, dva_problem_segment(q, "palm"),
                                            &rms, &ctx), DVA_OK);
    tu_assert_rel(rms, target, 1e-9, "calibrated palm rate rms");
    /* with --fit the tremor became the fitted band, judged by Dirlik */
    for (int i = 0; i < q->n_exc; i++) {
        assert_int_equal(q->exc[i].shape, DVA_SHAPE_GAUSSIAN);
        tu_assert_rel(q->exc[i].bandwidth_hz, num(fit, "fwhm_hz"), 1e-15, "band");
    }
    assert_string_equal(q->fatigue_method, "dirlik");
    free(q);
    char *out = output("spec", "out");
    tu_assert_contains(out, "verdict     clear");
    tu_assert_contains(out, "excitation  { joint = \"wrist\"; amplitude = 1.0;");
    tu_assert_contains(out, "psd = \"spectrum.csv\";");
    free(out);
    path_in(path, sizeof path, dir, "spectrum.gp");
    assert_true(exists(path));
    path_in(path, sizeof path, dir, "spectrum.png");
    assert_true(exists(path) == dva_plot_have_gnuplot());
    tu_assert_no_temporaries(dir);
    /* --json prints the same document */
    assert_status(run("spec-json", "spectrum", RECORDING, "--from", "148",
                      "--to", "164", "--fit", "gaussian", "--calibrate", DUAL,
                      "--segment", "palm", "-o", dir, "--json", NULL), 0,
                  "spec-json");
    json_t *k = json_output("spec-json");
    assert_true(json_equal(k, j));
    json_decref(k);
    /* in rad/s the same numbers are 180 / pi times larger rates */
    assert_status(run("spec-rad", "spectrum", RECORDING, "--from", "148",
                      "--to", "164", "--fit", "gaussian", "--calibrate", DUAL,
                      "--segment", "palm", "--units", "rad/s", "-o", dir,
                      "--json", NULL), 0,
                  "spec-rad");
    k = json_output("spec-rad");
    tu_assert_rel(num(get(k, "calibration"), "factor"),
                  num(cal, "factor") * 180 / M_PI, 1e-12, "rad/s factor");
    json_decref(k);
    json_decref(j);
    dva_psd_destroy(s);
}

static void test_spectrum_whole_cut_is_honest(void **state)
{
    (void)state;
    char dir[512];
    subdir(dir, sizeof dir, "spectrum-all");
    assert_status(run("spec-all", "spectrum", RECORDING, "--json", "--fit",
                      "lorentzian", "-o", dir, NULL), 0, "spec-all");
    json_t *j = json_output("spec-all"), *v = get(j, "verdict");
    assert_string_not_equal(json_string_value(get(v, "class")), "clear");
    int movement = 0;
    for (size_t i = 0; i < json_array_size(get(v, "flags")); i++)
        movement |= strcmp(json_string_value(json_array_get(get(v, "flags"), i)),
                           "movement") == 0;
    assert_true(movement);
    assert_true(json_array_size(get(v, "reasons")) >= 1);
    /* movement below 3 Hz: more power below the band than in it */
    assert_true(num(j, "below_band_rms") > num(j, "band_rms"));
    dva_psd *s = library_psd(0, 0);
    check_spectrum_csv(dir, s);
    dva_psd_destroy(s);
    json_decref(j);
}

static void test_spectrum_bad_input(void **state)
{
    (void)state;
    char dir[512], path[600];
    subdir(dir, sizeof dir, "spectrum-bad");
    assert_status(run("sb1", "spectrum", RECORDING, "--band", "5:3", NULL), 2,
                  "sb1");
    assert_status(run("sb2", "spectrum", RECORDING, "--fit", "cubic", NULL), 2,
                  "sb2");
    assert_status(run("sb3", "spectrum", RECORDING, "--calibrate", DUAL,
                      "-o", dir, NULL), 2, "sb3");
    assert_status(run("sb4", "spectrum", RECORDING, "--columns", "gyro_w",
                      "-o", dir, NULL), 2, "sb4");
    char *e = output("sb4", "err");
    tu_assert_contains(e, "gyro_x_deg_s");
    free(e);
    path_in(path, sizeof path, dir, "bad.csv");
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("time,x\n0,1\n0.01,oops\n", f);
    assert_int_equal(fclose(f), 0);
    assert_status(run("sb5", "spectrum", path, "-o", dir, NULL), 2, "sb5");
    e = output("sb5", "err");
    tu_assert_contains(e, "bad.csv:3:");
    free(e);
    assert_status(run("sb6", "spectrum", "--help", NULL), 0, "sb6");
    char *o = output("sb6", "out");
    tu_assert_contains(o, "deg/s");
    free(o);
}

/* ---- issue 13: one run per output directory, whole sets ---------------- */

/* A directory another run holds is refused (exit 2, naming the holder)
 * and nothing is written into it; a run removes the temporaries a killed
 * one left, and writes optimize.manifest after its files, which then
 * match it (and no longer do once one of them changes). */
static void test_output_dir_lock(void **state)
{
    (void)state;
    char d[512], lock[600], tmp[600], file[600];
    subdir(d, sizeof d, "locked");
    path_in(lock, sizeof lock, d, ".dva.lock");
    int fd = open(lock, O_RDWR | O_CREAT, 0666);
    assert_true(fd >= 0);
    assert_int_equal(flock(fd, LOCK_EX | LOCK_NB), 0);
    assert_int_equal(write(fd, "4242\n", 5), 5);
    assert_status(run("lk1", "optimize", DESIGN, "-o", d, "--quiet", NULL), 2,
                  "lk1");
    char *e = output("lk1", "err");
    tu_assert_contains(e, "another dva run (pid 4242)");
    free(e);
    path_in(file, sizeof file, d, "optimum.json");
    assert_int_equal(access(file, F_OK), -1);
    close(fd); /* released: the next run takes it */

    path_in(tmp, sizeof tmp, d, "starts.csv.tmp.999999999");
    FILE *f = fopen(tmp, "w");
    assert_non_null(f);
    fputs("start,half", f);
    fclose(f);
    assert_status(run("lk2", "optimize", DESIGN, "-o", d, "--quiet", NULL), 0,
                  "lk2");
    assert_int_equal(access(tmp, F_OK), -1);
    assert_int_equal(access(lock, F_OK), -1); /* removed by its holder */
    tu_assert_no_temporaries(d);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_manifest_check(d, "optimize", &ctx), DVA_OK);
    path_in(file, sizeof file, d, "starts.csv");
    f = fopen(file, "a");
    assert_non_null(f);
    fputs("\n", f);
    fclose(f);
    assert_int_equal(dva_manifest_check(d, "optimize", &ctx), DVA_EINPUT);
    tu_assert_contains(dva_ctx_message(&ctx), "starts.csv: differs");
    /* begin removes the manifest: a set being rewritten is no result */
    assert_int_equal(dva_manifest_begin(d, "optimize", &ctx), DVA_OK);
    assert_int_equal(dva_manifest_check(d, "optimize", &ctx), DVA_EINPUT);
    tu_assert_contains(dva_ctx_message(&ctx), "no manifest");
}

/* ---- issue 13: the catalogue of bad input ------------------------------ */

/* Entries of dir other than . and .. */
static int entries(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    if (!d)
        return -1;
    for (struct dirent *e; (e = readdir(d));)
        n += strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0;
    closedir(d);
    return n;
}

/* Every line of tests/bad/cases.txt (STATUS, message fragment, arguments;
 * made by tests/bad/make-cases) run in tests/bad/: the exit status, the
 * fragment on stderr, and nothing written into the output directory {out}.
 * All cases run; the failures are listed together. */
static void test_bad_catalogue(void **state)
{
    (void)state;
    const char *dir = DVA_SOURCE_ROOT "/tests/bad";
    char list[512];
    path_in(list, sizeof list, dir, "cases.txt");
    FILE *f = fopen(list, "r");
    assert_non_null(f);
    char line[2048];
    int n = 0, bad = 0;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        char *frag = strchr(line, '\t'), *args = frag ? strchr(frag + 1, '\t') : NULL;
        if (line[0] == '#' || !args)
            continue;
        *frag++ = '\0';
        *args++ = '\0';
        char out[512], name[32], expanded[2048], *argv[MAX_ARGS];
        snprintf(name, sizeof name, "bad%d", n);
        subdir(out, sizeof out, name);
        /* {out} -> the directory (its path has no spaces) */
        char *o = strstr(args, "{out}");
        if (o)
            snprintf(expanded, sizeof expanded, "%.*s%s%s", (int)(o - args),
                     args, out, o + 5);
        else
            snprintf(expanded, sizeof expanded, "%s", args);
        int argc = 0;
        argv[argc++] = "dva";
        char *save;
        for (char *a = strtok_r(expanded, " ", &save); a && argc < MAX_ARGS - 1;
             a = strtok_r(NULL, " ", &save))
            argv[argc++] = a;
        argv[argc] = NULL;
        char so[600], se[600];
        snprintf(so, sizeof so, "%s/%s.out", scratch, name);
        snprintf(se, sizeof se, "%s/%s.err", scratch, name);
        run_opts ro = {0, 1, NULL, dir};
        int st = run_with(&ro, so, se, argv);
        char *err = tu_read_file(se, NULL);
        int left = entries(out);
        if (st != atoi(line) || !strstr(err, frag) || left != 0) {
            print_message("tests/bad case %d (%s): status %d (want %s), %d "
                          "entries left in {out}; stderr: %s(want \"%s\")\n", n,
                          args, st, line, left, err, frag);
            bad++;
        }
        free(err);
        n++;
    }
    fclose(f);
    print_message("tests/bad: %d cases, %d failed\n", n, bad);
    assert_true(n >= 60);
    assert_int_equal(bad, 0);
}

/* ---- issue 13: killed at random points after the first write ------------ */

typedef struct {
    const char *name;      /* scratch prefix */
    const char *first;     /* the first file a run writes */
    const char *set[3];    /* the manifest's files (NULL-terminated) */
    const char *manifest;  /* its set name */
    int resume;            /* pareto: resume with --resume */
    char *argv[16];        /* "dva", command, problem, "-o", DIR, ... */
} kill_case;

/* Every file of the set present in dir parses (CSV rows as long as the
 * header, JSON, a loadable problem), and the manifest, when there, matches
 * them all: a kill never leaves a half-written file or a mixed set. */
static void check_killed_dir(const kill_case *k, const char *dir)
{
    char path[700];
    for (int i = 0; i < 3 && k->set[i]; i++) {
        path_in(path, sizeof path, dir, k->set[i]);
        if (!exists(path))
            continue;
        size_t len = strlen(path);
        if (strcmp(path + len - 4, ".csv") == 0) {
            csv_free(csv_read(path));
        } else if (strcmp(path + len - 5, ".json") == 0) {
            json_t *j = json_file(path);
            json_decref(j);
        } else if (strcmp(path + len - 3, ".md") == 0) {
            char *t = tu_read_file(path, NULL); /* whole: ends its table */
            assert_true(strlen(t) > 0 && t[strlen(t) - 1] == '\n');
            free(t);
        } else {
            dva_problem *p = tu_load_problem(path);
            free(p);
        }
    }
    path_in(path, sizeof path, dir, k->manifest);
    snprintf(path + strlen(path), sizeof path - strlen(path), ".manifest");
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (exists(path) && dva_manifest_check(dir, k->manifest, &ctx) != DVA_OK)
        fail_msg("%s: %s", k->name, dva_ctx_message(&ctx));
}

/* The set in dir equals the reference run's in ref (optimum.json without
 * its timing). */
static void assert_same_set(const kill_case *k, const char *dir, const char *ref)
{
    for (int i = 0; i < 3 && k->set[i]; i++) {
        char a[700], b[700];
        path_in(a, sizeof a, dir, k->set[i]);
        path_in(b, sizeof b, ref, k->set[i]);
        if (strcmp(k->set[i], "optimum.json") != 0) {
            assert_same_file(a, b);
            continue;
        }
        json_t *x = json_file(a), *y = json_file(b);
        json_object_del(x, "seconds");
        json_object_del(y, "seconds");
        if (!json_equal(x, y))
            fail_msg("%s and %s differ beyond their timing", a, b);
        json_decref(x);
        json_decref(y);
    }
}

/* Runs of k killed (SIGKILL) at a random offset after its first file
 * appeared, for about `budget` seconds (3 runs at least): each leaves parseable files and a
 * consistent set, and the resumed (pareto) or repeated run then gives the
 * uninterrupted run's files exactly, with no temporary left. The offsets
 * spread over the run's length (measured on the reference run), so kills
 * land during the writes of the set and during the plot's rendering. */
static double seconds_since(const struct timespec *t0)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (now.tv_sec - t0->tv_sec) + 1e-9 * (now.tv_nsec - t0->tv_nsec);
}

/* Start k into dir and poll until its first file appears or it ends:
 * the pid, and in *done whether it ended (status in *ws). */
static pid_t start_until_first(kill_case *k, const char *dir, int *done, int *ws)
{
    char first[700], out[600], err[600];
    path_in(first, sizeof first, dir, k->first);
    path_in(out, sizeof out, scratch, "kill.out");
    path_in(err, sizeof err, scratch, "kill.err");
    k->argv[4] = (char *)dir;
    run_opts bg = {0, 0, NULL, NULL};
    pid_t pid = (pid_t)run_with(&bg, out, err, k->argv);
    struct timespec nap = {0, 50000}; /* 50 us polls */
    while (!(*done = waitpid(pid, ws, WNOHANG) == pid) && !exists(first))
        nanosleep(&nap, NULL);
    return pid;
}

static void run_to_end(kill_case *k, const char *dir)
{
    char out[600], err[600];
    path_in(out, sizeof out, scratch, "kill.out");
    path_in(err, sizeof err, scratch, "kill.err");
    k->argv[4] = (char *)dir;
    run_opts fg = {0, 1, NULL, NULL};
    int st = run_with(&fg, out, err, k->argv);
    if (st != 0)
        fail_msg("%s: exit status %d: %s", k->name, st, tu_read_file(err, NULL));
}

/* Runs of k killed (SIGKILL) at a random offset after its first file
 * appeared, for about `budget` seconds (3 runs at least): each leaves parseable files and a
 * consistent set, and the resumed (pareto) or repeated run then gives the
 * uninterrupted run's files exactly, with no temporary left. Most of a run
 * comes before its first write, so the offsets spread over the window
 * from the first file to the end, measured on the reference run: kills
 * land between the files of the set and during the plot's rendering. */
static void kill_loop(kill_case *k, double budget)
{
    char ref[512], dir[512], name[64];
    snprintf(name, sizeof name, "%s-ref", k->name);
    subdir(ref, sizeof ref, name);
    struct timespec t0, t1;
    int ws = 0, done = 0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    pid_t pid = start_until_first(k, ref, &done, &ws);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (!done)
        assert_int_equal(waitpid(pid, &ws, 0), pid);
    assert_true(WIFEXITED(ws) && WEXITSTATUS(ws) == 0);
    double window = seconds_since(&t1);
    unsigned seed = 13;
    int runs = 0, killed = 0;
    /* at least 3 runs, however slow the build (the sanitizers') */
    while ((runs < 3 || seconds_since(&t0) < budget) && runs < 200) {
        snprintf(name, sizeof name, "%s-%d", k->name, runs++);
        subdir(dir, sizeof dir, name);
        pid = start_until_first(k, dir, &done, &ws);
        if (!done) {
            long ns = (long)(1e9 * window * (rand_r(&seed) / (RAND_MAX + 1.0)));
            struct timespec wait = {ns / 1000000000L, ns % 1000000000L};
            nanosleep(&wait, NULL);
            kill(pid, SIGKILL);
            assert_int_equal(waitpid(pid, &ws, 0), pid);
            killed += WIFSIGNALED(ws);
        }
        check_killed_dir(k, dir);
        if (k->resume)
            k->argv[5] = "--resume";
        run_to_end(k, dir);
        k->argv[5] = "--quiet";
        assert_same_set(k, dir, ref);
        tu_assert_no_temporaries(dir);
        tu_remove_tree(dir);
    }
    print_message("%s: %d runs, %d killed after the first file (window %.2g "
                  "s), each resumed exactly\n", k->name, runs, killed, window);
    assert_true(runs >= 3);
}

/* Write text to path (a test's fixture). */
static void put_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* sweep --resume (issue 12): from what a killed run leaves (its
 * fingerprint, the header and whole rows, then a row cut short), only the
 * missing points are computed: a kept row is not recomputed (one cell of it
 * changed here survives) and the cut row is; with the kept row as written,
 * the outputs are the uninterrupted run's. Another sweep's directory is
 * refused. */
static void test_sweep_resume(void **state)
{
    (void)state;
    char ref[512], dir[512], a[700], b[700];
    subdir(ref, sizeof ref, "sweep-res-ref");
    subdir(dir, sizeof dir, "sweep-res");
    assert_status(run("sres-ref", "sweep", DESIGN, "--optimize", "--set",
                      "device.mass=0.03:0.07:4", "--set", "optimize.starts=4",
                      "--quiet", "-o", ref, NULL), 0, "sres-ref");
    path_in(a, sizeof a, ref, "sweep.csv");
    char *text = tu_read_file(a, NULL);
    /* header, two rows, and half of the third */
    char *end = text;
    for (int k = 0; k < 3; k++)
        end = strchr(end, '\n') + 1;
    char *third = strchr(end, '\n');
    assert_non_null(third);
    size_t keep = (size_t)(end - text) + (size_t)(third - end) / 2;
    for (int variant = 0; variant < 2; variant++) {
        char *partial = malloc(keep + 1);
        assert_non_null(partial);
        memcpy(partial, text, keep);
        partial[keep] = '\0';
        /* variant 0 marks row 2's first figure after the axis: 1234.5 */
        char *row2 = strchr(strchr(partial, '\n') + 1, '\n') + 1;
        char *cell = strchr(row2, ',') + 1, *next = strchr(cell, ',');
        char *marked = NULL;
        if (variant == 0) {
            size_t n = strlen(partial) + 16;
            marked = malloc(n);
            assert_non_null(marked);
            snprintf(marked, n, "%.*s1234.5%s", (int)(cell - partial), partial, next);
        }
        tu_remove_tree(dir);
        subdir(dir, sizeof dir, "sweep-res");
        path_in(b, sizeof b, dir, "sweep.csv");
        put_file(b, marked ? marked : partial);
        path_in(a, sizeof a, ref, "sweep.resume");
        char *fp = tu_read_file(a, NULL);
        path_in(b, sizeof b, dir, "sweep.resume");
        put_file(b, fp);
        free(fp);
        assert_status(run("sres", "sweep", DESIGN, "--optimize", "--set",
                          "device.mass=0.03:0.07:4", "--set", "optimize.starts=4",
                          "--resume", "-o", dir, NULL), 0, "sres");
        char *e = output("sres", "err");
        tu_assert_contains(e, "resuming with 2 of 4 points done");
        free(e);
        path_in(b, sizeof b, dir, "sweep.csv");
        if (variant == 0) {
            csv *c = csv_read(b);
            assert_int_equal(c->n_rows, 4);
            tu_assert_close(csv_num(c, 1, 1), 1234.5, 0, "kept row not recomputed");
            csv_free(c);
        } else {
            static const char *const set[] = {"sweep.csv", "sweep.md"};
            for (int k = 0; k < 2; k++) {
                path_in(a, sizeof a, ref, set[k]);
                path_in(b, sizeof b, dir, set[k]);
                assert_same_file(a, b);
            }
        }
        free(marked);
        free(partial);
    }
    free(text);
    /* another sweep (5 points) into the same directory: refused */
    assert_status(run("sres-other", "sweep", DESIGN, "--optimize", "--set",
                      "device.mass=0.03:0.07:5", "--set", "optimize.starts=4",
                      "--resume", "-o", dir, NULL), 2, "sres-other");
    char *e = output("sres-other", "err");
    tu_assert_contains(e, "written for another problem or sweep; refusing to resume");
    free(e);
}

/* compare --resume (issue 12): configurations a killed run finished (a
 * whole optimize set) are kept, the rest computed, and the tables are the
 * uninterrupted run's; another problem's directory is refused. */
static void test_compare_resume(void **state)
{
    (void)state;
    char ref[512], dir[512], a[700], b[700];
    subdir(ref, sizeof ref, "compare-res-ref");
    subdir(dir, sizeof dir, "compare-res");
    assert_status(run("cres-ref", "compare", DESIGN, "--set", "optimize.starts=4",
                      "--quiet", "-o", ref, NULL), 0, "cres-ref");
    assert_status(run("cres-1", "compare", DESIGN, "--set", "optimize.starts=4",
                      "--quiet", "-o", dir, NULL), 0, "cres-1");
    /* as if killed while optimising "all" */
    path_in(a, sizeof a, dir, "all/optimize.manifest");
    assert_int_equal(unlink(a), 0);
    assert_status(run("cres-2", "compare", DESIGN, "--set", "optimize.starts=4",
                      "--resume", "-o", dir, NULL), 0, "cres-2");
    char *e = output("cres-2", "err");
    tu_assert_contains(e, "absorber1 kept from the earlier run");
    tu_assert_contains(e, "absorber2 kept from the earlier run");
    tu_assert_contains(e, "optimising all");
    assert_null(strstr(e, "optimising absorber"));
    free(e);
    static const char *const set[] = {"compare.csv", "compare.md"};
    for (int k = 0; k < 2; k++) {
        path_in(a, sizeof a, ref, set[k]);
        path_in(b, sizeof b, dir, set[k]);
        assert_same_file(a, b);
    }
    assert_status(run("cres-other", "compare", DESIGN, "--set", "optimize.starts=5",
                      "--resume", "-o", dir, NULL), 2, "cres-other");
    e = output("cres-other", "err");
    tu_assert_contains(e, "written for another problem or compare; refusing to resume");
    free(e);
}

static void test_kill_and_resume(void **state)
{
    (void)state;
    kill_case cases[] = {
        {"kill-optimize", "starts.csv", {"starts.csv", "optimum.json", "best.cfg"},
         "optimize", 0, {"dva", "optimize", DESIGN, "-o", NULL, "--quiet", "--set",
                         "optimize.starts=4", NULL}},
        {"kill-sweep", "sweep.csv", {"sweep.csv", "sweep.md", NULL}, "sweep", 0,
         {"dva", "sweep", DUAL, "-o", NULL, "--quiet", "--set",
          "absorbers.absorber1.pendulum.beta=0.0002:0.02:9:log", NULL}},
        {"kill-sweep-optimize", "sweep.csv", {"sweep.csv", "sweep.md", NULL},
         "sweep", 1, {"dva", "sweep", DESIGN, "-o", NULL, "--quiet", "--optimize",
                      "--set", "device.mass=0.03:0.07:5", "--set",
                      "optimize.starts=4", NULL}},
        {"kill-compare", "compare.csv", {"compare.csv", "compare.md", NULL},
         "compare", 1, {"dva", "compare", DESIGN, "-o", NULL, "--quiet", "--set",
                        "optimize.starts=4", NULL}},
        {"kill-pareto", "pareto.json", {"pareto.csv", "pareto.md", "pareto.json"},
         "pareto", 1, {"dva", "pareto", DESIGN, "-o", NULL, "--quiet", PARETO_SET,
                       NULL}},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++)
        kill_loop(&cases[i], 3.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_usage),
        cmocka_unit_test(test_analyze_json),
        cmocka_unit_test(test_analyze_text),
        cmocka_unit_test(test_analyze_set),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_help),
        cmocka_unit_test(test_wait_policy),
        cmocka_unit_test(test_set_integer_key),
        cmocka_unit_test(test_stdout_full),
        cmocka_unit_test(test_frf),
        cmocka_unit_test(test_frf_plot_marks),
        cmocka_unit_test(test_simulate),
        cmocka_unit_test(test_simulate_random),
        cmocka_unit_test(test_tune),
        cmocka_unit_test(test_tune_success),
        cmocka_unit_test(test_atomic_outputs),
        cmocka_unit_test(test_optimize),
        cmocka_unit_test(test_optimize_infeasible),
        cmocka_unit_test(test_pareto_resume),
        cmocka_unit_test(test_pareto_kill_stopped),
        cmocka_unit_test(test_pareto_max_rows_threads),
        cmocka_unit_test(test_pareto_resume_other_sweep),
        cmocka_unit_test(test_pareto_none_optimal),
        cmocka_unit_test(test_progress_lines),
        cmocka_unit_test(test_sweep),
        cmocka_unit_test(test_sweep_optimize),
        cmocka_unit_test(test_compare),
        cmocka_unit_test(test_output_dir_lock),
        cmocka_unit_test(test_bad_catalogue),
        cmocka_unit_test(test_sweep_resume),
        cmocka_unit_test(test_compare_resume),
        cmocka_unit_test(test_kill_and_resume),
        cmocka_unit_test(test_compare_error),
        cmocka_unit_test(test_spectrum_tremor_window),
        cmocka_unit_test(test_spectrum_whole_cut_is_honest),
        cmocka_unit_test(test_spectrum_bad_input),
    };
    return cmocka_run_group_tests_name("cli", tests, setup, teardown);
}
