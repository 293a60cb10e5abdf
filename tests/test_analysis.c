/* Unit tests for dva/analysis.h: the strength of the absorber beams as the
 * analysis judges it.
 *
 * Expected values are independent of the library: the paper's Tables 7-10
 * (Gebai et al. 2016), the project's docs/MODEL.md figures copied here as
 * numbers, or a hand computation in the test (eq. 43 stress
 * sigma = k_a theta (t/2) / I, the Goodman line, the Basquin S-N line, the
 * eq. 22 beam mode) from the Table 2 dimensions and the sec. 3.3 material
 * constants written out below. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "dva/analysis.h"
#include "dva/problem.h"
#include "dva/strength.h"

#include "testutil.h"

#ifndef DVA_SOURCE_ROOT
#define DVA_SOURCE_ROOT "."
#endif

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define MPA 1e6
#define PHYSICAL DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual.cfg"
#define DUAL DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg"

/* ---- the paper's numbers, copied ---------------------------------------- */

/* sec. 3.3: type 301 steel; eq. (24) */
static const double SUT = 1379e6, SY = 1138e6, E_STEEL = 189.6e9,
                    RHO_STEEL = 7800.0;
/* Se as the paper (410.67 MPa) and docs/MODEL.md (410.7 MPa) give it */
static const double SE_PAPER = 410.7e6;
/* Table 2 beams */
static const double BEAM_L[2] = {0.090, 0.075}, BEAM_W[2] = {0.024, 0.018};
static const double BEAM_T = 0.0003;
/* Table 3 */
static const double KA_T3[2] = {0.3184, 0.2662};
/* eq. (20) */
static const double F_ARM[2] = {3.564, 5.296};

/* One cell pair of Tables 8/10 with the Table 7/9 angles behind it. */
typedef struct {
    const char *what;
    int abs;                 /* 0: absorber 1, 1: absorber 2 */
    double max_deg, min_deg; /* Table 7 / 9 */
    double nf, ny;           /* Table 8 / 10 */
    int nf_matches_paper;    /* eq. (43)-(46) reproduce the paper's N_f */
} table_case;

/* docs/MODEL.md, known inconsistency 4: absorber 2's fatigue cells are
 * 9-13 % off, absorber 1's at c_a = 0.002 k_a 7 % off (1.12 against 1.21);
 * these are checked against the hand computation only. */
static const table_case CASES[] = {
    {"Table 8, absorber 1 alone", 0, 61.45, 42.97, 1.07, 1.20, 1},
    {"Table 8, absorber 2 alone", 1, 61.81, 23.83, 0.69, 1.07, 0},
    {"Table 8, dual, absorber 1", 0, 49.96, 49.43, 1.77, 1.47, 1},
    {"Table 8, dual, absorber 2", 1, 43.53, 43.00, 1.64, 1.54, 0},
    {"Table 10, c 0.002, absorber 1", 0, 58.61, 40.81, 1.21, 1.25, 0},
    {"Table 10, c 0.002, absorber 2", 1, 54.60, 18.69, 0.73, 1.21, 0},
    {"Table 10, c 0.02, absorber 1", 0, 36.16, 14.78, 1.42, 2.00, 1},
    {"Table 10, c 0.02, absorber 2", 1, 28.40, 5.64, 1.31, 2.43, 0},
};
#define N_CASES (sizeof CASES / sizeof CASES[0])

static void set_method(dva_problem *p, const char *name)
{
    snprintf(p->fatigue_method, sizeof p->fatigue_method, "%s", name);
}

/* Hand formulas. */
static double inertia_of(int i) { return BEAM_W[i] * pow(BEAM_T, 3) / 12.0; }
static double stress(int i, double ka, double theta)
{
    return ka * theta * (BEAM_T / 2) / inertia_of(i); /* eq. (43) */
}

/* Marin (Shigley): S'e = 0.5 Sut, machined k_a = 4.51 Sut_MPa^-0.265,
 * k_b = 1 (d_e = 0.808 sqrt(0.3 x 24 mm) = 2.17 mm), k_c = k_d = 1,
 * k_e(90 %) = 0.897. */
static double se_hand(void)
{
    return 0.5 * SUT * 4.51 * pow(SUT / MPA, -0.265) * 0.897;
}

/* ---- Se ------------------------------------------------------------------ */

static void test_endurance_limit(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(PHYSICAL);
    dva_analysis *a = tu_analyse(p);
    tu_assert_close(se_hand(), SE_PAPER, 0.1 * MPA, "hand Se vs the paper");
    for (int i = 0; i < 2; i++) {
        assert_true(a->abs[i].has_beam);
        tu_assert_close(a->abs[i].endurance_limit, SE_PAPER, 0.1 * MPA, "Se");
        tu_assert_rel(a->abs[i].endurance_limit, se_hand(), 1e-12, "Se by hand");
    }
    free(a);
    free(p);
}

/* ---- Tables 8 and 10, the paper's convention ------------------------------ */

/* The pendulum behind Tables 8/10: the Table 2 absorber (block mass and
 * position, beam for the stress) with k_a of Table 3. Table 3's k_a is
 * used, not the Table 2 beam under eq. (23) (0.3-0.7 % stiffer), because
 * the paper's Table 8 follows from it: its yield factors come out 1.200 and
 * 1.070 exactly with Table 3's k_a. */
static void table_pendulum(const dva_problem *p, int i, dva_pendulum *pd)
{
    dva_absorber_pendulum(&p->abs[i], p->mat, pd);
    pd->stiffness = KA_T3[i];
}

/* Absorber i of that pendulum judged at Table 7/9 angles (deg), swinging at
 * its arm mode, with mode 2 the highest excitation frequency. */
static void judge_table(const dva_problem *p, int i, double max_deg,
                        double min_deg, dva_absorber_result *r)
{
    dva_pendulum pd;
    table_pendulum(p, i, &pd);
    dva_analysis_judge(p, i, &pd, max_deg * DEG, min_deg * DEG, F_ARM[i],
                       F_ARM[1], r);
}

static void test_tables_8_10_paper_convention(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(PHYSICAL);
    set_method(p, "gebai2016");
    const double se = se_hand();
    for (size_t c = 0; c < N_CASES; c++) {
        const table_case *tc = &CASES[c];
        int i = tc->abs;
        dva_absorber_result r;
        judge_table(p, i, tc->max_deg, tc->min_deg, &r);
        assert_true(r.has_beam);
        tu_assert_close(r.pend.stiffness, KA_T3[i], 0.0, tc->what);
        /* the paper: every yield factor within 5 % */
        tu_assert_rel(r.yield_sf, tc->ny, 0.05, tc->what);
        if (tc->nf_matches_paper)
            tu_assert_rel(r.fatigue_sf, tc->nf, 0.05, tc->what);
        /* by hand: stresses between the envelope's local peaks */
        double smax = stress(i, KA_T3[i], tc->max_deg * DEG);
        double smin = stress(i, KA_T3[i], tc->min_deg * DEG);
        double sa = (smax - smin) / 2, sm = (smax + smin) / 2;
        tu_assert_rel(r.stress_max, smax, 1e-12, tc->what);
        tu_assert_rel(r.stress_alt, sa, 1e-9, tc->what);
        tu_assert_rel(r.stress_mean, sm, 1e-12, tc->what);
        tu_assert_rel(r.fatigue_sf, 1.0 / (sa / se + sm / SUT), 1e-9, tc->what);
        tu_assert_rel(r.yield_sf, SY / smax, 1e-12, tc->what);
        /* the same with the round Se = 410.7 MPa, to the 2 digits printed */
        tu_assert_close(r.fatigue_sf, 1.0 / (sa / SE_PAPER + sm / SUT), 5e-3,
                        tc->what);
    }
    free(p);
}

/* ---- fully reversed at the same angles ------------------------------------ */

static void test_fully_reversed(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(PHYSICAL);
    set_method(p, "fully-reversed");
    const double se = se_hand();
    for (size_t c = 0; c < N_CASES; c++) {
        const table_case *tc = &CASES[c];
        int i = tc->abs;
        dva_absorber_result r;
        judge_table(p, i, tc->max_deg, tc->min_deg, &r);
        double s = stress(i, KA_T3[i], tc->max_deg * DEG);
        tu_assert_rel(r.stress_max, s, 1e-12, tc->what);
        tu_assert_rel(r.stress_alt, s, 1e-12, tc->what);
        tu_assert_close(r.stress_mean, 0.0, 0.0, tc->what);
        tu_assert_rel(r.fatigue_sf, se / s, 1e-12, tc->what);
        tu_assert_rel(r.yield_sf, SY / s, 1e-12, tc->what);
        /* docs/MODEL.md, known inconsistency 3: every paper design fails
         * fully reversed */
        assert_true(r.fatigue_sf < 1.0);
    }
    /* docs/MODEL.md, known inconsistency 3: absorber 1 alone, N_f = 0.43
     * instead of 1.07 */
    dva_absorber_result r;
    judge_table(p, 0, 61.45, 42.97, &r);
    tu_assert_close(r.fatigue_sf, 0.43, 0.01, "MODEL.md inconsistency 3");
    free(p);
}

/* ---- life ---------------------------------------------------------------- */

static void test_life_basquin(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(PHYSICAL);
    set_method(p, "fully-reversed");
    dva_pendulum pd;
    dva_absorber_pendulum(&p->abs[0], p->mat, &pd);
    /* Euler-Bernoulli k_a = 3EI/a at a = 7.76 cm */
    double ka = 3 * E_STEEL * inertia_of(0) / 0.0776;
    tu_assert_rel(pd.stiffness, ka, 1e-12, "k_a");
    const double se = se_hand(), fdom = 3.564;
    double f = 0;
    assert_int_equal(dva_strength_fatigue_fraction(SUT, &f), 0);
    assert_true(f > 0.7 && f < 0.9); /* Shigley Fig. 6-18 at 200 kpsi */
    double A = (f * SUT) * (f * SUT) / se, b = -log10(f * SUT / se) / 3;
    static const double angles_deg[] = {30.0, 40.0, 50.0};
    for (size_t k = 0; k < sizeof angles_deg / sizeof *angles_deg; k++) {
        double th = angles_deg[k] * DEG, s = stress(0, ka, th);
        assert_true(s > se);
        dva_absorber_result r;
        dva_analysis_judge(p, 0, &pd, th, 0.5 * th, fdom, F_ARM[1], &r);
        double n = pow(s / A, 1.0 / b);
        tu_assert_rel(r.life_cycles, n, 1e-9, "Basquin cycles");
        tu_assert_rel(r.life_hours, n / (fdom * 3600), 1e-9, "hours");
        /* on the line: 10^3 cycles at f Sut, 10^6 at Se */
        assert_true(r.life_cycles > 1e3 && r.life_cycles < 1e6);
    }
    /* the line's ends by hand (A, b) */
    tu_assert_rel(A * pow(1e6, b), se, 1e-12, "10^6 cycles at Se");
    tu_assert_rel(A * pow(1e3, b), f * SUT, 1e-12, "10^3 cycles at f Sut");
    /* below Se: infinite */
    double th = 0.99 * se / stress(0, ka, 1.0);
    dva_absorber_result r;
    dva_analysis_judge(p, 0, &pd, th, 0.0, fdom, F_ARM[1], &r);
    tu_assert_rel(r.stress_alt, 0.99 * se, 1e-12, "stress at 0.99 Se");
    assert_true(isinf(r.life_cycles) && r.life_cycles > 0);
    assert_true(isinf(r.life_hours) && r.life_hours > 0);
    assert_true(r.fatigue_sf > 1.0);
    free(p);
}

/* ---- the beam-mode warning ------------------------------------------------ */

static double beam_mode_hz(int i, double length)
{
    double mb = RHO_STEEL * length * BEAM_W[i] * BEAM_T;
    return 3.5160 * sqrt(E_STEEL * inertia_of(i) / (mb * pow(length, 3)))
         / (2 * PI);
}

static void test_beam_mode_warning(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(PHYSICAL);
    dva_pendulum pd;
    dva_absorber_pendulum(&p->abs[0], p->mat, &pd);
    double fb = beam_mode_hz(0, BEAM_L[0]);
    dva_absorber_result r;
    /* just below / above 5 x the top excitation frequency */
    dva_analysis_judge(p, 0, &pd, 0.5, 0.3, F_ARM[0], fb / 5 * 1.001, &r);
    tu_assert_rel(r.beam_frequency_hz, fb, 1e-12, "eq. (22)");
    assert_int_equal(r.n_warn, 1);
    assert_non_null(strstr(r.warn[0], "beam's own mode"));
    dva_analysis_judge(p, 0, &pd, 0.5, 0.3, F_ARM[0], fb / 5 * 0.999, &r);
    assert_int_equal(r.n_warn, 0);

    /* through the whole analysis: the Table 2 beams (29.5 and 42.5 Hz) sit
     * above 5 x 5.296 = 26.5 Hz ... */
    dva_analysis *a = tu_analyse(p);
    assert_true(beam_mode_hz(0, BEAM_L[0]) > 5 * F_ARM[1]);
    assert_true(beam_mode_hz(1, BEAM_L[1]) > 5 * F_ARM[1]);
    assert_int_equal(a->abs[0].n_warn, 0);
    assert_int_equal(a->abs[1].n_warn, 0);
    free(a);
    /* ... a 10 cm beam 1 does not (mode 23.9 Hz) */
    p->abs[0].beam_length = 0.100;
    assert_true(beam_mode_hz(0, 0.100) < 5 * F_ARM[1]);
    a = tu_analyse(p);
    tu_assert_rel(a->abs[0].beam_frequency_hz, beam_mode_hz(0, 0.100), 1e-12,
                  "eq. (22), 10 cm");
    assert_int_equal(a->abs[0].n_warn, 1);
    assert_non_null(strstr(a->abs[0].warn[0], "beam's own mode"));
    assert_int_equal(a->abs[1].n_warn, 0);
    free(a);
    free(p);
}

/* ---- pendulum-form absorbers ------------------------------------------------ */

static void test_pendulum_form_has_no_beam(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_analysis *a = tu_analyse(p);
    static const double m[2] = {0.105239, 0.085044}, arm[2] = {0.0776, 0.0531};
    for (int i = 0; i < 2; i++) {
        assert_int_equal(p->abs[i].form, DVA_ABSORBER_PENDULUM);
        assert_int_equal(a->abs[i].has_beam, 0);
        assert_int_equal(a->abs[i].n_warn, 0);
        /* own frequency sqrt(k/(m a^2))/2pi from Table 3 */
        tu_assert_rel(a->abs[i].frequency_hz,
                      sqrt(KA_T3[i] / (m[i] * arm[i] * arm[i])) / (2 * PI), 1e-12,
                      "own frequency");
    }
    free(a);
    free(p);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_endurance_limit),
        cmocka_unit_test(test_tables_8_10_paper_convention),
        cmocka_unit_test(test_fully_reversed),
        cmocka_unit_test(test_life_basquin),
        cmocka_unit_test(test_beam_mode_warning),
        cmocka_unit_test(test_pendulum_form_has_no_beam),
    };
    return cmocka_run_group_tests_name("analysis", tests, NULL, NULL);
}
