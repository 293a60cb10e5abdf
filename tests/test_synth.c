/* synth: the seeded realisation and the rainflow judgement built on it. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dva/analysis.h"
#include "dva/rainflow.h"
#include "dva/random.h"
#include "dva/specfatigue.h"
#include "dva/strength.h"
#include "dva/synth.h"
#include "testutil.h"

#define PHYSICAL DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual.cfg"
#define SUT 1379e6
#define SE 410e6

/* Counted damage per second of the history sum c e^{jwt} over T. */
static double history_damage_rate(int n, const double *w,
                                  const double complex *c, double T,
                                  double rel_err, const dva_fatigue_curve *cv)
{
    double *tp = NULL, d = NAN;
    size_t n_tp = 0, n_c = 0;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_synth_extrema(n, w, c, T, rel_err, &tp, &n_tp, &ctx), DVA_OK);
    double *work = malloc(sizeof *work * (n_tp + 1));
    dva_rainflow_cycle *cyc = malloc(sizeof *cyc * (n_tp + 1));
    assert_non_null(work);
    assert_non_null(cyc);
    assert_int_equal(dva_rainflow_count(tp, n_tp, work, cyc, n_tp + 1, &n_c), 0);
    assert_int_equal(dva_rainflow_damage(cyc, n_c, cv, &d), 0);
    free(cyc);
    free(work);
    free(tp);
    return d / T;
}

static dva_fatigue_curve curve(int cutoff)
{
    dva_fatigue_curve c = {.endurance_cutoff = cutoff, .mean_pa = 0.0,
                           .sut_pa = SUT};
    assert_int_equal(dva_strength_sn_line_from_sut(SUT, SE, &c.sn), 0);
    return c;
}

/* A pure tone of amplitude S at f: one fully reversed cycle per period at
 * S, so the life is the Basquin N(S) / f (Shigley eq. 6-13). The history
 * is 300 whole periods with t = 0 off a turning point: 300 cycles. */
static void tone_life_is_basquin(void **state)
{
    (void)state;
    double f = 3.564, w = 2 * M_PI * f, S = 600e6, N = NAN;
    double complex c = S * cexp(0.3 * I);
    dva_fatigue_curve cv = curve(1);
    double rate = history_damage_rate(1, &w, &c, 300 / f, 1e-10, &cv);
    assert_int_equal(dva_strength_cycles_to_failure(&cv.sn, S, &N), 0);
    tu_assert_rel(1.0 / (rate * 3600), N / f / 3600, 1e-7, "tone life h");
}

/* The stress factor for a life: the tone's stress times lambda has life
 * exactly L, i.e. N(lambda S) = f L, so lambda S = a (f L)^b. */
static void stress_factor_inverts_basquin(void **state)
{
    (void)state;
    dva_fatigue_curve cv = curve(1);
    double S = 600e6, L = 3600.0 * 100, f = 2.0, lam = NAN;
    dva_rainflow_cycle cyc[100];
    for (int i = 0; i < 100; i++)
        cyc[i] = (dva_rainflow_cycle){2 * S, 0.0, 1.0};
    assert_int_equal(dva_rainflow_stress_factor(cyc, 100, &cv, 100 / f, L, &lam), 0);
    tu_assert_rel(lam * S, cv.sn.a_pa * pow(f * L, cv.sn.b), 1e-9, "lambda S");
}

/* The physical dual (absorber 1 at about 502 + 146 MPa at 3.56 and 5.30
 * Hz): rainflow + Miner gives about 7.4 h where the peak taken as the
 * amplitude gives 2.9 h (f = 0.776 at Sut = 1379 MPa; both figures worked
 * independently of this code). */
static void physical_dual_rainflow_life(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    dva_analysis *tone = tu_analyse(p);
    strcpy(p->fatigue_method, "rainflow");
    dva_analysis *rf = tu_analyse(p);
    tu_assert_rel(tone->abs[0].life_hours, 2.9, 0.02, "peak-as-amplitude h");
    tu_assert_rel(rf->abs[0].life_hours, 7.4, 0.02, "rainflow h");
    /* the factor on the stress for the design life lowers the life */
    assert_true(rf->abs[0].fatigue_sf < 1.0);
    free(rf);
    free(tone);
    free(p);
}

/* The realisation's variance over a whole period 2 pi / dw of its lines is
 * the sum |a|^2 / 2 = 1/2 per unit force (random.h's variance |F|^2/2):
 * the difference-frequency terms average out exactly, the sum-frequency
 * ones to O(1 / (w Tp)), about 1e-5 here. */
static void realisation_variance(void **state)
{
    (void)state;
    dva_excitation e;
    memset(&e, 0, sizeof e);
    e.n_freq = 1;
    e.omega[0] = 2 * M_PI * 4.0;
    e.shape[0] = DVA_SHAPE_GAUSSIAN;
    e.bandwidth[0] = 2 * M_PI * 0.5;
    e.random = 1;
    dva_synth_lines l;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_synth_lines_make(&e, 512, 7, &l, &ctx), DVA_OK);
    double lo, hi;
    dva_synth_support(&e, 0, &lo, &hi);
    double Tp = 2 * M_PI / ((hi - lo) / 512), dt = Tp / 40000, sum = 0.0;
    double *q = malloc(sizeof *q * 40000);
    assert_non_null(q);
    dva_synth_sample(l.n, l.w, l.a, 1, 0.0, dt, 40000, q, NULL, 1);
    for (int k = 0; k < 40000; k++)
        sum += q[k] * q[k];
    tu_assert_rel(sum / 40000, 0.5, 1e-4, "variance over a period");
    free(q);
    dva_synth_lines_free(&l);
}

/* A narrow Gaussian band of stress: Dirlik's expected damage against the
 * rainflow count of 8 seeded realisations of 600 s (about 2400 cycles
 * each). The scatter of a realisation's damage grows with the S-N
 * exponent k (E[S^2k] / E[S^k]^2 = Gamma(1 + k) / Gamma(1 + k/2)^2 for
 * Rayleigh amplitudes: 3.4 at k = 3, 130 at the steel's k near 7), so the
 * curve here is a k = 3 line without cutoff: about T B = 200 independent
 * envelope swings give some 10 % a realisation, 4 % for the mean of 8.
 * The mean must agree with Dirlik within 3 of its own standard errors,
 * and that error must be below 6 %: the comparison has teeth. */
static void narrow_band_agrees_with_dirlik(void **state)
{
    (void)state;
    dva_excitation e;
    memset(&e, 0, sizeof e);
    e.n_freq = 1;
    e.omega[0] = 2 * M_PI * 4.0;
    e.shape[0] = DVA_SHAPE_GAUSSIAN;
    e.bandwidth[0] = 2 * M_PI * 0.3;
    e.random = 1;
    double S0 = 500e6, lo, hi; /* complex "force" = stress per unit */
    dva_synth_support(&e, 0, &lo, &hi);
    dva_moments mo = {0, 0, 0, 0}; /* S_y = S0^2 g / 2, by a fine sum */
    for (int i = 0; i < 200000; i++) {
        double dw = (hi - lo) / 200000, w = lo + (i + 0.5) * dw;
        double s = 0.5 * S0 * S0 * dva_random_density(&e, 0, w) * dw;
        mo.m0 += s;
        mo.m1 += s * w;
        mo.m2 += s * w * w;
        mo.m4 += s * w * w * w * w;
    }
    dva_fatigue_curve cv = {.sn = {1000e6, -1.0 / 3, 100e6},
                            .endurance_cutoff = 0, .mean_pa = 0.0,
                            .sut_pa = SUT};
    double dirlik = NAN, mean = 0.0, d[8], ss = 0.0;
    assert_int_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_DIRLIK, &mo, &cv,
                                                 &dirlik), 0);
    for (unsigned long seed = 1; seed <= 8; seed++) {
        dva_synth_lines l;
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        assert_int_equal(dva_synth_lines_make(&e, 2048, seed, &l, &ctx), DVA_OK);
        for (int i = 0; i < l.n; i++)
            l.a[i] *= S0;
        d[seed - 1] = history_damage_rate(l.n, l.w, l.a, 600.0, 1e-5, &cv);
        mean += d[seed - 1] / 8;
        dva_synth_lines_free(&l);
    }
    for (int i = 0; i < 8; i++)
        ss += (d[i] - mean) * (d[i] - mean) / 7;
    double se = sqrt(ss / 8); /* the standard error of the mean */
    print_message("rainflow %.4g, Dirlik %.4g per s: ratio %.4f, standard "
                  "error %.4f\n", mean, dirlik, mean / dirlik, se / dirlik);
    assert_true(se < 0.06 * dirlik);
    tu_assert_close(mean, dirlik, 3 * se, "rainflow / Dirlik damage");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(tone_life_is_basquin),
        cmocka_unit_test(stress_factor_inverts_basquin),
        cmocka_unit_test(physical_dual_rainflow_life),
        cmocka_unit_test(realisation_variance),
        cmocka_unit_test(narrow_band_agrees_with_dirlik),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
