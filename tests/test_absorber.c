/* Unit tests for dva/absorber.h: physical (beam + tip block) absorbers.
 *
 * Every expected value is derived independently of the library: the
 * paper's tables (Gebai et al. 2016, Tables 2-4, eq. 20 and 25), or a
 * closed form evaluated in the test from the Table 2 dimensions and
 * eq. (24) material constants written out below (eq. 21-23, 3EI/a^3 for
 * Euler-Bernoulli, the inverse of the pendulum frequency formula, a
 * bisection of the test's own eq. 21-23). The docs/MODEL.md figures are
 * checked only as the rounding of those hand values. */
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

#include "dva/absorber.h"
#include "dva/problem.h"
#include "dva/strength.h"

#include "testutil.h"

#ifndef DVA_SOURCE_ROOT
#define DVA_SOURCE_ROOT "."
#endif

#define PI 3.14159265358979323846
#define PHYSICAL DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual.cfg"
#define DUAL DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg"

/* ---- the paper's numbers, copied (Table 2, eq. 24, Tables 3-4) --------- */

static const double E_STEEL = 189.6e9, RHO_STEEL = 7800.0, RHO_CU = 8900.0;
/* Table 2 (cm in the paper; m here): beam L x H x B, block L x H x B */
static const double BEAM_L[2] = {0.090, 0.075}, BEAM_W[2] = {0.024, 0.018};
static const double BEAM_T = 0.0003;
static const double TIP_L[2] = {0.0224, 0.024}, TIP_W[2] = {0.023, 0.020},
                    TIP_H[2] = {0.023, 0.020};
/* eq. (25): mass positions as printed */
static const double A_PAPER[2] = {0.0776, 0.0531};
/* Table 3 and Table 4 */
static const double MA_T3[2] = {0.105239, 0.085044};   /* kg */
static const double KA_T3[2] = {0.3184, 0.2662};       /* N m / rad */
static const double KAX_T4[2] = {52.78, 94.11};        /* N / m */
/* eq. (20): the arm's first two natural frequencies */
static const double F_ARM[2] = {3.564, 5.296};

static void use_model(dva_absorber *abs, const char *name)
{
    const dva_strength_stiffness_model *m = NULL;
    assert_int_equal(dva_strength_stiffness_find(name, &m), 0);
    assert_non_null(m);
    abs->stiffness_model = m;
}

/* Hand formulas from the Table 2 numbers. */
static double inertia_of(int i) { return BEAM_W[i] * pow(BEAM_T, 3) / 12.0; }
static double tip_mass_of(int i) { return RHO_CU * TIP_L[i] * TIP_W[i] * TIP_H[i]; }
static double beam_mass_of(int i) { return RHO_STEEL * BEAM_L[i] * BEAM_W[i] * BEAM_T; }

/* eq. (23): k_x = 6EI / (a^2 (3L - a)); k_a = k_x a^2 (eq. 37). */
static double ka_gebai(int i, double a)
{
    return 6 * E_STEEL * inertia_of(i) / (3 * BEAM_L[i] - a);
}

/* eq. (22) beam mode, rad/s */
static double omega_beam(int i)
{
    return 3.5160 * sqrt(E_STEEL * inertia_of(i)
                         / (beam_mass_of(i) * pow(BEAM_L[i], 3)));
}

/* eq. (21)-(23): the paper's Dunkerley frequency, Hz, at mass position a */
static double dunkerley_gebai_hz(int i, double a)
{
    double wm2 = ka_gebai(i, a) / (tip_mass_of(i) * a * a);
    double wb = omega_beam(i);
    return 1.0 / sqrt(1.0 / (wb * wb) + 1.0 / wm2) / (2 * PI);
}

/* ---- Tables 3 and 4 from Table 2 ------------------------------------- */

static void test_tables_3_4_from_table_2(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    assert_int_equal(p->n_abs, 2);
    for (int i = 0; i < 2; i++) {
        dva_absorber *abs = &p->abs[i];
        assert_int_equal(abs->form, DVA_ABSORBER_BEAM);
        tu_assert_close(abs->mass_position, A_PAPER[i], 1e-12, "mass position");
        use_model(abs, "gebai2016");
        dva_pendulum pd;
        dva_absorber_pendulum(abs, p->mat, &pd);
        double a = A_PAPER[i];
        /* the paper's tables (0.3-1.0 % off: docs/MODEL.md) */
        tu_assert_rel(pd.stiffness, KA_T3[i], 0.015, "k_a vs Table 3");
        tu_assert_rel(pd.stiffness / (pd.arm * pd.arm), KAX_T4[i], 0.015,
                      "k_ax vs Table 4");
        /* eq. (23) and (37) by hand */
        tu_assert_rel(pd.stiffness, ka_gebai(i, a), 1e-12, "k_a vs eq. (23)");
        tu_assert_close(pd.arm, a, 1e-15, "arm = mass position");
        tu_assert_close(pd.inertia, 0.0, 0.0, "point block");
        assert_true(abs->use_beta);
        tu_assert_rel(pd.damping, 0.0002 * pd.stiffness, 1e-12, "c_a = 0.0002 k_a");
        /* tip block: copper density x Table 2 volume, and Table 3's m_a */
        tu_assert_rel(pd.mass, tip_mass_of(i), 1e-12, "block mass by hand");
        tu_assert_rel(dva_absorber_tip_mass(abs, p->mat), tip_mass_of(i), 1e-12,
                      "dva_absorber_tip_mass");
        tu_assert_rel(pd.mass, MA_T3[i], 0.005, "m_a vs Table 3");
        /* Euler-Bernoulli: k_x = 3EI/a^3, so k_a = 3EI/a */
        use_model(abs, "euler-bernoulli");
        dva_absorber_pendulum(abs, p->mat, &pd);
        tu_assert_rel(pd.stiffness, 3 * E_STEEL * inertia_of(i) / a, 1e-12,
                      "k_a Euler-Bernoulli");
    }
    /* the hand numbers themselves: 8900 kg/m^3 x 2.24 x 2.3 x 2.3 cm^3 */
    tu_assert_close(tip_mass_of(0), 0.10546144, 1e-10, "block 1 arithmetic");
    tu_assert_close(tip_mass_of(1), 0.08544, 1e-10, "block 2 arithmetic");
    free(p);
}

/* ---- tuning ------------------------------------------------------------ */

static void arm_modes(const dva_problem *p, double *f)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_arm_frequencies(p, f, &ctx) != DVA_OK)
        fail_msg("arm frequencies: %s", dva_ctx_message(&ctx));
    tu_assert_close(f[0], F_ARM[0], 1e-3, "eq. (20) mode 1");
    tu_assert_close(f[1], F_ARM[1], 1e-3, "eq. (20) mode 2");
}

static dva_status tune(dva_absorber *abs, const dva_material *mats,
                       const char *key, double lo, double hi, double hz,
                       dva_tune_frequency kind, dva_ctx *ctx)
{
    dva_ctx_init(ctx);
    return dva_absorber_tune(abs, mats, key, lo, hi, hz, kind, ctx);
}

/* The test's own root of dunkerley_gebai_hz(i, a) = hz by bisection on
 * [lo, hi]: the frequency falls with a there (k_a / (m a^2) =
 * 6EI / (m a^2 (3L - a)) and a^2 (3L - a) rises for a < 2L). */
static double bisect_dunkerley_a(int i, double lo, double hi, double hz)
{
    double flo = dunkerley_gebai_hz(i, lo) - hz,
           fhi = dunkerley_gebai_hz(i, hi) - hz;
    if (!(flo > 0 && fhi < 0))
        fail_msg("bisection: %g Hz not bracketed by [%g, %g] (%g, %g Hz)", hz,
                 lo, hi, flo + hz, fhi + hz);
    for (int it = 0; it < 200 && hi - lo > 1e-16; it++) {
        double m = 0.5 * (lo + hi);
        if (dunkerley_gebai_hz(i, m) > hz)
            lo = m;
        else
            hi = m;
    }
    return 0.5 * (lo + hi);
}

/* The paper's way (eq. 21-23, Dunkerley): the tuned position against the
 * test's own bisection of the closed form, and that rounds to the
 * a3 = 7.70 cm, a5 = 5.28 cm docs/MODEL.md states (known inconsistency 2;
 * the paper prints 7.76 and 5.31). */
static void test_tune_paper_dunkerley(void **state)
{
    (void)state;
    static const double a_doc_cm[2] = {7.70, 5.28};
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    double f[DVA_MAX_SEGMENTS];
    arm_modes(p, f);
    for (int i = 0; i < 2; i++) {
        dva_absorber *abs = &p->abs[i];
        use_model(abs, "gebai2016");
        dva_ctx ctx;
        dva_status st = tune(abs, p->mat, "mass_position", TIP_L[i] / 2,
                             BEAM_L[i] - TIP_L[i] / 2, f[i], DVA_TUNE_DUNKERLEY,
                             &ctx);
        if (st != DVA_OK)
            fail_msg("tune: %s", dva_ctx_message(&ctx));
        double a_hand = bisect_dunkerley_a(i, TIP_L[i] / 2,
                                           BEAM_L[i] - TIP_L[i] / 2, f[i]);
        tu_assert_rel(abs->mass_position, a_hand, 1e-9,
                      "a3 / a5 vs the test's bisection");
        /* MODEL.md's figures are the hand root rounded to 0.01 cm */
        tu_assert_close(round(a_hand * 1e4) / 100, a_doc_cm[i], 1e-9,
                        "hand a3 / a5 to 2 decimals in cm vs MODEL.md");
        tu_assert_rel(dva_absorber_frequency_hz(abs, p->mat, DVA_TUNE_DUNKERLEY),
                      f[i], 1e-9, "tuned frequency on target");
        /* eq. (21)-(23) by hand at the tuned position */
        tu_assert_rel(dunkerley_gebai_hz(i, abs->mass_position), f[i], 1e-9,
                      "hand Dunkerley at the tuned position");
    }
    free(p);
}

/* Pendulum frequency, Euler-Bernoulli: f = sqrt(3EI/(m a^3)) / 2 pi, so
 * a = (3EI / (m (2 pi f)^2))^(1/3) in closed form. */
static void test_tune_pendulum_closed_form(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    double f[DVA_MAX_SEGMENTS];
    arm_modes(p, f);
    /* absorber 2 reaches mode 2; absorber 1 cannot reach mode 1 on its
     * beam (see the unreachable test), so it gets 4.5 Hz */
    const double target[2] = {4.5, f[1]};
    for (int i = 0; i < 2; i++) {
        dva_absorber *abs = &p->abs[i];
        double w = 2 * PI * target[i];
        double a = cbrt(3 * E_STEEL * inertia_of(i) / (tip_mass_of(i) * w * w));
        assert_true(a > TIP_L[i] / 2 && a < BEAM_L[i] - TIP_L[i] / 2);
        dva_ctx ctx;
        dva_status st = tune(abs, p->mat, "mass_position", TIP_L[i] / 2,
                             BEAM_L[i] - TIP_L[i] / 2, target[i],
                             DVA_TUNE_PENDULUM, &ctx);
        if (st != DVA_OK)
            fail_msg("tune: %s", dva_ctx_message(&ctx));
        tu_assert_rel(abs->mass_position, a, 1e-9, "closed-form mass position");
        tu_assert_rel(dva_absorber_frequency_hz(abs, p->mat, DVA_TUNE_PENDULUM),
                      target[i], 1e-9, "on target");
        dva_pendulum pd;
        dva_absorber_pendulum(abs, p->mat, &pd);
        tu_assert_rel(dva_pendulum_frequency_hz(&pd), target[i], 1e-9,
                      "dva_pendulum_frequency_hz agrees");
    }
    /* the paper's stiffness model, pendulum frequency, on the arm modes:
     * 6EI/(3L - a) = m w^2 a^2 checked by hand at the answer */
    dva_problem *q = tu_load_problem_eb(PHYSICAL);
    for (int i = 0; i < 2; i++) {
        dva_absorber *abs = &q->abs[i];
        use_model(abs, "gebai2016");
        dva_ctx ctx;
        if (tune(abs, q->mat, "mass_position", TIP_L[i] / 2,
                 BEAM_L[i] - TIP_L[i] / 2, f[i], DVA_TUNE_PENDULUM, &ctx))
            fail_msg("tune: %s", dva_ctx_message(&ctx));
        double a = abs->mass_position, w = 2 * PI * f[i];
        tu_assert_rel(tip_mass_of(i) * w * w * a * a, ka_gebai(i, a), 1e-8,
                      "eq. (23) balance at the tuned position");
    }
    free(q);
    free(p);
}

/* beam.width and beam.thickness: k_a = 3 E w t^3 / (12 a), so for the
 * pendulum frequency w = 4 m a^3 omega^2 / (E t^3) and
 * t = (4 m a^3 omega^2 / (E w))^(1/3). */
static void test_tune_width_thickness(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    double f[DVA_MAX_SEGMENTS];
    arm_modes(p, f);
    for (int i = 0; i < 2; i++) {
        double om = 2 * PI * f[i], a = A_PAPER[i], m = tip_mass_of(i);
        double w_want = 4 * m * a * a * a * om * om / (E_STEEL * pow(BEAM_T, 3));
        double t_want = cbrt(4 * m * a * a * a * om * om / (E_STEEL * BEAM_W[i]));
        dva_ctx ctx;

        dva_problem *q = tu_load_problem_eb(PHYSICAL);
        if (tune(&q->abs[i], q->mat, "beam.width", 1e-3, 0.1, f[i],
                 DVA_TUNE_PENDULUM, &ctx))
            fail_msg("tune width: %s", dva_ctx_message(&ctx));
        tu_assert_rel(q->abs[i].beam_width, w_want, 1e-9, "closed-form width");
        tu_assert_rel(dva_absorber_frequency_hz(&q->abs[i], q->mat,
                                                DVA_TUNE_PENDULUM),
                      f[i], 1e-9, "width: on target");
        tu_assert_close(q->abs[i].beam_thickness, BEAM_T, 0.0, "thickness untouched");
        /* Dunkerley: the beam mode moves with the width too */
        if (tune(&q->abs[i], q->mat, "beam.width", 1e-3, 0.1, f[i],
                 DVA_TUNE_DUNKERLEY, &ctx))
            fail_msg("tune width (Dunkerley): %s", dva_ctx_message(&ctx));
        tu_assert_rel(dva_absorber_frequency_hz(&q->abs[i], q->mat,
                                                DVA_TUNE_DUNKERLEY),
                      f[i], 1e-9, "width (Dunkerley): on target");
        /* Dunkerley is a lower bound, so it needs a wider beam */
        assert_true(q->abs[i].beam_width > w_want);
        free(q);

        q = tu_load_problem_eb(PHYSICAL);
        if (tune(&q->abs[i], q->mat, "beam.thickness", 1e-5, 0.01, f[i],
                 DVA_TUNE_PENDULUM, &ctx))
            fail_msg("tune thickness: %s", dva_ctx_message(&ctx));
        tu_assert_rel(q->abs[i].beam_thickness, t_want, 1e-9, "closed-form thickness");
        tu_assert_rel(dva_absorber_frequency_hz(&q->abs[i], q->mat,
                                                DVA_TUNE_PENDULUM),
                      f[i], 1e-9, "thickness: on target");
        tu_assert_close(q->abs[i].beam_width, BEAM_W[i], 0.0, "width untouched");
        if (tune(&q->abs[i], q->mat, "beam.thickness", 1e-5, 0.01, f[i],
                 DVA_TUNE_DUNKERLEY, &ctx))
            fail_msg("tune thickness (Dunkerley): %s", dva_ctx_message(&ctx));
        tu_assert_rel(dva_absorber_frequency_hz(&q->abs[i], q->mat,
                                                DVA_TUNE_DUNKERLEY),
                      f[i], 1e-9, "thickness (Dunkerley): on target");
        free(q);
    }
    free(p);
}

/* Absorber 1 with Euler-Bernoulli stiffness cannot reach mode 1 by moving
 * its block: the pendulum frequency sqrt(3EI/(m a^3))/2pi at the far end of
 * the beam (a = L - tip/2 = 7.88 cm) is 3.883 Hz > 3.564 Hz. */
static void test_tune_unreachable(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    double f[DVA_MAX_SEGMENTS];
    arm_modes(p, f);
    dva_absorber *abs = &p->abs[0];
    double lo = TIP_L[0] / 2, hi = BEAM_L[0] - TIP_L[0] / 2;
    double k3 = 3 * E_STEEL * inertia_of(0), m = tip_mass_of(0);
    double f_lo = sqrt(k3 / (m * lo * lo * lo)) / (2 * PI);
    double f_hi = sqrt(k3 / (m * hi * hi * hi)) / (2 * PI);
    assert_true(f_hi > f[0]);
    dva_ctx ctx;
    /* no design in the bracket reaches it: a computation without a
     * solution (exit 1), not bad input */
    assert_int_equal(tune(abs, p->mat, "mass_position", lo, hi, f[0],
                          DVA_TUNE_PENDULUM, &ctx),
                     DVA_ECOMPUTE);
    const char *msg = dva_ctx_message(&ctx);
    char want[64];
    snprintf(want, sizeof want, "%.6g to %.6g Hz", f_lo, f_hi);
    if (!strstr(msg, want))
        fail_msg("message \"%s\" lacks the reachable range \"%s\"", msg, want);
    snprintf(want, sizeof want, "%.6g", f[0]);
    assert_non_null(strstr(msg, want));
    assert_non_null(strstr(msg, "absorber1"));
    assert_non_null(strstr(msg, "mass_position"));
    /* not a tunable key, and a pendulum-form absorber */
    assert_int_equal(tune(abs, p->mat, "tip.length", 0.001, 0.05, f[0],
                          DVA_TUNE_PENDULUM, &ctx),
                     DVA_EINPUT);
    assert_non_null(strstr(dva_ctx_message(&ctx), "tip.length"));
    dva_problem *q = tu_load_problem(DUAL);
    assert_int_equal(tune(&q->abs[0], q->mat, "mass_position", 0.01, 0.1, f[0],
                          DVA_TUNE_PENDULUM, &ctx),
                     DVA_EINPUT);
    free(q);
    free(p);
}

/* docs/MODEL.md, known inconsistency 2: absorber 1 at a = 7.70 cm (the
 * paper's tuning) built
 * with Euler-Bernoulli stiffness sits at about 3.98 Hz (Dunkerley), not
 * 3.564 Hz; its pendulum frequency is sqrt(3EI/(m a^3))/2pi. */
static void test_model_item2_detuned(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    dva_absorber *abs = &p->abs[0];
    assert_non_null(abs->stiffness_model);
    assert_string_equal(abs->stiffness_model->name, "euler-bernoulli");
    const double a = 0.0770;
    abs->mass_position = a;
    double fd = dva_absorber_frequency_hz(abs, p->mat, DVA_TUNE_DUNKERLEY);
    double fp = sqrt(3 * E_STEEL * inertia_of(0) / (tip_mass_of(0) * a * a * a))
              / (2 * PI);
    tu_assert_rel(dva_absorber_frequency_hz(abs, p->mat, DVA_TUNE_PENDULUM), fp,
                  1e-12, "pendulum frequency closed form");
    double wb = omega_beam(0), wp = 2 * PI * fp;
    double fd_hand = 1.0 / sqrt(1.0 / (wb * wb) + 1.0 / (wp * wp)) / (2 * PI);
    tu_assert_rel(fd, fd_hand, 1e-12, "Dunkerley closed form");
    /* MODEL.md's "3.98 Hz" is that closed form to 2 decimals */
    tu_assert_close(round(fd_hand * 100) / 100, 3.98, 1e-9,
                    "MODEL.md inconsistency 2 (hand value)");
    free(p);
}

/* ---- geometry, beam mass, beam modes ---------------------------------- */

/* dva_absorber_geometry: (tip/2 - a) / L, (a + tip/2 - L) / L and
 * (position + L - host) / host, each <= 0 when met, by hand for the Table 2
 * absorbers and for a block on / off each end and a beam over its host. */
static void test_geometry_by_hand(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    double host = p->arm.seg[p->abs[0].segment].length;
    tu_assert_close(host, 0.31113, 0.0, "forearm length (file)");
    typedef struct {
        const char *what;
        double a, position;
        int sign[3]; /* -1: < 0 (met with room), 0: == 0, 1: > 0 (violated) */
    } geo_case;
    for (int i = 0; i < 2; i++) {
        const double L = BEAM_L[i], h = TIP_L[i] / 2;
        const geo_case cases[] = {
            {"Table 2 design", A_PAPER[i], 0.2007, {-1, -1, -1}},
            {"block flush with the clamp end", h, 0.2007, {0, -1, -1}},
            {"block over the clamp end", 0.5 * h, 0.2007, {1, -1, -1}},
            {"block flush with the free end", L - h, 0.2007, {-1, 0, -1}},
            {"block over the free end", L - 0.5 * h, 0.2007, {-1, 1, -1}},
            {"beam flush with the host's end", A_PAPER[i], host - L, {-1, -1, 0}},
            {"beam over the host's end", A_PAPER[i], host - 0.5 * L, {-1, -1, 1}},
        };
        for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
            const geo_case *gc = &cases[k];
            dva_absorber ab = p->abs[i];
            ab.mass_position = gc->a;
            ab.position = gc->position;
            double c[3] = {NAN, NAN, NAN};
            dva_absorber_geometry(&ab, host, c);
            const double want[3] = {(h - gc->a) / L, (gc->a + h - L) / L,
                                    (gc->position + L - host) / host};
            for (int j = 0; j < 3; j++) {
                char what[128];
                snprintf(what, sizeof what, "absorber %d, %s, c[%d]", i + 1,
                         gc->what, j);
                tu_assert_close(c[j], want[j], 1e-15, what);
                if (gc->sign[j] == 0)
                    tu_assert_close(c[j], 0.0, 1e-15, what);
                else if (!(gc->sign[j] * c[j] > 1e-6))
                    fail_msg("%s: %.17g has the wrong sign", what, c[j]);
            }
        }
    }
    free(p);
}

/* dva_absorber_beam_mass = density x L x w x t (Table 2 beams, and the
 * same beam resized). */
static void test_beam_mass_by_hand(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    for (int i = 0; i < 2; i++) {
        dva_absorber ab = p->abs[i];
        tu_assert_rel(dva_absorber_beam_mass(&ab, p->mat), beam_mass_of(i),
                      1e-14, "beam mass, Table 2");
        ab.beam_length = 0.05;
        ab.beam_width = 0.011;
        ab.beam_thickness = 0.0007;
        tu_assert_rel(dva_absorber_beam_mass(&ab, p->mat),
                      RHO_STEEL * 0.05 * 0.011 * 0.0007, 1e-14,
                      "beam mass, resized");
    }
    /* 7800 x 9 x 2.4 x 0.03 cm^3 = 5.0544 g */
    tu_assert_close(beam_mass_of(0), 0.0050544, 1e-12, "beam 1 arithmetic");
    free(p);
}

/* dva_absorber_beam_modes: eq. (22) 3.5160 sqrt(EI / (m_b L^3)) and
 * Dunkerley's 1 / sqrt(1/wb^2 + 1/wp^2) (eq. 21) at a given pendulum
 * frequency, by hand. */
static void test_beam_modes_by_hand(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    const double pend_hz[] = {1.0, 3.564, 5.296, 40.0};
    for (int i = 0; i < 2; i++) {
        double fb = omega_beam(i) / (2 * PI);
        for (size_t k = 0; k < sizeof pend_hz / sizeof *pend_hz; k++) {
            double beam_hz = NAN, dk_hz = NAN;
            dva_absorber_beam_modes(&p->abs[i], p->mat, pend_hz[k], &beam_hz,
                                    &dk_hz);
            tu_assert_rel(beam_hz, fb, 1e-12, "eq. (22) beam mode");
            double want = 1.0 / sqrt(1.0 / (fb * fb)
                                     + 1.0 / (pend_hz[k] * pend_hz[k]));
            tu_assert_rel(dk_hz, want, 1e-12, "eq. (21) Dunkerley");
            assert_true(dk_hz < fmin(fb, pend_hz[k])); /* a lower bound */
        }
        /* a thicker, shorter beam: the mode by hand again */
        dva_absorber ab = p->abs[i];
        ab.beam_length = 0.06;
        ab.beam_thickness = 0.0005;
        double ib = BEAM_W[i] * pow(0.0005, 3) / 12,
               mb = RHO_STEEL * 0.06 * BEAM_W[i] * 0.0005;
        double fb2 = 3.5160 * sqrt(E_STEEL * ib / (mb * pow(0.06, 3))) / (2 * PI);
        double beam_hz, dk_hz;
        dva_absorber_beam_modes(&ab, p->mat, 4.0, &beam_hz, &dk_hz);
        tu_assert_rel(beam_hz, fb2, 1e-12, "eq. (22), resized beam");
        tu_assert_rel(dk_hz, 1.0 / sqrt(1.0 / (fb2 * fb2) + 1.0 / 16.0), 1e-12,
                      "eq. (21), resized beam");
    }
    free(p);
}

/* ---- dva_absorber_field ---------------------------------------------- */

static void check_field(dva_absorber *abs, const char *key, const double *member)
{
    double *x = dva_absorber_field(abs, key);
    if (x != member)
        fail_msg("key %s: pointer %p, member at %p", key, (void *)x,
                 (const void *)member);
    *x = 1234.5678;
    assert_true(*member == 1234.5678);
}

static void test_field_beam(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    dva_absorber *a = &p->abs[0];
    assert_true(a->use_beta);
    assert_true(a->tip_material >= 0);
    check_field(a, "position", &a->position);
    check_field(a, "beam.length", &a->beam_length);
    check_field(a, "beam.width", &a->beam_width);
    check_field(a, "beam.thickness", &a->beam_thickness);
    check_field(a, "tip.length", &a->tip_length);
    check_field(a, "tip.width", &a->tip_width);
    check_field(a, "tip.height", &a->tip_height);
    check_field(a, "mass_position", &a->mass_position);
    check_field(a, "beta", &a->beta);
    /* beta in use: damping is refused, and the other way round */
    assert_null(dva_absorber_field(a, "damping"));
    a->use_beta = 0;
    assert_null(dva_absorber_field(a, "beta"));
    check_field(a, "damping", &a->damping);
    /* a block given by material has no tip.mass; given by mass it has */
    assert_null(dva_absorber_field(a, "tip.mass"));
    a->tip_material = -1;
    check_field(a, "tip.mass", &a->tip_mass);
    /* the other form's keys and unknown keys */
    assert_null(dva_absorber_field(a, "pendulum.mass"));
    assert_null(dva_absorber_field(a, "pendulum.stiffness"));
    assert_null(dva_absorber_field(a, "stiffness"));
    assert_null(dva_absorber_field(a, "beam"));
    assert_null(dva_absorber_field(a, ""));
    free(p);
}

static void test_field_pendulum(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_absorber *a = &p->abs[1];
    assert_int_equal(a->form, DVA_ABSORBER_PENDULUM);
    assert_true(a->use_beta);
    /* the file's values read through the pointers (Table 3) */
    tu_assert_close(*dva_absorber_field(a, "pendulum.mass"), MA_T3[1], 0.0, "mass");
    tu_assert_close(*dva_absorber_field(a, "pendulum.stiffness"), KA_T3[1], 0.0,
                    "stiffness");
    check_field(a, "position", &a->position);
    check_field(a, "pendulum.mass", &a->mass);
    check_field(a, "pendulum.arm", &a->arm);
    check_field(a, "pendulum.stiffness", &a->stiffness);
    check_field(a, "pendulum.inertia", &a->inertia);
    check_field(a, "pendulum.beta", &a->beta);
    assert_null(dva_absorber_field(a, "pendulum.damping"));
    a->use_beta = 0;
    assert_null(dva_absorber_field(a, "pendulum.beta"));
    check_field(a, "pendulum.damping", &a->damping);
    assert_null(dva_absorber_field(a, "beam.length"));
    assert_null(dva_absorber_field(a, "mass_position"));
    assert_null(dva_absorber_field(a, "mass"));
    assert_null(dva_absorber_field(a, "beta"));
    /* the names listed for messages include every key checked above */
    const char *names = dva_absorber_field_names(DVA_ABSORBER_PENDULUM);
    assert_non_null(strstr(names, "pendulum.inertia"));
    assert_null(strstr(names, "beam."));
    names = dva_absorber_field_names(DVA_ABSORBER_BEAM);
    assert_non_null(strstr(names, "mass_position"));
    assert_null(strstr(names, "pendulum."));
    free(p);
}

/* ---- stiffness_model "fe" -------------------------------------------------- */

/* The FE beam of absorber i from Table 2 and eq. (24) written out here
 * (not through dva_absorber_beam_spec), block centred or on a face. */
static dva_beam_spec fe_by_hand(int i, int face)
{
    double mb = RHO_CU * TIP_L[i] * TIP_W[i] * TIP_H[i];
    dva_beam_spec sp = {E_STEEL, RHO_STEEL, BEAM_L[i], BEAM_W[i], BEAM_T, mb,
                        TIP_L[i], mb * (TIP_L[i] * TIP_L[i] + TIP_H[i] * TIP_H[i]) / 12,
                        face ? (TIP_H[i] + BEAM_T) / 2 : 0, A_PAPER[i]};
    return sp;
}

static dva_beam_modes fe_modes(const dva_beam_spec *sp)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(DVA_BEAM_ELEMENTS,
                                            DVA_BEAM_OVERHANG_ELEMENTS);
    assert_non_null(ws);
    dva_beam_modes m;
    if (dva_beam_solve(ws, sp, &m, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    dva_beam_free(ws);
    return m;
}

/* Under "fe" the pendulum is mode 1 of the beam as built: its own
 * frequency is the FE one (within 1 % of the independent 3.900 / 6.559 Hz
 * of docs/MODEL.md), it carries beam and block, and under the gebai2016
 * formulation (the bundled problem's) it is a point mass with mode 1's
 * inertia about the clamp; with inertia allowed the arm shrinks to mode
 * 1's translation coupling. */
static void test_fe_pendulum(void **state)
{
    (void)state;
    static const double ref[2] = {3.900, 6.559};
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    for (int i = 0; i < 2; i++) {
        dva_absorber *a = &p->abs[i];
        use_model(a, "fe");
        assert_true(dva_absorber_is_fe(a));
        assert_int_equal(a->point_mass, 1);
        dva_beam_spec sp = fe_by_hand(i, 0);
        dva_beam_modes m = fe_modes(&sp);
        dva_pendulum pd;
        dva_absorber_pendulum(a, p->mat, &pd);
        tu_assert_rel(dva_pendulum_frequency_hz(&pd), m.freq_hz[0], 1e-12,
                      "own frequency = FE mode 1");
        tu_assert_rel(m.freq_hz[0], ref[i], 0.01, "FE against the reference");
        double mass = sp.block_mass + RHO_STEEL * BEAM_L[i] * BEAM_W[i] * BEAM_T;
        tu_assert_rel(pd.mass, mass, 1e-12, "beam and block");
        assert_true(pd.inertia == 0);
        tu_assert_rel(pd.mass * pd.arm * pd.arm,
                      m.part_rotation * m.part_rotation, 1e-12, "J_O");
        tu_assert_rel(pd.damping, a->beta * pd.stiffness, 1e-15, "c_a = beta k_a");
        a->point_mass = 0;
        dva_absorber_pendulum(a, p->mat, &pd);
        assert_true(pd.inertia > 0);
        tu_assert_rel(pd.mass * pd.arm, m.part_translation * m.part_rotation,
                      1e-12, "m a = L_u L_r");
        tu_assert_rel(dva_pendulum_frequency_hz(&pd), m.freq_hz[0], 1e-12,
                      "the same frequency with inertia");
        /* the workspace form gives the same pendulum */
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        dva_beam_workspace *ws = dva_beam_alloc(DVA_BEAM_ELEMENTS,
                                                DVA_BEAM_OVERHANG_ELEMENTS);
        dva_pendulum q;
        assert_int_equal(dva_absorber_equivalent(a, p->mat, ws, &q, &ctx), DVA_OK);
        assert_true(q.mass == pd.mass && q.arm == pd.arm
                    && q.inertia == pd.inertia && q.stiffness == pd.stiffness
                    && q.damping == pd.damping && q.segment == pd.segment
                    && q.position == pd.position);
        dva_beam_free(ws);
    }
    free(p);
}

/* Under "fe" Dunkerley's estimate (eq. 21) would count the beam's mass
 * twice: both tuning kinds are FE mode 1, and tuning to either lands the
 * FE mode 1 (a second method: the beam module's own solve) on the target. */
static void test_fe_dunkerley_is_mode_1(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    dva_absorber *a = &p->abs[0];
    use_model(a, "fe");
    double f = dva_absorber_frequency_hz(a, p->mat, DVA_TUNE_PENDULUM);
    assert_true(dva_absorber_frequency_hz(a, p->mat, DVA_TUNE_DUNKERLEY) == f);
    double beam_hz, dk_hz;
    dva_absorber_beam_modes(a, p->mat, f, &beam_hz, &dk_hz);
    assert_true(dk_hz == f);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    double half = a->tip_length / 2;
    if (dva_absorber_tune(a, p->mat, "mass_position", half + 1e-3,
                          a->beam_length - half, 4.2, DVA_TUNE_DUNKERLEY, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    dva_beam_spec sp;
    dva_absorber_beam_spec(a, p->mat, &sp);
    dva_beam_modes m = fe_modes(&sp);
    tu_assert_rel(m.freq_hz[0], 4.2, 1e-9, "FE mode 1 at the target");
    free(p);
}

/* The optimiser's bounded linearity figure: the exact one inside the
 * elastica table; beyond it, when the table's edge already breaks the
 * limit, above the limit and growing (a swing there is infeasible either
 * way); when the limit is looser than the edge's error, the exact one. */
static void test_large_deflection_bounded(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    const dva_absorber *a = &p->abs[0];
    dva_beam_workspace *ws = dva_beam_alloc(DVA_BEAM_ELEMENTS,
                                            DVA_BEAM_OVERHANG_ELEMENTS);
    assert_non_null(ws);
    dva_absorber_deflection ex, bd, edge;
    dva_absorber_large_deflection(a, p->mat, ws, 0.5, &ex);
    dva_absorber_large_deflection_bounded(a, p->mat, ws, 0.5, 5.0, &bd);
    assert_true(ex.linearity_error_pct == bd.linearity_error_pct
                && ex.envelope == bd.envelope);
    dva_absorber_large_deflection(a, p->mat, ws, DVA_ELASTICA_PHI_MAX, &edge);
    assert_true(edge.exact && fabs(edge.linearity_error_pct) > 5.0);
    double prev = fabs(edge.linearity_error_pct);
    for (double phi = 0.85; phi < 1.5; phi += 0.1) {
        dva_absorber_large_deflection_bounded(a, p->mat, ws, phi, 5.0, &bd);
        assert_true(fabs(bd.linearity_error_pct) > prev);
        prev = fabs(bd.linearity_error_pct);
    }
    double loose = 2 * fabs(edge.linearity_error_pct);
    dva_absorber_large_deflection(a, p->mat, ws, 0.85, &ex);
    dva_absorber_large_deflection_bounded(a, p->mat, ws, 0.85, loose, &bd);
    assert_true(ex.exact == bd.exact && (ex.linearity_error_pct
                == bd.linearity_error_pct || (isnan(ex.linearity_error_pct)
                && isnan(bd.linearity_error_pct))));
    dva_beam_free(ws);
    free(p);
}

/* tip.mount = "face" puts the block's centroid (h + t)/2 off the axis:
 * 3.80 Hz for absorber 1 (docs/MODEL.md, within 1 %); a mount that is
 * neither is refused, naming both. */
static void test_fe_mount(void **state)
{
    (void)state;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    const dva_override face[] = {
        {"absorbers.absorber1.tip.mount", "face"},
        {"absorbers.absorber1.stiffness_model", "fe"}};
    dva_problem *p = malloc(sizeof *p);
    assert_non_null(p);
    if (dva_problem_load_with(PHYSICAL, face, 2, p, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    assert_int_equal(p->abs[0].tip_on_face, 1);
    assert_int_equal(p->abs[1].tip_on_face, 0);
    dva_beam_spec sp, hand = fe_by_hand(0, 1);
    dva_absorber_beam_spec(&p->abs[0], p->mat, &sp);
    tu_assert_rel(sp.block_offset, hand.block_offset, 1e-15, "offset");
    tu_assert_rel(sp.block_inertia, hand.block_inertia, 1e-12, "inertia");
    tu_assert_rel(sp.block_mass, hand.block_mass, 1e-12, "block mass");
    dva_pendulum pd;
    dva_absorber_pendulum(&p->abs[0], p->mat, &pd);
    tu_assert_rel(dva_pendulum_frequency_hz(&pd), 3.80, 0.01, "on a face");
    const dva_override bad = {"absorbers.absorber1.tip.mount", "side"};
    assert_int_equal(dva_problem_load_with(PHYSICAL, &bad, 1, p, &ctx),
                     DVA_EINPUT);
    tu_assert_contains(dva_ctx_message(&ctx), "\"centred\" or \"face\"");
    free(p);
}

/* Outside the geometry (block over the clamp) "fe" is continued by the
 * point mass on 3EI/a^3, so that an optimiser's trial point stays defined. */
static void test_fe_outside_geometry(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    dva_absorber *a = &p->abs[0];
    a->mass_position = 0.005; /* near face behind the clamp */
    dva_pendulum eb, fe;
    dva_absorber_pendulum(a, p->mat, &eb);
    use_model(a, "fe");
    dva_absorber_pendulum(a, p->mat, &fe);
    double Ib = BEAM_W[0] * BEAM_T * BEAM_T * BEAM_T / 12;
    tu_assert_rel(eb.stiffness, 3 * E_STEEL * Ib / 0.005, 1e-12, "3EI/a");
    tu_assert_rel(fe.stiffness, eb.stiffness, 1e-12, "continued");
    free(p);
}

/* Large deflection of a bundled absorber: the elastica of the beam to the
 * block's near face with the block a rigid extension to its centre; no
 * swing, no error; the paper's 33.7 deg on absorber 1 well above 5 %; the
 * envelope is the load point's displacement plus the far face's reach and
 * the half-height. */
static void test_large_deflection(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(PHYSICAL);
    dva_absorber *a = &p->abs[0];
    dva_beam_workspace *ws = dva_beam_alloc(DVA_BEAM_ELEMENTS,
                                            DVA_BEAM_OVERHANG_ELEMENTS);
    assert_non_null(ws);
    dva_absorber_deflection d;
    dva_absorber_large_deflection(a, p->mat, ws, 0.0, &d);
    assert_true(d.exact && d.linearity_error_pct == 0);
    tu_assert_close(d.envelope, TIP_H[0] / 2, 1e-15, "at rest");
    double phi = 33.7 * PI / 180, flex = A_PAPER[0] - TIP_L[0] / 2;
    dva_absorber_large_deflection(a, p->mat, ws, phi, &d);
    assert_true(d.exact);
    assert_true(d.linearity_error_pct > 15 && d.linearity_error_pct < 30);
    /* the load point crosses a phi, by the swing's definition */
    tu_assert_rel(d.swing.exact.tip_y * flex, A_PAPER[0] * phi, 1e-9, "a phi");
    tu_assert_rel(d.envelope, A_PAPER[0] * phi
                  + TIP_L[0] / 2 * sin(d.swing.exact.tip_rotation)
                  + TIP_H[0] / 2, 1e-12, "envelope");
    /* beyond 1 rad: no elastica, the whole arm across */
    dva_absorber_large_deflection(a, p->mat, ws, 1.1, &d);
    assert_false(d.exact);
    assert_true(isnan(d.linearity_error_pct));
    tu_assert_rel(d.envelope, A_PAPER[0] + TIP_L[0] / 2 + TIP_H[0] / 2, 1e-12,
                  "beyond");
    dva_beam_free(ws);
    free(p);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tables_3_4_from_table_2),
        cmocka_unit_test(test_tune_paper_dunkerley),
        cmocka_unit_test(test_tune_pendulum_closed_form),
        cmocka_unit_test(test_tune_width_thickness),
        cmocka_unit_test(test_tune_unreachable),
        cmocka_unit_test(test_model_item2_detuned),
        cmocka_unit_test(test_geometry_by_hand),
        cmocka_unit_test(test_beam_mass_by_hand),
        cmocka_unit_test(test_beam_modes_by_hand),
        cmocka_unit_test(test_field_beam),
        cmocka_unit_test(test_fe_pendulum),
        cmocka_unit_test(test_fe_mount),
        cmocka_unit_test(test_fe_dunkerley_is_mode_1),
        cmocka_unit_test(test_large_deflection_bounded),
        cmocka_unit_test(test_fe_outside_geometry),
        cmocka_unit_test(test_large_deflection),
        cmocka_unit_test(test_field_pendulum),
    };
    return cmocka_run_group_tests_name("absorber", tests, NULL, NULL);
}
