/* Unit tests for dva/analysis.h: the strength of the absorber beams as the
 * analysis judges it.
 *
 * Expected values are independent of the library: the paper's Tables 7-10
 * (Gebai et al. 2016), or a hand computation in the test (eq. 43 stress
 * sigma = k_a theta (t/2) / I, the Goodman line, the Basquin S-N line with
 * Shigley's Fig. 6-18 fraction, the eq. 22 beam mode) from the Table 2
 * dimensions and the sec. 3.3 material constants written out below. The
 * docs/MODEL.md figures are checked only as the rounding of hand values. */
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

#include "dva/report.h"

#include "dva/analysis.h"
#include "dva/gravity.h"
#include "dva/beam.h"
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
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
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
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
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
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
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
     * instead of 1.07; by hand Se / sigma(61.45 deg) with Table 3's k_a */
    dva_absorber_result r;
    judge_table(p, 0, 61.45, 42.97, &r);
    double nf_hand = se / stress(0, KA_T3[0], 61.45 * DEG);
    tu_assert_rel(r.fatigue_sf, nf_hand, 1e-12, "Se / sigma(peak)");
    tu_assert_close(round(nf_hand * 100) / 100, 0.43, 1e-9,
                    "MODEL.md inconsistency 3 (hand value to 2 decimals)");
    free(p);
}

/* ---- life ---------------------------------------------------------------- */

static void test_life_basquin(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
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

/* Shigley Fig. 6-18 fit, f = 1.06 - 2.8e-3 S + 6.9e-6 S^2 with Sut in kpsi
 * (70 to 200 kpsi, the paper's steel at the top end). */
static double fatigue_fraction_hand(double sut)
{
    double s = fmin(sut / 6.894757e6, 200.0);
    return 1.06 - 2.8e-3 * s + 6.9e-6 * s * s;
}

/* The paper's convention (mean stress): life on the Basquin line at the
 * Goodman-equivalent reversed stress s_rev = sa / (1 - sm/Sut) (analysis.h),
 * a = (f Sut)^2 / Se, b = -log10(f Sut / Se) / 3, all by hand. */
static void test_life_mean_stress(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    set_method(p, "gebai2016");
    dva_pendulum pd;
    dva_absorber_pendulum(&p->abs[0], p->mat, &pd);
    double ka = 3 * E_STEEL * inertia_of(0) / 0.0776;
    tu_assert_rel(pd.stiffness, ka, 1e-12, "k_a");
    const double se = se_hand(), f = fatigue_fraction_hand(SUT), fdom = 4.25;
    double flib = 0;
    assert_int_equal(dva_strength_fatigue_fraction(SUT, &flib), 0);
    tu_assert_rel(flib, f, 1e-12, "f from the Fig. 6-18 fit");
    double A = (f * SUT) * (f * SUT) / se, b = -log10(f * SUT / se) / 3;
    static const double ang[][2] = {{45.0, 5.0}, {50.0, 30.0}, {60.0, 10.0},
                                    {40.0, 0.0}};
    for (size_t k = 0; k < sizeof ang / sizeof *ang; k++) {
        double smax = stress(0, ka, ang[k][0] * DEG),
               smin = stress(0, ka, ang[k][1] * DEG);
        double sa = (smax - smin) / 2, sm = (smax + smin) / 2;
        double s_rev = sa / (1 - sm / SUT);
        assert_true(s_rev > se && sm > 0 && sm < SUT); /* on the line */
        dva_absorber_result r;
        dva_analysis_judge(p, 0, &pd, ang[k][0] * DEG, ang[k][1] * DEG, fdom,
                           F_ARM[1], &r);
        tu_assert_rel(r.stress_alt, sa, 1e-9, "sa");
        tu_assert_rel(r.stress_mean, sm, 1e-12, "sm");
        double n = pow(s_rev / A, 1.0 / b);
        tu_assert_rel(r.life_cycles, n, 1e-9, "cycles at s_rev");
        tu_assert_rel(r.life_hours, n / (fdom * 3600), 1e-9, "hours");
        /* the mean counts: less life than sa alone would give */
        if (sa > se)
            assert_true(r.life_cycles < pow(sa / A, 1.0 / b));
    }
    /* a mean at or above Sut: no life at all (80 deg on both ends) */
    double th = 80 * DEG;
    assert_true(stress(0, ka, th) > SUT);
    dva_absorber_result r;
    dva_analysis_judge(p, 0, &pd, th, th, fdom, F_ARM[1], &r);
    assert_true(r.stress_mean >= SUT);
    assert_true(r.life_cycles == 0.0);
    assert_true(r.life_hours == 0.0);
    /* a mean over Sut with a small alternating part too */
    dva_analysis_judge(p, 0, &pd, 85 * DEG, 78 * DEG, fdom, F_ARM[1], &r);
    assert_true(stress(0, ka, 78 * DEG) > SUT);
    assert_true(r.life_cycles == 0.0 && r.life_hours == 0.0);
    free(p);
}

/* No S-N line: an endurance limit above f Sut (here 1200 MPa against
 * 0.776 x 1379 = 1070 MPa) but below Sut, which the parser accepts; the
 * life is NaN (analysis.h), not a finite or infinite number. */
static void test_life_without_sn_line(void **state)
{
    (void)state;
    const dva_override ov = {"materials.steel301.endurance_limit", "1200e6"};
    dva_problem *p = malloc(sizeof *p);
    assert_non_null(p);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_load_with(PHYSICAL, &ov, 1, p, &ctx) != DVA_OK)
        fail_msg("endurance_limit 1200 MPa refused: %s", dva_ctx_message(&ctx));
    const double se = 1200e6, f = fatigue_fraction_hand(SUT);
    assert_true(p->mat[0].endurance_limit == se);
    assert_true(f * SUT < se && se < SUT);
    dva_pendulum pd;
    dva_absorber_pendulum(&p->abs[0], p->mat, &pd);
    const char *methods[] = {"fully-reversed", "gebai2016"};
    for (int m = 0; m < 2; m++) {
        set_method(p, methods[m]);
        /* 1300 MPa at the peak, 1300/2 at the envelope minimum */
        double th = 1300e6 / stress(0, pd.stiffness, 1.0);
        dva_absorber_result r;
        dva_analysis_judge(p, 0, &pd, th, m ? 0.0 : 0.5 * th, 3.5, F_ARM[1], &r);
        tu_assert_rel(r.endurance_limit, se, 1e-15, "Se overridden");
        tu_assert_rel(r.stress_max, 1300e6, 1e-12, "peak stress");
        assert_true(r.stress_mean < SUT);
        if (!isnan(r.life_cycles) || !isnan(r.life_hours))
            fail_msg("%s: life %g cycles, %g h; want NaN (no S-N line)",
                     methods[m], r.life_cycles, r.life_hours);
        /* the Goodman factor is still defined: by hand */
        double sa = m ? 650e6 : 1300e6, sm = m ? 650e6 : 0.0;
        tu_assert_rel(r.fatigue_sf, 1.0 / (sa / se + sm / SUT), 1e-9, "N_f");
    }
    free(p);
}

/* The life is counted at the frequency the absorber swings at most: two
 * harmonics where the second (mode 2, the larger moment) dominates the
 * absorber's swing; f_dominant from the test's own comparison of |X_k| in
 * dva_eval_run's response, hours = N / (f_dominant 3600), N by hand from
 * the response's peak angle. */
static void test_life_dominant_frequency(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    assert_int_equal(p->n_exc, 4);
    /* the mode-1 harmonics small, the mode-2 ones large */
    for (int i = 0; i < p->n_exc; i++)
        p->exc[i].amplitude = p->exc[i].mode == 1 ? 0.05 : 4.0;
    dva_system *s = tu_problem_system(p);
    assert_int_equal(s->exc.n_freq, 2);
    dva_eval *ev = tu_make_eval(s);
    dva_response *resp = tu_run(ev);
    dva_analysis *a = tu_analyse(p);
    assert_int_equal(p->n_abs, 2);
    for (int i = 0; i < p->n_abs; i++) {
        int dof = resp->n_arm + i, kd = 0;
        double amp[DVA_MAX_FREQ], sum = 0;
        for (int k = 0; k < resp->n_freq; k++) {
            amp[k] = cabs(resp->X[k][dof]);
            sum += amp[k];
            if (amp[k] > amp[kd])
                kd = k;
        }
        /* the premise: the second harmonic dominates */
        if (kd != 1)
            fail_msg("absorber %d: |X| %g at %g Hz, %g at %g Hz: the test "
                     "needs the second to dominate", i, amp[0],
                     s->exc.omega[0] / (2 * PI), amp[1], s->exc.omega[1] / (2 * PI));
        double f_dom = s->exc.omega[kd] / (2 * PI);
        const dva_absorber_result *r = &a->abs[i];
        tu_assert_rel(r->angle_peak, sum, 1e-12, "peak angle = sum |X_k|");
        tu_assert_rel(r->dominant_hz, f_dom, 1e-15, "dominant frequency");
        double sig = stress(i, r->pend.stiffness, sum);
        tu_assert_rel(r->stress_alt, sig, 1e-12, "fully reversed stress");
        assert_true(sig > se_hand()); /* finite life, so hours say something */
        double f = fatigue_fraction_hand(SUT), se = se_hand();
        double A = (f * SUT) * (f * SUT) / se, b = -log10(f * SUT / se) / 3;
        double n = pow(sig / A, 1.0 / b);
        tu_assert_rel(r->life_cycles, n, 1e-9, "cycles");
        tu_assert_rel(r->life_hours, n / (f_dom * 3600), 1e-9,
                      "hours at the dominant frequency");
        /* and not at the first harmonic's */
        assert_true(fabs(r->life_hours - n / (s->exc.omega[0] / (2 * PI) * 3600))
                    > 1e-3 * r->life_hours);
    }
    free(a);
    free(resp);
    dva_eval_destroy(ev);
    free(s);
    free(p);
}

/* The figures of absorber i at response r, the beam as built included
 * (as the optimiser judges them: no words). */
static void judge_whole(const dva_problem *p, int i, const dva_system *s,
                        const dva_response *r, dva_beam_workspace *ws,
                        dva_absorber_result *out)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_analysis_absorber_figures(p, i, &s->pend[i], r, &s->exc, out);
    assert_int_equal(dva_analysis_absorber_beam(p, i, ws, 0, 10.0, out, &ctx),
                     DVA_OK);
}

/* dva_analysis_absorber_swing (the optimiser's slopes in the swing alone)
 * against a whole judgement of the response with that swing: the same
 * figures bit for bit, under both fatigue conventions (the paper's takes
 * the envelope minimum as the cycle's trough), for closed-form and FE
 * beams. */
static void test_swing_update_matches_judgement(void **state)
{
    (void)state;
    static const char *const methods[] = {"fully-reversed", "gebai2016"};
    dva_beam_workspace *ws = dva_beam_alloc(DVA_BEAM_ELEMENTS,
                                            DVA_BEAM_OVERHANG_ELEMENTS);
    assert_non_null(ws);
    for (int m = 0; m < 4; m++) {
        dva_problem *p = m < 2 ? tu_load_problem_eb(PHYSICAL)
                               : tu_load_problem(PHYSICAL);
        snprintf(p->fatigue_method, sizeof p->fatigue_method, "%s",
                 methods[m % 2]);
        dva_system *s = tu_problem_system(p);
        dva_eval *ev = tu_make_eval(s);
        dva_response *r = tu_run(ev);
        for (int i = 0; i < p->n_abs; i++) {
            int dof = r->n_arm + i;
            dva_absorber_result up, whole;
            judge_whole(p, i, s, r, ws, &up);
            double fsf0 = up.fatigue_sf, lin0 = up.linearity_error_pct;
            r->peak[dof] *= 1.3;
            r->envmin[dof] *= 0.5;
            dva_analysis_absorber_swing(p, i, r->peak[dof], r->envmin[dof], ws,
                                        &up);
            judge_whole(p, i, s, r, ws, &whole);
            const double got[] = {up.angle_peak, up.angle_envmin, up.stress_max,
                                  up.stress_alt, up.stress_mean, up.fatigue_sf,
                                  up.yield_sf, up.endurance_limit,
                                  up.frequency_hz, up.beam_frequency_hz,
                                  up.fixed_base_hz[1], up.linearity_error_pct,
                                  up.envelope};
            const double want[] = {whole.angle_peak, whole.angle_envmin,
                                   whole.stress_max, whole.stress_alt,
                                   whole.stress_mean, whole.fatigue_sf,
                                   whole.yield_sf, whole.endurance_limit,
                                   whole.frequency_hz, whole.beam_frequency_hz,
                                   whole.fixed_base_hz[1],
                                   whole.linearity_error_pct, whole.envelope};
            for (size_t k = 0; k < sizeof got / sizeof got[0]; k++)
                if (memcmp(&got[k], &want[k], sizeof got[k]) != 0)
                    fail_msg("%s (%s), absorber %d, figure %zu: moved %.17g, "
                             "judged %.17g", methods[m % 2], m < 2 ? "eb" : "fe",
                             i, k, got[k], want[k]);
            /* the swing moved the figures: the update did something */
            assert_true(fabs(up.fatigue_sf - fsf0) > 1e-3 * fsf0);
            assert_true(fabs(up.linearity_error_pct - lin0) > 1e-3 * fabs(lin0));
        }
        free(r);
        dva_eval_destroy(ev);
        free(s);
        free(p);
    }
    dva_beam_free(ws);
}

/* ---- the beam-mode warning ------------------------------------------------ */

static double beam_mode_hz(int i, double length)
{
    double mb = RHO_STEEL * length * BEAM_W[i] * BEAM_T;
    return 3.5160 * sqrt(E_STEEL * inertia_of(i) / (mb * pow(length, 3)))
         / (2 * PI);
}

/* Beam-mode warnings among r's (a large swing adds a linearity one). */
static int beam_mode_warnings(const dva_absorber_result *r)
{
    int n = 0;
    for (int k = 0; k < r->n_warn; k++)
        n += strstr(r->warn[k], "beam's own mode") != NULL;
    return n;
}

static void test_beam_mode_warning(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    dva_pendulum pd;
    dva_absorber_pendulum(&p->abs[0], p->mat, &pd);
    double fb = beam_mode_hz(0, BEAM_L[0]);
    dva_absorber_result r;
    /* just below / above 5 x the top excitation frequency */
    dva_analysis_judge(p, 0, &pd, 0.5, 0.3, F_ARM[0], fb / 5 * 1.001, &r);
    tu_assert_rel(r.beam_frequency_hz, fb, 1e-12, "eq. (22)");
    assert_int_equal(beam_mode_warnings(&r), 1);
    dva_analysis_judge(p, 0, &pd, 0.5, 0.3, F_ARM[0], fb / 5 * 0.999, &r);
    assert_int_equal(beam_mode_warnings(&r), 0);

    /* through the whole analysis: the Table 2 beams (29.5 and 42.5 Hz) sit
     * above 5 x 5.296 = 26.5 Hz ... */
    dva_analysis *a = tu_analyse(p);
    assert_true(beam_mode_hz(0, BEAM_L[0]) > 5 * F_ARM[1]);
    assert_true(beam_mode_hz(1, BEAM_L[1]) > 5 * F_ARM[1]);
    assert_int_equal(beam_mode_warnings(&a->abs[0]), 0);
    assert_int_equal(beam_mode_warnings(&a->abs[1]), 0);
    free(a);
    /* ... a 10 cm beam 1 does not (mode 23.9 Hz) */
    p->abs[0].beam_length = 0.100;
    assert_true(beam_mode_hz(0, 0.100) < 5 * F_ARM[1]);
    a = tu_analyse(p);
    tu_assert_rel(a->abs[0].beam_frequency_hz, beam_mode_hz(0, 0.100), 1e-12,
                  "eq. (22), 10 cm");
    assert_int_equal(beam_mode_warnings(&a->abs[0]), 1);
    assert_int_equal(beam_mode_warnings(&a->abs[1]), 0);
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
        /* no beam warning; only the swing (50 and 43 deg) beyond 10 deg */
        assert_int_equal(a->abs[i].n_warn, a->abs[i].angle_peak > p->small_angle);
        /* own frequency sqrt(k/(m a^2))/2pi from Table 3 */
        tu_assert_rel(a->abs[i].frequency_hz,
                      sqrt(KA_T3[i] / (m[i] * arm[i] * arm[i])) / (2 * PI), 1e-12,
                      "own frequency");
    }
    free(a);
    free(p);
}

/* The start-up figures: the Table 3 dual's absorber 1 swings to 74.7 deg
 * from rest (an independent simulation; 1 %), pendulums have no beam to
 * judge; the physical dual's clamp stress at that swing by hand, eq. (43)
 * sigma = k_a theta (t/2) / I with I = w t^3 / 12, and Sy / sigma. */
static void test_start_up_figures(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_analysis *a = tu_analyse(p);
    tu_assert_rel(a->abs[0].transient_peak / DEG, 74.7, 0.01, "start-up peak");
    assert_true(isnan(a->abs[0].transient_yield_sf));
    free(a);
    free(p);
    p = tu_load_problem_eb(PHYSICAL);
    a = tu_analyse(p);
    for (int i = 0; i < p->n_abs; i++) {
        const dva_absorber_result *r = &a->abs[i];
        const dva_absorber *ab = &p->abs[i];
        double w = ab->beam_width, t = ab->beam_thickness;
        double sigma = r->pend.stiffness * r->transient_peak * (t / 2)
                     / (w * t * t * t / 12);
        assert_true(r->transient_peak > r->angle_peak);
        tu_assert_rel(r->transient_yield_sf, p->mat[ab->beam_material].Sy / sigma,
                      1e-12, "start-up yield factor");
    }
    free(a);
    free(p);
}

/* Issue 13: a document with text jansson refuses (a name that is not
 * UTF-8, as an unchecked problem would carry) is refused whole, not
 * written with the field missing; the valid document has every name. */
static void test_report_json_refuses_bad_text(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_analysis *a = tu_analyse(p);
    json_t *doc = dva_report_analysis_json(p, a);
    assert_non_null(doc);
    assert_string_equal(json_string_value(json_object_get(doc, "name")), p->name);
    json_t *j2 = json_array_get(json_object_get(doc, "joints"), 2);
    assert_string_equal(json_string_value(json_object_get(j2, "name")), "wrist");
    json_decref(doc);
    static const char *const bad[] = {"\377", "abc\300\257", "x\355\240\200"};
    for (int i = 0; i < 3; i++) {
        dva_problem *q = tu_load_problem(DUAL);
        snprintf(q->arm.seg[1].joint, sizeof q->arm.seg[1].joint, "%s", bad[i]);
        assert_null(dva_report_analysis_json(q, a));
        snprintf(q->abs[0].name, sizeof q->abs[0].name, "%s", bad[i]);
        assert_null(dva_report_absorber_json(q, &a->abs[0], 0));
        free(q);
    }
    int failed = 0;
    json_t *o = json_object();
    dva_json_set(&failed, o, "k", NULL);
    assert_int_equal(failed, 1);
    json_decref(o);
    free(a);
    free(p);
}

/* ---- the beam as built ------------------------------------------------------ */

/* How many of the n warnings w contain what. */
static int warnings_in(const char (*w)[160], int n, const char *what)
{
    int found = 0;
    for (int k = 0; k < n; k++)
        found += strstr(w[k], what) != NULL;
    return found;
}

static int warnings_with(const dva_absorber_result *r, const char *what)
{
    return warnings_in(r->warn, r->n_warn, what);
}

/* The paper's dual swings absorber 1 by 33.7 deg: the elastica is 20-25 %
 * off linear theory there and the analysis warns (5 % by default);
 * absorber 2 at 10 deg stays under. The fixed-base FE frequencies are
 * reported whatever the stiffness model; under "fe" the second one is the
 * beam mode. A clearance smaller than the block's envelope warns. */
static void test_beam_as_built(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    dva_analysis *a = tu_analyse(p);
    const dva_absorber_result *r1 = &a->abs[0], *r2 = &a->abs[1];
    assert_true(r1->linearity_error_pct > 15 && r1->linearity_error_pct < 30);
    assert_int_equal(warnings_with(r1, "large deflection"), 1);
    assert_true(fabs(r2->linearity_error_pct) < DVA_LINEARITY_WARN_PCT);
    assert_int_equal(warnings_with(r2, "large deflection"), 0);
    tu_assert_rel(r1->fixed_base_hz[0], 3.900, 0.01, "FE absorber 1");
    tu_assert_rel(r2->fixed_base_hz[0], 6.559, 0.01, "FE absorber 2");
    tu_assert_rel(r1->fixed_base_hz[1], 51, 0.01, "FE mode 2");
    /* eq. (22) under euler-bernoulli, the FE's second mode under "fe" */
    assert_true(fabs(r1->beam_frequency_hz - r1->fixed_base_hz[1]) > 1);
    double f2 = r1->fixed_base_hz[1];
    free(a);
    const dva_strength_stiffness_model *fe = NULL;
    assert_int_equal(dva_strength_stiffness_find("fe", &fe), 0);
    p->abs[0].stiffness_model = fe;
    p->abs[0].clearance = 0.05; /* the block sweeps about 66 mm */
    a = tu_analyse(p);
    tu_assert_rel(a->abs[0].beam_frequency_hz, f2, 1e-9, "fe: beam mode");
    tu_assert_rel(a->abs[0].frequency_hz, a->abs[0].fixed_base_hz[0], 1e-12,
                  "fe: own frequency");
    assert_true(a->abs[0].envelope > 0.05);
    assert_int_equal(warnings_with(&a->abs[0], "clearance"), 1);
    free(a);
    /* a problem's own limit replaces the 5 % */
    p->opt.limits.has_linearity_error_max_pct = 1;
    p->opt.limits.linearity_error_max_pct = 50;
    a = tu_analyse(p);
    assert_int_equal(warnings_with(&a->abs[0], "large deflection"), 0);
    free(a);
    free(p);
}

/* ---- where the model stops being true (issue 12) ------------------------ */

/* Warnings of a (the problem's own) containing what. */
static int problem_warnings_with(const dva_analysis *a, const char *what)
{
    return warnings_in(a->warn, a->n_warn, what);
}

/* Upright absorbers on beams far too weak to hold their blocks fall over
 * to near hanging, never past it (|sag| < 180 deg: the branch from the
 * unloaded beam, gravity.c), and the elastica's warning names the bend
 * as the swing on that sag. */
static void test_fallen_sag_warning(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(PHYSICAL);
    p->arm.gravity = (dva_gravity){1, -M_PI / 2, 9.81};
    for (int i = 0; i < p->n_abs; i++) {
        p->abs[i].beam_thickness = 1e-4;
        p->abs[i].beam_width = 0.002;
    }
    dva_analysis *a = tu_analyse(p);
    for (int i = 0; i < p->n_abs; i++) {
        const dva_absorber_result *r = &a->abs[i];
        double mga = r->pend.mass * 9.81 * r->pend.arm;
        assert_true(mga > 10 * r->pend.stiffness); /* it cannot stand */
        assert_true(fabs(r->static_angle) > M_PI / 2
                    && fabs(r->static_angle) < M_PI);
        assert_int_equal(warnings_with(r, "on a static deflection of"), 1);
    }
    free(a);
    free(p);
}

/* A swing beyond limits.small_angle_deg warns, one just within does not;
 * the limit defaults to 10 deg, where sin theta / theta = 0.995 (0.5 %,
 * the linearisation's error the default stands for). */
static void test_small_angle_warning(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(PHYSICAL);
    tu_assert_rel(p->small_angle, 10 * M_PI / 180, 1e-15, "default 10 deg");
    double th = p->small_angle;
    tu_assert_close(1 - sin(th) / th, 0.005, 2e-4, "0.5 % at 10 deg");
    dva_pendulum pd;
    dva_absorber_pendulum(&p->abs[1], p->mat, &pd);
    dva_absorber_result r;
    const char *what = "beyond the small-angle range";
    dva_analysis_judge(p, 1, &pd, th * 1.001, 0.0, F_ARM[1], F_ARM[1], &r);
    assert_int_equal(warnings_with(&r, what), 1);
    dva_analysis_judge(p, 1, &pd, th * 0.999, 0.0, F_ARM[1], F_ARM[1], &r);
    assert_int_equal(warnings_with(&r, what), 0);
    /* the pendulum form too, and a limit from the file */
    free(p);
    static const char *lim = "\nlimits = { small_angle_deg = 0.01; };\n";
    char *text = tu_read_file(DUAL, NULL);
    assert_non_null(text);
    size_t n = strlen(text) + strlen(lim) + 1;
    char *more = malloc(n);
    assert_non_null(more);
    snprintf(more, n, "%s%s", text, lim);
    p = tu_parse_problem(more, "dual-small-angle");
    free(more);
    free(text);
    tu_assert_rel(p->small_angle, 0.01 * M_PI / 180, 1e-15, "limits.small_angle_deg");
    dva_analysis *a = tu_analyse(p);
    for (int i = 0; i < p->n_abs; i++)
        assert_int_equal(warnings_with(&a->abs[i], what),
                         a->abs[i].angle_peak > p->small_angle);
    assert_true(a->abs[0].angle_peak > p->small_angle);
    free(a);
    free(p);
}

/* Values outside their stated plausible ranges warn, naming the key: a
 * forearm of 450 m (m for mm), a muscle of 1e6 N m/rad; the bundled
 * problems' values are all plausible. A beam thicker than wide and a block
 * wider than its beam warn per absorber. */
static void test_implausible_values(void **state)
{
    (void)state;
    double lo, hi;
    assert_int_equal(dva_analysis_plausible("segment.length", &lo, &hi), 0);
    assert_true(lo <= 0.1 && hi >= 0.5 && hi < 450);
    assert_int_equal(dva_analysis_plausible("muscle.stiffness", &lo, &hi), 0);
    assert_true(lo <= 10 && hi >= 180 && hi < 1e6); /* Gebai Table 1 */
    assert_int_equal(dva_analysis_plausible("nonsense", &lo, &hi), -1);
    dva_problem *p = tu_load_problem(DUAL);
    dva_analysis *a = tu_analyse(p);
    assert_int_equal(a->n_warn, 0);
    free(a);
    int fa = dva_problem_segment(p, "forearm");
    p->arm.seg[fa].length = 450;
    p->arm.mus[1].stiffness = 1e6;
    a = tu_analyse(p);
    assert_int_equal(a->n_warn, 2);
    assert_int_equal(problem_warnings_with(a, "arm.segments.forearm.length = 450 m"), 1);
    assert_int_equal(problem_warnings_with(a, "arm.muscles.elbow.stiffness = 1e+06"), 1);
    free(a);
    free(p);

    p = tu_load_problem(PHYSICAL);
    a = tu_analyse(p);
    assert_int_equal(a->n_warn, 0);
    /* Table 2: block 2 (20 mm) is wider than beam 2 (18 mm), block 1 (23
     * mm) narrower than beam 1 (24 mm) */
    assert_int_equal(warnings_with(&a->abs[0], "wider than its beam"), 0);
    assert_int_equal(warnings_with(&a->abs[1], "wider than its beam"), 1);
    assert_int_equal(warnings_with(&a->abs[0], "thicker"), 0);
    free(a);
    /* width and thickness swapped (and the width in mm) */
    double w = p->abs[0].beam_width;
    p->abs[0].beam_width = p->abs[0].beam_thickness;
    p->abs[0].beam_thickness = w;
    p->abs[1].beam_width = 18;
    a = tu_analyse(p);
    assert_int_equal(warnings_with(&a->abs[0], "thicker (24 mm) than it is wide"), 1);
    assert_int_equal(problem_warnings_with(a, "absorbers.absorber2.beam.width = 18 m"), 1);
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
        cmocka_unit_test(test_life_mean_stress),
        cmocka_unit_test(test_life_without_sn_line),
        cmocka_unit_test(test_life_dominant_frequency),
        cmocka_unit_test(test_beam_mode_warning),
        cmocka_unit_test(test_beam_as_built),
        cmocka_unit_test(test_pendulum_form_has_no_beam),
        cmocka_unit_test(test_report_json_refuses_bad_text),
        cmocka_unit_test(test_start_up_figures),
        cmocka_unit_test(test_swing_update_matches_judgement),
        cmocka_unit_test(test_small_angle_warning),
        cmocka_unit_test(test_fallen_sag_warning),
        cmocka_unit_test(test_implausible_values),
    };
    return cmocka_run_group_tests_name("analysis", tests, NULL, NULL);
}
