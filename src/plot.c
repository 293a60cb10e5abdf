/* gnuplot scripts for dva's tables, and running gnuplot on them. The
 * scripts name their files relative to themselves so a user can move,
 * edit and rerun them. */
#include "dva/plot.h"

#include <errno.h>
#include <math.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <signal.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dva/io.h"

#define PLOT_W 1000
#define PANEL_H 280
#define NAME_BUF 512

/* ---- finding and running gnuplot ------------------------------------- */

/* First executable gnuplot on PATH (an empty entry is ".") into out. */
static int find_gnuplot(char *out, size_t n)
{
    const char *p = getenv("PATH");
    if (!p)
        p = "/usr/bin:/bin";
    for (;;) {
        int len = (int)strcspn(p, ":");
        int w = len ? snprintf(out, n, "%.*s/gnuplot", len, p)
                    : snprintf(out, n, "./gnuplot");
        struct stat sb;
        if (w > 0 && (size_t)w < n && stat(out, &sb) == 0 &&
            S_ISREG(sb.st_mode) && access(out, X_OK) == 0)
            return 0;
        if (!p[len])
            return -1;
        p += len + 1;
    }
}

int dva_plot_have_gnuplot(void)
{
    char exe[DVA_PLOT_PATH_MAX];
    return find_gnuplot(exe, sizeof exe) == 0;
}

/* "a/b.gp" -> "a" and "b.gp"; "b.gp" -> "." and "b.gp". */
static const char *split_path(const char *path, char *dir, size_t n)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, n, ".");
    else if (slash == path)
        snprintf(dir, n, "/");
    else
        snprintf(dir, n, "%.*s", (int)(slash - path), path);
    return slash ? slash + 1 : path;
}

/* Between fork and exec only async-signal-safe calls (dva may run
 * OpenMP threads). */
static void run_child(const char *exe, const char *dir, char *const argv[],
                      int out_fd, pid_t parent)
{
    /* gnuplot dies with dva: a killed run must not leave it writing the
     * temporaries after the next run has cleared them (Linux prctl(2)) */
    if (prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || getppid() != parent)
        _exit(126);
    int null = open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (null < 0 || dup2(null, 0) < 0 || dup2(out_fd, 1) < 0 ||
        dup2(out_fd, 2) < 0)
        _exit(126);
    if (chdir(dir) != 0)
        _exit(125);
    execv(exe, argv);
    _exit(127);
}

/* Read fd to its end, keeping the first n - 1 bytes. */
static void drain(int fd, char *buf, size_t n)
{
    size_t len = 0;
    char chunk[512];
    for (;;) {
        ssize_t r = read(fd, chunk, sizeof chunk);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            break;
        size_t take = (size_t)r < n - 1 - len ? (size_t)r : n - 1 - len;
        memcpy(buf + len, chunk, take);
        len += take;
    }
    buf[len] = '\0';
}

/* gnuplot's messages on one line: "a; b", blank and caret lines dropped. */
static void join_lines(const char *in, char *out, size_t n)
{
    size_t len = 0;
    out[0] = '\0';
    while (*in) {
        size_t l = strcspn(in, "\n");
        size_t ink = strspn(in, " \t^\r");
        if (ink < l && len + 3 < n)
            len += (size_t)snprintf(out + len, n - len, "%s%.*s",
                                    len ? "; " : "", (int)l, in);
        if (len >= n)
            len = n - 1;
        in += l + (in[l] == '\n');
    }
}

static dva_status spawn_failed(const char *script, dva_ctx *ctx)
{
    return dva_fail(ctx, DVA_EIO, "%s: cannot run gnuplot (%s)", script,
                    strerror(errno));
}

static dva_status exit_status(const char *script, const char *dir, int ws,
                              const char *said, dva_ctx *ctx)
{
    char msg[DVA_MSG_MAX / 2];
    join_lines(said, msg, sizeof msg);
    if (WIFEXITED(ws) && WEXITSTATUS(ws) == 125)
        return dva_fail(ctx, DVA_EIO, "%s: cannot enter the directory", dir);
    if (WIFEXITED(ws) && WEXITSTATUS(ws) >= 126)
        return dva_fail(ctx, DVA_EIO, "%s: cannot run gnuplot", script);
    if (WIFSIGNALED(ws))
        return dva_fail(ctx, DVA_EIO, "gnuplot %s: killed by signal %d",
                        script, WTERMSIG(ws));
    return dva_fail(ctx, DVA_EIO, "gnuplot %s failed (exit status %d): %s",
                    script, WEXITSTATUS(ws), msg[0] ? msg : "no message");
}

/* Run gnuplot on the script in its directory, with "suffix" defined as
 * suffix; DVA_OK when it exits 0. */
static dva_status run_gnuplot(const char *exe, const char *script_path,
                              const char *suffix, dva_ctx *ctx)
{
    char dir[DVA_PLOT_PATH_MAX], def[64];
    const char *base = split_path(script_path, dir, sizeof dir);
    snprintf(def, sizeof def, "suffix='%s'", suffix);
    char *argv[] = {"gnuplot", "-e", def, (char *)base, NULL};
    int fds[2];
    if (pipe(fds) != 0)
        return spawn_failed(script_path, ctx);
    /* the child's dup2 copies survive exec; these ends do not */
    fcntl(fds[0], F_SETFD, FD_CLOEXEC);
    fcntl(fds[1], F_SETFD, FD_CLOEXEC);
    pid_t parent = getpid(), pid = fork();
    if (pid == 0)
        run_child(exe, dir, argv, fds[1], parent);
    close(fds[1]);
    if (pid < 0) {
        close(fds[0]);
        return spawn_failed(script_path, ctx);
    }
    char said[DVA_MSG_MAX];
    drain(fds[0], said, sizeof said);
    close(fds[0]);
    int ws = 0;
    while (waitpid(pid, &ws, 0) < 0)
        if (errno != EINTR)
            return spawn_failed(script_path, ctx);
    if (WIFEXITED(ws) && WEXITSTATUS(ws) == 0)
        return DVA_OK;
    return exit_status(script_path, dir, ws, said, ctx);
}

/* gnuplot draws into PATH + suffix; these are moved into place only after
 * it succeeded, so a failed or killed run never leaves half an image under
 * the final name. A temporary gnuplot did not write (a script without the
 * suffix variable, one format only) is skipped. */
static dva_status place_image(const char *path, const char *suffix, int keep,
                              dva_ctx *ctx)
{
    char tmp[DVA_PLOT_PATH_MAX + 64];
    snprintf(tmp, sizeof tmp, "%s%s", path, suffix);
    if (!keep || access(tmp, F_OK) != 0) {
        remove(tmp);
        return DVA_OK;
    }
    if (rename(tmp, path) == 0)
        return DVA_OK;
    dva_status st = dva_fail(ctx, DVA_EIO, "%s: cannot rename into place (%s)",
                             path, strerror(errno));
    remove(tmp);
    return st;
}

/* Render script_path into svg and png by way of temporaries. */
static dva_status render_to(const char *script_path, const char *svg,
                            const char *png, int *rendered, dva_ctx *ctx)
{
    char exe[DVA_PLOT_PATH_MAX], suffix[32];
    if (rendered)
        *rendered = 0;
    if (find_gnuplot(exe, sizeof exe) != 0)
        return DVA_OK;
    snprintf(suffix, sizeof suffix, ".tmp.%ld", (long)getpid());
    dva_status st = run_gnuplot(exe, script_path, suffix, ctx);
    dva_status s1 = place_image(svg, suffix, !st, ctx);
    dva_status s2 = place_image(png, suffix, !st && !s1, ctx);
    if (!st)
        st = s1 ? s1 : s2;
    if (!st && rendered)
        *rendered = 1;
    return st;
}

dva_status dva_plot_render(const char *script_path, int *rendered,
                           dva_ctx *ctx)
{
    char svg[DVA_PLOT_PATH_MAX], png[DVA_PLOT_PATH_MAX];
    if (rendered)
        *rendered = 0;
    if (!script_path || strlen(script_path) + 2 >= sizeof svg)
        return dva_fail(ctx, DVA_EINPUT, "plot: no script path or too long");
    /* FILE.gp draws FILE.svg and FILE.png (plan_files) */
    size_t len = strlen(script_path);
    if (len > 3 && strcmp(script_path + len - 3, ".gp") == 0)
        len -= 3;
    snprintf(svg, sizeof svg, "%.*s.svg", (int)len, script_path);
    snprintf(png, sizeof png, "%.*s.png", (int)len, script_path);
    return render_to(script_path, svg, png, rendered, ctx);
}

/* ---- file names and the CSV header ----------------------------------- */

/* File names as the script sees them: relative to its own directory. */
typedef struct {
    const char *data;            /* the CSV */
    const char *script;
    char out[DVA_PLOT_PATH_MAX]; /* the outputs, without extension */
} plot_names;

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* FILE.csv (or FILE) -> FILE.gp, FILE.svg, FILE.png. */
static dva_status plan_files(const char *csv, dva_plot_files *f,
                             plot_names *nm, dva_ctx *ctx)
{
    if (!csv || !*csv)
        return dva_fail(ctx, DVA_EINPUT, "plot: no CSV file given");
    size_t len = strlen(csv);
    if (len + 5 > sizeof f->script)
        return dva_fail(ctx, DVA_EINPUT, "plot: %s: path too long", csv);
    if (len > 4 && strcmp(csv + len - 4, ".csv") == 0)
        len -= 4;
    snprintf(f->script, sizeof f->script, "%.*s.gp", (int)len, csv);
    snprintf(f->svg, sizeof f->svg, "%.*s.svg", (int)len, csv);
    snprintf(f->png, sizeof f->png, "%.*s.png", (int)len, csv);
    f->rendered = 0;
    nm->data = base_name(csv);
    nm->script = base_name(f->script);
    const char *svg = base_name(f->svg);
    snprintf(nm->out, sizeof nm->out, "%.*s", (int)(strlen(svg) - 4), svg);
    return DVA_OK;
}

/* The first line of csv without its line end (caller frees *line, which
 * is NULL on every failure: the callers free it on their one exit path). */
static dva_status read_header(const char *csv, char **line, dva_ctx *ctx)
{
    *line = NULL; /* callers free it, on failure too */
    FILE *f = fopen(csv, "r");
    if (!f)
        return dva_fail(ctx, DVA_EIO, "%s: cannot read (%s)", csv,
                        strerror(errno));
    size_t cap = 0;
    ssize_t len = getline(line, &cap, f);
    fclose(f);
    if (len <= 0) {
        free(*line);
        *line = NULL;
        return dva_fail(ctx, DVA_EINPUT, "%s: empty, expected a header line",
                        csv);
    }
    (*line)[strcspn(*line, "\r\n")] = '\0';
    return DVA_OK;
}

/* Index of the comma-separated field equal to name, or -1. */
static int field_index(const char *line, const char *name)
{
    size_t n = strlen(name);
    for (int k = 0;; k++) {
        size_t len = strcspn(line, ",\r\n");
        if (len == n && strncmp(line, name, n) == 0)
            return k;
        if (line[len] != ',')
            return -1;
        line += len + 1;
    }
}

static int field_equals(const char *line, int k, const char *want)
{
    for (int i = 0; i < k; i++) {
        line = strchr(line, ',');
        if (!line)
            return 0;
        line++;
    }
    size_t len = strcspn(line, ",\r\n");
    return len == strlen(want) && strncmp(line, want, len) == 0;
}

/* name + suffix into buf; -1 when it does not fit. */
static int column_name(char *buf, const char *name, const char *suffix)
{
    int w = snprintf(buf, NAME_BUF, "%s%s", name, suffix);
    return w < 0 || w >= NAME_BUF ? -1 : 0;
}

/* DVA_EINPUT unless the header has a column name + suffix. */
static dva_status need_column(const char *csv, const char *header,
                              const char *name, const char *suffix,
                              dva_ctx *ctx)
{
    char col[NAME_BUF];
    if (!name || column_name(col, name, suffix) != 0)
        return dva_fail(ctx, DVA_EINPUT, "plot: %s: a column name is "
                        "missing or too long", csv);
    if (field_index(header, col) < 0)
        return dva_fail(ctx, DVA_EINPUT, "plot: %s: no column \"%s\" (the "
                        "header is \"%.400s\")", csv, col, header);
    return DVA_OK;
}

/* ---- script pieces ----------------------------------------------------- */

/* A gnuplot single-quoted string: ' doubled, control characters blanked. */
static void put_str(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'')
            fputs("''", f);
        else
            fputc((unsigned char)*s < 0x20 ? ' ' : *s, f);
    }
    fputc('\'', f);
}

/* Text inside a comment: no line breaks. */
static void put_plain(FILE *f, const char *s)
{
    for (; *s; s++)
        fputc((unsigned char)*s < 0x20 ? '?' : *s, f);
}

static void put_column(FILE *f, const char *name, const char *suffix)
{
    char col[NAME_BUF];
    column_name(col, name, suffix); /* checked by need_column */
    put_str(f, col);
}

/* what: one comment line per entry (NULL-terminated). */
static void put_head(FILE *f, const plot_names *nm, const char *const *what)
{
    for (; *what; what++)
        fprintf(f, "# %s\n", *what);
    fputs("#\n# Render from any directory: gnuplot ", f);
    put_plain(f, nm->script);
    fputs("\n#   writes ", f);
    put_plain(f, nm->out);
    fputs(".svg and ", f);
    put_plain(f, nm->out);
    fputs(".png beside this script; one format only:\n"
          "#   gnuplot -e \"formats='png'\" ", f);
    put_plain(f, nm->script);
    fputs("\n# Written by dva; restyle freely, the settings are grouped "
          "below.\n\n# ---- files, relative to this script's directory\n"
          "data = ", f);
    put_str(f, nm->data);
    fputs("\nout = ", f);
    put_str(f, nm->out);
    fputs("\nif (!exists('formats')) formats = 'svg png'\n"
          "# dva renders to temporary names (suffix) and renames them\n"
          "if (!exists('suffix')) suffix = ''\n"
          "here = ''\n"
          "if (exists('ARG0')) { do for [i = strlen(ARG0):1:-1] {\n"
          "    if (here eq '' && ARG0[i:i] eq '/') { here = ARG0[1:i] } } }\n"
          "if (strlen(here) > 0) { cd here }\n\n"
          "# ---- style\n"
          "set datafile separator comma\n"
          "set grid xtics ytics back lt 1 lc rgb '#e3e3e3'\n"
          "set border lw 1.2\n", f);
}

/* Opens the per-format loop: sets the terminal and the output. */
static void put_loop_begin(FILE *f, int w, int h)
{
    fprintf(f,
        "\n# ---- draw, once per format (svg, png)\n"
        "do for [fmt in formats] {\n"
        "    if (fmt eq 'svg') {\n"
        "        set terminal svg size %d,%d dynamic noenhanced font 'Sans,11' "
        "background rgb 'white'\n"
        "    } else {  # png: cairo when built in, else libgd\n"
        "        if (exists('GPVAL_TERMINALS') && "
        "strstrt(GPVAL_TERMINALS, 'pngcairo')) {\n"
        "            set terminal pngcairo size %d,%d noenhanced "
        "font 'Sans,11' background rgb 'white'\n"
        "        } else {\n"
        "            set terminal png size %d,%d noenhanced font 'Sans,11' "
        "background rgb 'white'\n"
        "        }\n"
        "    }\n"
        "    set output out.'.'.fmt.suffix\n", w, h, w, h, w, h);
}

static void put_loop_end(FILE *f)
{
    fputs("    set output\n}\n", f);
}

/* Colours of the curves after the first two styles. */
static const char *const palette[] = {
    "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf",
};
#define N_PALETTE ((int)(sizeof palette / sizeof *palette))

/* ---- stacked panels: a joint per panel, then the absorbers -------------- */

/* A figure of one panel per joint (the arm alone against the arm with
 * absorbers) and a last one of the absorbers' angles, all against column
 * x, a region of x shaded: the frequency response and the time histories. */
typedef struct panel_plot panel_plot;
struct panel_plot {
    int n_joints, n_abs;
    const char *const *joints, *const *abs;
    const char *title, *default_title;
    const char *const *what;       /* the script's head comment */
    const char *x, *alone, *with;  /* x column; the joints' column suffixes */
    const char *ylabel;            /* every panel's y label */
    const char *abs_ylabel;        /* the absorber panel's own, or NULL */
    double lo, hi;                 /* the shaded region (time histories) */
    void (*settings)(FILE *f, const panel_plot *pp);
    void (*key)(FILE *f, const panel_plot *pp); /* the marks' legend */
    /* labels of the first panel (on), removed after it; NULL: none */
    void (*labels)(FILE *f, const panel_plot *pp, int on);
    const void *marks;             /* what settings, key and labels draw */
    plot_names nm;                 /* set by plot_panels */
};

/* Line styles (width, dash, comment): arm alone, with absorbers, then
 * one per absorber. */
static void put_panel_styles(FILE *f, const panel_plot *pp, const char *alone,
                             const char *with, const char *absorber)
{
    fprintf(f,
        "set style line 1 lc rgb '#444444' %s\n"
        "set style line 2 lc rgb '#1f77b4' %s\n", alone, with);
    for (int i = 0; i < pp->n_abs; i++)
        fprintf(f, "set style line %d lc rgb '%s' %s\n", 3 + i,
                palette[i % N_PALETTE], absorber);
}

/* After the x label: the x range, the margins, the legends. */
static void put_panel_axes(FILE *f)
{
    fputs("set autoscale xfix\n"
          "# fixed margins align the panels; the legends sit in the right one\n"
          "set lmargin 12\n"
          "set rmargin 26\n"
          "set key outside right top Left reverse\n", f);
}

static void put_joint_panel(FILE *f, const panel_plot *pp, const char *joint)
{
    fputs("\n    set title ", f);
    put_str(f, joint);
    fputs("\n    plot data using ", f);
    put_str(f, pp->x);
    fputc(':', f);
    put_column(f, joint, pp->alone);
    fputs(" with lines ls 1 title 'arm alone', \\\n         data using ", f);
    put_str(f, pp->x);
    fputc(':', f);
    put_column(f, joint, pp->with);
    fputs(" with lines ls 2 title 'with absorbers', \\\n         ", f);
    pp->key(f, pp);
}

static void put_absorber_panel(FILE *f, const panel_plot *pp)
{
    fputs("\n    set title 'absorbers'\n", f);
    if (pp->abs_ylabel) {
        fputs("    set ylabel ", f);
        put_str(f, pp->abs_ylabel);
        fputc('\n', f);
    }
    fputs("    plot ", f);
    for (int i = 0; i < pp->n_abs; i++) {
        fputs(i ? ", \\\n         data using " : "data using ", f);
        put_str(f, pp->x);
        fputc(':', f);
        put_column(f, pp->abs[i], "_deg");
        fprintf(f, " with lines ls %d title ", 3 + i);
        put_str(f, pp->abs[i]);
    }
    fputs(", \\\n         ", f);
    pp->key(f, pp);
}

static dva_status write_panels_script(FILE *f, void *arg, dva_ctx *ctx)
{
    (void)ctx;
    const panel_plot *pp = arg;
    put_head(f, &pp->nm, pp->what);
    pp->settings(f, pp);
    int panels = pp->n_joints + (pp->n_abs > 0);
    put_loop_begin(f, PLOT_W, PANEL_H * panels + 40);
    fprintf(f, "    set multiplot layout %d,1 title ", panels);
    put_str(f, pp->title ? pp->title : pp->default_title);
    fputs("\n    set ylabel ", f);
    put_str(f, pp->ylabel);
    fputc('\n', f);
    for (int j = 0; j < pp->n_joints; j++) {
        if (pp->labels && j < 2)
            pp->labels(f, pp, j == 0);
        put_joint_panel(f, pp, pp->joints[j]);
    }
    if (pp->labels && pp->n_joints < 2)
        pp->labels(f, pp, 0);
    if (pp->n_abs > 0)
        put_absorber_panel(f, pp);
    fputs("    unset multiplot\n", f);
    put_loop_end(f);
    return DVA_OK;
}

static dva_status check_panels(const char *csv, const panel_plot *pp,
                               dva_ctx *ctx)
{
    if (pp->n_joints < 1 || !pp->joints || (pp->n_abs > 0 && !pp->abs) ||
        pp->n_abs < 0 || !(pp->hi >= pp->lo))
        return dva_fail(ctx, DVA_EINPUT, "plot: %s: expected at least one "
                        "joint", csv);
    char *header = NULL;
    dva_status st = read_header(csv, &header, ctx);
    if (!st)
        st = need_column(csv, header, pp->x, "", ctx);
    for (int j = 0; !st && j < pp->n_joints; j++) {
        st = need_column(csv, header, pp->joints[j], pp->alone, ctx);
        if (!st)
            st = need_column(csv, header, pp->joints[j], pp->with, ctx);
    }
    for (int i = 0; !st && i < pp->n_abs; i++)
        st = need_column(csv, header, pp->abs[i], "_deg", ctx);
    free(header);
    return st;
}

/* Write the script, then render it. */
static dva_status write_and_render(dva_plot_files *files, dva_writer w,
                                   void *arg, dva_ctx *ctx)
{
    dva_status st = dva_write_atomic(files->script, w, arg, ctx);
    return st ? st : render_to(files->script, files->svg, files->png,
                               &files->rendered, ctx);
}

/* Plan the files of csv_path, check its columns, write and render. */
static dva_status plot_panels(const char *csv_path, panel_plot *pp,
                              dva_plot_files *files, dva_ctx *ctx)
{
    dva_plot_files local;
    if (!files)
        files = &local;
    dva_status st = plan_files(csv_path, files, &pp->nm, ctx);
    if (!st)
        st = check_panels(csv_path, pp, ctx);
    return st ? st : write_and_render(files, write_panels_script, pp, ctx);
}

/* ---- frequency response ------------------------------------------------ */

/* Where a measured shape g(w) is at least half its peak: its half-power
 * band, the crossings interpolated linearly between the table's points. */
static void table_half_power(const dva_psd_shape *t, double *lo, double *hi)
{
    double top = 0;
    for (int i = 0; i < t->n; i++)
        top = fmax(top, t->g[i]);
    int first = -1, last = -1;
    for (int i = 0; i < t->n; i++)
        if (t->g[i] >= top / 2) {
            if (first < 0)
                first = i;
            last = i;
        }
    *lo = *hi = first >= 0 ? t->w[first] : 0.0;
    if (first < 0)
        return;
    *hi = t->w[last];
    double h = top / 2;
    if (first > 0) /* g rises through h between first - 1 and first */
        *lo = t->w[first - 1] + (h - t->g[first - 1]) / (t->g[first] - t->g[first - 1])
                                * (t->w[first] - t->w[first - 1]);
    if (last < t->n - 1)
        *hi = t->w[last] + (t->g[last] - h) / (t->g[last] - t->g[last + 1])
                           * (t->w[last + 1] - t->w[last]);
}

int dva_plot_excitation_tones(const dva_excitation *exc, dva_plot_tone *out,
                              int max)
{
    int n = 0;
    for (int g = 0; g < exc->n_freq && n < max; g++) {
        double f = exc->omega[g] / (2 * M_PI), lo = f, hi = f;
        if (exc->shape[g] == DVA_SHAPE_TABLE && exc->table[g] >= 0
            && exc->table[g] < exc->n_tables) {
            table_half_power(&exc->tables[exc->table[g]], &lo, &hi);
            lo /= 2 * M_PI;
            hi /= 2 * M_PI;
        } else if (exc->shape[g] != DVA_SHAPE_TONE) {
            double half = exc->bandwidth[g] / (4 * M_PI); /* FWHM / 2, Hz */
            lo = f - half;
            hi = f + half;
        }
        out[n++] = (dva_plot_tone){f, lo, hi};
    }
    return n;
}

/* The tones of an FRF plot (panel_plot.marks). */
typedef struct {
    int n;
    const dva_plot_tone *t;
} frf_marks;

static int any_band(const frf_marks *m)
{
    for (int i = 0; i < m->n; i++)
        if (m->t[i].hi_hz > m->t[i].lo_hz)
            return 1;
    return 0;
}

static void put_frf_settings(FILE *f, const panel_plot *pp)
{
    const frf_marks *m = pp->marks;
    put_panel_styles(f, pp, "lw 2 dt 2  # arm alone",
                     "lw 2       # with absorbers", "lw 2");
    fputs("\n# ---- axes and the problem's excitation: a dashed line at each\n"
          "# frequency, each band's half-power width (FWHM) shaded\n"
          "tone_color = '#8b6508'\n"
          "band_color = '#f4d03f'\n", f);
    for (int i = 0; i < m->n; i++) {
        const dva_plot_tone *t = &m->t[i];
        fprintf(f, "set arrow %d from %.17g, graph 0 to %.17g, graph 1 nohead "
                "back lc rgb tone_color lw 1.2 dt 3\n", 1 + i, t->freq_hz,
                t->freq_hz);
        if (t->hi_hz > t->lo_hz)
            fprintf(f, "set object %d rect from %.17g, graph 0 to %.17g, "
                    "graph 1 behind fc rgb band_color fs solid 0.35 noborder\n",
                    1 + i, t->lo_hz, t->hi_hz);
    }
    fputs("set style textbox opaque noborder  # the labels over the curves\n"
          "set logscale y\n"
          "set format y '%g'\n"
          "set xlabel 'frequency (Hz)'\n", f);
    put_panel_axes(f);
}

/* The first panel names the frequencies at its top. */
static void put_frf_labels(FILE *f, const panel_plot *pp, int on)
{
    const frf_marks *m = pp->marks;
    if (!on) {
        fputs("    unset label\n", f);
        return;
    }
    for (int i = 0; i < m->n; i++)
        fprintf(f, "    set label %d '%.2f Hz' at %.17g, graph 0.92 left "
                "offset 0.4, 0 front boxed tc rgb tone_color\n", 1 + i,
                m->t[i].freq_hz, m->t[i].freq_hz);
}

/* The legend entries of the marks, ending the plot command. */
static void put_band_key(FILE *f, const panel_plot *pp)
{
    const frf_marks *m = pp->marks;
    if (m->n == 0) {
        fputs("NaN notitle\n", f);
        return;
    }
    fputs("keyentry with lines lc rgb tone_color lw 1.2 dt 3 "
          "title 'excitation frequency'", f);
    if (any_band(m))
        fputs(", \\\n         keyentry with boxes fc rgb band_color fs solid "
              "0.35 noborder title 'band FWHM'", f);
    fputc('\n', f);
}

dva_status dva_plot_frf(const char *csv_path, int n_joints,
                        const char *const *joints, int n_abs,
                        const char *const *absorbers, int n_tones,
                        const dva_plot_tone *tones, const char *title,
                        dva_plot_files *files, dva_ctx *ctx)
{
    static const char *const what[] = {
        "Frequency response (Gebai 2016 Figures 6 and 7): the magnitude of",
        "each joint's angle per unit tremor moment, deg per N m, of the arm",
        "alone against the arm with absorbers; one panel per joint, the last",
        "panel the absorbers' own angles. Dashed: the problem's excitation",
        "frequencies; shaded: the half-power width of its bands.",
        NULL};
    if (n_tones < 0 || (n_tones > 0 && !tones))
        return dva_fail(ctx, DVA_EINPUT, "plot: %s: no excitation tones "
                        "given", csv_path ? csv_path : "");
    frf_marks m = {n_tones, tones};
    panel_plot pp = {n_joints, n_abs, joints, absorbers, title,
                     "Frequency response", what, "frequency_hz", "_arm_deg",
                     "_controlled_deg", "angle (deg per N m)", NULL, 0, 0,
                     put_frf_settings, put_band_key, put_frf_labels, &m,
                     {NULL, NULL, ""}};
    return plot_panels(csv_path, &pp, files, ctx);
}

/* ---- Pareto front ------------------------------------------------------ */

typedef struct {
    const plot_names *nm;
    dva_plot_pareto_spec spec; /* defaults filled in */
    int n_optimal;
} pareto_plot;

/* Where the optimal rows are drawn and the front's table. */
static void put_pareto_data(FILE *f, const pareto_plot *pp)
{
    fputs("\n# ---- what is drawn: optimal rows only, at the achieved value\n"
          "achieved = ", f);
    put_str(f, pp->spec.achieved);
    fputs("  # the column of the swept quantity as achieved\n"
          "optimal(y) = strcol('status') eq 'optimal' ? y : NaN\n"
          "knee(y) = strcol('status') eq 'optimal' && column('knee') == 1 "
          "? y : NaN\n"
          "# the front goes through a table first, as a NaN row would break "
          "its line\n# (appended to an empty block: gnuplot makes none from "
          "no rows)\n"
          "$front << EOD\nEOD\n"
          "set table $front append separator comma\n"
          "plot data using (column(achieved)):'objective' with table if "
          "(strcol('status') eq 'optimal' && column('non_dominated') == 1)\n"
          "unset table\n", f);
}

static void put_pareto_settings(FILE *f, const pareto_plot *pp)
{
    fputs("set style line 1 lc rgb '#1f77b4' lw 2                "
          "# the front\n"
          "set style line 2 lc rgb '#1f77b4' pt 6 ps 1.3 lw 1.5  "
          "# optimal designs\n"
          "set style line 3 lc rgb '#d62728' pt 7 ps 2.6         "
          "# the knee\n"
          "set style line 4 lc rgb '#999999' lw 1 dt 2 pt 2 ps 0.9  "
          "# required levels\n", f);
    put_pareto_data(f, pp);
    fputs("\n# ---- axes\nset xlabel ", f);
    put_str(f, pp->spec.x_label);
    fputs("\nset ylabel ", f);
    put_str(f, pp->spec.y_label);
    fputs("\nset title ", f);
    put_str(f, pp->spec.title);
    fputs("\nset offsets graph 0.03, graph 0.03, graph 0.12, graph 0.05\n"
          "set key outside right top Left reverse\n"
          "set rmargin 34\n", f);
    if (pp->n_optimal == 0)
        fputs("# no optimal level in the data: fixed axes, so gnuplot can "
              "draw them empty\nset xrange [0:1]\nset yrange [0:100]\n"
              "set label 1 'no optimal level' at graph 0.5, graph 0.5 "
              "center\n", f);
}

static dva_status write_pareto_script(FILE *f, void *arg, dva_ctx *ctx)
{
    (void)ctx;
    const pareto_plot *pp = arg;
    static const char *const what[] = {
        "Pareto front of a sweep: the objective optimised at each level of",
        "the swept limit, drawn at the value the optimum achieves (x column",
        "`achieved`). Circles: every optimal design; crosses joined to them:",
        "the level required (a level that does not bind returns the design of",
        "a stricter one: one point); line: the non-dominated points; the large",
        "dot: the knee, the point farthest from the chord between the front's",
        "ends. Levels that are infeasible or failed are not drawn.",
        NULL};
    put_head(f, pp->nm, what);
    put_pareto_settings(f, pp);
    put_loop_begin(f, PLOT_W, 600);
    fputs("    plot $front using 1:2 smooth unique with lines ls 1 "
          "title 'non-dominated front', \\\n"
          "         data using 'level':(optimal(column('objective'))):"
          "(column(achieved) - column('level')):(0) with vectors nohead "
          "ls 4 notitle, \\\n"
          "         data using 'level':(optimal(column('objective'))) "
          "with points ls 4 title 'required level', \\\n"
          "         data using (column(achieved)):(optimal(column('objective'))) "
          "with points ls 2 title 'optimal design', \\\n"
          "         data using (column(achieved)):(knee(column('objective'))) "
          "with points ls 3 title 'knee', \\\n"
          "         data using (column(achieved)):(knee(column('objective'))):"
          "(sprintf('knee (level %g)', column('level'))) "
          "with labels offset 0,1.6 notitle\n", f);
    put_loop_end(f);
    return DVA_OK;
}

/* Rows of csv whose status is "optimal". */
static int count_optimal(const char *csv, int status_col)
{
    FILE *f = fopen(csv, "r");
    if (!f)
        return 0;
    char *line = NULL;
    size_t cap = 0;
    int n = 0, first = 1;
    while (getline(&line, &cap, f) > 0) {
        if (!first && field_equals(line, status_col, "optimal"))
            n++;
        first = 0;
    }
    free(line);
    fclose(f);
    return n;
}

static dva_status check_pareto(const char *csv, pareto_plot *pp,
                               dva_ctx *ctx)
{
    static const char *const cols[] = {"level", "status", "objective",
                                       "non_dominated", "knee"};
    char *header = NULL;
    dva_status st = read_header(csv, &header, ctx);
    for (int i = 0; !st && i < (int)(sizeof cols / sizeof *cols); i++)
        st = need_column(csv, header, cols[i], "", ctx);
    if (!st)
        st = need_column(csv, header, pp->spec.achieved, "", ctx);
    if (!st)
        pp->n_optimal = count_optimal(csv, field_index(header, "status"));
    free(header);
    return st;
}

dva_status dva_plot_pareto(const char *csv_path,
                           const dva_plot_pareto_spec *spec,
                           dva_plot_files *files, dva_ctx *ctx)
{
    dva_plot_files local;
    plot_names nm;
    if (!files)
        files = &local;
    dva_status st = plan_files(csv_path, files, &nm, ctx);
    pareto_plot pp = {&nm, {"level", "level", "objective", "Pareto front"}, 0};
    if (spec && spec->achieved)
        pp.spec.achieved = spec->achieved;
    if (spec && spec->x_label)
        pp.spec.x_label = spec->x_label;
    if (spec && spec->y_label)
        pp.spec.y_label = spec->y_label;
    if (spec && spec->title)
        pp.spec.title = spec->title;
    if (!st)
        st = check_pareto(csv_path, &pp, ctx);
    return st ? st : write_and_render(files, write_pareto_script, &pp, ctx);
}

/* ---- sweeps: curves of one key, heat maps of two ------------------------ */

/* The figures a sweep table holds, by column suffix (cmd_sweep's names):
 * which panel each goes in and how its legend names it. */
typedef struct {
    const char *suffix, *legend; /* legend: printf of the column's prefix */
    int panel;
} sweep_kind;

static const sweep_kind sweep_kinds[] = {
    {"_reduction_pct", "%s", 0},
    {"_angle_peak_deg", "%s", 1},
    {"_fatigue_sf", "%s fatigue", 2},
    {"_yield_sf", "%s yield", 2},
    {"_stress_max_mpa", "%s", 3},
    {"_life_hours", "%s", 4},
};
#define N_SWEEP_KINDS ((int)(sizeof sweep_kinds / sizeof *sweep_kinds))
#define N_SWEEP_PANELS 5
#define LIFE_PANEL 4 /* on a log axis */
#define SWEEP_MAX_CURVES 16

static const char *const sweep_panel_label[N_SWEEP_PANELS] = {
    NULL, /* the caller's reduction label */
    "absorber angle, peak (deg)",
    "safety factor",
    "largest beam stress (MPa)",
    "fatigue life (h)",
};

typedef struct {
    char column[NAME_BUF], legend[NAME_BUF];
    char owner[NAME_BUF]; /* the column's prefix: a joint or an absorber */
    int second;           /* a second figure of its owner's (a yield factor) */
    int colour;           /* its owner's, 0 for the first owner */
    int n, n_inf; /* rows finite, infinite (a life's: drawn at the top) */
} sweep_curve;

typedef struct {
    int n;
    sweep_curve c[SWEEP_MAX_CURVES];
} sweep_panel;

typedef struct {
    const plot_names *nm;
    dva_plot_sweep_spec spec;
    double lo[2], hi[2];        /* the axes' ranges */
    sweep_panel panel[N_SWEEP_PANELS];
    int n_panels;
    double life_top; /* where the life panel draws infinite lives */
} sweep_plot;

/* Per column of csv: rows with a finite value (a positive one when
 * positive is set: a log axis) and the range of the finite ones. */
typedef struct {
    int col, positive, n;
    double lo, hi;
    int n_inf; /* rows at +infinity ("inf") */
} column_scan;

static double field_value(const char *line, int k)
{
    for (int i = 0; i < k && line; i++)
        if ((line = strchr(line, ',')))
            line++;
    if (!line)
        return NAN;
    char *end;
    double v = strtod(line, &end);
    return end == line ? NAN : v;
}

static void scan_columns(const char *csv, column_scan *sc, int n)
{
    for (int i = 0; i < n; i++) {
        sc[i].n = sc[i].n_inf = 0;
        sc[i].lo = INFINITY;
        sc[i].hi = -INFINITY;
    }
    FILE *f = fopen(csv, "r");
    if (!f)
        return; /* read_header already said why */
    char *line = NULL;
    size_t cap = 0;
    for (int first = 1; getline(&line, &cap, f) > 0; first = 0)
        for (int i = 0; !first && i < n; i++) {
            double v = field_value(line, sc[i].col);
            sc[i].n_inf += v == INFINITY;
            if (!isfinite(v) || (sc[i].positive && !(v > 0)))
                continue;
            sc[i].n++;
            sc[i].lo = fmin(sc[i].lo, v);
            sc[i].hi = fmax(sc[i].hi, v);
        }
    free(line);
    fclose(f);
}

/* Column col of csv scanned (positive: only values > 0 count). */
static column_scan column_of(const char *csv, const char *header,
                             const char *col, int positive)
{
    column_scan sc = {field_index(header, col), positive, 0, 0, 0, 0};
    scan_columns(csv, &sc, 1);
    return sc;
}

/* Column name (its owner the first `owner` characters) into panel pn:
 * n finite rows, n_inf infinite ones; the colour its owner's. */
static void add_curve(sweep_panel *pn, const sweep_kind *kd, const char *name,
                      int owner, int n, int n_inf)
{
    sweep_curve *cv = &pn->c[pn->n];
    snprintf(cv->owner, NAME_BUF, "%.*s", owner, name);
    snprintf(cv->column, NAME_BUF, "%s", name);
    snprintf(cv->legend, NAME_BUF, kd->legend, cv->owner);
    cv->n = n;
    cv->n_inf = n_inf;
    cv->second = 0;
    cv->colour = 0;
    for (int i = 0; i < pn->n && !cv->second; i++) {
        cv->second = strcmp(pn->c[i].owner, cv->owner) == 0;
        cv->colour = cv->second ? pn->c[i].colour
                                : cv->colour + !pn->c[i].second;
    }
    pn->n++;
}

/* The header's columns into the panels, those without data left out. */
static void find_curves(const char *csv, const char *header, sweep_plot *sp)
{
    for (const char *c = header; *c;) {
        size_t len = strcspn(c, ",\r\n");
        char name[NAME_BUF];
        snprintf(name, sizeof name, "%.*s", (int)(len < NAME_BUF ? len : 0), c);
        for (int k = 0; k < N_SWEEP_KINDS; k++) {
            const sweep_kind *kd = &sweep_kinds[k];
            size_t sl = strlen(kd->suffix), nl = strlen(name);
            sweep_panel *pn = &sp->panel[kd->panel];
            int life = kd->panel == LIFE_PANEL;
            if (nl <= sl || strcmp(name + nl - sl, kd->suffix) != 0
                || pn->n >= SWEEP_MAX_CURVES)
                continue;
            column_scan sc = column_of(csv, header, name, life);
            if (sc.n + (life ? sc.n_inf : 0) == 0)
                continue;
            /* an infinite life a decade and a half above the finite ones */
            if (life && sc.n > 0)
                sp->life_top = fmax(sp->life_top, 30.0 * sc.hi);
            add_curve(pn, kd, name, (int)(nl - sl), sc.n, life ? sc.n_inf : 0);
        }
        c += len;
        if (*c != ',')
            break;
        c++;
    }
    for (int k = 0; k < N_SWEEP_PANELS; k++)
        sp->n_panels += sp->panel[k].n > 0;
    if (!(sp->life_top > 0)) /* every life infinite */
        sp->life_top = 1.0;
}

static const char *panel_label(const sweep_plot *sp, int k)
{
    return k == 0 ? sp->spec.reduction_label : sweep_panel_label[k];
}

/* A log axis as decades on a linear one: the heat map's cells are
 * uniform in log10 of a log-spaced key. Tics inside [lo, hi], labelled
 * with the key's own value: at 1, 2 and 5 times each decade over at most
 * one decade, 1 and 3 over at most three, else decades only. */
static void put_log_tics(FILE *f, const char *axis, double lo, double hi)
{
    static const int m125[] = {1, 2, 5, 0}, m13[] = {1, 3, 0}, m1[] = {1, 0};
    const int *m = hi <= 10.001 * lo ? m125 : hi < 999 * lo ? m13 : m1;
    fprintf(f, "set %stics (", axis);
    int first = 1;
    for (int d = (int)floor(log10(lo)); d <= (int)ceil(log10(hi)); d++)
        for (int i = 0; m[i]; i++) {
            double v = m[i] * pow(10.0, d);
            if (v < lo * (1 - 1e-9) || v > hi * (1 + 1e-9))
                continue;
            fprintf(f, "%s'%g' %.17g", first ? "" : ", ", v, log10(v));
            first = 0;
        }
    fputs(")\n", f);
}

/* gnuplot's expression for axis i's coordinate. */
static void put_axis_using(FILE *f, const sweep_plot *sp, int i)
{
    fputs(sp->spec.axis_log[i] ? "(log10(column(" : "(column(", f);
    put_str(f, sp->spec.axis[i]);
    fputs(sp->spec.axis_log[i] ? ")))" : "))", f);
}

static void put_sweep_styles(FILE *f)
{
    fputs("set style line 1 lc rgb '#1f77b4' lw 2 pt 7 ps 0.7\n", f);
    for (int i = 0; i < N_PALETTE; i++)
        fprintf(f, "set style line %d lc rgb '%s' lw 2 pt 7 ps 0.7\n", 2 + i,
                palette[i]);
    fputs("set style line 20 lc rgb '#444444' lw 1 dt 2  # factor 1\n", f);
}

/* One curve's plot item: its finite values as a line in line style ls
 * (dash-dotted for its owner's second figure), and its infinite lives as
 * triangles at height top (a log axis cannot hold infinity). */
static void put_curve(FILE *f, const sweep_plot *sp, const sweep_curve *c,
                      int ls, double top, int *first)
{
    if (c->n > 0) {
        fputs(*first ? "data using " : ", \\\n         data using ", f);
        put_str(f, sp->spec.axis[0]);
        fputc(':', f);
        put_str(f, c->column);
        fprintf(f, " with linespoints ls %d%s title ", ls,
                c->second ? " dt 4" : "");
        put_str(f, c->legend);
        *first = 0;
    }
    if (c->n_inf == 0)
        return;
    char t[NAME_BUF + 32];
    snprintf(t, sizeof t, "%s: infinite", c->legend);
    fputs(*first ? "data using " : ", \\\n         data using ", f);
    put_str(f, sp->spec.axis[0]);
    fputs(":(strcol(", f);
    put_str(f, c->column);
    fprintf(f, ") eq 'inf' ? %.17g : NaN) with points ls %d pt 9 ps 1.2 "
            "title ", top, ls);
    put_str(f, t);
    *first = 0;
}

static void put_curves_panel(FILE *f, const sweep_plot *sp, int k)
{
    const sweep_panel *pn = &sp->panel[k];
    fputs("\n    set ylabel ", f);
    put_str(f, panel_label(sp, k));
    fprintf(f, "\n    %s\n    plot ", k == LIFE_PANEL ? "set logscale y"
                                               : "unset logscale y");
    /* a colour per owner (an absorber's fatigue and yield factors alike);
     * each curve's infinite lives a factor 2 above the last's, none hidden */
    double top = sp->life_top;
    for (int i = 0, first = 1; i < pn->n; i++) {
        put_curve(f, sp, &pn->c[i], 1 + pn->c[i].colour % (N_PALETTE + 1), top,
                  &first);
        top *= pn->c[i].n_inf > 0 ? 2.0 : 1.0;
    }
    if (k == 2)
        fputs(", \\\n         1 with lines ls 20 title 'factor 1'", f);
    fputc('\n', f);
}

static void put_heat_panel(FILE *f, const sweep_plot *sp, int k, int i)
{
    const sweep_curve *c = &sp->panel[k].c[i];
    fputs("\n    set title ", f);
    char t[2 * NAME_BUF + 8];
    snprintf(t, sizeof t, "%s: %s", c->legend, panel_label(sp, k));
    put_str(f, t);
    fputs("\n    plot data using ", f);
    put_axis_using(f, sp, 0);
    fputc(':', f);
    put_axis_using(f, sp, 1);
    fputs(":(column(", f);
    put_str(f, c->column);
    fputs(")) with image notitle\n", f);
}

static void put_sweep_axes(FILE *f, const sweep_plot *sp)
{
    fputs("\n# ---- axes\nset xlabel ", f);
    put_str(f, sp->spec.axis_label[0]);
    fputc('\n', f);
    if (sp->spec.n_axes == 1) {
        if (sp->spec.axis_log[0])
            fputs("set logscale x\nset format x '%g'\n", f);
        fputs("set autoscale xfix\n"
              "set offsets 0, 0, graph 0.05, graph 0.05\n"
              "set lmargin 12\nset rmargin 26\n"
              "set key outside right top Left reverse\n", f);
        return;
    }
    fputs("set ylabel ", f);
    put_str(f, sp->spec.axis_label[1]);
    fputc('\n', f);
    for (int i = 0; i < 2; i++) {
        if (sp->spec.axis_log[i])
            put_log_tics(f, i ? "y" : "x", sp->lo[i], sp->hi[i]);
    }
    fputs("set autoscale fix\nunset grid\n"
          "# viridis: light is high, readable in grey\n"
          "set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', "
          "0.75 '#5ec962', 1 '#fde725')\n", f);
}

static dva_status write_sweep_script(FILE *f, void *arg, dva_ctx *ctx)
{
    (void)ctx;
    const sweep_plot *sp = arg;
    static const char *const curves[] = {
        "Sweep of one key: against the swept value, one panel each for the",
        "tremor reduction of every joint, the absorbers' angles, the beams'",
        "fatigue (solid) and yield (dash-dotted) safety factors in the",
        "absorber's colour (dashed: 1), their largest stress",
        "and their fatigue life (an infinite life, at or below the endurance",
        "limit, as triangles above the finite ones).", NULL};
    static const char *const maps[] = {
        "Sweep of two keys: heat maps of every joint's tremor reduction and",
        "every beam's fatigue safety factor over the grid of both.", NULL};
    int two = sp->spec.n_axes == 2, n = 0;
    put_head(f, sp->nm, two ? maps : curves);
    put_sweep_styles(f);
    put_sweep_axes(f, sp);
    for (int k = 0; k < N_SWEEP_PANELS; k++)
        n += two ? (k == 0 || k == 2 ? sp->panel[k].n : 0) : sp->panel[k].n > 0;
    int cols = two && n > 1 ? 2 : 1, rows = (n + cols - 1) / cols;
    put_loop_begin(f, PLOT_W, (two ? 380 : PANEL_H) * rows + 40);
    fprintf(f, "    set multiplot layout %d,%d title ", rows, cols);
    put_str(f, sp->spec.title);
    fputc('\n', f);
    for (int k = 0; k < N_SWEEP_PANELS; k++) {
        if (!two && sp->panel[k].n > 0)
            put_curves_panel(f, sp, k);
        for (int i = 0; two && (k == 0 || k == 2) && i < sp->panel[k].n; i++)
            put_heat_panel(f, sp, k, i); /* the yield factors were dropped */
    }
    fputs("    unset multiplot\n", f);
    put_loop_end(f);
    return DVA_OK;
}

/* The heat maps of panel 2 are the fatigue factors only. */
static void drop_yield_maps(sweep_plot *sp)
{
    sweep_panel *pn = &sp->panel[2];
    int m = 0;
    for (int i = 0; i < pn->n; i++)
        if (strstr(pn->c[i].legend, " fatigue"))
            pn->c[m++] = pn->c[i];
    pn->n = m;
}

static dva_status check_sweep(const char *csv, sweep_plot *sp, dva_ctx *ctx)
{
    int na = sp->spec.n_axes;
    if (na < 1 || na > 2)
        return dva_fail(ctx, DVA_EINPUT, "plot: %s: expected one or two swept "
                        "keys, found %d", csv, na);
    char *header = NULL;
    dva_status st = read_header(csv, &header, ctx);
    column_scan sc[2];
    for (int i = 0; !st && i < na; i++) {
        st = need_column(csv, header, sp->spec.axis[i], "", ctx);
        sc[i] = (column_scan){field_index(header, sp->spec.axis[i]),
                              sp->spec.axis_log[i], 0, 0, 0, 0};
    }
    if (!st) {
        scan_columns(csv, sc, na);
        find_curves(csv, header, sp);
    }
    for (int i = 0; !st && i < na; i++) {
        sp->lo[i] = sc[i].lo;
        sp->hi[i] = sc[i].hi;
        if (sc[i].n == 0)
            st = dva_fail(ctx, DVA_EINPUT, "plot: %s: column \"%s\" has no %s "
                          "value", csv, sp->spec.axis[i],
                          sp->spec.axis_log[i] ? "positive" : "finite");
    }
    if (!st && sp->n_panels == 0)
        st = dva_fail(ctx, DVA_EINPUT, "plot: %s: no figure to draw (no "
                      "column ending in _reduction_pct, _fatigue_sf, ... with "
                      "a value)", csv);
    if (!st && na == 2)
        drop_yield_maps(sp);
    free(header);
    return st;
}

dva_status dva_plot_sweep(const char *csv_path, const dva_plot_sweep_spec *spec,
                          dva_plot_files *files, dva_ctx *ctx)
{
    dva_plot_files local;
    plot_names nm;
    if (!files)
        files = &local;
    if (!spec)
        return dva_fail(ctx, DVA_EINPUT, "plot: no sweep given");
    dva_status st = plan_files(csv_path, files, &nm, ctx);
    sweep_plot *sp = calloc(1, sizeof *sp);
    if (!st && !sp)
        st = dva_fail(ctx, DVA_ENOMEM, "out of memory");
    if (!st) {
        sp->nm = &nm;
        sp->spec = *spec;
        for (int i = 0; i < 2; i++)
            if (!sp->spec.axis_label[i])
                sp->spec.axis_label[i] = sp->spec.axis[i];
        if (!sp->spec.title)
            sp->spec.title = "Sweep";
        if (!sp->spec.reduction_label)
            sp->spec.reduction_label = "tremor reduction (%)";
        st = check_sweep(csv_path, sp, ctx);
    }
    if (!st)
        st = write_and_render(files, write_sweep_script, sp, ctx);
    free(sp);
    return st;
}

/* ---- labels of problem-file keys ---------------------------------------- */

/* The last part of a key, and what it is with its unit (problem-file
 * units: SI, degrees and Hz where the key says so). */
static const char *const key_labels[][2] = {
    {"beta", "damping coefficient beta = c/k (s)"},
    {"damping", "damping (N m s/rad)"},
    {"stiffness", "stiffness (N m/rad)"},
    {"mass", "mass (kg)"},
    {"inertia", "inertia (kg m^2)"},
    {"length", "length (m)"},
    {"width", "width (m)"},
    {"thickness", "thickness (m)"},
    {"mass_position", "block position on the beam (m)"},
    {"arm", "pendulum arm (m)"},
    {"position", "position (m)"},
    {"com", "centre of mass (m)"},
    {"frequency", "frequency (Hz)"},
    {"amplitude", "moment amplitude (N m)"},
    {"bandwidth_hz", "bandwidth, FWHM (Hz)"},
    {"fatigue_sf_min", "fatigue safety factor (smallest of the beams)"},
    {"yield_sf_min", "yield safety factor (smallest of the beams)"},
    {"max_angle_deg", "largest absorber angle (deg)"},
    {"max_added_mass", "added mass (kg)"},
};

/* Parts of a key path that say where, not whose. */
static int structural(const char *part, size_t len)
{
    static const char *const words[] = {"absorbers", "pendulum", "beam",
        "block", "arm", "muscles", "segments", "optimize", "constraints",
        "pareto", NULL};
    for (const char *const *w = words; *w; w++)
        if (strlen(*w) == len && strncmp(part, *w, len) == 0)
            return 1;
    return 0;
}

/* key (one, no '+', len chars): its owner ("absorber1", "elbow",
 * "excitation 0", "" for none) and its last part. */
static void key_parts(const char *key, size_t len, char *owner, size_t n,
                      const char **last, size_t *last_len)
{
    const char *end = key + len, *p = end;
    while (p > key && p[-1] != '.')
        p--;
    *last = p;
    *last_len = (size_t)(end - p);
    owner[0] = '\0';
    while (p > key) {
        const char *e = p - 1, *b = e; /* the part before the dot at e */
        while (b > key && b[-1] != '.')
            b--;
        size_t pl = (size_t)(e - b);
        if (pl && !structural(b, pl)) {
            int index = strspn(b, "0123456789") == pl;
            if (index && b > key) { /* "excitation.0" */
                const char *bb = b - 1;
                while (bb > key && bb[-1] != '.')
                    bb--;
                snprintf(owner, n, "%.*s %.*s", (int)(b - 1 - bb), bb, (int)pl, b);
            } else
                snprintf(owner, n, "%.*s", (int)pl, b);
            return;
        }
        p = b;
    }
}

static const char *known_label(const char *last, size_t len)
{
    for (size_t i = 0; i < sizeof key_labels / sizeof *key_labels; i++)
        if (strlen(key_labels[i][0]) == len && strncmp(last, key_labels[i][0], len) == 0)
            return key_labels[i][1];
    return NULL;
}

void dva_plot_key_label(const char *keys, char *buf, size_t n)
{
    if (!buf || n == 0)
        return;
    buf[0] = '\0';
    if (!keys)
        return;
    /* owners of keys that share their last part, then its label */
    char owners[NAME_BUF] = "";
    const char *first_last = NULL, *what = NULL;
    size_t first_len = 0;
    int same = 1;
    for (const char *k = keys; *k;) {
        size_t len = strcspn(k, "+"), ll;
        char owner[NAME_BUF];
        const char *last;
        key_parts(k, len, owner, sizeof owner, &last, &ll);
        if (!first_last) {
            first_last = last;
            first_len = ll;
        } else if (ll != first_len || strncmp(last, first_last, ll) != 0)
            same = 0;
        if (owner[0])
            snprintf(owners + strlen(owners), sizeof owners - strlen(owners),
                     "%s%s", owners[0] ? ", " : "", owner);
        k += len + (k[len] == '+');
    }
    if (!same || !first_last) { /* different quantities: the keys as given */
        snprintf(buf, n, "%s", keys);
        return;
    }
    what = known_label(first_last, first_len);
    if (what)
        snprintf(buf, n, "%s%s%s", owners, owners[0] ? " " : "", what);
    else
        snprintf(buf, n, "%s%s%.*s", owners, owners[0] ? " " : "",
                 (int)first_len, first_last);
}

/* ---- tremor spectrum ---------------------------------------------------- */

typedef struct {
    const plot_names *nm;
    const dva_peaks *pk;
    const dva_fit *fit;
    const char *title;
} spectrum_plot;

static void put_spectrum_settings(FILE *f, const spectrum_plot *sp)
{
    fprintf(f,
        "set style line 1 lc rgb '#1f77b4' lw 1.6       # the PSD\n"
        "set style line 2 lc rgb '#d62728' pt 7 ps 1.4  # significant peaks\n"
        "set style line 3 lc rgb '#d62728' pt 6 ps 1.4  # other peaks\n"
        "set style line 4 lc rgb '#2ca02c' lw 2 dt 2    # the fit\n\n"
        "# ---- axes and the analysed band\n"
        "band_lo = %.17g  # Hz\n"
        "band_hi = %.17g\n"
        "band_color = '#f4d03f'\n"
        "set object 1 rect from band_lo, graph 0 to band_hi, graph 1 behind "
        "fc rgb band_color fs solid 0.35 noborder\n"
        "set format y '%%g'\n"
        "stats data using 'psd' nooutput\n"
        "# log scale unless the PSD is zero throughout (a constant signal)\n"
        "if (STATS_max > 0) { set logscale y } else { set yrange [0:1] }\n"
        "set xrange [0:%.17g]\n"
        "set xlabel 'frequency (Hz)'\n"
        "set ylabel 'PSD ((recording unit)^2/Hz, axes summed)'\n"
        "set key outside right top Left reverse\n"
        "set rmargin 30\n\n"
        "# ---- the peaks: frequency, PSD, significant (1/0), label (the\n"
        "# significant ones only)\n"
        "$peaks << EOD\n", sp->pk->lo_hz, sp->pk->hi_hz, 2 * sp->pk->hi_hz);
    for (int i = 0; i < sp->pk->n_peaks; i++) {
        const dva_peak *p = &sp->pk->peak[i];
        char label[64] = "";
        if (p->significant)
            snprintf(label, sizeof label, "%.2f Hz%s", p->frequency_hz,
                     i == sp->pk->tremor ? " (tremor)" : "");
        fprintf(f, "%.17g,%.17g,%d,\"%s\"\n", p->frequency_hz, p->psd,
                p->significant, label);
    }
    fputs("EOD\n", f);
    if (sp->fit) {
        const dva_fit *ft = sp->fit;
        fprintf(f, "\n# ---- the fitted %s: floor + height shape((f - centre) "
                "/ fwhm)\nfit_centre = %.17g\nfit_fwhm = %.17g\n"
                "fit_height = %.17g\nfit_floor = %.17g\n",
                dva_shape_name(ft->shape), ft->centre_hz, ft->fwhm_hz,
                ft->height, ft->floor);
        fputs(ft->shape == DVA_SHAPE_LORENTZIAN
              ? "shape(u) = 1.0 / (1.0 + 4.0 * u**2)\n"
              : "shape(u) = exp(-4.0 * log(2.0) * u**2)\n", f);
        fprintf(f, "fit_psd(x) = (x >= %.17g && x <= %.17g) ? fit_floor + "
                "fit_height * shape((x - fit_centre) / fit_fwhm) : NaN\n"
                "set samples 1000\n", ft->lo_hz, ft->hi_hz);
    }
    fputs("\nset title ", f);
    put_str(f, sp->title ? sp->title : "Tremor spectrum");
    fprintf(f, "\nset label 2 'verdict: %s' at graph 0.98, graph 0.95 right "
            "front\n", dva_tremor_verdict_name(sp->pk->verdict));
}

static dva_status write_spectrum_script(FILE *f, void *arg, dva_ctx *ctx)
{
    (void)ctx;
    const spectrum_plot *sp = arg;
    static const char *const what[] = {
        "Tremor spectrum (dva spectrum): the one-sided Welch PSD of the",
        "recording's axes, summed. Shaded: the analysed band. Dots: the",
        "peaks that stand out of noise (significant), circles: the others.",
        NULL};
    put_head(f, sp->nm, what);
    put_spectrum_settings(f, sp);
    put_loop_begin(f, PLOT_W, 600);
    fputs("    plot data using 'frequency_hz':'psd' with lines ls 1 "
          "title 'PSD', \\\n", f);
    if (sp->pk->n_peaks > 0) /* gnuplot refuses an empty block */
        fputs("         $peaks using 1:($3 == 1 ? $2 : NaN) with points ls 2 "
              "title 'significant peak', \\\n"
              "         $peaks using 1:($3 == 1 ? NaN : $2) with points ls 3 "
              "title 'other peak', \\\n"
              "         $peaks using 1:2:4 with labels offset 0,1.2 notitle, "
              "\\\n", f);
    if (sp->fit) {
        fputs("         fit_psd(x) with lines ls 4 title 'fit', \\\n", f);
    }
    fputs("         keyentry with boxes fc rgb band_color fs solid 0.35 "
          "noborder title sprintf('band %g-%g Hz', band_lo, band_hi)\n", f);
    put_loop_end(f);
    return DVA_OK;
}

dva_status dva_plot_spectrum(const char *csv_path, const dva_peaks *pk,
                             const dva_fit *fit, const char *title,
                             dva_plot_files *files, dva_ctx *ctx)
{
    dva_plot_files local;
    plot_names nm;
    if (!files)
        files = &local;
    dva_status st = plan_files(csv_path, files, &nm, ctx);
    spectrum_plot sp = {&nm, pk, fit, title};
    char *header = NULL;
    if (!st)
        st = read_header(csv_path, &header, ctx);
    if (!st)
        st = need_column(csv_path, header, "frequency_hz", "", ctx);
    if (!st)
        st = need_column(csv_path, header, "psd", "", ctx);
    free(header);
    return st ? st : write_and_render(files, write_spectrum_script, &sp, ctx);
}

/* ---- time histories ---------------------------------------------------- */

static void put_sim_settings(FILE *f, const panel_plot *pp)
{
    put_panel_styles(f, pp, "lw 1.2  # arm alone",
                     "lw 1.5  # with absorbers", "lw 1.2");
    fprintf(f,
        "\n# ---- axes and the summary window\n"
        "win_lo = %.17g  # s, the window the summary covers\n"
        "win_hi = %.17g\n"
        "win_color = '#f4d03f'\n"
        "set object 1 rect from win_lo, graph 0 to win_hi, graph 1 behind "
        "fc rgb win_color fs solid 0.25 noborder\n"
        "set xlabel 'time (s)'\n", pp->lo, pp->hi);
    put_panel_axes(f);
}

static void put_window_key(FILE *f, const panel_plot *pp)
{
    (void)pp;
    fputs("keyentry with boxes fc rgb win_color fs solid 0.25 noborder "
          "title 'summary window'\n", f);
}

dva_status dva_plot_simulate(const char *csv_path, int n_joints,
                             const char *const *joints, int n_abs,
                             const char *const *absorbers, double t0,
                             double t1, const char *title,
                             dva_plot_files *files, dva_ctx *ctx)
{
    static const char *const what[] = {
        "Time histories from rest (Gebai 2016 Figures 8 and 10): every joint's",
        "angle, deg, of the arm alone against the arm with absorbers, one panel",
        "per joint, the last panel the absorbers' own angles. Shaded: the",
        "window the summary covers.",
        NULL};
    panel_plot pp = {n_joints, n_abs, joints, absorbers, title,
                     "Time histories from rest", what, "time_s",
                     "_uncontrolled_deg", "_controlled_deg", "angle (deg)", NULL,
                     t0, t1, put_sim_settings, put_window_key, NULL, NULL,
                     {NULL, NULL, ""}};
    return plot_panels(csv_path, &pp, files, ctx);
}

/* ---- the note for the user --------------------------------------------- */

/* path for a POSIX shell: as is when plain, else single-quoted. */
static void shell_word(const char *path, char *out, size_t n)
{
    if (strspn(path, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                     "0123456789._/-+,=:@%") == strlen(path)) {
        snprintf(out, n, "%s", path);
        return;
    }
    size_t len = 0;
    out[len++] = '\'';
    for (; *path && len + 5 < n; path++) {
        if (*path == '\'') {
            memcpy(out + len, "'\\''", 4);
            len += 4;
        } else
            out[len++] = *path;
    }
    out[len++] = '\'';
    out[len] = '\0';
}

void dva_plot_note(const dva_plot_files *files, char *buf, size_t n)
{
    if (!buf || n == 0)
        return;
    if (files->rendered) {
        snprintf(buf, n, "plots: %s, %s (script %s)", files->svg, files->png,
                 files->script);
        return;
    }
    char word[DVA_PLOT_PATH_MAX];
    shell_word(files->script, word, sizeof word);
    snprintf(buf, n, "plots: gnuplot not found; render with: gnuplot %s",
             word);
}
