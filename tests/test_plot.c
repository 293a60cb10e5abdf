/* Unit tests for dva/plot.h: the scripts written, and the SVG and PNG
 * gnuplot renders from them. gnuplot is a required test dependency
 * (scripts/setup installs gnuplot-nox): without it on PATH every rendering
 * test fails instead of passing untested; only test_without_gnuplot, which
 * empties PATH itself, checks what dva does when it is missing. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dva/plot.h"

#include "testutil.h"

/* A fresh temporary directory per test (state). */
static int make_dir(void **state)
{
    char *dir = strdup("/tmp/dva-test-plot-XXXXXX");
    if (!dir || !mkdtemp(dir)) {
        free(dir);
        return -1;
    }
    *state = dir;
    return 0;
}

/* Remove the directory and the files the tests wrote in it. */
static int remove_dir(void **state)
{
    tu_remove_tree(*state);
    free(*state);
    return 0;
}

static void join(char *out, const char *dir, const char *name)
{
    snprintf(out, 4096, "%s/%s", dir, name);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* gnuplot must be there: a missing one fails the test (not a skip). */
static void require_gnuplot(void)
{
    if (!dva_plot_have_gnuplot())
        fail_msg("gnuplot is not on PATH (PATH=%s): it is a required test "
                 "dependency (scripts/setup installs gnuplot-nox)",
                 getenv("PATH") ? getenv("PATH") : "(unset)");
}

/* gnuplot drew the plot: both images there, an SVG and a PNG. */
static void assert_rendered(const dva_plot_files *f)
{
    require_gnuplot();
    assert_int_equal(f->rendered, 1);
    long n = 0;
    char *svg = tu_read_file(f->svg, &n);
    assert_true(n > 0);
    assert_true(strncmp(svg, "<?xml", 5) == 0 || strstr(svg, "<svg"));
    free(svg);
    char *png = tu_read_file(f->png, &n);
    assert_true(n > 8);
    assert_memory_equal(png, "\x89PNG", 4);
    free(png);
}

/* A small response: a resonance at 5 Hz, halved by the absorber. */
static void write_frf_csv(const char *path)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("frequency_hz,shoulder_arm_deg,shoulder_controlled_deg,"
          "elbow_arm_deg,elbow_controlled_deg,a1_deg\n", f);
    for (int k = 0; k <= 56; k++) {
        double hz = 1.0 + 0.25 * k, r = 1.0 / (0.05 + (hz - 5) * (hz - 5));
        fprintf(f, "%g,%g,%g,%g,%g,%g\n", hz, r, r / 2, 2 * r, r, 3 * r);
    }
    assert_int_equal(fclose(f), 0);
}

static const char *const joints[] = {"shoulder", "elbow"};
static const char *const absorbers[] = {"a1"};

static void test_frf(void **state)
{
    char csv[4096];
    join(csv, *state, "frf.csv");
    write_frf_csv(csv);
    dva_plot_files f;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_status st = dva_plot_frf(csv, 2, joints, 1, absorbers, "test's frf",
                                 &f, &ctx);
    if (st)
        fail_msg("%s", ctx.msg);
    char want[4096];
    join(want, *state, "frf.gp");
    assert_string_equal(f.script, want);
    char *gp = tu_read_file(f.script, NULL);
    tu_assert_contains(gp, "data = 'frf.csv'");
    tu_assert_contains(gp, "'frequency_hz':'shoulder_arm_deg'");
    tu_assert_contains(gp, "'frequency_hz':'elbow_controlled_deg'");
    tu_assert_contains(gp, "'frequency_hz':'a1_deg'");
    tu_assert_contains(gp, "band_lo = 3");
    tu_assert_contains(gp, "band_hi = 7");
    tu_assert_contains(gp, "rect from band_lo, graph 0 to band_hi, graph 1");
    tu_assert_contains(gp, "tremor band 3-7 Hz");
    tu_assert_contains(gp, "title 'arm alone'");
    tu_assert_contains(gp, "title 'with absorbers'");
    tu_assert_contains(gp, "set logscale y");
    tu_assert_contains(gp, "multiplot layout 3,1 title 'test''s frf'");
    /* final names unless dva passes a suffix (`gnuplot frf.gp` by hand) */
    tu_assert_contains(gp, "if (!exists('suffix')) suffix = ''");
    tu_assert_contains(gp, "set output out.'.'.fmt.suffix");
    free(gp);
    assert_rendered(&f);
    tu_assert_no_temporaries(*state);
}

static void test_frf_missing_column(void **state)
{
    char csv[4096];
    join(csv, *state, "frf.csv");
    write_frf_csv(csv);
    static const char *const wrong[] = {"wrist"};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_plot_frf(csv, 1, wrong, 0, NULL, NULL, NULL, &ctx),
                     DVA_EINPUT);
    assert_non_null(strstr(ctx.msg, "wrist_arm_deg"));
    assert_int_equal(dva_plot_frf(csv, 0, joints, 0, NULL, NULL, NULL, &ctx),
                     DVA_EINPUT);
    join(csv, *state, "none.csv");
    assert_int_equal(dva_plot_frf(csv, 2, joints, 0, NULL, NULL, NULL, &ctx),
                     DVA_EIO);
}

static const char pareto_csv[] =
    "level,status,objective,fatigue_sf,non_dominated,knee\n"
    "1.0,optimal,80,1.0,1,0\n"
    "1.5,optimal,70,1.5,0,0\n"
    "2.0,optimal,75,2.0,1,0\n"
    "2.5,infeasible,nan,nan,0,0\n"
    "3.0,optimal,60,3.0,1,1\n"
    "3.5,failed,nan,nan,0,0\n"
    "4.0,optimal,30,4.0,1,0\n";

static void test_pareto(void **state)
{
    char csv[4096];
    join(csv, *state, "pareto.csv");
    write_text(csv, pareto_csv);
    dva_plot_files f;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_plot_pareto(csv, "fatigue safety factor, minimum",
                        "tremor reduction (%)", &f, &ctx))
        fail_msg("%s", ctx.msg);
    char *gp = tu_read_file(f.script, NULL);
    tu_assert_contains(gp, "strcol('status') eq 'optimal'");
    tu_assert_contains(gp, "column('non_dominated') == 1");
    tu_assert_contains(gp, "column('knee') == 1");
    tu_assert_contains(gp, "'level':'objective'");
    tu_assert_contains(gp, "with labels");
    tu_assert_contains(gp, "set xlabel 'fatigue safety factor, minimum'");
    assert_null(strstr(gp, "no optimal level"));
    free(gp);
    assert_rendered(&f);
    tu_assert_no_temporaries(*state);
}

/* No optimal row: still a plot (empty axes), not a gnuplot error. */
static void test_pareto_no_optimal(void **state)
{
    char csv[4096];
    join(csv, *state, "none.csv");
    write_text(csv, "level,status,objective,non_dominated,knee\n"
                    "1,infeasible,nan,0,0\n2,failed,nan,0,0\n");
    dva_plot_files f;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_plot_pareto(csv, NULL, NULL, &f, &ctx))
        fail_msg("%s", ctx.msg);
    char *gp = tu_read_file(f.script, NULL);
    tu_assert_contains(gp, "no optimal level");
    free(gp);
    assert_rendered(&f);
    tu_assert_no_temporaries(*state);
}

static void test_pareto_missing_column(void **state)
{
    char csv[4096];
    join(csv, *state, "pareto.csv");
    write_text(csv, "level,status,objective\n1,optimal,50\n");
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_plot_pareto(csv, NULL, NULL, NULL, &ctx),
                     DVA_EINPUT);
    assert_non_null(strstr(ctx.msg, "non_dominated"));
}

/* Some <text> element of the SVG at path reads want, once its markup
 * (<tspan> and the like, gnuplot versions differ) and surrounding white
 * space are stripped. */
static int svg_has_text(const char *path, const char *want)
{
    char *svg = tu_read_file(path, NULL);
    int found = 0;
    for (char *p = svg; !found && (p = strstr(p, "<text"));) {
        char *body = strchr(p, '>'), *end = body ? strstr(body, "</text>") : NULL;
        if (!end)
            break;
        char buf[256];
        size_t n = 0;
        int in_tag = 0;
        for (char *c = body + 1; c < end && n + 1 < sizeof buf; c++) {
            if (*c == '<')
                in_tag = 1;
            else if (*c == '>')
                in_tag = 0;
            else if (!in_tag)
                buf[n++] = *c;
        }
        buf[n] = '\0';
        char *s = buf;
        while (*s == ' ' || *s == '\t' || *s == '\n')
            s++;
        while (n > 0 && (buf[n - 1] == ' ' || buf[n - 1] == '\t'
                         || buf[n - 1] == '\n'))
            buf[--n] = '\0';
        found = strcmp(s, want) == 0;
        p = end;
    }
    free(svg);
    return found;
}

static void write_sweep_csv(const char *path, double x0, double ratio)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("mass_kg,reduction_pct,angle_deg\n", f);
    for (int k = 0; k < 7; k++) {
        double x = x0;
        for (int i = 0; i < k; i++)
            x *= ratio;
        fprintf(f, "%g,%g,%g\n", x, 10.0 * k, 5.0 + k);
    }
    assert_int_equal(fclose(f), 0);
}

static void test_sweep(void **state)
{
    char csv[4096];
    join(csv, *state, "sweep.csv");
    write_sweep_csv(csv, 0.001, 10.0); /* six decades */
    static const char *const ys[] = {"reduction_pct", "angle_deg"};
    dva_plot_files f;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_plot_sweep(csv, "mass_kg", 2, ys, "mass sweep", &f, &ctx))
        fail_msg("%s", ctx.msg);
    char *gp = tu_read_file(f.script, NULL);
    tu_assert_contains(gp, "data using 'mass_kg':'reduction_pct'");
    tu_assert_contains(gp, "data using 'mass_kg':'angle_deg'");
    tu_assert_contains(gp, "STATS_max > 100 * STATS_min");
    tu_assert_contains(gp, "set logscale x");
    free(gp);
    assert_rendered(&f);
    tu_assert_no_temporaries(*state);
    /* the log x decision is gnuplot's: its svg has a 0.01 tick (a linear
     * axis over 0.001..1000 would tick at 0, 200, ...) */
    assert_true(svg_has_text(f.svg, "0.01"));
    static const char *const missing[] = {"nope"};
    assert_int_equal(dva_plot_sweep(csv, "mass_kg", 1, missing, NULL, NULL,
                                    &ctx), DVA_EINPUT);
    assert_int_equal(dva_plot_sweep(csv, "mass_kg", 0, ys, NULL, NULL, &ctx),
                     DVA_EINPUT);

    /* under two decades (0.01..0.64, max < 100 min) the x axis stays
     * linear: ticks 0, 0.1, ..., and no 0.01, which a log axis over the
     * same data would show */
    join(csv, *state, "sweep2.csv");
    write_sweep_csv(csv, 0.01, 2.0);
    if (dva_plot_sweep(csv, "mass_kg", 2, ys, "mass sweep", &f, &ctx))
        fail_msg("%s", ctx.msg);
    assert_rendered(&f);
    assert_false(svg_has_text(f.svg, "0.01"));
    assert_true(svg_has_text(f.svg, "0.1"));
}

/* gnuplot exits non-zero on a missing data file: render reports it, and
 * the images of the last good run stay as they were, no temporary left. */
static void test_render_missing_data(void **state)
{
    require_gnuplot();
    char csv[4096];
    join(csv, *state, "frf.csv");
    write_frf_csv(csv);
    dva_plot_files f;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_plot_frf(csv, 2, joints, 0, NULL, NULL, &f, &ctx),
                     DVA_OK);
    long n_svg, n_png, n;
    char *svg = tu_read_file(f.svg, &n_svg), *png = tu_read_file(f.png, &n_png);
    assert_int_equal(remove(csv), 0);
    int rendered = 1;
    assert_int_equal(dva_plot_render(f.script, &rendered, &ctx), DVA_EIO);
    assert_int_equal(rendered, 0);
    assert_non_null(strstr(ctx.msg, "frf.csv"));
    tu_assert_no_temporaries(*state);
    char *svg2 = tu_read_file(f.svg, &n), *png2 = tu_read_file(f.png, NULL);
    assert_int_equal(n, n_svg);
    assert_string_equal(svg2, svg);
    assert_memory_equal(png2, png, (size_t)n_png);
    free(svg);
    free(png);
    free(svg2);
    free(png2);
}

static void test_render_bad_script(void **state)
{
    require_gnuplot();
    char gp[4096];
    join(gp, *state, "bad.gp");
    write_text(gp, "set terminal svg\nset output 'bad.svg'\nplot 1 +\n");
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_plot_render(gp, NULL, &ctx), DVA_EIO);
    assert_non_null(strstr(ctx.msg, "bad.gp"));
    tu_assert_no_temporaries(*state);
}

/* Without gnuplot on PATH: the script, no images, no error, the note. */
static void test_without_gnuplot(void **state)
{
    const char *old = getenv("PATH");
    char *saved = old ? strdup(old) : NULL;
    assert_int_equal(setenv("PATH", *state, 1), 0); /* no gnuplot there */
    assert_int_equal(dva_plot_have_gnuplot(), 0);
    char csv[4096];
    join(csv, *state, "frf.csv");
    write_frf_csv(csv);
    dva_plot_files f;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_status st = dva_plot_frf(csv, 2, joints, 1, absorbers, NULL, &f,
                                 &ctx);
    int rendered = 1;
    dva_status st2 = dva_plot_render(f.script, &rendered, &ctx);
    if (saved)
        setenv("PATH", saved, 1);
    else
        unsetenv("PATH");
    free(saved);
    assert_int_equal(st, DVA_OK);
    assert_int_equal(st2, DVA_OK);
    assert_int_equal(f.rendered, 0);
    assert_int_equal(rendered, 0);
    struct stat sb;
    assert_int_equal(stat(f.script, &sb), 0);
    assert_int_not_equal(stat(f.svg, &sb), 0);
    char note[16384], want[8192];
    dva_plot_note(&f, note, sizeof note);
    snprintf(want, sizeof want,
             "plots: gnuplot not found; render with: gnuplot %s", f.script);
    assert_string_equal(note, want);
}

static void test_paths(void **state)
{
    char csv[4096];
    join(csv, *state, "sweep.data");
    write_text(csv, "x,y\n1,2\n2,3\n");
    static const char *const ys[] = {"y"};
    dva_plot_files f;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_plot_sweep(csv, "x", 1, ys, NULL, &f, &ctx), DVA_OK);
    char want[4096];
    join(want, *state, "sweep.data.gp");
    assert_string_equal(f.script, want);
    char *gp = tu_read_file(f.script, NULL);
    tu_assert_contains(gp, "out = 'sweep.data'");
    free(gp);
    join(want, *state, "sweep.data.svg");
    assert_string_equal(f.svg, want);
    remove(csv);
    remove(f.script);
    remove(f.svg);
    remove(f.png);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_frf, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_frf_missing_column, make_dir,
                                        remove_dir),
        cmocka_unit_test_setup_teardown(test_pareto, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_pareto_no_optimal, make_dir,
                                        remove_dir),
        cmocka_unit_test_setup_teardown(test_pareto_missing_column, make_dir,
                                        remove_dir),
        cmocka_unit_test_setup_teardown(test_sweep, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_render_missing_data, make_dir,
                                        remove_dir),
        cmocka_unit_test_setup_teardown(test_render_bad_script, make_dir,
                                        remove_dir),
        cmocka_unit_test_setup_teardown(test_without_gnuplot, make_dir,
                                        remove_dir),
        cmocka_unit_test_setup_teardown(test_paths, make_dir, remove_dir),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
