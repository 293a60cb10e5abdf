/* Unit tests for dva/study.h (issue "Pareto tables"). Every expected value
 * is derived in the test itself: a hand-made front with its dominance and
 * knee worked out independently (ends of the front = its extreme points),
 * a one-variable problem whose optimum at each level is the root of the
 * binding mass constraint (found by bisection with dva_optimise_evaluate),
 * a serial run against a parallel one, an interrupted and resumed sweep
 * against an uninterrupted one, and axis values by hand. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "dva/optimise.h"
#include "dva/problem.h"
#include "dva/study.h"

#include "testutil.h"

#define DESIGN DVA_SOURCE_ROOT "/problems/gebai2016-design.cfg"

/* Scratch directory of the group (made by setup, removed by teardown). */
static char scratch[] = "/tmp/dva-study-XXXXXX";

static int setup(void **state)
{
    (void)state;
    return mkdtemp(scratch) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char path[256];
    snprintf(path, sizeof path, "%s/pareto.json", scratch);
    unlink(path);
    return rmdir(scratch);
}

/* ---- 1. dva_pareto_mark on hand-made rows ------------------------------ */

typedef struct {
    double level;
    dva_row_status status;
    double safety_value; /* the achieved factor, angle (deg) or mass (kg) */
    double objective;
} hand_row;

/* A problem that only names the swept constraint (all mark looks at). */
static dva_problem *sweep_of(const char *constraint)
{
    dva_problem *p = calloc(1, sizeof *p);
    assert_non_null(p);
    snprintf(p->pareto.constraint, sizeof p->pareto.constraint, "%s", constraint);
    assert_true(dva_limit_find(constraint) >= 0);
    p->pareto.limit = (dva_limit)dva_limit_find(constraint);
    return p;
}

/* Rows from hand rows: the swept measure in its own field, decoys in the
 * others (reversed order, so a mark that reads the wrong field fails). */
static void make_rows(const char *constraint, const hand_row *h, int n,
                      dva_pareto_row *rows)
{
    memset(rows, 0, sizeof *rows * n);
    for (int k = 0; k < n; k++) {
        dva_pareto_row *r = &rows[k];
        double decoy = 100.0 - 7.0 * k;
        r->level = h[k].level;
        r->status = h[k].status;
        r->objective = h[k].objective;
        r->fatigue_sf = r->yield_sf = decoy;
        r->max_angle_deg = decoy;
        r->added_mass = decoy;
        if (strcmp(constraint, "fatigue_sf_min") == 0)
            r->fatigue_sf = h[k].safety_value;
        else if (strcmp(constraint, "yield_sf_min") == 0)
            r->yield_sf = h[k].safety_value;
        else if (strcmp(constraint, "max_angle_deg") == 0)
            r->max_angle_deg = h[k].safety_value;
        else
            r->added_mass = h[k].safety_value;
        r->non_dominated = r->knee = 7; /* must be overwritten */
    }
}

/* The test's own front: safety s (larger safer) and objective f of the
 * optimal rows; non-dominated, and the knee measured from the chord between
 * the front's extreme points (least safe / most safe), scaled to [0, 1]. */
static void expected_front(const hand_row *h, int n, int less_is_safer,
                           int *nd, int *knee)
{
    double s[64], f[64];
    *knee = -1;
    for (int k = 0; k < n; k++) {
        s[k] = less_is_safer ? -h[k].safety_value : h[k].safety_value;
        f[k] = h[k].objective;
        nd[k] = 0;
    }
    int lo = -1, hi = -1, m = 0;
    for (int k = 0; k < n; k++) {
        if (h[k].status != DVA_ROW_OPTIMAL)
            continue;
        int dom = 0;
        for (int j = 0; j < n; j++)
            if (j != k && h[j].status == DVA_ROW_OPTIMAL && s[j] >= s[k]
                && f[j] >= f[k] && (s[j] > s[k] || f[j] > f[k]))
                dom = 1;
        nd[k] = !dom;
        if (dom)
            continue;
        m++;
        if (lo < 0 || s[k] < s[lo])
            lo = k;
        if (hi < 0 || s[k] > s[hi])
            hi = k;
    }
    if (m < 3)
        return;
    double best = 0;
    for (int k = 0; k < n; k++) {
        if (!nd[k] || k == lo || k == hi)
            continue;
        double u = (s[k] - s[lo]) / (s[hi] - s[lo]);
        double v = (f[k] - f[lo]) / (f[hi] - f[lo]);
        double d = fabs(u - v) / sqrt(2.0);
        if (d > best) {
            best = d;
            *knee = k;
        }
    }
}

/* Mark hand rows and compare non_dominated, same_as (row index or -1) and
 * the knee with the indices worked out by hand. */
static void check_merged(const char *constraint, const hand_row *h, int n,
                         const int *want_nd, const int *want_same,
                         int want_knee)
{
    dva_problem *p = sweep_of(constraint);
    dva_pareto_row rows[64];
    make_rows(constraint, h, n, rows);
    for (int k = 0; k < n; k++)
        rows[k].same_as = 99; /* must be overwritten */
    dva_pareto_mark(p, rows, n);
    for (int k = 0; k < n; k++) {
        if (rows[k].non_dominated != want_nd[k])
            fail_msg("%s: row %d (level %g): non_dominated %d, want %d",
                     constraint, k, h[k].level, rows[k].non_dominated, want_nd[k]);
        if (rows[k].same_as != want_same[k])
            fail_msg("%s: row %d (level %g): same_as %d, want %d", constraint,
                     k, h[k].level, rows[k].same_as, want_same[k]);
        if (rows[k].knee != (k == want_knee))
            fail_msg("%s: row %d (level %g): knee %d, want %d", constraint, k,
                     h[k].level, rows[k].knee, k == want_knee);
    }
    free(p);
}

/* Mark hand rows and compare with the test's front and with the indices
 * worked out by hand (want_nd, want_knee; -1 for no knee). */
static void check_mark(const char *constraint, const hand_row *h, int n,
                       const int *want_nd, int want_knee)
{
    int nd[64], knee;
    int less = strncmp(constraint, "max_", 4) == 0;
    expected_front(h, n, less, nd, &knee);
    /* the hand working agrees with the generic one */
    for (int k = 0; k < n; k++)
        assert_int_equal(nd[k], want_nd[k]);
    assert_int_equal(knee, want_knee);
    int none[64];
    for (int k = 0; k < n; k++)
        none[k] = -1; /* no two rows at one point */
    check_merged(constraint, h, n, want_nd, none, want_knee);
}

/* A fatigue sweep: a row dominated at equal safety, one at equal
 * objective, an infeasible row that would dominate everything and a failed
 * row. Ends (1, 80) and (5, 40): u = (s - 1) / 4, v = (80 - f) / 40;
 * |u - v| (the distance times sqrt 2): level 1.5 0.1, level 2 0.15,
 * level 3 0.25 (the knee). */
static const hand_row FATIGUE[] = {
    {1.0, DVA_ROW_OPTIMAL, 1.0, 80.0},
    {1.5, DVA_ROW_OPTIMAL, 1.5, 79.0},
    {2.0, DVA_ROW_OPTIMAL, 2.0, 76.0},
    {2.5, DVA_ROW_OPTIMAL, 3.0, 65.0},    /* dominated by level 3 */
    {3.0, DVA_ROW_OPTIMAL, 3.0, 70.0},    /* knee */
    {3.5, DVA_ROW_INFEASIBLE, 9.0, 99.0},
    {4.0, DVA_ROW_FAILED, 0.0, 0.0},
    {4.5, DVA_ROW_OPTIMAL, 4.6, 40.0},    /* dominated by level 5 */
    {5.0, DVA_ROW_OPTIMAL, 5.0, 40.0},
};
static const int FATIGUE_ND[] = {1, 1, 1, 0, 1, 0, 0, 0, 1};

/* Both axes must be scaled: ends (0, 100) and (1, 0), u = s, v = (100 -
 * f) / 100. Level 0.1 is at (0.1, 0.6), |u - v| = 0.5 (the knee); level 0.8
 * at (0.8, 0.85), |u - v| = 0.05. A mark that scaled only one axis, or
 * halved v, would pick level 0.8 (|0.8 - 0.425| = 0.375 > |0.1 - 0.3|). */
static const hand_row SCALED[] = {
    {0.0, DVA_ROW_OPTIMAL, 0.0, 100.0},
    {0.1, DVA_ROW_OPTIMAL, 0.1, 40.0},    /* knee */
    {0.8, DVA_ROW_OPTIMAL, 0.8, 15.0},
    {1.0, DVA_ROW_OPTIMAL, 1.0, 0.0},
};
static const int SCALED_ND[] = {1, 1, 1, 1};

static void test_mark_fatigue(void **state)
{
    (void)state;
    check_mark("fatigue_sf_min", SCALED, 4, SCALED_ND, 1);
    check_mark("fatigue_sf_min", FATIGUE, 9, FATIGUE_ND, 4);
    /* the same numbers as a yield sweep: the yield factor counts */
    check_mark("yield_sf_min", FATIGUE, 9, FATIGUE_ND, 4);
}

/* An angle sweep (less angle is safer). Ends (10 deg, 50) and (40, 76):
 * u = (a - 10) / 30, v = (f - 50) / 26; 20 deg: |0.3333 - 0.7692| = 0.436
 * (the knee), 30 deg: |0.6667 - 0.9615| = 0.295. 25 deg / 60 is dominated
 * by 20 deg / 70; the infeasible 5 deg / 90 row is ignored. */
static const hand_row ANGLE[] = {
    {10.0, DVA_ROW_OPTIMAL, 10.0, 50.0},
    {15.0, DVA_ROW_INFEASIBLE, 5.0, 90.0},
    {20.0, DVA_ROW_OPTIMAL, 20.0, 70.0},  /* knee */
    {25.0, DVA_ROW_OPTIMAL, 25.0, 60.0},  /* dominated */
    {30.0, DVA_ROW_OPTIMAL, 30.0, 75.0},
    {40.0, DVA_ROW_OPTIMAL, 40.0, 76.0},
};
static const int ANGLE_ND[] = {1, 0, 1, 0, 1, 1};

/* A mass sweep (less mass is safer): 0.10 kg / 30, 0.12 / 50, 0.14 / 55,
 * 0.16 / 57, a failed row and 0.13 kg / 45 dominated by 0.12 / 50.
 * u = (m - 0.10) / 0.06, v = (f - 30) / 27: 0.12 kg |0.333 - 0.741| =
 * 0.407 (knee), 0.14 kg |0.667 - 0.926| = 0.259. */
static const hand_row MASS[] = {
    {0.10, DVA_ROW_OPTIMAL, 0.10, 30.0},
    {0.12, DVA_ROW_OPTIMAL, 0.12, 50.0},  /* knee */
    {0.13, DVA_ROW_OPTIMAL, 0.13, 45.0},  /* dominated */
    {0.14, DVA_ROW_OPTIMAL, 0.14, 55.0},
    {0.15, DVA_ROW_FAILED, 0.0, 0.0},
    {0.16, DVA_ROW_OPTIMAL, 0.16, 57.0},
};
static const int MASS_ND[] = {1, 1, 0, 1, 0, 1};

static void test_mark_less_is_safer(void **state)
{
    (void)state;
    check_mark("max_angle_deg", ANGLE, 6, ANGLE_ND, 2);
    check_mark("max_added_mass", MASS, 6, MASS_ND, 1);
}

/* Fewer than three front points: no knee (two optimal rows, or three of
 * which one is dominated). */
static void test_mark_small_front(void **state)
{
    (void)state;
    static const hand_row two[] = {
        {1.0, DVA_ROW_OPTIMAL, 1.0, 80.0},
        {2.0, DVA_ROW_INFEASIBLE, 2.5, 90.0},
        {3.0, DVA_ROW_OPTIMAL, 3.0, 60.0},
        {4.0, DVA_ROW_FAILED, 0.0, 0.0},
    };
    static const int two_nd[] = {1, 0, 1, 0};
    check_mark("fatigue_sf_min", two, 4, two_nd, -1);
    static const hand_row dom[] = {
        {1.0, DVA_ROW_OPTIMAL, 1.0, 80.0},
        {2.0, DVA_ROW_OPTIMAL, 2.0, 50.0}, /* dominated by level 3 */
        {3.0, DVA_ROW_OPTIMAL, 3.0, 60.0},
    };
    static const int dom_nd[] = {1, 0, 1};
    check_mark("fatigue_sf_min", dom, 3, dom_nd, -1);
    static const hand_row one[] = {{1.0, DVA_ROW_OPTIMAL, 1.0, 80.0}};
    static const int one_nd[] = {1};
    check_mark("fatigue_sf_min", one, 1, one_nd, -1);
}

/* The front's ends are its extreme points even when the levels visit the
 * front out of order (a multistart that missed the best design at the
 * lowest level: at level 0.5 it found (2, 78) while level 1 found (1, 80),
 * both non-dominated). Ends (1, 80) and (4, 20): u = (s - 1) / 3,
 * v = (80 - f) / 60; (2, 78): |0.333 - 0.033| = 0.300, (3, 60): |0.667 -
 * 0.333| = 0.333, the knee. An extreme point is never the knee. */
static void test_mark_front_out_of_level_order(void **state)
{
    (void)state;
    static const hand_row h[] = {
        {0.5, DVA_ROW_OPTIMAL, 2.0, 78.0},
        {1.0, DVA_ROW_OPTIMAL, 1.0, 80.0},
        {1.5, DVA_ROW_OPTIMAL, 3.0, 60.0}, /* knee */
        {2.0, DVA_ROW_OPTIMAL, 4.0, 20.0},
    };
    static const int nd[] = {1, 1, 1, 1};
    check_mark("fatigue_sf_min", h, 4, nd, 2);
}

/* The committed yield front's shape: levels 1.0-2.0 do not bind and return
 * one design, its figures differing in the 7th digit (1e-7 relative, inside
 * DVA_PARETO_SAME_REL): one point, which the strictest level (2.0) stands
 * for, not a flat run of non-dominated levels with its ends dominated by
 * 1e-13. Level 3.25's factor is 1e-4 above level 3's at the same objective,
 * beyond the tolerance, so it dominates level 3. Level 2.75 is dominated by
 * level 2.5 on achieved values. Front (2.0446, 90.79), (2.25, 89),
 * (2.5, 83), (3.0003, 80); u = (s - 2.0446) / 0.95569, v = (90.79 - f) /
 * 10.79: 2.25 |0.2149 - 0.1663| = 0.049, 2.5 |0.4765 - 0.7221| = 0.246,
 * the knee. The infeasible row at the design's point is not merged. */
static const hand_row YIELD_SAME[] = {
    {1.0, DVA_ROW_OPTIMAL, 2.0446109932036007, 90.79461877257994},
    {1.25, DVA_ROW_OPTIMAL, 2.04461113323008, 90.79461877258045},
    {1.5, DVA_ROW_OPTIMAL, 2.04461113323008, 90.79461877258045},
    {2.0, DVA_ROW_OPTIMAL, 2.044611124023249, 90.7946187725825},
    {2.25, DVA_ROW_OPTIMAL, 2.25, 89.0},
    {2.5, DVA_ROW_OPTIMAL, 2.5, 83.0},        /* knee */
    {2.75, DVA_ROW_OPTIMAL, 2.4, 82.0},       /* dominated by 2.5 */
    {3.0, DVA_ROW_OPTIMAL, 3.0, 80.0},        /* dominated by 3.25 */
    {3.25, DVA_ROW_OPTIMAL, 3.0003, 80.0},
    {3.5, DVA_ROW_INFEASIBLE, 2.04461113323008, 90.79461877258045},
};
static const int YIELD_SAME_ND[] = {0, 0, 0, 1, 1, 1, 0, 0, 1, 0};
static const int YIELD_SAME_AS[] = {3, 3, 3, -1, -1, -1, -1, -1, -1, -1};

/* An angle sweep whose limits 10-30 deg do not bind: one design at 8 deg,
 * stood for by the strictest level, the least angle (10 deg, not 30). The
 * 40 deg level at (35 deg, 75) is the front's other point; two points, no
 * knee. */
static const hand_row ANGLE_SAME[] = {
    {10.0, DVA_ROW_OPTIMAL, 8.0, 60.0},
    {20.0, DVA_ROW_OPTIMAL, 8.0000001, 60.0000001},
    {30.0, DVA_ROW_OPTIMAL, 8.0, 60.0},
    {40.0, DVA_ROW_OPTIMAL, 35.0, 75.0},
};
static const int ANGLE_SAME_ND[] = {1, 0, 0, 1};
static const int ANGLE_SAME_AS[] = {-1, 0, 0, -1};

static void test_mark_same_design(void **state)
{
    (void)state;
    check_merged("yield_sf_min", YIELD_SAME, 10, YIELD_SAME_ND, YIELD_SAME_AS, 5);
    check_merged("max_angle_deg", ANGLE_SAME, 4, ANGLE_SAME_ND, ANGLE_SAME_AS, -1);
    /* the tolerance is relative: the same rows at a thousandth of the
     * objective's scale merge alike (1e-7 relative apart) */
    hand_row small[4];
    for (int k = 0; k < 4; k++) {
        small[k] = ANGLE_SAME[k];
        small[k].objective *= 1e-3;
    }
    check_merged("max_angle_deg", small, 4, ANGLE_SAME_ND, ANGLE_SAME_AS, -1);
}

/* ---- 2. a synthetic problem with a known front ------------------------- */

/* One pendulum on the forearm, excited at the arm's first mode; its mass is
 * the only variable, on [0.01, 0.09] kg, below the tuned mass (about 0.105
 * kg), so the wrist reduction rises with it (checked below) and the best
 * design under max_added_mass uses all the mass allowed: mass = level -
 * 0.052 (the device). Levels 0.04 and 0.06 are below 0.052 + 0.01. */
static const char SYNTHETIC[] =
    "name = \"synthetic-mass\";\n"
    TU_GEBAI2016_ARM
    "excitation = (\n"
    "  { joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode1\"; },\n"
    "  { joint = \"elbow\";    amplitude = 1.0; frequency = \"mode1\"; }\n"
    ");\n"
    "device = { segment = \"forearm\"; position = 0.2007; mass = 0.052; };\n"
    "absorbers = (\n"
    "  { name = \"absorber1\"; segment = \"forearm\"; position = 0.2007;\n"
    "    pendulum = { mass = 0.05; arm = 0.0776; stiffness = 0.3184; beta = 0.0002; }; }\n"
    ");\n"
    "optimize = {\n"
    "  objective = { joint = \"wrist\"; measure = \"peak\"; };\n"
    "  variables = ( { absorber = \"absorber1\"; key = \"pendulum.mass\"; min = 0.01; max = 0.09; } );\n"
    "  constraints = { max_added_mass = 1.0; };\n"
    "  starts = 4;\n"
    "  seed = 1;\n"
    "};\n"
    "pareto = { constraint = \"max_added_mass\"; from = 0.04; to = 0.14; points = 6; };\n";

/* Objective and the largest constraint value of q at mass x. */
static double eval_mass(const dva_problem *q, double x, double *cmax)
{
    double f, c[DVA_MAX_CONSTRAINTS];
    int n = 0;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_optimise_evaluate(q, &x, &f, c, &n, &ctx) != DVA_OK)
        fail_msg("dva_optimise_evaluate at %g: %s", x, dva_ctx_message(&ctx));
    *cmax = -INFINITY;
    for (int k = 0; k < n; k++)
        *cmax = fmax(*cmax, c[k]);
    return f;
}

/* Run the sweep in a child process (rows in shared memory), so that a
 * crash inside dva_pareto_run is a test failure, not the end of the
 * program. */
static void run_isolated(const dva_problem *p, dva_pareto_row *shared,
                         const dva_pareto_options *o)
{
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        static const int sigs[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
        for (size_t i = 0; i < sizeof sigs / sizeof *sigs; i++)
            signal(sigs[i], SIG_DFL); /* not cmocka's handlers */
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        dva_status st = dva_pareto_run(p, shared, o, &ctx);
        if (st)
            fprintf(stderr, "dva_pareto_run: %s\n", dva_ctx_message(&ctx));
        _exit(st == DVA_OK ? 0 : 10 + (int)st);
    }
    int ws = 0;
    assert_int_equal(waitpid(pid, &ws, 0), pid);
    if (WIFSIGNALED(ws))
        fail_msg("dva_pareto_run died of signal %d (%s)", WTERMSIG(ws),
                 strsignal(WTERMSIG(ws)));
    assert_true(WIFEXITED(ws));
    assert_int_equal(WEXITSTATUS(ws), 0);
}

static void test_front_known(void **state)
{
    (void)state;
    dva_problem *p = tu_parse_problem(SYNTHETIC, "synthetic");
    dva_problem *q = malloc(sizeof *q);
    int n = p->pareto.points;
    assert_non_null(q);
    assert_int_equal(n, 6);
    const double lo = p->opt.var[0].min, hi = p->opt.var[0].max;
    const double device = 0.052;

    /* the premise: the objective rises strictly over the whole box */
    double prev = -INFINITY, cmax;
    for (int i = 0; i <= 400; i++) {
        double x = lo + (hi - lo) * i / 400.0, f = eval_mass(p, x, &cmax);
        if (!(f > prev))
            fail_msg("objective not increasing at mass %g: %g after %g", x, f, prev);
        prev = f;
    }

    dva_pareto_row *rows = mmap(NULL, sizeof *rows * n, PROT_READ | PROT_WRITE,
                                MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    assert_true(rows != MAP_FAILED);
    memset(rows, 0, sizeof *rows * n);
    dva_pareto_levels(p, rows);
    for (int k = 0; k < n; k++) {
        tu_assert_rel(rows[k].level, 0.04 + 0.02 * k, 1e-14, "level");
        assert_int_equal(rows[k].status, DVA_ROW_PENDING);
    }
    dva_pareto_options o = {.threads = 1};
    run_isolated(p, rows, &o);

    hand_row h[6];
    for (int k = 0; k < n; k++) {
        const dva_pareto_row *r = &rows[k];
        double level = r->level;
        h[k] = (hand_row){level, r->status, r->added_mass, r->objective};
        dva_pareto_level_problem(p, level, q);
        if (level < device + lo) {
            /* no design fits: every mass misses the limit */
            eval_mass(q, lo, &cmax);
            assert_true(cmax > 0);
            if (r->status != DVA_ROW_INFEASIBLE)
                fail_msg("level %g: status %d, want infeasible (%s)", level,
                         r->status, r->message);
            if (!strstr(r->message, "added mass"))
                fail_msg("level %g: message \"%s\" does not name the mass "
                         "constraint", level, r->message);
            continue;
        }
        if (r->status != DVA_ROW_OPTIMAL)
            fail_msg("level %g: status %d (%s), want optimal", level, r->status,
                     r->message);
        /* bisection on the binding constraint: the largest feasible mass */
        double a = lo, b = hi, ca, cb;
        eval_mass(q, a, &ca);
        eval_mass(q, b, &cb);
        assert_true(ca <= 0 && cb > 0);
        for (int it = 0; it < 200 && b - a > 1e-15; it++) {
            double m = 0.5 * (a + b), cm;
            eval_mass(q, m, &cm);
            if (cm <= 0)
                a = m;
            else
                b = m;
        }
        double want = eval_mass(q, a, &cmax);
        tu_assert_rel(a, level - device, 1e-9, "root of the mass constraint");
        tu_assert_rel(r->objective, want, 1e-6, "front objective");
        tu_assert_rel(r->x[0], a, 1e-6, "front mass");
        /* it meets its level, and no grid design that does beats it */
        if (!(r->added_mass <= level * (1 + 1e-12)))
            fail_msg("level %g: added mass %.17g over the limit", level, r->added_mass);
        tu_assert_rel(r->added_mass, device + r->x[0], 1e-12, "added mass");
        for (int i = 0; i <= 200; i++) {
            double x = lo + (hi - lo) * i / 200.0, f = eval_mass(q, x, &cmax);
            if (cmax <= 0 && f > r->objective * (1 + 1e-6))
                fail_msg("level %g: mass %g gives %.12g > the row's %.12g",
                         level, x, f, r->objective);
        }
        /* a pendulum has no beam: the factors are infinite */
        assert_true(isinf(r->fatigue_sf) && r->fatigue_sf > 0);
    }
    /* the front: every optimal row (more mass, more reduction) and the
     * knee from the test's own computation */
    int nd[6], knee;
    expected_front(h, n, 1, nd, &knee);
    for (int k = 0; k < n; k++) {
        assert_int_equal(rows[k].non_dominated, rows[k].status == DVA_ROW_OPTIMAL);
        assert_int_equal(rows[k].non_dominated, nd[k]);
        assert_int_equal(rows[k].knee, k == knee);
    }
    assert_true(knee >= 0);
    munmap(rows, sizeof *rows * n);
    free(q);
    free(p);
}

/* ---- 3. thread independence ------------------------------------------- */

static dva_problem *small_design(int points)
{
    dva_problem *p = tu_load_problem(DESIGN);
    p->opt.starts = 4;
    p->pareto.points = points;
    return p;
}

static dva_pareto_row *sweep(const dva_problem *p, int threads, int max_new)
{
    dva_pareto_row *rows = calloc(p->pareto.points, sizeof *rows);
    dva_ctx ctx;
    assert_non_null(rows);
    dva_ctx_init(&ctx);
    dva_pareto_levels(p, rows);
    dva_pareto_options o = {.threads = threads, .max_new_rows = max_new};
    if (dva_pareto_run(p, rows, &o, &ctx) != DVA_OK)
        fail_msg("dva_pareto_run: %s", dva_ctx_message(&ctx));
    return rows;
}

static int count_done(const dva_pareto_row *rows, int n)
{
    int c = 0;
    for (int k = 0; k < n; k++)
        c += rows[k].status != DVA_ROW_PENDING;
    return c;
}

static void test_threads_identical(void **state)
{
    (void)state;
    dva_problem *p = small_design(5);
    dva_pareto_row *r1 = sweep(p, 1, 0), *r2 = sweep(p, 2, 0);
    int n = p->pareto.points;
    assert_int_equal(count_done(r1, n), n);
    for (int k = 0; k < n; k++)
        if (r1[k].status != DVA_ROW_OPTIMAL)
            fail_msg("level %g: status %d (%s)", r1[k].level, r1[k].status,
                     r1[k].message);
    for (int k = 0; k < n; k++)
        if (memcmp(&r1[k], &r2[k], sizeof r1[k]) != 0)
            fail_msg("row %d (level %g) differs between 1 and 2 threads: "
                     "objective %.17g / %.17g", k, r1[k].level, r1[k].objective,
                     r2[k].objective);
    assert_memory_equal(r1, r2, sizeof *r1 * n);
    free(r1);
    free(r2);
    free(p);
}

/* The warm-start polish (study.h: "the better of the two is the row"):
 * every optimal row of a small fatigue sweep is at least as good as an
 * independent multistart of its level problem with the same starts, and
 * its objective is that of its own (feasible) design. The swept factor is
 * active, fatigue_sf == level, unless the row is optimal without the swept
 * limit at all: then a local search of the level problem with the fatigue
 * limit dropped, started from the row's design, finds nothing better (on
 * gebai2016-design.cfg that is the case at level 1, where the row's
 * fatigue factor is 1.018). */
static void test_polish_no_worse_than_multistart(void **state)
{
    (void)state;
    dva_problem *p = small_design(5), *q = malloc(sizeof *q);
    assert_non_null(q);
    assert_int_equal(p->pareto.limit, DVA_LIMIT_FATIGUE_SF);
    int n = p->pareto.points, n_active = 0;
    dva_pareto_row *rows = sweep(p, 1, 0);
    for (int k = 0; k < n; k++) {
        const dva_pareto_row *row = &rows[k];
        if (row->status != DVA_ROW_OPTIMAL)
            fail_msg("level %g: status %d (%s)", row->level, row->status,
                     row->message);
        dva_pareto_level_problem(p, row->level, q);
        assert_true(q->opt.limits.has_fatigue_sf_min
                    && q->opt.limits.fatigue_sf_min == row->level);
        assert_int_equal(q->opt.starts, 4);
        dva_opt_result r = {0};
        dva_opt_options o = {.threads = 1};
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        if (dva_optimise_run(q, &o, &r, &ctx) != DVA_OK)
            fail_msg("dva_optimise_run: %s", dva_ctx_message(&ctx));
        assert_true(r.feasible);
        double own = r.starts[r.best].objective;
        if (!(row->objective >= own - 1e-9 * fabs(own)))
            fail_msg("level %g: row %.17g < its own multistart's %.17g",
                     row->level, row->objective, own);
        dva_opt_result_clear(&r);
        /* the row's objective is its design's, which is feasible */
        double f, c[DVA_MAX_CONSTRAINTS], cmax = -INFINITY;
        int nc = 0;
        if (dva_optimise_evaluate(q, row->x, &f, c, &nc, &ctx) != DVA_OK)
            fail_msg("dva_optimise_evaluate: %s", dva_ctx_message(&ctx));
        tu_assert_rel(f, row->objective, 1e-12, "row objective at row x");
        for (int m = 0; m < nc; m++)
            cmax = fmax(cmax, c[m]);
        assert_true(cmax <= 0);
        assert_true(row->fatigue_sf >= row->level * (1 - 1e-9));
        /* the swept limit binds, or is not needed at all */
        if (fabs(row->fatigue_sf - row->level) <= 1e-6 * row->level) {
            n_active++;
            continue;
        }
        q->opt.limits.has_fatigue_sf_min = 0;
        q->opt.starts = 0;
        dva_opt_options warm = {.threads = 1, .n_warm = 1, .warm = row->x};
        if (dva_optimise_run(q, &warm, &r, &ctx) != DVA_OK)
            fail_msg("dva_optimise_run (no fatigue limit): %s",
                     dva_ctx_message(&ctx));
        double freed = r.starts[r.best].objective;
        print_message("level %g: fatigue_sf %.10g off the level; without the "
                      "limit from the row's design: %.10g (row %.10g)\n",
                      row->level, row->fatigue_sf, freed, row->objective);
        if (!(freed <= row->objective + 1e-9 * fabs(row->objective)))
            fail_msg("level %g: fatigue_sf %.17g is not on the level, yet "
                     "dropping the limit improves the row from %.17g to %.17g",
                     row->level, row->fatigue_sf, row->objective, freed);
        dva_opt_result_clear(&r);
    }
    /* the sweep is about the fatigue limit: it binds on most rows */
    assert_true(n_active >= n - 1);
    free(rows);
    free(q);
    free(p);
}

/* max_new_rows is "stop after this many new rows" (dva pareto --max-rows:
 * "compute at most N new rows"), whatever the thread count. */
static void test_max_new_rows_parallel(void **state)
{
    (void)state;
    dva_problem *p = small_design(5);
    /* rows under way in the other thread are the risk: several tries */
    for (int t = 0; t < 10; t++) {
        dva_pareto_row *r = sweep(p, 2, 1);
        int done = count_done(r, p->pareto.points);
        free(r);
        if (done != 1)
            fail_msg("max_new_rows = 1 with 2 threads (try %d): %d rows "
                     "computed", t + 1, done);
    }
    dva_pareto_row *r = sweep(p, 2, 3);
    assert_int_equal(count_done(r, p->pareto.points), 3);
    free(r);
    free(p);
}

/* ---- 4. resume ---------------------------------------------------------- */

static void assert_same_double(double a, double b, const char *what, int k)
{
    if (!(a == b || (isnan(a) && isnan(b))))
        fail_msg("row %d: %s %.17g != %.17g", k, what, a, b);
}

static void assert_rows_equal(const dva_problem *p, const dva_pareto_row *a,
                              const dva_pareto_row *b, int k)
{
    assert_same_double(a->level, b->level, "level", k);
    if (a->status != b->status)
        fail_msg("row %d: status %d != %d", k, a->status, b->status);
    assert_same_double(a->objective, b->objective, "objective", k);
    for (int j = 0; j < p->arm.n_segments; j++)
        assert_same_double(a->reduction[j], b->reduction[j], "reduction", k);
    assert_same_double(a->fatigue_sf, b->fatigue_sf, "fatigue_sf", k);
    assert_same_double(a->yield_sf, b->yield_sf, "yield_sf", k);
    assert_same_double(a->max_angle_deg, b->max_angle_deg, "max_angle_deg", k);
    assert_same_double(a->added_mass, b->added_mass, "added_mass", k);
    for (int i = 0; i < p->opt.n_var; i++)
        assert_same_double(a->x[i], b->x[i], "x", k);
    if (a->non_dominated != b->non_dominated || a->knee != b->knee)
        fail_msg("row %d: non_dominated/knee %d/%d != %d/%d", k,
                 a->non_dominated, a->knee, b->non_dominated, b->knee);
    assert_string_equal(a->message, b->message);
}

static void write_json(const char *path, const dva_problem *p,
                       const dva_pareto_row *rows)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    if (dva_pareto_write_json(f, p, rows, p->pareto.points, &ctx) != DVA_OK)
        fail_msg("dva_pareto_write_json: %s", dva_ctx_message(&ctx));
    assert_int_equal(fclose(f), 0);
}

static void test_resume(void **state)
{
    (void)state;
    dva_problem *p = small_design(9);
    int n = p->pareto.points;
    char path[256], other_path[256];
    snprintf(path, sizeof path, "%s/pareto.json", scratch);
    snprintf(other_path, sizeof other_path, "%s/missing.json", scratch);

    dva_pareto_row *full = sweep(p, 1, 0);
    assert_int_equal(count_done(full, n), n);

    /* interrupted after 3 rows, which are those of the full run */
    dva_pareto_row *part = sweep(p, 1, 3);
    assert_int_equal(count_done(part, n), 3);
    for (int k = 0; k < n; k++)
        if (part[k].status != DVA_ROW_PENDING) {
            dva_pareto_row a = part[k], b = full[k];
            a.non_dominated = b.non_dominated = a.knee = b.knee = 0;
            assert_rows_equal(p, &a, &b, k);
        }
    write_json(path, p, part);

    /* fresh rows from the file, then the rest */
    dva_pareto_row *rows = calloc(n, sizeof *rows);
    dva_ctx ctx;
    int loaded = -1;
    assert_non_null(rows);
    dva_ctx_init(&ctx);
    dva_pareto_levels(p, rows);
    if (dva_pareto_load_json(path, p, rows, &loaded, &ctx) != DVA_OK)
        fail_msg("dva_pareto_load_json: %s", dva_ctx_message(&ctx));
    assert_int_equal(loaded, 3);
    assert_int_equal(count_done(rows, n), 3);
    /* dva_pareto_levels keeps loaded rows */
    dva_pareto_levels(p, rows);
    assert_int_equal(count_done(rows, n), 3);
    dva_pareto_options o = {.threads = 1};
    if (dva_pareto_run(p, rows, &o, &ctx) != DVA_OK)
        fail_msg("dva_pareto_run (resume): %s", dva_ctx_message(&ctx));
    for (int k = 0; k < n; k++)
        assert_rows_equal(p, &rows[k], &full[k], k);

    /* a missing file is no error and loads nothing */
    dva_pareto_row *fresh = calloc(n, sizeof *fresh);
    assert_non_null(fresh);
    dva_pareto_levels(p, fresh);
    loaded = -1;
    assert_int_equal(dva_pareto_load_json(other_path, p, fresh, &loaded, &ctx), DVA_OK);
    assert_int_equal(loaded, 0);
    assert_int_equal(count_done(fresh, n), 0);

    /* another sweep (pareto.to changed) is refused */
    dva_problem *q = malloc(sizeof *q);
    assert_non_null(q);
    *q = *p;
    q->pareto.to = 2.5;
    memset(fresh, 0, sizeof *fresh * n);
    dva_pareto_levels(q, fresh);
    dva_ctx_init(&ctx);
    assert_int_equal(dva_pareto_load_json(path, q, fresh, &loaded, &ctx), DVA_EINPUT);
    assert_non_null(strstr(dva_ctx_message(&ctx), path));
    assert_int_equal(count_done(fresh, n), 0);
    /* and so is another constraint */
    *q = *p;
    snprintf(q->pareto.constraint, sizeof q->pareto.constraint, "yield_sf_min");
    q->pareto.limit = DVA_LIMIT_YIELD_SF;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_pareto_load_json(path, q, fresh, &loaded, &ctx), DVA_EINPUT);
    /* and so is the same sweep of a problem changed elsewhere (rows
     * computed under other limits must not be kept) */
    *q = *p;
    q->opt.limits.has_yield_sf_min = 1;
    q->opt.limits.yield_sf_min = 2.0;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_pareto_load_json(path, q, fresh, &loaded, &ctx), DVA_EINPUT);
    *q = *p;
    q->device.mass *= 1.001;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_pareto_load_json(path, q, fresh, &loaded, &ctx), DVA_EINPUT);
    /* while the very same problem loads */
    *q = *p;
    memset(fresh, 0, sizeof *fresh * n);
    dva_pareto_levels(q, fresh);
    assert_int_equal(dva_pareto_load_json(path, q, fresh, &loaded, &ctx), DVA_OK);
    assert_true(loaded > 0);

    free(q);
    free(fresh);
    free(rows);
    free(part);
    free(full);
    free(p);
}

/* ---- 5. sweep axes ------------------------------------------------------ */

static void test_sweep_axis(void **state)
{
    (void)state;
    dva_sweep_axis ax;
    dva_ctx ctx;
    dva_ctx_init(&ctx);

    assert_int_equal(dva_sweep_parse_axis("absorbers.absorber1.beta=0.001:0.005:5",
                                          &ax, &ctx), 1);
    assert_int_equal(ax.n_keys, 1);
    assert_string_equal(ax.keys[0], "absorbers.absorber1.beta");
    assert_int_equal(ax.n, 5);
    assert_int_equal(ax.log, 0);
    tu_assert_rel(ax.from, 0.001, 0, "from");
    tu_assert_rel(ax.to, 0.005, 0, "to");
    for (int k = 0; k < 5; k++)
        tu_assert_rel(dva_sweep_value(&ax, k), 0.001 * (k + 1), 1e-15, "linear value");

    assert_int_equal(dva_sweep_parse_axis("arm.muscles.elbow.stiffness=80:40:3",
                                          &ax, &ctx), 1);
    tu_assert_rel(dva_sweep_value(&ax, 0), 80, 0, "descending axis");
    tu_assert_rel(dva_sweep_value(&ax, 1), 60, 0, "descending axis");
    tu_assert_rel(dva_sweep_value(&ax, 2), 40, 0, "descending axis");

    assert_int_equal(dva_sweep_parse_axis("a.beta,b.beta=0.0002:0.02:3:log", &ax,
                                          &ctx), 1);
    assert_int_equal(ax.n_keys, 2);
    assert_string_equal(ax.keys[0], "a.beta");
    assert_string_equal(ax.keys[1], "b.beta");
    assert_int_equal(ax.log, 1);
    assert_int_equal(ax.n, 3);
    tu_assert_rel(dva_sweep_value(&ax, 0), 0.0002, 1e-15, "log value 0");
    tu_assert_rel(dva_sweep_value(&ax, 1), 0.002, 1e-15, "log value 1");
    tu_assert_rel(dva_sweep_value(&ax, 2), 0.02, 1e-15, "log value 2");

    /* four decades in 5 points: 1, 10, 100, 1000, 10000 */
    assert_int_equal(dva_sweep_parse_axis("k=1:1e4:5:log", &ax, &ctx), 1);
    for (int k = 0; k < 5; k++)
        tu_assert_rel(dva_sweep_value(&ax, k), pow(10.0, k), 1e-14, "decades");

    assert_int_equal(dva_sweep_parse_axis("a,b,c,d=1:2:2", &ax, &ctx), 1);
    assert_int_equal(ax.n_keys, 4);
    assert_string_equal(ax.keys[3], "d");

    /* plain KEY=VALUE is not an axis */
    assert_int_equal(dva_sweep_parse_axis("absorbers.absorber1.beta=0.002", &ax, &ctx), 0);
    assert_int_equal(dva_sweep_parse_axis("excitation.0.frequency=mode2", &ax, &ctx), 0);
    assert_int_equal(dva_sweep_parse_axis("no-equals-sign", &ax, &ctx), 0);

    static const char *const bad[] = {
        "k=1:2",              /* two fields */
        "k=1:2:1",            /* N < 2 */
        "k=1:2:x",            /* N not an integer */
        "k=1:2:2.5",
        "k=a:2:3",            /* FROM not a number */
        "k=1:2b:3",
        "k=1:2:3:lin",        /* unknown spacing */
        "k=1:2:3:log:x",      /* five fields */
        "k=0:1:3:log",        /* log through zero */
        "k=-1:1:3:log",
        "a,b,c,d,e=1:2:2",    /* five keys */
        "=1:2:3",             /* no key */
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        dva_ctx_init(&ctx);
        int r = dva_sweep_parse_axis(bad[i], &ax, &ctx);
        if (r != -1)
            fail_msg("dva_sweep_parse_axis(\"%s\") = %d, want -1", bad[i], r);
        if (ctx.status != DVA_EINPUT || !strstr(ctx.msg, "--set"))
            fail_msg("\"%s\": message \"%s\" (status %d)", bad[i], ctx.msg,
                     ctx.status);
    }
}

int main(void)
{
    gsl_set_error_handler_off();
    /* test_front_known forks: it runs before anything starts OpenMP
     * threads in this process */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mark_fatigue),
        cmocka_unit_test(test_mark_less_is_safer),
        cmocka_unit_test(test_mark_small_front),
        cmocka_unit_test(test_mark_front_out_of_level_order),
        cmocka_unit_test(test_mark_same_design),
        cmocka_unit_test(test_sweep_axis),
        cmocka_unit_test(test_front_known),
        cmocka_unit_test(test_threads_identical),
        cmocka_unit_test(test_polish_no_worse_than_multistart),
        cmocka_unit_test(test_max_new_rows_parallel),
        cmocka_unit_test(test_resume),
    };
    return cmocka_run_group_tests_name("study", tests, setup, teardown);
}
