/* Unit tests for dva/timedomain.h. Expected values: the steady state of
 * response.c (dva_eval_run, a different solver), a least-squares harmonic
 * fit, GSL's adaptive rk8pd and fixed-step RK4 (second methods), the
 * textbook closed form of a damped oscillator from rest, energy
 * conservation, and the start-up overshoot of the Table 3 dual simulated
 * independently (74.7 deg at 1.84 s, 1.50 times the steady swing;
 * absorber 2 1.41 times; the physical dual 1.31 times). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>

#include "dva/model.h"
#include "dva/problem.h"
#include "dva/random.h"
#include "dva/response.h"
#include "dva/timedomain.h"

#include "testutil.h"

#define PI 3.14159265358979323846
#define DEG (180.0 / PI)
#define DUAL DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg"
#define PHYSICAL DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual.cfg"
#define RANDOM DVA_SOURCE_ROOT "/problems/gebai2016-random.cfg"

/* ---- fixtures ----------------------------------------------------------- */

typedef struct {
    dva_problem *p;
    dva_system *sys;
    dva_eval *ev;
    dva_timedomain *td; /* for the controlled system */
    dva_response ss;
    int n, nd;
    double M[DVA_MAX_DOF * DVA_MAX_DOF], K[DVA_MAX_DOF * DVA_MAX_DOF],
        C[DVA_MAX_DOF * DVA_MAX_DOF];
} fixture;

static fixture *load(const char *path)
{
    fixture *f = calloc(1, sizeof *f);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    /* the physical dual's figures are the closed form's (3EI/a^3) */
    f->p = tu_load_problem_eb(path);
    f->sys = tu_problem_system(f->p);
    f->ev = tu_make_eval(f->sys);
    assert_int_equal(dva_eval_run(f->ev, &f->ss, &ctx), DVA_OK);
    f->n = f->sys->arm.n_segments;
    f->nd = f->n + f->sys->n_abs;
    dva_model_assemble(&f->sys->arm, &f->sys->device, f->sys->pend,
                       f->sys->n_abs, f->M, f->K, f->C);
    f->td = dva_timedomain_create(f->nd, &ctx);
    assert_non_null(f->td);
    return f;
}

static void unload(fixture *f)
{
    dva_eval_destroy(f->ev);
    dva_timedomain_destroy(f->td);
    free(f->sys);
    free(f->p);
    free(f);
}

static dva_td_linear controlled(const fixture *f)
{
    return (dva_td_linear){f->nd, f->M, f->K, f->C, &f->sys->exc, f->n, 0.0,
                           NULL, NULL};
}

static dva_td_run simulate(const fixture *f, dva_td_method m, double tol,
                           double duration, double rate, double ramp)
{
    dva_td_options o = {m, duration, rate, ramp, tol, 1};
    dva_td_run run;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_timedomain_simulate(f->sys, &o, &run, &ctx))
        fail_msg("simulate: %s", ctx.msg);
    return run;
}

static dva_td_summary summarise(const fixture *f, const dva_td_run *run,
                                double t0, double t1)
{
    dva_td_summary s;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_timedomain_summarise(run, &f->ss, t0, t1, &s, &ctx))
        fail_msg("summarise: %s", ctx.msg);
    return s;
}

/* ---- after the transients: the steady state ----------------------------- */

/* From rest, the homogeneous part decays with the slowest time constant
 * (~4.2 s): after 60 s it is below 1e-6 of the swing, and over a long
 * window the incommensurate tones line up to within 0.1 % of the sum of
 * their amplitudes (response.c's peak). */
static void test_late_window_matches_steady_state(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    dva_td_run run = simulate(f, DVA_TD_EXACT, 0, 260.0, 500.0, 0.0);
    dva_td_summary s = summarise(f, &run, 60.0, -1.0);
    char what[64];
    for (int j = 0; j < f->n; j++) {
        snprintf(what, sizeof what, "arm-alone peak of joint %d", j);
        tu_assert_rel(s.arm[j].peak, f->ss.peak0[j], 1e-3, what);
        snprintf(what, sizeof what, "arm-alone rms of joint %d", j);
        tu_assert_rel(s.arm[j].rms, f->ss.rms0[j], 1e-3, what);
        tu_assert_rel(s.reduction[j], f->ss.reduction[j], 1e-3, "reduction");
    }
    for (int j = 0; j < f->nd; j++) {
        snprintf(what, sizeof what, "controlled peak of DOF %d", j);
        tu_assert_rel(s.ctl[j].peak, f->ss.peak[j], 1e-3, what);
        snprintf(what, sizeof what, "controlled rms of DOF %d", j);
        tu_assert_rel(s.ctl[j].rms, f->ss.rms[j], 1e-3, what);
    }
    dva_td_run_free(&run);
    unload(f);
}

/* Least squares of q_j = sum_k a_k cos(w_k t) + b_k sin(w_k t) over
 * samples i0..i1 of column j: X_k = a_k - j b_k. */
static void fit_harmonics(const double *q, int ld, int j, double dt, int i0,
                          int i1, const dva_excitation *e, double complex *X)
{
    int m = 2 * e->n_freq;
    gsl_matrix *A = gsl_matrix_calloc(m, m);
    gsl_vector *b = gsl_vector_calloc(m), *x = gsl_vector_alloc(m);
    double basis[2 * DVA_MAX_FREQ];
    for (int i = i0; i <= i1; i++) {
        double t = i * dt;
        for (int k = 0; k < e->n_freq; k++) {
            basis[2 * k] = cos(e->omega[k] * t);
            basis[2 * k + 1] = sin(e->omega[k] * t);
        }
        for (int r = 0; r < m; r++) {
            *gsl_vector_ptr(b, r) += basis[r] * q[i * ld + j];
            for (int c = 0; c < m; c++)
                *gsl_matrix_ptr(A, r, c) += basis[r] * basis[c];
        }
    }
    assert_int_equal(gsl_linalg_cholesky_decomp1(A), GSL_SUCCESS);
    assert_int_equal(gsl_linalg_cholesky_solve(A, b, x), GSL_SUCCESS);
    for (int k = 0; k < e->n_freq; k++)
        X[k] = gsl_vector_get(x, 2 * k) - I * gsl_vector_get(x, 2 * k + 1);
    gsl_matrix_free(A);
    gsl_vector_free(b);
    gsl_vector_free(x);
}

static void test_late_harmonic_fit_matches_complex_amplitudes(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    dva_td_run run = simulate(f, DVA_TD_EXACT, 0, 100.0, 200.0, 0.0);
    int i0 = (int)(60.0 * 200.0), i1 = run.n_t - 1;
    char what[64];
    for (int j = 0; j < f->nd; j++) {
        double complex X[DVA_MAX_FREQ];
        fit_harmonics(run.q, f->nd, j, run.dt, i0, i1, &f->sys->exc, X);
        for (int k = 0; k < f->ss.n_freq; k++) {
            snprintf(what, sizeof what, "DOF %d harmonic %d", j, k);
            tu_assert_close(cabs(X[k] - f->ss.X[k][j]), 0.0,
                            1e-4 * cabs(f->ss.X[k][j]), what);
        }
    }
    for (int j = 0; j < f->n; j++) {
        double complex X[DVA_MAX_FREQ];
        fit_harmonics(run.q0, f->n, j, run.dt, i0, i1, &f->sys->exc, X);
        for (int k = 0; k < f->ss.n_freq; k++)
            tu_assert_close(cabs(X[k] - f->ss.X0[k][j]), 0.0,
                            1e-4 * cabs(f->ss.X0[k][j]), "arm-alone harmonic");
    }
    dva_td_run_free(&run);
    unload(f);
}

/* ---- exact against the integrators ------------------------------------- */

static double max_diff(const dva_td_run *a, const dva_td_run *b)
{
    double d = 0.0;
    for (int i = 0; i < a->n_t * a->n_dof; i++)
        d = fmax(d, fabs(a->q[i] - b->q[i]));
    for (int i = 0; i < a->n_t * a->n_arm; i++)
        d = fmax(d, fabs(a->q0[i] - b->q0[i]));
    return d;
}

/* rk8pd keeps each step's error below tol (rad, rad/s); over 10 s of
 * this smooth, damped response the global error stays within a few tol
 * (10 tol asserted), and halving tol moves the summary by less than tol. */
static void test_exact_matches_adaptive_ode(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    const double tol = 1e-9;
    dva_td_run ex = simulate(f, DVA_TD_EXACT, 0, 10.0, 100.0, 0.0);
    dva_td_run ode = simulate(f, DVA_TD_ODE, tol, 10.0, 100.0, 0.0);
    dva_td_run half = simulate(f, DVA_TD_ODE, tol / 2, 10.0, 100.0, 0.0);
    tu_assert_close(max_diff(&ex, &ode), 0.0, 10 * tol, "exact - ode");
    tu_assert_close(max_diff(&ex, &half), 0.0, 10 * tol / 2, "exact - ode/2");
    dva_td_summary a = summarise(f, &ode, 2.0, -1.0),
                   b = summarise(f, &half, 2.0, -1.0);
    for (int j = 0; j < f->nd; j++) {
        tu_assert_close(a.ctl[j].peak, b.ctl[j].peak, tol, "peak, tol/2");
        tu_assert_close(a.ctl[j].transient_peak, b.ctl[j].transient_peak, tol,
                        "start-up peak, tol/2");
        tu_assert_close(a.ctl[j].rms, b.ctl[j].rms, tol, "rms, tol/2");
    }
    dva_td_run_free(&ex);
    dva_td_run_free(&ode);
    dva_td_run_free(&half);
    unload(f);
}

/* Classical RK4's global error is O(h^4): at h = 1e-4 s and the 12.5 Hz
 * top mode, (w h)^4 ~ 4e-11 per radian of phase; and halving h cuts the
 * difference from the exact solution about 16-fold. */
static void test_rk4_converges_at_fourth_order(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    dva_td_run ex = simulate(f, DVA_TD_EXACT, 0, 5.0, 100.0, 0.0);
    dva_td_run a = simulate(f, DVA_TD_RK4, 2e-3, 5.0, 100.0, 0.0);
    dva_td_run b = simulate(f, DVA_TD_RK4, 1e-3, 5.0, 100.0, 0.0);
    double ea = max_diff(&ex, &a), eb = max_diff(&ex, &b);
    assert_true(ea > 0 && eb > 0);
    tu_assert_close(ea / eb, 16.0, 2.0, "RK4 error ratio at h and h/2");
    tu_assert_close(eb, 0.0, 1e-4, "RK4 error at 1 ms");
    dva_td_run_free(&ex);
    dva_td_run_free(&a);
    dva_td_run_free(&b);
    unload(f);
}

/* The raised-cosine onset: the two closed-form pieces against the ODE,
 * which integrates r(t) F cos(w t) itself. */
static void test_ramp_matches_ode(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    dva_td_run ex = simulate(f, DVA_TD_EXACT, 0, 8.0, 100.0, 1.7);
    dva_td_run ode = simulate(f, DVA_TD_ODE, 1e-10, 8.0, 100.0, 1.7);
    tu_assert_close(max_diff(&ex, &ode), 0.0, 1e-9, "ramped exact - ode");
    /* a slow ramp lowers the overshoot: less of the step reaches the
     * absorbers' modes */
    dva_td_run step = simulate(f, DVA_TD_EXACT, 0, 8.0, 100.0, 0.0);
    dva_td_summary r = summarise(f, &ex, 0, -1), s = summarise(f, &step, 0, -1);
    assert_true(r.ctl[f->n].transient_peak < s.ctl[f->n].transient_peak);
    dva_td_run_free(&ex);
    dva_td_run_free(&ode);
    dva_td_run_free(&step);
    unload(f);
}

/* ---- free response: energy -------------------------------------------- */

static double energy(const double *M, const double *K, const double *q,
                     const double *v, int n)
{
    double e = 0.0;
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++)
            e += 0.5 * (v[r] * M[r * n + c] * v[c] + q[r] * K[r * n + c] * q[c]);
    return e;
}

static void test_undamped_free_response_conserves_energy(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    double C0[DVA_MAX_DOF * DVA_MAX_DOF] = {0}, q0[DVA_MAX_DOF], v0[DVA_MAX_DOF];
    int nd = f->nd, nt = 2001;
    for (int j = 0; j < nd; j++) {
        q0[j] = 0.1 * (j + 1) * (j % 2 ? -1 : 1);
        v0[j] = 0.3 * j;
    }
    dva_td_linear s = {nd, f->M, f->K, C0, NULL, 0, 0.0, q0, v0};
    double *q = malloc(sizeof(double) * nt * nd), *v = malloc(sizeof(double) * nt * nd);
    double e0 = energy(f->M, f->K, q0, v0, nd), worst = 0.0;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_timedomain *td = f->td;
    assert_int_equal(dva_timedomain_set(td, &s, &ctx), DVA_OK);
    assert_true(isinf(dva_timedomain_decay_time(td)));
    dva_timedomain_sample(td, 0.0, 0.01, nt, q, v, nd);
    /* the modal coordinates rebuild the initial state, and nothing drifts */
    tu_assert_rel(q[0], q0[0], 1e-12, "initial angle");
    tu_assert_rel(v[nd - 1], v0[nd - 1], 1e-12, "initial rate");
    double e1 = energy(f->M, f->K, q, v, nd);
    tu_assert_rel(e1, e0, 1e-12, "initial energy");
    for (int i = 0; i < nt; i++)
        worst = fmax(worst, fabs(energy(f->M, f->K, q + i * nd, v + i * nd, nd) - e1));
    tu_assert_close(worst / e0, 0.0, 1e-12, "exact: relative energy drift");
    /* rk8pd: per-step error 1e-10 on every coordinate, ~2000 steps */
    assert_int_equal(dva_timedomain_integrate(&s, DVA_TD_ODE, 1e-10, 0.01, nt,
                                              q, v, nd, &ctx), DVA_OK);
    worst = 0.0;
    for (int i = 0; i < nt; i++)
        worst = fmax(worst, fabs(energy(f->M, f->K, q + i * nd, v + i * nd, nd) - e0));
    tu_assert_close(worst / e0, 0.0, 1e-8, "ode: relative energy drift");
    /* no decay: the start-up peak is undefined */
    double pk[DVA_MAX_DOF], tm[DVA_MAX_DOF];
    assert_int_equal(dva_timedomain_transient_peak(td, 0, 1, pk, tm, &ctx),
                     DVA_ECOMPUTE);
    free(q);
    free(v);
    unload(f);
}

/* ---- one degree of freedom from rest (textbook) ------------------------ */

/* m x'' + c x' + k x = F cos(w t), x(0) = x'(0) = 0 (Rao, Mechanical
 * Vibrations, sec. 3.6): x = X cos(w t - phi) + e^{-z wn t} (A cos wd t +
 * B sin wd t), X = F / |k - m w^2 + j c w|, phi = arg(k - m w^2 + j c w),
 * A = -X cos phi, B = (z wn A - X w sin phi) / wd. */
static double sdof(double m, double c, double k, double F, double w, double t)
{
    double wn = sqrt(k / m), z = c / (2 * sqrt(k * m)), wd = wn * sqrt(1 - z * z);
    double re = k - m * w * w, im = c * w;
    double X = F / hypot(re, im), phi = atan2(im, re);
    double A = -X * cos(phi), B = (z * wn * A - X * w * sin(phi)) / wd;
    return X * cos(w * t - phi) + exp(-z * wn * t) * (A * cos(wd * t) + B * sin(wd * t));
}

static void test_single_dof_matches_textbook(void **state)
{
    (void)state;
    const double m = 0.7, k = m * pow(2 * PI * 3.0, 2), c = 2 * 0.04 * sqrt(k * m),
                 F = 1.3, w = 2 * PI * 2.4;
    dva_excitation e = {.n_freq = 1, .omega = {w}};
    e.force[0][0] = F;
    dva_td_linear s = {1, &m, &k, &c, &e, 1, 0.0, NULL, NULL};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_timedomain *td = dva_timedomain_create(1, &ctx);
    assert_int_equal(dva_timedomain_set(td, &s, &ctx), DVA_OK);
    tu_assert_rel(dva_timedomain_decay_time(td), 1.0 / (0.04 * 2 * PI * 3.0),
                  1e-12, "decay time 1/(z wn)");
    double q[1001], peak = 0, tpk = 0, pk, tm;
    dva_timedomain_sample(td, 0.0, 0.002, 1001, q, NULL, 1);
    for (int i = 0; i < 1001; i++) {
        double t = 0.002 * i, want = sdof(m, c, k, F, w, t);
        tu_assert_close(q[i], want, 1e-12, "sampled x(t)");
        double x;
        dva_timedomain_state(td, t, &x, NULL);
        tu_assert_close(x, want, 1e-12, "x(t)");
    }
    /* the start-up peak against a fine brute-force scan of the textbook
     * formula (1 us over the 12 s until the transient has decayed) */
    for (double t = 0; t < 12.0; t += 1e-6) {
        double x = fabs(sdof(m, c, k, F, w, t));
        if (x > peak) {
            peak = x;
            tpk = t;
        }
    }
    assert_int_equal(dva_timedomain_transient_peak(td, 0, 1, &pk, &tm, &ctx), DVA_OK);
    tu_assert_rel(pk, peak, 1e-9, "start-up peak");
    tu_assert_close(tm, tpk, 2e-6, "its time");
    double xs;
    assert_int_equal(dva_timedomain_integrate(&s, DVA_TD_ODE, 1e-11, 0.01, 301,
                                              q, NULL, 1, &ctx), DVA_OK);
    dva_timedomain_state(td, 3.0, &xs, NULL);
    tu_assert_close(q[300], xs, 1e-8, "ode x(3 s)");
    dva_timedomain_destroy(td);
}

/* ---- the paper's dual: the start-up overshoot ---------------------------- */

/* Independent simulations from rest of the Table 3 dual give absorber 1
 * 74.7 deg at 1.84 s, 1.50 times its steady swing, absorber 2 1.41 times;
 * those figures are quoted to 3 digits and from another code, so 1 %. */
static void test_table3_dual_overshoot(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    double pk[2], tm[2];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_timedomain_absorber_peaks(f->td, f->sys, pk, tm, &ctx),
                     DVA_OK);
    tu_assert_rel(pk[0] * DEG, 74.7, 0.01, "absorber 1 start-up peak, deg");
    tu_assert_close(tm[0], 1.84, 0.02, "its time, s");
    tu_assert_rel(pk[0] / f->ss.peak[f->n], 1.50, 0.01, "absorber 1 ratio");
    tu_assert_rel(pk[1] / f->ss.peak[f->n + 1], 1.41, 0.01, "absorber 2 ratio");
    /* the slowest modes decay with time constants of about 3.9-4.2 s */
    tu_assert_close(dva_timedomain_decay_time(f->td), 4.05, 0.25, "decay time");
    /* the steady peaks of the closed form are response.c's */
    for (int j = 0; j < f->nd; j++)
        tu_assert_rel(dva_timedomain_steady_peak(f->td, j), f->ss.peak[j], 1e-9,
                      "steady peak");
    unload(f);
    f = load(PHYSICAL);
    assert_int_equal(dva_timedomain_absorber_peaks(f->td, f->sys, pk, tm, &ctx),
                     DVA_OK);
    tu_assert_rel(pk[0] / f->ss.peak[f->n], 1.31, 0.01, "physical dual ratio");
    unload(f);
}

/* A start-up too slow to scan is refused, not scanned for seconds: the
 * dual with a 450 m forearm (its slowest mode's time constant 1.2e6 s, the
 * fuzzers' kind of input) gives DVA_ECOMPUTE and says why; the bundled
 * dual's (4 s) is scanned (test_table3_dual_overshoot). */
static void test_slow_startup_refused(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(DUAL);
    p->arm.seg[dva_problem_segment(p, "forearm")].length = 450;
    dva_system *sys = tu_problem_system(p);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_timedomain *td = dva_timedomain_create(sys->arm.n_segments + sys->n_abs,
                                               &ctx);
    assert_non_null(td);
    double pk[2], tm[2];
    assert_int_equal(dva_timedomain_absorber_peaks(td, sys, pk, tm, &ctx),
                     DVA_ECOMPUTE);
    tu_assert_contains(dva_ctx_message(&ctx), "decays too slowly to scan");
    double tau = dva_timedomain_decay_time(td);
    assert_true(isfinite(tau) && tau > 1e5);
    dva_timedomain_destroy(td);
    free(sys);
    free(p);
}

/* The fast start-up peak against the maximum of a dense (10 kHz)
 * simulation, parabola-refined: 0.1 %, and the same time. */
static void test_fast_peak_matches_dense_simulation(void **state)
{
    (void)state;
    const char *files[] = {DUAL, PHYSICAL};
    for (int k = 0; k < 2; k++) {
        fixture *f = load(files[k]);
        double pk[DVA_MAX_ABSORBERS], tm[DVA_MAX_ABSORBERS];
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        dva_timedomain *td = f->td;
        assert_int_equal(dva_timedomain_absorber_peaks(td, f->sys, pk, tm, &ctx),
                         DVA_OK);
        dva_td_run run = simulate(f, DVA_TD_EXACT, 0, 30.0, 10000.0, 0.0);
        dva_td_summary s = summarise(f, &run, 0, -1);
        for (int i = 0; i < f->sys->n_abs; i++) {
            tu_assert_rel(pk[i], s.ctl[f->n + i].transient_peak, 1e-3, "peak");
            tu_assert_close(tm[i], s.ctl[f->n + i].transient_time, 1e-3, "time");
        }
        /* every DOF, the joints too (a different, faster swing) */
        double all[DVA_MAX_DOF], at[DVA_MAX_DOF];
        dva_td_linear lin = controlled(f);
        assert_int_equal(dva_timedomain_set(td, &lin, &ctx), DVA_OK);
        assert_int_equal(dva_timedomain_transient_peak(td, 0, f->nd, all, at, &ctx),
                         DVA_OK);
        for (int j = 0; j < f->nd; j++)
            tu_assert_rel(all[j], s.ctl[j].transient_peak, 1e-3, "DOF peak");
        dva_td_run_free(&run);
        unload(f);
    }
}

/* The start-up peak with the raised-cosine onset (two closed-form pieces,
 * which the scan and Newton's refinement both cross) against the maximum
 * of a dense (10 kHz) simulation of the same onset: 0.1 %, every DOF, for
 * onsets shorter and longer than the swings' build-up. */
static void test_ramped_peak_matches_dense_simulation(void **state)
{
    (void)state;
    const double ramps[] = {0.3, 1.3};
    fixture *f = load(DUAL);
    for (int k = 0; k < 2; k++) {
        double pk[DVA_MAX_DOF], tm[DVA_MAX_DOF];
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        dva_td_linear lin = controlled(f);
        lin.ramp_s = ramps[k];
        assert_int_equal(dva_timedomain_set(f->td, &lin, &ctx), DVA_OK);
        assert_int_equal(dva_timedomain_transient_peak(f->td, 0, f->nd, pk, tm,
                                                       &ctx), DVA_OK);
        dva_td_run run = simulate(f, DVA_TD_EXACT, 0, 30.0, 10000.0, ramps[k]);
        dva_td_summary s = summarise(f, &run, 0, -1);
        for (int j = 0; j < f->nd; j++) {
            tu_assert_rel(pk[j], s.ctl[j].transient_peak, 1e-3, "ramped peak");
            tu_assert_close(tm[j], s.ctl[j].transient_time, 1e-3, "its time");
        }
        dva_td_run_free(&run);
    }
    unload(f);
}

/* The start-up peak's time is a maximum of the swing: q' vanishes there
 * to rounding (1e-11 of the peak's rate scale w |q|), so the peak's slope
 * (Danskin) is taken at the stationary point, not at a Newton iterate a
 * rounding higher and up to 1e-10 s away from it. */
static void test_peak_time_is_stationary(void **state)
{
    (void)state;
    const char *files[] = {DUAL, PHYSICAL};
    for (int k = 0; k < 2; k++) {
        fixture *f = load(files[k]);
        double pk[DVA_MAX_ABSORBERS], tm[DVA_MAX_ABSORBERS], w = 0.0;
        double q[DVA_MAX_DOF], v[DVA_MAX_DOF];
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        assert_int_equal(dva_timedomain_absorber_peaks(f->td, f->sys, pk, tm,
                                                       &ctx), DVA_OK);
        for (int m = 0; m < f->sys->exc.n_freq; m++)
            w = fmax(w, f->sys->exc.omega[m]);
        for (int i = 0; i < f->sys->n_abs; i++) {
            dva_timedomain_state(f->td, tm[i], q, v);
            tu_assert_rel(fabs(q[f->n + i]), pk[i], 1e-14, "peak value");
            if (!(fabs(v[f->n + i]) <= 1e-11 * w * pk[i]))
                fail_msg("absorber %d: q' = %g at its peak time, against w q = %g",
                         i, v[f->n + i], w * pk[i]);
        }
        unload(f);
    }
}

/* A warm start (the modes of a system 5 % away, refined) and a cold one
 * (GSL's, polished alike) give the same start-up peaks to 1e-14 over 40
 * nearby systems (GSL's vectors alone: 4e-14 here, 4e-11 on the design
 * problem): an optimiser's result must not hang on which design a
 * workspace saw before. */
static void test_warm_and_cold_starts_agree(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    dva_system *sys = f->sys;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_timedomain *cold = dva_timedomain_create(sys->arm.n_segments + sys->n_abs,
                                                &ctx);
    assert_non_null(cold);
    double k0 = sys->pend[0].stiffness, c1 = sys->pend[1].damping, worst = 0;
    for (int t = 0; t < 40; t++) {
        double pw[DVA_MAX_ABSORBERS], tw[DVA_MAX_ABSORBERS],
            pc[DVA_MAX_ABSORBERS], tc[DVA_MAX_ABSORBERS];
        /* a scattered grid of stiffness and damping changes */
        double dk = 0.2 * ((t * 7 % 40) / 40.0 - 0.5),
               dc = 0.4 * ((t * 13 % 40) / 40.0 - 0.5);
        sys->pend[0].stiffness = k0 * (1 + dk + 0.05);
        assert_int_equal(dva_timedomain_absorber_peaks(f->td, sys, pw, tw, &ctx),
                         DVA_OK);
        sys->pend[0].stiffness = k0 * (1 + dk);
        sys->pend[1].damping = c1 * (1 + dc);
        assert_int_equal(dva_timedomain_absorber_peaks(f->td, sys, pw, tw, &ctx),
                         DVA_OK);
        dva_timedomain_destroy(cold);
        cold = dva_timedomain_create(sys->arm.n_segments + sys->n_abs, &ctx);
        assert_int_equal(dva_timedomain_absorber_peaks(cold, sys, pc, tc, &ctx),
                         DVA_OK);
        for (int i = 0; i < sys->n_abs; i++)
            worst = fmax(worst, fabs(pw[i] - pc[i]) / pc[i]);
        sys->pend[1].damping = c1;
    }
    sys->pend[0].stiffness = k0;
    if (!(worst <= 1e-14))
        fail_msg("warm and cold start-up peaks differ by %.3g (relative)", worst);
    dva_timedomain_destroy(cold);
    unload(f);
}

/* Pendulum i's parameter k of sys (mass, inertia, arm, stiffness, damping). */
static double *pendulum_param(dva_system *sys, int i, int k)
{
    dva_pendulum *p = &sys->pend[i];
    double *f[] = {&p->mass, &p->inertia, &p->arm, &p->stiffness, &p->damping};
    return f[k];
}

/* The start-up peaks' slopes in each parameter of each pendulum, from the
 * modes' Duhamel integrals (dva_timedomain_peak_sensitivity, dotted with
 * the system's matrices' derivative: central differences of the assembly,
 * exact to 1e-10 here), against central differences of two full searches
 * (relative step 1e-5: their error about 1e-8), to 1e-6 of the peak's
 * scale (peak over parameter). */
static void test_peak_slopes_match_full_search(void **state)
{
    (void)state;
    const char *files[] = {DUAL, PHYSICAL};
    for (int k = 0; k < 2; k++) {
        fixture *f = load(files[k]);
        dva_system *sys = f->sys;
        int n = sys->arm.n_segments + sys->n_abs, na = sys->n_abs;
        double pk[DVA_MAX_ABSORBERS], tm[DVA_MAX_ABSORBERS];
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        for (int i = 0; i < na; i++)
            for (int q = 0; q < 5; q++) {
                double *v = pendulum_param(sys, i, q), v0 = *v, h = 1e-5 * v0;
                if (v0 == 0)
                    continue; /* a point mass's inertia */
                double M[2][DVA_MAX_DOF * DVA_MAX_DOF], K[2][DVA_MAX_DOF * DVA_MAX_DOF],
                    C[2][DVA_MAX_DOF * DVA_MAX_DOF], dM[DVA_MAX_DOF * DVA_MAX_DOF],
                    dK[DVA_MAX_DOF * DVA_MAX_DOF], dC[DVA_MAX_DOF * DVA_MAX_DOF],
                    side[2][DVA_MAX_ABSORBERS], slope[DVA_MAX_ABSORBERS];
                for (int s = 0; s < 2; s++) {
                    *v = v0 + (s ? -h : h);
                    dva_model_assemble(&sys->arm, &sys->device, sys->pend, na,
                                       M[s], K[s], C[s]);
                    assert_int_equal(dva_timedomain_absorber_peaks(f->td, sys,
                                                                   side[s], tm,
                                                                   &ctx), DVA_OK);
                }
                *v = v0;
                for (int e = 0; e < n * n; e++) {
                    dM[e] = (M[0][e] - M[1][e]) / (2 * h);
                    dK[e] = (K[0][e] - K[1][e]) / (2 * h);
                    dC[e] = (C[0][e] - C[1][e]) / (2 * h);
                }
                assert_int_equal(dva_timedomain_absorber_peaks(f->td, sys, pk, tm,
                                                               &ctx), DVA_OK);
                dva_td_sensitivity sens[DVA_MAX_ABSORBERS];
                long before = tu_allocations();
                assert_int_equal(dva_timedomain_peak_sensitivity(f->td,
                                                                 sys->arm.n_segments,
                                                                 na, tm, NULL, sens,
                                                                 &ctx),
                                 DVA_OK);
                assert_int_equal(tu_allocations(), before);
                for (int b = 0; b < na; b++)
                    slope[b] = dva_td_sensitivity_dot(&sens[b], n, dM, dC, dK);
                for (int b = 0; b < na; b++) {
                    double fd = (side[0][b] - side[1][b]) / (2 * h);
                    tu_assert_close(slope[b], fd, 1e-6 * pk[b] / fabs(v0),
                                    "peak slope");
                }
            }
        unload(f);
    }
}

/* A sensitivity asked for some entries only (M alone, C and K alone,
 * both, none, in turn over the matrix) holds the full one's values there,
 * bit for bit, and 0 elsewhere. */
static void test_sensitivity_wanted_entries(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    dva_system *sys = f->sys;
    int na = sys->n_abs, n = sys->arm.n_segments + na;
    double pk[DVA_MAX_ABSORBERS], tm[DVA_MAX_ABSORBERS];
    unsigned char want[DVA_MAX_DOF * DVA_MAX_DOF];
    dva_td_sensitivity all[DVA_MAX_ABSORBERS], some[DVA_MAX_ABSORBERS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_timedomain_absorber_peaks(f->td, sys, pk, tm, &ctx), DVA_OK);
    for (int e = 0; e < n * n; e++)
        want[e] = (unsigned char)(e % 4); /* none, M, C and K, both */
    assert_int_equal(dva_timedomain_peak_sensitivity(f->td, sys->arm.n_segments,
                                                     na, tm, NULL, all, &ctx),
                     DVA_OK);
    assert_int_equal(dva_timedomain_peak_sensitivity(f->td, sys->arm.n_segments,
                                                     na, tm, want, some, &ctx),
                     DVA_OK);
    for (int b = 0; b < na; b++)
        for (int e = 0; e < n * n; e++) {
            int m = want[e] & DVA_TD_WANT_M, ck = want[e] & DVA_TD_WANT_CK;
            assert_true(some[b].M[e] == (m ? all[b].M[e] : 0.0));
            assert_true(some[b].C[e] == (ck ? all[b].C[e] : 0.0));
            assert_true(some[b].K[e] == (ck ? all[b].K[e] : 0.0));
            assert_true(!m || all[b].M[e] != 0.0); /* a real comparison */
        }
    unload(f);
}

static void test_absorber_peaks_do_not_allocate(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    double pk[2], tm[2];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    long before = tu_allocations();
    for (int i = 0; i < 20; i++) {
        f->sys->pend[0].stiffness *= 1.001;
        assert_int_equal(dva_timedomain_absorber_peaks(f->td, f->sys, pk, tm, &ctx),
                         DVA_OK);
    }
    assert_int_equal(tu_allocations(), before);
    unload(f);
}

/* ---- local peaks ---------------------------------------------------------- */

/* Over a late window the local peaks of two beating tones run between
 * the envelope's bounds, 2 max A - sum A and sum A (response.c). */
static void test_local_peaks_span_the_envelope(void **state)
{
    (void)state;
    fixture *f = load(DUAL);
    dva_td_run run = simulate(f, DVA_TD_EXACT, 0, 200.0, 1000.0, 0.0);
    dva_td_summary s = summarise(f, &run, 60.0, -1.0);
    for (int i = 0; i < f->sys->n_abs; i++) {
        const dva_td_dof_summary *d = &s.ctl[f->n + i];
        tu_assert_rel(d->lpk_max, f->ss.peak[f->n + i], 1e-3, "largest local peak");
        tu_assert_rel(d->lpk_min, f->ss.envmin[f->n + i], 2e-3, "smallest local peak");
        assert_true(d->lpk_min <= d->lpk_max && d->lpk_max <= d->peak);
    }
    dva_td_run_free(&run);
    unload(f);
}

/* ---- bad input ---------------------------------------------------------- */

static void test_rejects_bad_input(void **state)
{
    (void)state;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_null(dva_timedomain_create(0, &ctx));
    assert_int_equal(ctx.status, DVA_EINPUT);
    assert_null(dva_timedomain_create(DVA_MAX_DOF + 1, &ctx));
    dva_timedomain *td = dva_timedomain_create(2, &ctx);
    double M[4] = {1, 2, 2, 1}, K[4] = {1, 0, 0, 1}, C[4] = {0};
    dva_td_linear s = {2, M, K, C, NULL, 0, 0.0, NULL, NULL};
    assert_int_equal(dva_timedomain_set(td, &s, &ctx), DVA_ECOMPUTE); /* M indefinite */
    tu_assert_contains(ctx.msg, "positive definite");
    s.n = 3;
    assert_int_equal(dva_timedomain_set(td, &s, &ctx), DVA_EINPUT);
    s.n = 2;
    M[1] = M[2] = 0;
    s.ramp_s = -1;
    assert_int_equal(dva_timedomain_set(td, &s, &ctx), DVA_EINPUT);
    s.ramp_s = 0;
    assert_int_equal(dva_timedomain_set(td, &s, &ctx), DVA_OK);
    double pk[2], tm[2];
    assert_int_equal(dva_timedomain_transient_peak(td, 1, 2, pk, tm, &ctx), DVA_EINPUT);
    dva_timedomain_destroy(td);
    dva_timedomain_destroy(NULL);
    fixture *f = load(DUAL);
    dva_td_options o = dva_td_options_default();
    dva_td_run run;
    o.duration_s = 0;
    assert_int_equal(dva_timedomain_simulate(f->sys, &o, &run, &ctx), DVA_EINPUT);
    o = dva_td_options_default();
    o.method = DVA_TD_ODE;
    o.tol = 0;
    assert_int_equal(dva_timedomain_simulate(f->sys, &o, &run, &ctx), DVA_EINPUT);
    run = simulate(f, DVA_TD_EXACT, 0, 1.0, 100.0, 0.0);
    dva_td_summary sum;
    assert_int_equal(dva_timedomain_summarise(&run, &f->ss, 0.995, -1, &sum, &ctx),
                     DVA_EINPUT);
    dva_td_run_free(&run);
    dva_td_run_free(NULL);
    assert_int_equal(dva_td_method_find("rk4"), DVA_TD_RK4);
    assert_int_equal(dva_td_method_find("euler"), -1);
    unload(f);
}

/* One-sided response PSD of arm joint j (alone) at w: the groups add,
 * each (1/2)|Y|^2 g (random.h). */
static double arm_psd(dva_eval *ev, const dva_excitation *e, int j, double w)
{
    double complex x0[DVA_MAX_SEGMENTS];
    double s = 0.0;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    for (int k = 0; k < e->n_freq; k++) {
        assert_int_equal(dva_eval_solve(ev, w, e->force[k], x0, NULL, &ctx), DVA_OK);
        s += 0.5 * creal(x0[j] * conj(x0[j])) * dva_random_density(e, k, w);
    }
    return s;
}

/* Random tremor: the simulated arm's variance over a long run against
 * random.c's m0. The sample variance of a stationary Gaussian process
 * over T has variance (2/T) int R^2 dtau = (2 pi / T) int_0^inf S^2 dw
 * (Parseval; a random-phase realisation scatters less), so the mean of
 * 4 seeds is asked to agree within 4 of its standard deviations. */
static void test_random_variance_matches_m0(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(RANDOM);
    dva_system *sys = tu_problem_system(p);
    dva_eval *ev = tu_make_eval(sys);
    dva_response r;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_true(sys->exc.random);
    assert_int_equal(dva_eval_run(ev, &r, &ctx), DVA_OK);
    const double T = 180.0, skip = 20.0, rate = 40.0;
    const int n = sys->arm.n_segments, seeds = 4;
    double var[DVA_MAX_SEGMENTS] = {0};
    for (unsigned long seed = 1; seed <= (unsigned long)seeds; seed++) {
        dva_td_options o = {DVA_TD_EXACT, T + skip, rate, 0.0, 0.0, seed};
        dva_td_run run;
        assert_int_equal(dva_timedomain_simulate(sys, &o, &run, &ctx), DVA_OK);
        int i0 = (int)(skip * rate), m = run.n_t - i0;
        for (int j = 0; j < n; j++)
            for (int i = i0; i < run.n_t; i++)
                var[j] += run.q0[i * n + j] * run.q0[i * n + j] / m / seeds;
        dva_td_run_free(&run);
    }
    for (int j = 0; j < n; j++) {
        double m0 = 0.0, s2 = 0.0, dw = 1e-3;
        for (double w = 0.5 * dw; w < 80.0; w += dw) {
            double s = arm_psd(ev, &sys->exc, j, w);
            m0 += s * dw;
            s2 += s * s * dw;
        }
        tu_assert_rel(m0, r.mom0[j][0], 1e-4, "m0 by a fine sum");
        double sd = sqrt(2 * PI * s2 / T) / m0 / sqrt(seeds);
        tu_assert_rel(var[j], r.mom0[j][0], 4 * sd, "simulated variance");
        print_message("joint %d: variance %.4g, m0 %.4g, ratio %.4f (sd %.3f)\n",
                      j, var[j], r.mom0[j][0], var[j] / r.mom0[j][0], sd);
    }
    dva_eval_destroy(ev);
    free(sys);
    free(p);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_late_window_matches_steady_state),
        cmocka_unit_test(test_late_harmonic_fit_matches_complex_amplitudes),
        cmocka_unit_test(test_exact_matches_adaptive_ode),
        cmocka_unit_test(test_rk4_converges_at_fourth_order),
        cmocka_unit_test(test_ramp_matches_ode),
        cmocka_unit_test(test_ramped_peak_matches_dense_simulation),
        cmocka_unit_test(test_undamped_free_response_conserves_energy),
        cmocka_unit_test(test_single_dof_matches_textbook),
        cmocka_unit_test(test_table3_dual_overshoot),
        cmocka_unit_test(test_slow_startup_refused),
        cmocka_unit_test(test_fast_peak_matches_dense_simulation),
        cmocka_unit_test(test_peak_time_is_stationary),
        cmocka_unit_test(test_peak_slopes_match_full_search),
        cmocka_unit_test(test_sensitivity_wanted_entries),
        cmocka_unit_test(test_warm_and_cold_starts_agree),
        cmocka_unit_test(test_absorber_peaks_do_not_allocate),
        cmocka_unit_test(test_local_peaks_span_the_envelope),
        cmocka_unit_test(test_rejects_bad_input),
        cmocka_unit_test(test_random_variance_matches_m0),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
