/* Unit tests for dva/response.h (and the analysis figures built on it).
 * Expected values: Gebai 2016 Tables 5 and 7, closed-form receptances of a
 * one-segment arm derived by hand below, the test's own complex Gaussian
 * elimination on the paper's eq. (16)-(18) matrices, brute-force
 * time-domain sampling, and identities (superposition, phase rotation). */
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

#include <gsl/gsl_complex_math.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>

#include "dva/analysis.h"
#include "dva/problem.h"
#include "dva/response.h"

#include "testutil.h"

#define PI 3.14159265358979323846
#define DUAL DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg"

static void assert_cclose(double complex got, double complex want, double rel,
                          const char *what)
{
    double tol = rel * cabs(want);
    if (!(cabs(got - want) <= tol))
        fail_msg("%s: got %.15g%+.15gi, want %.15g%+.15gi (|diff| %.3g, tol "
                 "%.3g)", what, creal(got), cimag(got), creal(want),
                 cimag(want), cabs(got - want), tol);
}

static void run_eval(dva_eval *ev, dva_response *r)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_eval_run(ev, r, &ctx) != DVA_OK)
        fail_msg("dva_eval_run: %s", dva_ctx_message(&ctx));
}

/* ---- 1, 2: Tables 5 and 7 -------------------------------------------- */

static void test_table5_dual_reduction(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_analysis *a = tu_analyse(p);
    /* paper ranges, +- 1.5 points */
    const double lo[3] = {98.3, 97.0, 97.4}, hi[3] = {99.5, 97.3, 97.5};
    const char *joint[3] = {"shoulder", "elbow", "wrist"};
    for (int j = 0; j < 3; j++) {
        double r = a->resp.reduction[j];
        if (!(r >= lo[j] - 1.5 && r <= hi[j] + 1.5))
            fail_msg("%s reduction %.3f %% outside [%.1f, %.1f]", joint[j], r,
                     lo[j] - 1.5, hi[j] + 1.5);
    }
    free(a);
    free(p);
}

static void test_table7_dual_angles(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_analysis *a = tu_analyse(p);
    const double deg = 180.0 / PI;
    tu_assert_close(a->abs[0].angle_envmin * deg, 49.43, 1.5, "absorber 1 min");
    tu_assert_close(a->abs[0].angle_peak * deg, 49.96, 1.5, "absorber 1 max");
    tu_assert_close(a->abs[1].angle_envmin * deg, 43.00, 1.5, "absorber 2 min");
    tu_assert_close(a->abs[1].angle_peak * deg, 43.53, 1.5, "absorber 2 max");
    /* the analysis's figures are the response's absorber DOFs */
    assert_true(a->abs[0].angle_peak == a->resp.peak[3]);
    assert_true(a->abs[1].angle_envmin == a->resp.envmin[4]);
    free(a);
    free(p);
}

/* ---- 3: one segment, one absorber, closed form -------------------------- */

/* segment, muscle, device and absorber of the one-segment system */
static const double S_m = 1.2, S_Ic = 0.015, S_L = 0.40, S_c = 0.17;
static const double S_k1 = 60.0, S_c1 = 0.12;
static const double S_md = 0.05, S_p = 0.30;
static const double S_ma = 0.08, S_a = 0.06, S_Ia = 2.0e-5, S_ka = 0.35,
                    S_ca = 7.0e-5;

static void one_segment_system(dva_system *s)
{
    memset(s, 0, sizeof *s);
    dva_arm *arm = &s->arm;
    arm->form = &dva_formulation_rigid_body;
    arm->n_segments = 1;
    snprintf(arm->seg[0].name, sizeof arm->seg[0].name, "upper_arm");
    snprintf(arm->seg[0].joint, sizeof arm->seg[0].joint, "shoulder");
    arm->seg[0].mass = S_m;
    arm->seg[0].inertia = S_Ic;
    arm->seg[0].length = S_L;
    arm->seg[0].com = S_c;
    arm->posture[0] = 0.0;
    arm->n_muscles = 1;
    snprintf(arm->mus[0].name, sizeof arm->mus[0].name, "shoulder");
    arm->mus[0].first = 0;
    arm->mus[0].count = 1;
    arm->mus[0].stiffness = S_k1;
    arm->mus[0].damping = S_c1;
    s->device.present = 1;
    s->device.segment = 0;
    s->device.position = S_p;
    s->device.mass = S_md;
    s->n_abs = 1;
    s->pend[0].segment = 0;
    s->pend[0].position = S_p;
    s->pend[0].mass = S_ma;
    s->pend[0].arm = S_a;
    s->pend[0].inertia = S_Ia;
    s->pend[0].stiffness = S_ka;
    s->pend[0].damping = S_ca;
    s->exc.n_freq = 1;
    s->exc.omega[0] = 2 * PI * 3.0;
    s->exc.force[0][0] = 1.0;
}

/* Hand-derived receptance of the 2-DOF system (posture 0: every point at
 * distance r along the segment moves with velocity r th1' normal to it, the
 * absorber mass with (p + a) th1' + a th_a'):
 *   J = Ic + m c^2 + md p^2 + ma (p+a)^2 + Ia,
 *   M12 = ma a (p+a) + Ia, M22 = ma a^2 + Ia,
 *   [k1 - w^2 J + j w c1,  -w^2 M12          ] [X1]   [F]
 *   [-w^2 M12,             ka - w^2 M22 + jwca] [Xa] = [0]. */
static void closed_form(double w, double complex F, double complex *X1,
                        double complex *Xa, double complex *X0)
{
    double J = S_Ic + S_m * S_c * S_c + S_md * S_p * S_p
             + S_ma * (S_p + S_a) * (S_p + S_a) + S_Ia;
    double M12 = S_ma * S_a * (S_p + S_a) + S_Ia;
    double M22 = S_ma * S_a * S_a + S_Ia;
    double complex d11 = S_k1 - w * w * J + I * w * S_c1;
    double complex d22 = S_ka - w * w * M22 + I * w * S_ca;
    double complex det = d11 * d22 - (w * w * M12) * (w * w * M12);
    *X1 = F * d22 / det;
    *Xa = F * (w * w * M12) / det;
    *X0 = F / (S_k1 - w * w * (S_Ic + S_m * S_c * S_c) + I * w * S_c1);
}

static void test_one_segment_closed_form(void **state)
{
    (void)state;
    dva_system *s = malloc(sizeof *s);
    one_segment_system(s);
    dva_eval *ev = tu_make_eval(s);
    double J0 = S_Ic + S_m * S_c * S_c;
    double w_arm = sqrt(S_k1 / J0);                        /* arm alone */
    double w_abs = sqrt(S_ka / (S_ma * S_a * S_a + S_Ia)); /* absorber */
    const double ws[] = {0.3 * w_arm, w_arm, w_abs, 0.999 * w_abs,
                         1.7 * w_arm, 2 * PI * 0.2, 2 * PI * 11.0};
    const double complex F = 0.8 * cexp(I * 0.4);
    for (size_t i = 0; i < sizeof ws / sizeof *ws; i++) {
        double complex x0[1], x[2], X1, Xa, X0;
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        assert_int_equal(dva_eval_solve(ev, ws[i], &F, x0, x, &ctx), DVA_OK);
        closed_form(ws[i], F, &X1, &Xa, &X0);
        assert_cclose(x[0], X1, 1e-10, "X1");
        assert_cclose(x[1], Xa, 1e-10, "Xa");
        assert_cclose(x0[0], X0, 1e-10, "X0");
        /* either output may be NULL */
        double complex y[2];
        assert_int_equal(dva_eval_solve(ev, ws[i], &F, NULL, y, &ctx), DVA_OK);
        assert_cclose(y[1], Xa, 1e-10, "Xa (x0 NULL)");
        assert_int_equal(dva_eval_solve(ev, ws[i], &F, x0, NULL, &ctx), DVA_OK);
        assert_cclose(x0[0], X0, 1e-10, "X0 (x NULL)");
    }
    dva_eval_destroy(ev);
    free(s);
}

/* Changing the absorber in place (dva_eval_system) is seen by the next
 * solve: a softer absorber follows the same closed form with new k_a. */
static void test_eval_system_in_place_change(void **state)
{
    (void)state;
    dva_system *s = malloc(sizeof *s);
    one_segment_system(s);
    dva_eval *ev = tu_make_eval(s);
    dva_system *es = dva_eval_system(ev);
    assert_non_null(es);
    es->pend[0].stiffness = 2 * S_ka;
    double w = 2 * PI * 2.5;
    double complex F = 1.0, x[2];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_eval_solve(ev, w, &F, NULL, x, &ctx), DVA_OK);
    double J = S_Ic + S_m * S_c * S_c + S_md * S_p * S_p
             + S_ma * (S_p + S_a) * (S_p + S_a) + S_Ia;
    double M12 = S_ma * S_a * (S_p + S_a) + S_Ia;
    double M22 = S_ma * S_a * S_a + S_Ia;
    double complex d11 = S_k1 - w * w * J + I * w * S_c1;
    double complex d22 = 2 * S_ka - w * w * M22 + I * w * S_ca;
    double complex det = d11 * d22 - pow(w * w * M12, 2);
    assert_cclose(x[0], F * d22 / det, 1e-10, "X1");
    assert_cclose(x[1], F * w * w * M12 / det, 1e-10, "Xa");
    dva_eval_destroy(ev);
    free(s);
}

/* ---- 4: peak / envelope / rms ------------------------------------------ */

static void test_summary_definitions(void **state)
{
    (void)state;
    double pk, em, rms;
    const double a2[2] = {3.0, 1.0};
    dva_response_summary(a2, 2, &pk, &em, &rms);
    tu_assert_close(pk, 4.0, 1e-15, "peak 2");
    tu_assert_close(em, 2.0, 1e-15, "envmin 2");
    tu_assert_close(rms, sqrt(5.0), 1e-15, "rms 2");
    const double a3[3] = {1.0, 2.0, 4.0};      /* 2 max - sum = 1 */
    dva_response_summary(a3, 3, &pk, &em, &rms);
    tu_assert_close(pk, 7.0, 1e-15, "peak 3");
    tu_assert_close(em, 1.0, 1e-15, "envmin 3");
    tu_assert_close(rms, sqrt(21.0 / 2), 1e-15, "rms 3");
    const double b3[3] = {2.0, 2.0, 3.0};      /* 2 max - sum = -1 -> 0 */
    dva_response_summary(b3, 3, &pk, &em, &rms);
    tu_assert_close(pk, 7.0, 1e-15, "peak 3b");
    tu_assert_close(em, 0.0, 0.0, "envmin 3b");
    tu_assert_close(rms, sqrt(17.0 / 2), 1e-15, "rms 3b");
    const double a1[1] = {2.5};
    dva_response_summary(a1, 1, &pk, &em, &rms);
    tu_assert_close(pk, 2.5, 0, "peak 1");
    tu_assert_close(em, 2.5, 0, "envmin 1");
    tu_assert_close(rms, 2.5 / sqrt(2.0), 1e-14, "rms 1");
    const double eq[2] = {1.5, 1.5};
    dva_response_summary(eq, 2, &pk, &em, &rms);
    tu_assert_close(em, 0.0, 0, "envmin equal");
}

/* Two incommensurate harmonics on the one-segment system: dva_eval_run's
 * summaries against the closed form and a time-domain sampling. */
static void test_two_harmonics_time_domain(void **state)
{
    (void)state;
    dva_system *s = malloc(sizeof *s);
    one_segment_system(s);
    double w1 = 2 * PI * 3.0, w2 = w1 * sqrt(3.0);
    s->exc.n_freq = 2;
    s->exc.omega[0] = w1;
    s->exc.omega[1] = w2;
    s->exc.force[0][0] = 1.0;
    s->exc.force[1][0] = 0.6 * cexp(I * 1.1);
    dva_eval *ev = tu_make_eval(s);
    dva_response *r = malloc(sizeof *r);
    run_eval(ev, r);
    assert_int_equal(r->n_arm, 1);
    assert_int_equal(r->n_dof, 2);
    assert_int_equal(r->n_freq, 2);

    double complex X[2][2], X0[2];
    closed_form(w1, s->exc.force[0][0], &X[0][0], &X[0][1], &X0[0]);
    closed_form(w2, s->exc.force[1][0], &X[1][0], &X[1][1], &X0[1]);
    for (int j = 0; j < 2; j++) {
        double A1 = cabs(X[0][j]), A2 = cabs(X[1][j]);
        tu_assert_close(r->peak[j], A1 + A2, 1e-10 * (A1 + A2), "peak");
        tu_assert_close(r->envmin[j], fabs(A1 - A2), 1e-10 * (A1 + A2), "envmin");
        tu_assert_close(r->rms[j], sqrt((A1 * A1 + A2 * A2) / 2),
                        1e-10 * (A1 + A2), "rms");
    }
    double B1 = cabs(X0[0]), B2 = cabs(X0[1]);
    tu_assert_close(r->peak0[0], B1 + B2, 1e-10 * (B1 + B2), "peak0");
    tu_assert_close(r->envmin0[0], fabs(B1 - B2), 1e-10 * (B1 + B2), "envmin0");
    tu_assert_close(r->rms0[0], sqrt((B1 * B1 + B2 * B2) / 2), 1e-10 * (B1 + B2),
                    "rms0");

    /* brute force: x(t) = Re(X1 e^{j w1 t}) + Re(X2 e^{j w2 t}) */
    for (int j = 0; j < 2; j++) {
        double complex Y1 = r->X[0][j], Y2 = r->X[1][j];
        double T = 300.0, dt = 2e-4, sum2 = 0, xmax = 0, envlo = INFINITY;
        long n = (long)(T / dt);
        for (long i = 0; i < n; i++) {
            double t = i * dt;
            double complex z = Y1 * cexp(I * w1 * t) + Y2 * cexp(I * w2 * t);
            double x = creal(z);
            sum2 += x * x;
            xmax = fmax(xmax, fabs(x));
            envlo = fmin(envlo, cabs(z)); /* analytic-signal envelope */
        }
        double pk = r->peak[j];
        tu_assert_close(sqrt(sum2 / n), r->rms[j], 2e-3 * r->rms[j], "rms(t)");
        assert_true(xmax <= pk * (1 + 1e-12));
        tu_assert_close(xmax, pk, 2e-3 * pk, "max|x(t)|");
        tu_assert_close(envlo, r->envmin[j], 2e-3 * pk, "min envelope(t)");
    }
    free(r);
    dva_eval_destroy(ev);
    free(s);
}

/* ---- 5: reduction, and the dual problem by a second solver ------------- */

/* Gaussian elimination with partial pivoting, n <= 8, A row-major. */
static void csolve_test(int n, double complex *A, double complex *b)
{
    for (int k = 0; k < n; k++) {
        int piv = k;
        for (int r = k + 1; r < n; r++)
            if (cabs(A[r * n + k]) > cabs(A[piv * n + k]))
                piv = r;
        if (piv != k) {
            for (int c = 0; c < n; c++) {
                double complex t = A[k * n + c];
                A[k * n + c] = A[piv * n + c];
                A[piv * n + c] = t;
            }
            double complex t = b[k];
            b[k] = b[piv];
            b[piv] = t;
        }
        for (int r = k + 1; r < n; r++) {
            double complex f = A[r * n + k] / A[k * n + k];
            for (int c = k; c < n; c++)
                A[r * n + c] -= f * A[k * n + c];
            b[r] -= f * b[k];
        }
    }
    for (int k = n - 1; k >= 0; k--) {
        for (int c = k + 1; c < n; c++)
            b[k] -= A[k * n + c] * b[c];
        b[k] /= A[k * n + k];
    }
}

/* Eq. (16)-(18) for the bundled dual problem, written out (numbers copied
 * from gebai2016-dual.cfg); n = 3 gives the arm alone (no device). */
static void paper_matrices(int n, double *M, double *K, double *C)
{
    const double m1 = 2.070, I1 = 0.0228, l1 = 0.34280, a1 = 0.14946;
    const double m2 = 1.160, I2 = 0.0082, l2 = 0.31113, a2 = 0.13379;
    const double m4 = 0.540, I4 = 0.0012, a4 = 0.08379;
    double m3 = 0.052, l3 = 0.2007;
    const double la = 0.2007;
    double ma1 = 0.105239, a3 = 0.0776, ka1 = 0.3184;
    double ma2 = 0.085044, a5 = 0.0531, ka2 = 0.2662;
    if (n == 3)
        m3 = ma1 = ma2 = 0;
    double M11 = (I1 + m1 * a1 * a1) + (I2 + m2 * a2 * a2) + m2 * l1 * l1
               + m3 * (l1 * l1 + l3 * l3)
               + m4 * (l1 * l1 + l2 * l2 + a4 * a4 + 2 * l2 * a4)
               + ma1 * (l1 * l1 + la * la + a3 * a3 + 2 * la * a3)
               + ma2 * (l1 * l1 + la * la + a5 * a5 + 2 * la * a5);
    double M12 = (I2 + m2 * a2 * a2) + m3 * l3 * l3
               + m4 * (l2 * l2 + a4 * a4 + 2 * l2 * a4)
               + ma1 * (la * la + a3 * a3 + 2 * la * a3)
               + ma2 * (la * la + a5 * a5 + 2 * la * a5);
    double M13 = m4 * (a4 * a4 + l2 * a4), M14 = ma1 * (a3 * a3 + la * a3),
           M15 = ma2 * (a5 * a5 + la * a5);
    const double M5[25] = {
        M11, M12, M13, M14, M15,
        M12, M12, M13, M14, M15,
        M13, M13, I4 + m4 * a4 * a4, 0, 0,
        M14, M14, 0, ma1 * a3 * a3, 0,
        M15, M15, 0, 0, ma2 * a5 * a5};
    const double K5[25] = {
        220, 40, 0, 0, 0,
        40, 110, 0, 0, 0,
        0, 0, 10, 0, 0,
        0, 0, 0, ka1, 0,
        0, 0, 0, 0, ka2};
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++) {
            M[r * n + c] = M5[r * 5 + c];
            K[r * n + c] = K5[r * 5 + c];
            /* c = beta k: 0.002 for the arm muscles except 0.001 wrist,
             * 0.0002 for the absorbers */
            double beta = r >= 3 ? 0.0002 : r == 2 ? 0.001 : 0.002;
            C[r * n + c] = beta * K5[r * 5 + c];
        }
}

static void paper_response(int n, double w, const double complex *F,
                           double complex *X)
{
    double M[25], K[25], C[25];
    double complex A[25];
    paper_matrices(n, M, K, C);
    for (int i = 0; i < n * n; i++)
        A[i] = K[i] - w * w * M[i] + I * w * C[i];
    for (int i = 0; i < n; i++)
        X[i] = i < 3 ? F[i] : 0;
    csolve_test(n, A, X);
}

static void test_dual_against_second_solver(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_analysis *a = tu_analyse(p);
    const dva_response *r = &a->resp;
    assert_int_equal(r->n_arm, 3);
    assert_int_equal(r->n_dof, 5);
    assert_int_equal(r->n_freq, 2);
    /* eq. (27): 1 N m at shoulder and elbow at each of eq. (20)'s first two
     * frequencies */
    tu_assert_close(a->exc_hz[0], 3.564, 0.001, "exc 1");
    tu_assert_close(a->exc_hz[1], 5.296, 0.001, "exc 2");
    for (int k = 0; k < 2; k++) {
        assert_cclose(a->sys.exc.force[k][0], 1.0, 1e-15, "F shoulder");
        assert_cclose(a->sys.exc.force[k][1], 1.0, 1e-15, "F elbow");
        assert_true(a->sys.exc.force[k][2] == 0.0);
    }
    double pk[5] = {0}, pk0[3] = {0};
    for (int k = 0; k < 2; k++) {
        const double complex F[3] = {1.0, 1.0, 0.0};
        double complex X[5], X0[3];
        double w = a->sys.exc.omega[k];
        paper_response(5, w, F, X);
        paper_response(3, w, F, X0);
        for (int j = 0; j < 5; j++) {
            assert_cclose(r->X[k][j], X[j], 1e-9, "X");
            pk[j] += cabs(X[j]);
        }
        for (int j = 0; j < 3; j++) {
            assert_cclose(r->X0[k][j], X0[j], 1e-9, "X0");
            pk0[j] += cabs(X0[j]);
        }
    }
    for (int j = 0; j < 5; j++)
        tu_assert_close(r->peak[j], pk[j], 1e-9 * pk[j], "peak");
    for (int j = 0; j < 3; j++) {
        tu_assert_close(r->peak0[j], pk0[j], 1e-9 * pk0[j], "peak0");
        double red = 100.0 * (pk0[j] - pk[j]) / pk0[j];
        tu_assert_close(r->reduction[j], red, 1e-7, "reduction (second solver)");
        /* eq. (39) from the response's own peaks */
        tu_assert_close(r->reduction[j],
                        100.0 * (r->peak0[j] - r->peak[j]) / r->peak0[j], 1e-12,
                        "reduction identity");
    }
    free(a);
    free(p);
}

static void test_no_absorbers_no_reduction(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_system *s = tu_problem_system(p);
    s->n_abs = 0; /* device still "present": it comes only with absorbers */
    dva_eval *ev = tu_make_eval(s);
    dva_response *r = malloc(sizeof *r);
    run_eval(ev, r);
    assert_int_equal(r->n_dof, 3);
    for (int j = 0; j < 3; j++) {
        tu_assert_close(r->peak[j], r->peak0[j], 1e-12 * r->peak0[j], "peak");
        tu_assert_close(r->envmin[j], r->envmin0[j], 1e-12 * r->peak0[j], "envmin");
        tu_assert_close(r->rms[j], r->rms0[j], 1e-12 * r->peak0[j], "rms");
        tu_assert_close(r->reduction[j], 0.0, 1e-9, "reduction");
        for (int k = 0; k < r->n_freq; k++)
            assert_cclose(r->X[k][j], r->X0[k][j], 1e-12, "X = X0");
    }
    free(r);
    dva_eval_destroy(ev);
    free(s);
    free(p);
}

/* ---- inline problems: the dual file's arm with a chosen excitation ------ */

static char *problem_text(const char *excitation, const char *absorbers)
{
    static char buf[8192];
    int n = snprintf(buf, sizeof buf,
        "name = \"inline\";\n"
        TU_GEBAI2016_ARM
        "excitation = (\n%s\n);\n"
        "%s",
        excitation, absorbers);
    assert_true(n > 0 && (size_t)n < sizeof buf);
    return buf;
}

static const char dual_absorbers[] =
    "device = { segment = \"forearm\"; position = 0.2007; mass = 0.052; };\n"
    "absorbers = (\n"
    "  { name = \"absorber1\"; segment = \"forearm\"; position = 0.2007;\n"
    "    pendulum = { mass = 0.105239; arm = 0.0776; stiffness = 0.3184; beta = 0.0002; }; },\n"
    "  { name = \"absorber2\"; segment = \"forearm\"; position = 0.2007;\n"
    "    pendulum = { mass = 0.085044; arm = 0.0531; stiffness = 0.2662; beta = 0.0002; }; }\n"
    ");\n";

/* The inline text reproduces the bundled file's system exactly. */
static void test_inline_matches_file(void **state)
{
    (void)state;
    dva_problem *p = tu_parse_problem(problem_text(
        "{ joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode1\"; },\n"
        "{ joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\"; },\n"
        "{ joint = \"elbow\";    amplitude = 1.0; frequency = \"mode1\"; },\n"
        "{ joint = \"elbow\";    amplitude = 1.0; frequency = \"mode2\"; }",
        dual_absorbers), "inline.cfg");
    dva_problem *q = tu_load_problem(DUAL);
    dva_analysis *a = tu_analyse(p), *b = tu_analyse(q);
    for (int j = 0; j < 5; j++)
        assert_true(a->resp.peak[j] == b->resp.peak[j]);
    free(a);
    free(b);
    free(q);
    free(p);
}

/* ---- 6: excitation grouping -------------------------------------------- */

static void test_same_frequency_opposite_phase_cancels(void **state)
{
    (void)state;
    dva_problem *p = tu_parse_problem(problem_text(
        "{ joint = \"elbow\"; amplitude = 1.0; frequency = 4.0; },\n"
        "{ joint = \"elbow\"; amplitude = 1.0; frequency = 4.0; phase_deg = 180.0; }",
        dual_absorbers), "inline.cfg");
    dva_system *s = tu_problem_system(p);
    assert_int_equal(s->exc.n_freq, 1);
    tu_assert_close(s->exc.omega[0], 2 * PI * 4.0, 1e-12, "omega");
    /* 1 + e^{j pi} = 0 up to sin(pi) in double */
    assert_true(cabs(s->exc.force[0][1]) < 1e-15);
    dva_eval *ev = tu_make_eval(s);
    dva_response *r = malloc(sizeof *r);
    run_eval(ev, r);
    /* a 1 N m moment at 4 Hz moves the joints by ~1e-2 rad; the residual
     * moment ~1.2e-16 N m moves them by ~1e-18 rad */
    for (int j = 0; j < 5; j++)
        assert_true(r->peak[j] < 1e-14);
    for (int j = 0; j < 3; j++)
        assert_true(r->peak0[j] < 1e-14);
    free(r);
    dva_eval_destroy(ev);
    free(s);
    free(p);
}

static void test_same_frequency_different_joints_superpose(void **state)
{
    (void)state;
    dva_problem *p = tu_parse_problem(problem_text(
        "{ joint = \"shoulder\"; amplitude = 1.0; frequency = 4.2; },\n"
        "{ joint = \"elbow\"; amplitude = 0.7; frequency = 4.2; phase_deg = 30.0; },\n"
        "{ joint = \"wrist\"; amplitude = 0.2; frequency = 6.5; }",
        dual_absorbers), "inline.cfg");
    dva_system *s = tu_problem_system(p);
    assert_int_equal(s->exc.n_freq, 2);
    const double complex Fc[3] = {1.0, 0.7 * cexp(I * PI / 6), 0.0};
    for (int j = 0; j < 3; j++)
        assert_cclose(s->exc.force[0][j], Fc[j], 1e-15, "grouped force");
    dva_eval *ev = tu_make_eval(s);
    dva_response *r = malloc(sizeof *r);
    run_eval(ev, r);
    const double complex F1[3] = {1.0, 0, 0},
                         F2[3] = {0, 0.7 * cexp(I * PI / 6), 0},
                         Fw[3] = {0, 0, 0.2};
    double complex x1[5], x2[5], xc[5], xw[5], x01[3], x02[3];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    double w = 2 * PI * 4.2;
    assert_int_equal(dva_eval_solve(ev, w, F1, x01, x1, &ctx), DVA_OK);
    assert_int_equal(dva_eval_solve(ev, w, F2, x02, x2, &ctx), DVA_OK);
    assert_int_equal(dva_eval_solve(ev, w, Fc, NULL, xc, &ctx), DVA_OK);
    assert_int_equal(dva_eval_solve(ev, 2 * PI * 6.5, Fw, NULL, xw, &ctx),
                     DVA_OK);
    /* the paper's matrices and the test's own solver: second method */
    double complex xp[5];
    paper_response(5, w, Fc, xp);
    for (int j = 0; j < 5; j++) {
        assert_cclose(r->X[0][j], x1[j] + x2[j], 1e-12, "superposition");
        assert_cclose(r->X[0][j], xc[j], 1e-12, "combined force");
        assert_cclose(r->X[0][j], xp[j], 1e-9, "second solver");
        assert_cclose(r->X[1][j], xw[j], 1e-12, "second frequency");
        double A1 = cabs(x1[j] + x2[j]), A2 = cabs(xw[j]);
        tu_assert_close(r->peak[j], A1 + A2, 1e-12 * (A1 + A2), "peak");
    }
    for (int j = 0; j < 3; j++)
        assert_cclose(r->X0[0][j], x01[j] + x02[j], 1e-12, "X0 superposition");
    free(r);
    dva_eval_destroy(ev);
    free(s);
    free(p);
}

/* ---- 7: no allocation in dva_eval_run / dva_eval_solve ----------------- */

static void *volatile sink;

static void test_eval_run_does_not_allocate(void **state)
{
    (void)state;
    /* the counter sees allocations at all (so this test can fail) */
    long before = tu_allocations();
    sink = malloc(24);
    free(sink);
    assert_true(tu_allocations() > before);

    dva_problem *p = tu_load_problem(DUAL);
    dva_system *s = tu_problem_system(p);
    dva_response *r = malloc(sizeof *r);
    before = tu_allocations();
    dva_eval *ev = tu_make_eval(s);
    assert_true(tu_allocations() > before); /* the workspace itself: seen */
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    double complex F[3] = {1, 1, 0}, x0[3], x[5];
    before = tu_allocations();
    for (int i = 0; i < 50; i++) {
        dva_system *es = dva_eval_system(ev);
        es->pend[0].stiffness = 0.3184 * (1 + 0.001 * i);
        assert_int_equal(dva_eval_run(ev, r, &ctx), DVA_OK);
        assert_int_equal(dva_eval_solve(ev, 2 * PI * 4.0, F, x0, x, &ctx),
                         DVA_OK);
    }
    long during = tu_allocations() - before;
    assert_int_equal(during, 0);
    dva_eval_destroy(ev);
    free(r);
    free(s);
    free(p);
}

/* ---- 7b: the solver against GSL's complex LU ---------------------------- */

/* dva's own elimination against gsl_linalg_complex_LU_decomp/solve on the
 * dual system, built here from dva_model_assemble, at frequencies around
 * every resonance (the controlled system's five natural frequencies,
 * computed here from the assembled M and K, and the paper's eq. (20) arm
 * modes, each also 1 % either side) and with a complex right-hand side. */
static void test_solver_matches_gsl_lu(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_system *s = tu_problem_system(p);
    dva_eval *ev = tu_make_eval(s);
    double M[25], K[25], C[25];
    dva_model_assemble(&s->arm, &s->device, s->pend, s->n_abs, M, K, C);
    gsl_matrix_complex *A = gsl_matrix_complex_alloc(5, 5);
    gsl_vector_complex *b = gsl_vector_complex_alloc(5), *x = gsl_vector_complex_alloc(5);
    gsl_permutation *perm = gsl_permutation_alloc(5);
    double complex F[3] = {1.0 - 0.5 * I, 0.25 + 2.0 * I, -0.75};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    double ctl[5], hz[2 + 3 * 7];
    size_t n_hz = 0;
    assert_int_equal(dva_model_natural_frequencies(M, K, 5, ctl, NULL, &ctx),
                     DVA_OK);
    const double arm_hz[2] = {3.564, 5.296}; /* eq. (20) */
    hz[n_hz++] = 0.5;
    hz[n_hz++] = 30.0;
    for (int m = 0; m < 7; m++) {
        double f0 = m < 5 ? ctl[m] : arm_hz[m - 5];
        hz[n_hz++] = f0;
        hz[n_hz++] = 0.99 * f0;
        hz[n_hz++] = 1.01 * f0;
    }
    /* the resonances lie inside the probed range */
    assert_true(ctl[0] > 0.5 && ctl[4] < 30.0);
    for (size_t k = 0; k < n_hz; k++) {
        double w = 2 * PI * hz[k];
        double complex xd[5];
        int sig;
        for (int r = 0; r < 5; r++) {
            for (int c = 0; c < 5; c++)
                gsl_matrix_complex_set(A, r, c, gsl_complex_rect(
                    K[r * 5 + c] - w * w * M[r * 5 + c], w * C[r * 5 + c]));
            double complex f = r < 3 ? F[r] : 0;
            gsl_vector_complex_set(b, r, gsl_complex_rect(creal(f), cimag(f)));
        }
        assert_int_equal(gsl_linalg_complex_LU_decomp(A, perm, &sig), GSL_SUCCESS);
        assert_int_equal(gsl_linalg_complex_LU_solve(A, perm, b, x), GSL_SUCCESS);
        assert_int_equal(dva_eval_solve(ev, w, F, NULL, xd, &ctx), DVA_OK);
        for (int r = 0; r < 5; r++) {
            gsl_complex g = gsl_vector_complex_get(x, r);
            double complex gx = GSL_REAL(g) + I * GSL_IMAG(g);
            assert_true(cabs(xd[r] - gx) <= 1e-11 * cabs(gx) + 1e-300);
        }
    }
    gsl_permutation_free(perm);
    gsl_vector_complex_free(x);
    gsl_vector_complex_free(b);
    gsl_matrix_complex_free(A);
    dva_eval_destroy(ev);
    free(s);
    free(p);
}

/* The Schur route of dva_complex_solve_leaves against GSL's complex LU on
 * Q(lam) = lam^2 M + lam C + K of the dual system (its two absorbers and
 * the palm are mutually uncoupled, so 1, 2 or 3 leaves) at complex lam
 * near each of its modes, as the time domain's Newton meets them, and on
 * a matrix without symmetry; then its refusals, which leave b as it was. */
static void assert_solves_like_gsl(const double complex *A, int n, int m)
{
    double complex b[5], x[5], want[5];
    for (int r = 0; r < n; r++)
        b[r] = x[r] = (r + 1.0) - (0.5 * r) * I;
    tu_gsl_solve(A, b, n, want);
    assert_int_equal(dva_complex_solve_leaves(A, x, n, m), 0);
    double big = 0.0;
    for (int r = 0; r < n; r++)
        big = fmax(big, cabs(want[r]));
    for (int r = 0; r < n; r++)
        if (!(cabs(x[r] - want[r]) <= 1e-12 * big))
            fail_msg("%d leaves, x[%d] = %.15g%+.15gi, GSL %.15g%+.15gi", m, r,
                     creal(x[r]), cimag(x[r]), creal(want[r]), cimag(want[r]));
}

static void test_solve_leaves_matches_gsl_lu(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_system *s = tu_problem_system(p);
    double M[25], K[25], C[25], hz[5];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_model_assemble(&s->arm, &s->device, s->pend, s->n_abs, M, K, C);
    assert_int_equal(dva_model_natural_frequencies(M, K, 5, hz, NULL, &ctx), DVA_OK);
    /* the premise: DOFs 2, 3, 4 (palm, absorbers) mutually uncoupled */
    for (int i = 2; i < 5; i++)
        for (int k = 2; k < 5; k++)
            if (i != k)
                assert_true(M[i * 5 + k] == 0 && K[i * 5 + k] == 0
                            && C[i * 5 + k] == 0);
    for (int mode = 0; mode < 5; mode++)
        for (int side = -1; side <= 1; side++) {
            double w = 2 * PI * hz[mode] * (1 + 1e-3 * side);
            double complex lam = -0.02 * w + I * w, A[25];
            for (int e = 0; e < 25; e++)
                A[e] = lam * lam * M[e] + lam * C[e] + K[e];
            for (int m = 1; m <= 3; m++)
                assert_solves_like_gsl(A, 5, m);
        }
    /* no symmetry: the coupling rows and columns differ */
    double complex B[16] = {4, 1 + I, 2, 0.5,
                            -1, 3 - I, 0.25, -2 * I,
                            1 - 2 * I, 0.5, 5 + I, 0,
                            0.75, 1, 0, -3 + 0.5 * I};
    assert_solves_like_gsl(B, 4, 2);
    /* refusals: a leaf pivot under 1e-3 of its coupling, no leaves, no
     * complement; b as it was */
    double complex b[4] = {1, 2, 3, 4};
    B[15] = 1e-4;
    assert_int_equal(dva_complex_solve_leaves(B, b, 4, 2), -1);
    assert_int_equal(dva_complex_solve_leaves(B, b, 4, 0), -1);
    assert_int_equal(dva_complex_solve_leaves(B, b, 4, 4), -1);
    for (int r = 0; r < 4; r++)
        assert_true(b[r] == r + 1.0);
    free(s);
    free(p);
}

/* ---- 8: phase ----------------------------------------------------------- */

static void test_phase_rotates_only(void **state)
{
    (void)state;
    dva_problem *p0 = tu_parse_problem(problem_text(
        "{ joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode1\"; }",
        dual_absorbers), "inline.cfg");
    dva_problem *p90 = tu_parse_problem(problem_text(
        "{ joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode1\"; phase_deg = 90.0; }",
        dual_absorbers), "inline.cfg");
    tu_assert_close(p90->exc[0].phase, PI / 2, 1e-15, "phase rad");
    dva_analysis *a = tu_analyse(p0), *b = tu_analyse(p90);
    assert_int_equal(b->resp.n_freq, 1);
    assert_cclose(b->sys.exc.force[0][0], I, 1e-15, "F = j");
    for (int j = 0; j < 5; j++) {
        tu_assert_close(b->resp.peak[j], a->resp.peak[j], 1e-12 * a->resp.peak[j],
                        "peak");
        tu_assert_close(b->resp.rms[j], a->resp.rms[j], 1e-12 * a->resp.peak[j],
                        "rms");
        /* linearity: X(j F) = j X(F) */
        assert_cclose(b->resp.X[0][j], I * a->resp.X[0][j], 1e-12, "X");
    }
    for (int j = 0; j < 3; j++) {
        tu_assert_close(b->resp.peak0[j], a->resp.peak0[j],
                        1e-12 * a->resp.peak0[j], "peak0");
        tu_assert_close(b->resp.reduction[j], a->resp.reduction[j], 1e-9,
                        "reduction");
    }
    free(a);
    free(b);
    free(p0);
    free(p90);
}

/* ---- errors ------------------------------------------------------------- */

static void test_eval_create_rejects_bad_systems(void **state)
{
    (void)state;
    dva_system *s = malloc(sizeof *s);
    one_segment_system(s);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    s->exc.n_freq = 0;
    assert_null(dva_eval_create(s, &ctx));
    assert_int_equal(ctx.status, DVA_EINPUT);
    one_segment_system(s);
    s->pend[0].segment = 1; /* no such segment */
    dva_ctx_init(&ctx);
    assert_null(dva_eval_create(s, &ctx));
    assert_int_equal(ctx.status, DVA_EINPUT);
    /* an arm with no muscle at all, driven at omega = 0: K - 0 M + 0 C = 0,
     * exactly singular */
    one_segment_system(s);
    s->arm.n_muscles = 0;
    s->exc.omega[0] = 0.0;
    dva_ctx_init(&ctx);
    assert_null(dva_eval_create(s, &ctx));
    assert_int_equal(ctx.status, DVA_ECOMPUTE);
    assert_non_null(strstr(dva_ctx_message(&ctx), "singular"));
    /* issue 13: no damping, driven exactly at the natural frequency of the
     * arm alone, sqrt(K / M) of its 1x1 matrices: K - w^2 M is singular
     * up to rounding, and the solve is refused rather than reporting a
     * finite 1e14-degree peak; 1 % off resonance it stands */
    for (int off = 0; off < 2; off++) {
        one_segment_system(s);
        s->arm.mus[0].damping = 0.0;
        double M, K, C;
        dva_model_arm_matrices(&s->arm, &M, &K, &C, 1);
        s->exc.omega[0] = sqrt(K / M) * (off ? 1.01 : 1);
        dva_ctx_init(&ctx);
        dva_eval *ev = dva_eval_create(s, &ctx);
        if (off) {
            assert_non_null(ev);
        } else {
            assert_null(ev);
            assert_int_equal(ctx.status, DVA_ECOMPUTE);
            assert_non_null(strstr(dva_ctx_message(&ctx), "arm alone"));
            assert_non_null(strstr(dva_ctx_message(&ctx), "nearly so"));
        }
        dva_eval_destroy(ev);
    }
    dva_eval_destroy(NULL);
    free(s);
}

/* ---- 9: the reduced (Schur complement) solve against the full system ---- */

/* Four rigid-body segments at a general posture, absorbers with rotary
 * inertia on the first, third and fourth segments and a device on the
 * second: GSL's complex LU of the full assembled system (dva_model_assemble,
 * the dense reference) at frequencies through every resonance. */
static void rigid4_system(dva_system *s)
{
    static const double len[4] = {0.34, 0.31, 0.17, 0.05},
        mass[4] = {2.0, 1.2, 0.5, 0.1}, inertia[4] = {0.02, 0.008, 0.0012, 2e-4},
        posture_deg[4] = {10.0, 70.0, -20.0, 15.0}, k[4] = {180, 70, 10, 3};
    memset(s, 0, sizeof *s);
    dva_arm *a = &s->arm;
    a->form = &dva_formulation_rigid_body;
    a->n_segments = 4;
    for (int i = 0; i < 4; i++) {
        a->seg[i] = (dva_segment){.mass = mass[i], .inertia = inertia[i],
                                  .length = len[i], .com = 0.45 * len[i]};
        a->posture[i] = posture_deg[i] * PI / 180;
        a->mus[i] = (dva_muscle){.first = i, .count = 1, .stiffness = k[i],
                                 .damping = 0.002 * k[i]};
    }
    a->mus[4] = (dva_muscle){.first = 0, .count = 2, .stiffness = 40,
                             .damping = 0.08};
    a->n_muscles = 5;
    s->device = (dva_device){1, 1, 0.2, 0.05};
    s->n_abs = 3;
    s->pend[0] = (dva_pendulum){0, 0.2, 0.1, 0.07, 2e-5, 0.5, 0.002};
    s->pend[1] = (dva_pendulum){2, 0.1, 0.08, 0.05, 1e-5, 0.3, 0.001};
    s->pend[2] = (dva_pendulum){3, 0.03, 0.02, 0.03, 1e-6, 0.05, 5e-4};
    s->exc.n_freq = 1;
    s->exc.omega[0] = 2 * PI * 3.0;
    s->exc.force[0][0] = 1.0 - 0.5 * I;
    s->exc.force[0][1] = 0.25 + 2.0 * I;
    s->exc.force[0][3] = -0.75;
}

/* Regression (the first reduced solver applied its row swaps interleaved
 * with the forward substitution, wrong whenever a later step pivoted):
 * 200 frequencies from 0.2 to 40 Hz make the LU pivot. */
static void test_reduced_matches_full_rigid_body(void **state)
{
    (void)state;
    dva_system *s = malloc(sizeof *s);
    rigid4_system(s);
    dva_eval *ev = tu_make_eval(s);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    for (int m = 0; m < 200; m++) {
        double w = 2 * PI * 0.2 * pow(200.0, m / 199.0);
        double complex x[DVA_MAX_DOF], g[DVA_MAX_DOF];
        assert_int_equal(dva_eval_solve(ev, w, s->exc.force[0], NULL, x, &ctx),
                         DVA_OK);
        tu_full_solve(s, w, s->exc.force[0], g);
        for (int r = 0; r < 7; r++)
            assert_true(cabs(x[r] - g[r]) <= 1e-12 * cabs(g[r]) + 1e-300);
    }
    dva_eval_destroy(ev);
    free(s);
}

/* The same system in a vertical plane, gravity along three directions:
 * the absorbers about their sags, coupled to the arm by gravity's
 * stiffness, the device's gravity stiffness on the arm (the evaluator's
 * dense route), against GSL's LU of the system assembled about them. */
static void test_reduced_matches_full_gravity(void **state)
{
    (void)state;
    dva_system *s = malloc(sizeof *s);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    for (int d = 0; d < 3; d++) {
        rigid4_system(s);
        s->arm.gravity = (dva_gravity){1, (-60.0 + 75.0 * d) * PI / 180, 9.81};
        dva_eval *ev = tu_make_eval(s);
        for (int m = 0; m < 60; m++) {
            double w = 2 * PI * 0.2 * pow(200.0, m / 59.0);
            double complex x[DVA_MAX_DOF], g[DVA_MAX_DOF];
            assert_int_equal(dva_eval_solve(ev, w, s->exc.force[0], NULL, x,
                                            &ctx), DVA_OK);
            tu_full_solve(s, w, s->exc.force[0], g);
            for (int r = 0; r < 7; r++)
                assert_true(cabs(x[r] - g[r]) <= 1e-12 * cabs(g[r]) + 1e-300);
        }
        /* and the gravity terms matter: the horizontal system differs */
        double complex x[DVA_MAX_DOF], g[DVA_MAX_DOF];
        assert_int_equal(dva_eval_solve(ev, s->exc.omega[0], s->exc.force[0],
                                        NULL, x, &ctx), DVA_OK);
        s->arm.gravity.present = 0;
        tu_full_solve(s, s->exc.omega[0], s->exc.force[0], g);
        assert_true(cabs(x[4] - g[4]) > 1e-6 * cabs(g[4]));
        dva_eval_destroy(ev);
    }
    free(s);
}

/* Absorber i of s undamped; its tuning frequency sqrt(k / (m a^2 + I)),
 * where its 1x1 block k - w^2 (m a^2 + I) vanishes. */
static double undamped_tuning(dva_system *s, int i)
{
    dva_pendulum *q = &s->pend[i];
    q->damping = 0.0;
    return sqrt(q->stiffness / (q->mass * q->arm * q->arm + q->inertia));
}

/* An undamped absorber tuned exactly to the tone (k = w^2 (m a^2 + I)):
 * its 1x1 block vanishes, so the reduced solve cannot eliminate it, yet
 * the whole system is regular and the dense factors answer (against GSL's
 * LU of the assembled system). An undamped arm and absorber driven at a
 * natural frequency of the whole system, from the eigenvalues of
 * K - w^2 M in closed form (2x2), are refused as singular. */
static void test_reduced_tuned_and_singular(void **state)
{
    (void)state;
    dva_system *s = malloc(sizeof *s);
    rigid4_system(s);
    s->exc.omega[0] = undamped_tuning(s, 1);
    dva_eval *ev = tu_make_eval(s);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    double complex x[DVA_MAX_DOF], g[DVA_MAX_DOF];
    assert_int_equal(dva_eval_solve(ev, s->exc.omega[0], s->exc.force[0], NULL,
                                    x, &ctx), DVA_OK);
    tu_full_solve(s, s->exc.omega[0], s->exc.force[0], g);
    for (int r = 0; r < 7; r++)
        assert_true(cabs(x[r] - g[r]) <= 1e-9 * cabs(g[r]) + 1e-300);
    dva_eval_destroy(ev);

    one_segment_system(s);
    s->arm.mus[0].damping = 0.0;
    s->pend[0].damping = 0.0;
    double M[4], K[4], C[4];
    dva_model_assemble(&s->arm, &s->device, s->pend, 1, M, K, C);
    /* det(K - l M) = 0: a l^2 + b l + c with these coefficients */
    double a = M[0] * M[3] - M[1] * M[2];
    double b = -(K[0] * M[3] + K[3] * M[0] - K[1] * M[2] - K[2] * M[1]);
    double c = K[0] * K[3] - K[1] * K[2];
    double lam = (-b + sqrt(b * b - 4 * a * c)) / (2 * a); /* no cancellation */
    s->exc.omega[0] = sqrt(lam);
    ev = tu_make_eval(s); /* the arm alone is regular there */
    dva_response *r = malloc(sizeof *r);
    assert_int_equal(dva_eval_run(ev, r, &ctx), DVA_ECOMPUTE);
    assert_non_null(strstr(dva_ctx_message(&ctx), "with the absorbers"));
    assert_non_null(strstr(dva_ctx_message(&ctx), "nearly so"));
    dva_eval_destroy(ev);
    free(r);
    free(s);
}

/* dva_eval_derivative against central differences of the full dense
 * solve in each pendulum parameter of each absorber. */
static void test_derivative_matches_differences(void **state)
{
    (void)state;
    dva_system *s = malloc(sizeof *s), *t = malloc(sizeof *t);
    rigid4_system(s);
    dva_eval *ev = tu_make_eval(s);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_response *r = malloc(sizeof *r);
    assert_int_equal(dva_eval_run(ev, r, &ctx), DVA_OK);
    for (int i = 0; i < 3; i++)
        for (int q = 0; q < 6; q++) {
            dva_pendulum dp = {0};
            double *f[6] = {&dp.position, &dp.mass, &dp.arm, &dp.inertia,
                            &dp.stiffness, &dp.damping};
            *f[q] = 1.0;
            double complex dX[DVA_MAX_FREQ][DVA_MAX_DOF], xp[DVA_MAX_DOF],
                xm[DVA_MAX_DOF];
            assert_int_equal(dva_eval_derivative(ev, i, &dp, r, dX), DVA_OK);
            double *g[6];
            *t = *s;
            dva_pendulum *pt = &t->pend[i];
            g[0] = &pt->position; g[1] = &pt->mass; g[2] = &pt->arm;
            g[3] = &pt->inertia; g[4] = &pt->stiffness; g[5] = &pt->damping;
            double h = 1e-5 * *g[q];
            *g[q] += h;
            tu_full_solve(t, s->exc.omega[0], t->exc.force[0], xp);
            *g[q] -= 2 * h;
            tu_full_solve(t, s->exc.omega[0], t->exc.force[0], xm);
            double scale = 0.0;
            for (int j = 0; j < 7; j++)
                scale = fmax(scale, cabs(xp[j] - xm[j]) / (2 * h));
            for (int j = 0; j < 7; j++)
                assert_true(cabs(dX[0][j] - (xp[j] - xm[j]) / (2 * h))
                            <= 1e-6 * scale);
        }
    free(r);
    dva_eval_destroy(ev);
    free(t);
    free(s);
}

/* dva_eval_derivative_rows from dva_eval_adjoint's rows of A^-1 (one
 * solve per row, A symmetric) against dva_eval_derivative's column solves
 * (one per parameter), every DOF and parameter, at a tone the Schur
 * factors answer and at one where an undamped absorber is tuned exactly,
 * which the dense factors answer. */
static void test_adjoint_rows_match_derivative(void **state)
{
    (void)state;
    dva_system *s = malloc(sizeof *s);
    rigid4_system(s);
    s->exc.n_freq = 2;
    s->exc.omega[1] = undamped_tuning(s, 1);
    s->exc.force[1][2] = 0.5 + 0.5 * I;
    dva_eval *ev = tu_make_eval(s);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_response *r = malloc(sizeof *r);
    assert_int_equal(dva_eval_run(ev, r, &ctx), DVA_OK);
    enum { ND = 7 };
    int rows[ND] = {6, 0, 1, 2, 3, 4, 5};
    double complex Y[2 * ND * ND], dX[DVA_MAX_FREQ][DVA_MAX_DOF],
        dXr[ND][DVA_MAX_FREQ];
    assert_int_equal(dva_eval_adjoint(ev, rows, ND, Y), DVA_OK);
    for (int i = 0; i < 3; i++)
        for (int f = 0; f < 6; f++) {
            dva_pendulum dp = {0};
            double *v[6] = {&dp.position, &dp.mass, &dp.arm, &dp.inertia,
                            &dp.stiffness, &dp.damping};
            *v[f] = 1.0;
            assert_int_equal(dva_eval_derivative(ev, i, &dp, r, dX), DVA_OK);
            assert_int_equal(dva_eval_derivative_rows(ev, i, &dp, r, Y, ND,
                                                      dXr), DVA_OK);
            for (int k = 0; k < 2; k++) {
                double scale = 0.0;
                for (int j = 0; j < ND; j++)
                    scale = fmax(scale, cabs(dX[k][j]));
                assert_true(scale > 0);
                for (int m = 0; m < ND; m++)
                    assert_true(cabs(dXr[m][k] - dX[k][rows[m]]) <= 1e-12 * scale);
            }
        }
    free(r);
    dva_eval_destroy(ev);
    free(s);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table5_dual_reduction),
        cmocka_unit_test(test_adjoint_rows_match_derivative),
        cmocka_unit_test(test_table7_dual_angles),
        cmocka_unit_test(test_one_segment_closed_form),
        cmocka_unit_test(test_eval_system_in_place_change),
        cmocka_unit_test(test_summary_definitions),
        cmocka_unit_test(test_two_harmonics_time_domain),
        cmocka_unit_test(test_dual_against_second_solver),
        cmocka_unit_test(test_no_absorbers_no_reduction),
        cmocka_unit_test(test_inline_matches_file),
        cmocka_unit_test(test_same_frequency_opposite_phase_cancels),
        cmocka_unit_test(test_same_frequency_different_joints_superpose),
        cmocka_unit_test(test_eval_run_does_not_allocate),
        cmocka_unit_test(test_solver_matches_gsl_lu),
        cmocka_unit_test(test_solve_leaves_matches_gsl_lu),
        cmocka_unit_test(test_phase_rotates_only),
        cmocka_unit_test(test_eval_create_rejects_bad_systems),
        cmocka_unit_test(test_reduced_matches_full_rigid_body),
        cmocka_unit_test(test_reduced_matches_full_gravity),
        cmocka_unit_test(test_derivative_matches_differences),
        cmocka_unit_test(test_reduced_tuned_and_singular),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
