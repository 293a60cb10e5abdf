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

#include <math.h>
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

static int svg_has_text(const char *path, const char *want);

/* Every string after svg (NULL-terminated) is the text of some <text>
 * element of it (svg_has_text). */
static void assert_svg_texts(const char *svg, ...)
{
    va_list ap;
    va_start(ap, svg);
    for (const char *want; (want = va_arg(ap, const char *));)
        if (!svg_has_text(svg, want))
            fail_msg("%s: no text \"%s\"", svg, want);
    va_end(ap);
}

/* A tone at 3.5 Hz and a band over 4.75-5.25 Hz around 5 Hz. */
static const dva_plot_tone tones[] = {{3.5, 3.5, 3.5}, {5.0, 4.75, 5.25}};

static void test_frf(void **state)
{
    char csv[4096];
    join(csv, *state, "frf.csv");
    write_frf_csv(csv);
    dva_plot_files f;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_status st = dva_plot_frf(csv, 2, joints, 1, absorbers, 2, tones,
                                 "test's frf", &f, &ctx);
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
    /* a line at each frequency, a band only where there is one */
    tu_assert_contains(gp, "set arrow 1 from 3.5, graph 0 to 3.5, graph 1");
    tu_assert_contains(gp, "set arrow 2 from 5, graph 0 to 5, graph 1");
    tu_assert_contains(gp, "set object 2 rect from 4.75, graph 0 to 5.25, graph 1");
    assert_null(strstr(gp, "set object 1 rect"));
    assert_null(strstr(gp, "3-7"));
    tu_assert_contains(gp, "title 'arm alone'");
    tu_assert_contains(gp, "title 'with absorbers'");
    tu_assert_contains(gp, "title 'band FWHM'");
    tu_assert_contains(gp, "set logscale y");
    tu_assert_contains(gp, "multiplot layout 3,1 title 'test''s frf'");
    /* final names unless dva passes a suffix (`gnuplot frf.gp` by hand) */
    tu_assert_contains(gp, "if (!exists('suffix')) suffix = ''");
    tu_assert_contains(gp, "set output out.'.'.fmt.suffix");
    free(gp);
    assert_rendered(&f);
    tu_assert_no_temporaries(*state);
    assert_svg_texts(f.svg, "3.50 Hz", "5.00 Hz", "excitation frequency",
                     "frequency (Hz)", "angle (deg per N m)", NULL);
    assert_false(svg_has_text(f.svg, "shoulder_arm_deg"));
    /* no tones: no marks, still a plot */
    if (dva_plot_frf(csv, 2, joints, 1, absorbers, 0, NULL, NULL, &f, &ctx))
        fail_msg("%s", ctx.msg);
    gp = tu_read_file(f.script, NULL);
    assert_null(strstr(gp, "set arrow"));
    free(gp);
    assert_rendered(&f);
    assert_int_equal(dva_plot_frf(csv, 2, joints, 1, absorbers, 1, NULL, NULL,
                                  NULL, &ctx), DVA_EINPUT);
}

/* The marks of an excitation: a tone its frequency; Gaussian and
 * Lorentzian bands +- half their FWHM; a measured triangle over 6-8 Hz
 * peaking at 7 is at least half its peak over 6.5-7.5 Hz. */
static void test_excitation_tones(void **state)
{
    (void)state;
    static dva_excitation exc; /* large: not on the stack */
    memset(&exc, 0, sizeof exc);
    double w = 2 * M_PI;
    exc.n_freq = 4;
    exc.omega[0] = 3.5 * w;
    exc.omega[1] = 5.0 * w;
    exc.shape[1] = DVA_SHAPE_GAUSSIAN;
    exc.bandwidth[1] = 0.5 * w;
    exc.omega[2] = 6.0 * w;
    exc.shape[2] = DVA_SHAPE_LORENTZIAN;
    exc.bandwidth[2] = 1.0 * w;
    exc.omega[3] = 7.0 * w;
    exc.shape[3] = DVA_SHAPE_TABLE;
    exc.table[3] = 0;
    exc.n_tables = 1;
    exc.tables[0].n = 3;
    exc.tables[0].w[0] = 6 * w;
    exc.tables[0].w[1] = 7 * w;
    exc.tables[0].w[2] = 8 * w;
    exc.tables[0].g[1] = 1.0 / w; /* unit area */
    dva_plot_tone t[8];
    assert_int_equal(dva_plot_excitation_tones(&exc, t, 8), 4);
    static const double want[4][3] = {{3.5, 3.5, 3.5}, {5.0, 4.75, 5.25},
                                      {6.0, 5.5, 6.5}, {7.0, 6.5, 7.5}};
    for (int i = 0; i < 4; i++) {
        tu_assert_rel(t[i].freq_hz, want[i][0], 1e-14, "freq");
        tu_assert_rel(t[i].lo_hz, want[i][1], 1e-14, "lo");
        tu_assert_rel(t[i].hi_hz, want[i][2], 1e-14, "hi");
    }
    assert_int_equal(dva_plot_excitation_tones(&exc, t, 2), 2); /* max */
}

static void test_frf_missing_column(void **state)
{
    char csv[4096];
    join(csv, *state, "frf.csv");
    write_frf_csv(csv);
    static const char *const wrong[] = {"wrist"};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_plot_frf(csv, 1, wrong, 0, NULL, 0, NULL, NULL, NULL, &ctx),
                     DVA_EINPUT);
    assert_non_null(strstr(ctx.msg, "wrist_arm_deg"));
    assert_int_equal(dva_plot_frf(csv, 0, joints, 0, NULL, 0, NULL, NULL, NULL, &ctx),
                     DVA_EINPUT);
    join(csv, *state, "none.csv");
    assert_int_equal(dva_plot_frf(csv, 2, joints, 0, NULL, 0, NULL, NULL, NULL, &ctx),
                     DVA_EIO);
}

/* Level 1.0 does not bind: it returns level 2's design (fatigue factor
 * 2.0 achieved), so it is drawn at 2.0, its cross at 1.0. */
static const char pareto_csv[] =
    "level,status,objective,fatigue_sf,non_dominated,knee\n"
    "1.0,optimal,75,2.0,0,0\n"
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
    dva_plot_pareto_spec spec = {"fatigue_sf", "fatigue safety factor",
                                 "wrist reduction (%)", "test's front"};
    if (dva_plot_pareto(csv, &spec, &f, &ctx))
        fail_msg("%s", ctx.msg);
    char *gp = tu_read_file(f.script, NULL);
    tu_assert_contains(gp, "achieved = 'fatigue_sf'");
    tu_assert_contains(gp, "strcol('status') eq 'optimal'");
    tu_assert_contains(gp, "column('non_dominated') == 1");
    tu_assert_contains(gp, "column('knee') == 1");
    /* points at the achieved value, crosses at the level joined to them */
    tu_assert_contains(gp, "data using (column(achieved)):(optimal(");
    tu_assert_contains(gp, "(column(achieved) - column('level')):(0) with vectors");
    tu_assert_contains(gp, "set xlabel 'fatigue safety factor'");
    tu_assert_contains(gp, "set title 'test''s front'");
    assert_null(strstr(gp, "no optimal level"));
    free(gp);
    assert_rendered(&f);
    tu_assert_no_temporaries(*state);
    /* what a reader sees: labels and legend in words, the knee's level */
    assert_svg_texts(f.svg, "wrist reduction (%)", "knee (level 3)",
                     "required level", NULL);
    assert_false(svg_has_text(f.svg, "non_dominated"));
    assert_false(svg_has_text(f.svg, "objective"));
    /* the achieved column must be there */
    spec.achieved = "yield_sf";
    assert_int_equal(dva_plot_pareto(csv, &spec, NULL, &ctx), DVA_EINPUT);
    assert_non_null(strstr(ctx.msg, "yield_sf"));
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
    if (dva_plot_pareto(csv, NULL, &f, &ctx))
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
    assert_int_equal(dva_plot_pareto(csv, NULL, NULL, &ctx), DVA_EINPUT);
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

/* A `dva sweep` table of one key over 7 values x0 * ratio^k: a joint's
 * reduction, an absorber's angle, factors, stress and life (infinite,
 * "inf", above k = 3; the second beam's always), and a column
 * the plot does not draw. */
static void write_sweep_csv(const char *path, double x0, double ratio)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("absorbers.a1.beta,wrist_reduction_pct,wrist_controlled_rms_deg,"
          "a1_angle_peak_deg,a1_stress_max_mpa,a1_fatigue_sf,a1_yield_sf,"
          "a1_life_hours,a2_life_hours\n", f);
    for (int k = 0; k < 7; k++) {
        double x = x0;
        for (int i = 0; i < k; i++)
            x *= ratio;
        fprintf(f, "%g,%g,%g,%g,%g,%g,%g,", x, 10.0 * k, 1.0, 5.0 + k,
                300.0 - 20 * k, 0.5 + 0.2 * k, 1.5 + 0.5 * k);
        if (k <= 3)
            fprintf(f, "%g,inf\n", 10.0 * (k + 1));
        else
            fputs("inf,inf\n", f);
    }
    assert_int_equal(fclose(f), 0);
}

static void test_sweep(void **state)
{
    char csv[4096];
    join(csv, *state, "sweep.csv");
    write_sweep_csv(csv, 0.001, 10.0); /* six decades */
    dva_plot_files f;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_plot_sweep_spec spec = {1, {"absorbers.a1.beta", NULL},
                                {"a1 beta (s)", NULL}, {1, 0}, "beta sweep",
                                NULL};
    if (dva_plot_sweep(csv, &spec, &f, &ctx))
        fail_msg("%s", ctx.msg);
    char *gp = tu_read_file(f.script, NULL);
    tu_assert_contains(gp, "data using 'absorbers.a1.beta':'wrist_reduction_pct'");
    tu_assert_contains(gp, "'absorbers.a1.beta':'a1_fatigue_sf'");
    /* an absorber's factors in its colour, the yield factor dash-dotted */
    tu_assert_contains(gp, "'absorbers.a1.beta':'a1_fatigue_sf' with "
                           "linespoints ls 1 title");
    tu_assert_contains(gp, "'absorbers.a1.beta':'a1_yield_sf' with "
                           "linespoints ls 1 dt 4 title");
    tu_assert_contains(gp, "'absorbers.a1.beta':'a1_stress_max_mpa'");
    tu_assert_contains(gp, "'absorbers.a1.beta':'a1_life_hours'");
    tu_assert_contains(gp, "multiplot layout 5,1 title 'beta sweep'");
    /* infinite lives as triangles 30 times the largest finite one (40 h),
     * the next curve's twice as high; a2's, never finite, only so */
    tu_assert_contains(gp, "'absorbers.a1.beta':(strcol('a1_life_hours') eq "
                           "'inf' ? 1200 : NaN) with points");
    tu_assert_contains(gp, "'absorbers.a1.beta':(strcol('a2_life_hours') eq "
                           "'inf' ? 2400 : NaN) with points");
    assert_null(strstr(gp, "'absorbers.a1.beta':'a2_life_hours'"));
    assert_null(strstr(gp, "controlled_rms")); /* not a figure drawn */
    tu_assert_contains(gp, "set logscale x");
    free(gp);
    assert_rendered(&f);
    tu_assert_no_temporaries(*state);
    /* the axes and legends in words; ticks of a log x (0.01) */
    assert_svg_texts(f.svg, "a1 beta (s)", "tremor reduction (%)",
                     "safety factor", "a1 fatigue", "a1 yield",
                     "fatigue life (h)", "wrist", "a1: infinite",
                     "a2: infinite", NULL);
    assert_false(svg_has_text(f.svg, "a1_fatigue_sf"));
    assert_true(svg_has_text(f.svg, "0.01"));

    /* a linear key over 0.01..0.64: ticks 0, 0.1, ... and no 0.01 */
    join(csv, *state, "sweep2.csv");
    write_sweep_csv(csv, 0.01, 2.0);
    spec.axis_log[0] = 0;
    if (dva_plot_sweep(csv, &spec, &f, &ctx))
        fail_msg("%s", ctx.msg);
    assert_rendered(&f);
    assert_false(svg_has_text(f.svg, "0.01"));
    assert_true(svg_has_text(f.svg, "0.1"));

    spec.axis[0] = "nope";
    assert_int_equal(dva_plot_sweep(csv, &spec, NULL, &ctx), DVA_EINPUT);
    spec.axis[0] = "absorbers.a1.beta";
    spec.n_axes = 3;
    assert_int_equal(dva_plot_sweep(csv, &spec, NULL, &ctx), DVA_EINPUT);
    join(csv, *state, "nothing.csv");
    write_text(csv, "x,y\n1,2\n2,3\n");
    spec = (dva_plot_sweep_spec){1, {"x", NULL}, {NULL, NULL}, {0, 0}, NULL, NULL};
    assert_int_equal(dva_plot_sweep(csv, &spec, NULL, &ctx), DVA_EINPUT);
    assert_non_null(strstr(ctx.msg, "no figure"));
}

/* Two keys: a heat map per joint's reduction and per fatigue factor (not
 * the yield factors), a log-spaced key drawn in decades with ticks at its
 * own values (1e-4, 0.001, 0.01: three decades, decades only). */
static void test_sweep_heat_map(void **state)
{
    char csv[4096];
    join(csv, *state, "grid.csv");
    FILE *f = fopen(csv, "w");
    assert_non_null(f);
    fputs("a.beta,b.mass,wrist_reduction_pct,elbow_reduction_pct,"
          "a_fatigue_sf,a_yield_sf\n", f);
    for (int i = 0; i < 4; i++)     /* the first key slowest */
        for (int j = 0; j < 3; j++)
            fprintf(f, "%g,%g,%d,%d,%g,%g\n", 1e-4 * pow(10.0, i), 0.1 * (j + 1),
                    10 * i + j, 5 * j, 0.5 * (i + 1), 1.5 * (i + 1));
    assert_int_equal(fclose(f), 0);
    dva_plot_files fl;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_plot_sweep_spec spec = {2, {"a.beta", "b.mass"},
                                {"a beta (s)", "b mass (kg)"}, {1, 0},
                                "grid", NULL};
    if (dva_plot_sweep(csv, &spec, &fl, &ctx))
        fail_msg("%s", ctx.msg);
    char *gp = tu_read_file(fl.script, NULL);
    tu_assert_contains(gp, "with image");
    tu_assert_contains(gp, "(log10(column('a.beta'))):(column('b.mass'))"
                           ":(column('wrist_reduction_pct'))");
    tu_assert_contains(gp, "column('a_fatigue_sf')");
    assert_null(strstr(gp, "column('a_yield_sf')"));
    tu_assert_contains(gp, "multiplot layout 2,2");
    /* log10 of 1e-4 .. 0.1 as the ticks' places */
    tu_assert_contains(gp, "set xtics ('0.0001' -4, '0.001' -3, '0.01' -2, "
                           "'0.1' -1)");
    free(gp);
    assert_rendered(&fl);
    assert_svg_texts(fl.svg, "wrist: tremor reduction (%)",
                     "a fatigue: safety factor", "b mass (kg)", "0.001", NULL);
}

/* Labels of problem-file keys, worked out from the key tables' units. */
static void test_key_label(void **state)
{
    (void)state;
    char b[512];
    dva_plot_key_label("absorbers.absorber1.pendulum.beta+"
                       "absorbers.absorber2.pendulum.beta", b, sizeof b);
    assert_string_equal(b, "absorber1, absorber2 damping coefficient beta = c/k (s)");
    dva_plot_key_label("arm.muscles.elbow.stiffness", b, sizeof b);
    assert_string_equal(b, "elbow stiffness (N m/rad)");
    dva_plot_key_label("excitation.0.frequency", b, sizeof b);
    assert_string_equal(b, "excitation 0 frequency (Hz)");
    dva_plot_key_label("device.mass", b, sizeof b);
    assert_string_equal(b, "device mass (kg)");
    dva_plot_key_label("fatigue_sf_min", b, sizeof b);
    assert_string_equal(b, "fatigue safety factor (smallest of the beams)");
    dva_plot_key_label("max_angle_deg", b, sizeof b);
    assert_string_equal(b, "largest absorber angle (deg)");
    /* different quantities: the keys as given; an unknown one as it is */
    dva_plot_key_label("absorbers.a.beam.length+absorbers.a.beam.width", b,
                       sizeof b);
    assert_string_equal(b, "absorbers.a.beam.length+absorbers.a.beam.width");
    dva_plot_key_label("absorbers.a.novel", b, sizeof b);
    assert_string_equal(b, "a novel");
    dva_plot_key_label("absorbers.a.beam.length", b, 6); /* truncated, ended */
    assert_string_equal(b, "a len");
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
    assert_int_equal(dva_plot_frf(csv, 2, joints, 0, NULL, 0, NULL, NULL, &f, &ctx),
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
    dva_status st = dva_plot_frf(csv, 2, joints, 1, absorbers, 2, tones, NULL,
                                 &f, &ctx);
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
    write_text(csv, "x,y_reduction_pct\n1,2\n2,3\n");
    dva_plot_files f;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_plot_sweep_spec spec = {1, {"x", NULL}, {NULL, NULL}, {0, 0}, NULL, NULL};
    assert_int_equal(dva_plot_sweep(csv, &spec, &f, &ctx), DVA_OK);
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
        cmocka_unit_test(test_excitation_tones),
        cmocka_unit_test_setup_teardown(test_frf_missing_column, make_dir,
                                        remove_dir),
        cmocka_unit_test_setup_teardown(test_pareto, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_pareto_no_optimal, make_dir,
                                        remove_dir),
        cmocka_unit_test_setup_teardown(test_pareto_missing_column, make_dir,
                                        remove_dir),
        cmocka_unit_test_setup_teardown(test_sweep, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_sweep_heat_map, make_dir,
                                        remove_dir),
        cmocka_unit_test(test_key_label),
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
