/* Unit tests for dva/model.h. Every expected value is derived independently
 * of the library: the paper's printed eq. (16)-(18) and (20) written out
 * here, a finite-difference Hessian of the kinetic energy computed with the
 * test's own forward kinematics, or an identity (characteristic-polynomial
 * invariants, the I4 palm-rate difference between the formulations). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "dva/model.h"
#include "dva/problem.h"
#include "dva/response.h"

#include "testutil.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define DUAL DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg"

/* ---- the bundled problem's numbers, copied from gebai2016-dual.cfg ------- */

static const double m1 = 2.070, I1 = 0.0228, l1 = 0.34280, a1 = 0.14946;
static const double m2 = 1.160, I2 = 0.0082, l2 = 0.31113, a2 = 0.13379;
static const double m4 = 0.540, I4 = 0.0012, a4 = 0.08379;
static const double m3 = 0.052, l3 = 0.2007;          /* device */
static const double la1 = 0.2007, ma1 = 0.105239, a3 = 0.0776, ka1 = 0.3184;
static const double la2 = 0.2007, ma2 = 0.085044, a5 = 0.0531, ka2 = 0.2662;
static const double k1 = 180.0, k2 = 70.0, k3 = 40.0, k4 = 10.0;
static const double b1 = 0.002, b2 = 0.002, b3 = 0.002, b4 = 0.001,
                    ba = 0.0002;

/* Guard: the file still holds the numbers typed above. */
static void check_dual_file_numbers(const dva_problem *p)
{
    assert_int_equal(p->arm.n_segments, 3);
    assert_ptr_equal(p->arm.form, &dva_formulation_gebai2016);
    assert_true(p->arm.seg[0].mass == m1 && p->arm.seg[0].inertia == I1 &&
                p->arm.seg[0].length == l1 && p->arm.seg[0].com == a1);
    assert_true(p->arm.seg[1].mass == m2 && p->arm.seg[1].inertia == I2 &&
                p->arm.seg[1].length == l2 && p->arm.seg[1].com == a2);
    assert_true(p->arm.seg[2].mass == m4 && p->arm.seg[2].inertia == I4 &&
                p->arm.seg[2].com == a4);
    assert_true(p->device.present && p->device.segment == 1 &&
                p->device.mass == m3 && p->device.position == l3);
    assert_int_equal(p->n_abs, 2);
    assert_true(p->abs[0].position == la1 && p->abs[0].mass == ma1 &&
                p->abs[0].arm == a3 && p->abs[0].stiffness == ka1);
    assert_true(p->abs[1].position == la2 && p->abs[1].mass == ma2 &&
                p->abs[1].arm == a5 && p->abs[1].stiffness == ka2);
}

/* Compare an n x n matrix to the expected one, relative tol to the largest
 * entry's scale floor (entries that are exactly zero in the paper come out
 * as ~1e-17 from cos(pi/2)). */
static void assert_matrix(const double *got, const double *want, int n,
                          double rel, double floor_abs, const char *name)
{
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++) {
            char what[64];
            snprintf(what, sizeof what, "%s[%d][%d]", name, r, c);
            double w = want[r * n + c];
            tu_assert_close(got[r * n + c], w, fmax(rel * fabs(w), floor_abs),
                            what);
        }
}

/* 1. Eq. (16)-(18) entry by entry. */
static void test_eq16_gebai_assembly(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    check_dual_file_numbers(p);
    dva_system *s = tu_problem_system(p);
    assert_int_equal(s->n_abs, 2);
    double M[25], K[25], C[25];
    dva_model_assemble(&s->arm, &s->device, s->pend, s->n_abs, M, K, C);

    double M11 = (I1 + m1 * a1 * a1) + (I2 + m2 * a2 * a2) + m2 * l1 * l1
               + m3 * (l1 * l1 + l3 * l3)
               + m4 * (l1 * l1 + l2 * l2 + a4 * a4 + 2 * l2 * a4)
               + ma1 * (l1 * l1 + la1 * la1 + a3 * a3 + 2 * la1 * a3)
               + ma2 * (l1 * l1 + la2 * la2 + a5 * a5 + 2 * la2 * a5);
    double M12 = (I2 + m2 * a2 * a2) + m3 * l3 * l3
               + m4 * (l2 * l2 + a4 * a4 + 2 * l2 * a4)
               + ma1 * (la1 * la1 + a3 * a3 + 2 * la1 * a3)
               + ma2 * (la2 * la2 + a5 * a5 + 2 * la2 * a5);
    double M13 = m4 * (a4 * a4 + l2 * a4);
    double M14 = ma1 * (a3 * a3 + la1 * a3);
    double M15 = ma2 * (a5 * a5 + la2 * a5);
    double M22 = M12, M23 = M13, M24 = M14, M25 = M15;
    double M33 = I4 + m4 * a4 * a4, M34 = 0, M35 = 0;
    double M44 = ma1 * a3 * a3, M45 = 0, M55 = ma2 * a5 * a5;
    const double Mw[25] = {
        M11, M12, M13, M14, M15,
        M12, M22, M23, M24, M25,
        M13, M23, M33, M34, M35,
        M14, M24, M34, M44, M45,
        M15, M25, M35, M45, M55};
    assert_matrix(M, Mw, 5, 1e-12, 1e-12 * M55, "M");

    const double Kw[25] = {
        k1 + k3, k3, 0, 0, 0,
        k3, k2 + k3, 0, 0, 0,
        0, 0, k4, 0, 0,
        0, 0, 0, ka1, 0,
        0, 0, 0, 0, ka2};
    assert_matrix(K, Kw, 5, 1e-12, 0.0, "K");

    double c1 = b1 * k1, c2 = b2 * k2, c3 = b3 * k3, c4 = b4 * k4;
    const double Cw[25] = {
        c1 + c3, c3, 0, 0, 0,
        c3, c2 + c3, 0, 0, 0,
        0, 0, c4, 0, 0,
        0, 0, 0, ba * ka1, 0,
        0, 0, 0, 0, ba * ka2};
    assert_matrix(C, Cw, 5, 1e-12, 0.0, "C");
    free(s);
    free(p);
}

/* 2. Eq. (20). */
static void test_eq20_arm_frequencies(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    double f[DVA_MAX_SEGMENTS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_problem_arm_frequencies(p, f, &ctx), DVA_OK);
    tu_assert_close(f[0], 3.564, 0.001, "f1");
    tu_assert_close(f[1], 5.296, 0.001, "f2");
    tu_assert_close(f[2], 12.496, 0.001, "f3");
    free(p);
}

/* ---- the test's own forward kinematics --------------------------------- */

/* Position of the point at distance s along segment seg for joint angles q
 * (relative, q[0..n_segments-1]). */
static void fk_point(const dva_arm *arm, const double *q, int seg, double s,
                     double *x, double *y)
{
    double phi = 0, px = 0, py = 0;
    for (int j = 0; j < seg; j++) {
        phi += q[j];
        px += arm->seg[j].length * cos(phi);
        py += arm->seg[j].length * sin(phi);
    }
    phi += q[seg];
    *x = px + s * cos(phi);
    *y = py + s * sin(phi);
}

static double host_angle(const double *q, int seg)
{
    double phi = 0;
    for (int j = 0; j <= seg; j++)
        phi += q[j];
    return phi;
}

/* Mass centre of absorber i; q has n_segments + n_abs entries. */
static void fk_absorber(const dva_arm *arm, const dva_pendulum *pd, int i,
                        const double *q, double *x, double *y)
{
    const dva_pendulum *p = &pd[i];
    double hx, hy;
    fk_point(arm, q, p->segment, p->position, &hx, &hy);
    double th = host_angle(q, p->segment) + q[arm->n_segments + i];
    *x = hx + p->arm * cos(th);
    *y = hy + p->arm * sin(th);
}

#define FD_H 1e-5

/* Kinetic energy at generalised rates qd about the configuration q0, with
 * velocities by central differences of positions along qd. */
static double kinetic_energy(const dva_arm *arm, const dva_device *dev,
                             const dva_pendulum *pd, int n_abs,
                             const double *q0, const double *qd)
{
    int n = arm->n_segments, nd = n + n_abs;
    double qp[DVA_MAX_DOF], qm[DVA_MAX_DOF];
    for (int k = 0; k < nd; k++) {
        qp[k] = q0[k] + FD_H * qd[k];
        qm[k] = q0[k] - FD_H * qd[k];
    }
    double T = 0, xp, yp, xm, ym, vx, vy;
    for (int i = 0; i < n; i++) {
        fk_point(arm, qp, i, arm->seg[i].com, &xp, &yp);
        fk_point(arm, qm, i, arm->seg[i].com, &xm, &ym);
        vx = (xp - xm) / (2 * FD_H);
        vy = (yp - ym) / (2 * FD_H);
        double w = host_angle(qd, i); /* sum_{j<=i} qdot_j */
        T += 0.5 * arm->seg[i].mass * (vx * vx + vy * vy)
           + 0.5 * arm->seg[i].inertia * w * w;
    }
    if (n_abs > 0 && dev && dev->present) {
        fk_point(arm, qp, dev->segment, dev->position, &xp, &yp);
        fk_point(arm, qm, dev->segment, dev->position, &xm, &ym);
        vx = (xp - xm) / (2 * FD_H);
        vy = (yp - ym) / (2 * FD_H);
        T += 0.5 * dev->mass * (vx * vx + vy * vy);
    }
    for (int i = 0; i < n_abs; i++) {
        fk_absorber(arm, pd, i, qp, &xp, &yp);
        fk_absorber(arm, pd, i, qm, &xm, &ym);
        vx = (xp - xm) / (2 * FD_H);
        vy = (yp - ym) / (2 * FD_H);
        double w = host_angle(qd, pd[i].segment) + qd[n + i];
        T += 0.5 * pd[i].mass * (vx * vx + vy * vy)
           + 0.5 * pd[i].inertia * w * w;
    }
    return T;
}

/* M_ij by polarisation of T. */
static void fd_mass_matrix(const dva_arm *arm, const dva_device *dev,
                           const dva_pendulum *pd, int n_abs, double *M)
{
    int n = arm->n_segments, nd = n + n_abs;
    double q0[DVA_MAX_DOF] = {0}, e[DVA_MAX_DOF], Te[DVA_MAX_DOF];
    for (int k = 0; k < n; k++)
        q0[k] = arm->posture[k];
    for (int i = 0; i < nd; i++) {
        memset(e, 0, sizeof e);
        e[i] = 1;
        Te[i] = kinetic_energy(arm, dev, pd, n_abs, q0, e);
    }
    for (int i = 0; i < nd; i++)
        for (int j = 0; j < nd; j++) {
            if (i == j) {
                M[i * nd + j] = 2 * Te[i];
                continue;
            }
            memset(e, 0, sizeof e);
            e[i] = e[j] = 1;
            M[i * nd + j] = kinetic_energy(arm, dev, pd, n_abs, q0, e)
                          - Te[i] - Te[j];
        }
}

static void make_segment(dva_segment *s, const char *name, const char *joint,
                         double mass, double inertia, double length, double com)
{
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "%s", name);
    snprintf(s->joint, sizeof s->joint, "%s", joint);
    s->mass = mass;
    s->inertia = inertia;
    s->length = length;
    s->com = com;
}

/* A three-segment rigid-body arm at a posture other than the paper's, a
 * device on the forearm and three absorbers (forearm with rotary inertia,
 * palm, upper arm with inertia). */
static void make_test_system(dva_arm *arm, dva_device *dev, dva_pendulum *pd,
                             int *n_abs)
{
    memset(arm, 0, sizeof *arm);
    arm->form = &dva_formulation_rigid_body;
    arm->n_segments = 3;
    make_segment(&arm->seg[0], "upper_arm", "shoulder", 2.0, 0.021, 0.33, 0.145);
    make_segment(&arm->seg[1], "forearm", "elbow", 1.2, 0.0085, 0.30, 0.13);
    make_segment(&arm->seg[2], "palm", "wrist", 0.5, 0.0011, 0.17, 0.085);
    arm->posture[0] = 20 * DEG;
    arm->posture[1] = 60 * DEG;
    arm->posture[2] = -15 * DEG;
    arm->n_muscles = 2;
    arm->mus[0] = (dva_muscle){.name = "shoulder", .first = 0, .count = 1,
                               .stiffness = 150.0, .damping = 0.3};
    arm->mus[1] = (dva_muscle){.name = "biceps", .first = 0, .count = 2,
                               .stiffness = 35.0, .damping = 0.07};
    *dev = (dva_device){.present = 1, .segment = 1, .position = 0.21,
                        .mass = 0.05};
    pd[0] = (dva_pendulum){.segment = 1, .position = 0.24, .mass = 0.10,
                           .arm = 0.07, .inertia = 3.0e-5, .stiffness = 0.30,
                           .damping = 6e-5};
    pd[1] = (dva_pendulum){.segment = 2, .position = 0.06, .mass = 0.04,
                           .arm = 0.045, .inertia = 0.0, .stiffness = 0.20,
                           .damping = 4e-5};
    pd[2] = (dva_pendulum){.segment = 0, .position = 0.28, .mass = 0.06,
                           .arm = 0.05, .inertia = 1.5e-5, .stiffness = 0.25,
                           .damping = 5e-5};
    *n_abs = 3;
}

/* 3. rigid-body mass matrix against the FD Hessian of T. */
static void test_rigid_body_mass_matches_kinetic_energy(void **state)
{
    (void)state;
    dva_arm arm;
    dva_device dev;
    dva_pendulum pd[DVA_MAX_ABSORBERS];
    int n_abs;
    make_test_system(&arm, &dev, pd, &n_abs);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_check(&arm, &dev, pd, n_abs, &ctx), DVA_OK);
    int nd = arm.n_segments + n_abs;
    double M[DVA_MAX_DOF * DVA_MAX_DOF], K[DVA_MAX_DOF * DVA_MAX_DOF],
        C[DVA_MAX_DOF * DVA_MAX_DOF], Mfd[DVA_MAX_DOF * DVA_MAX_DOF];
    dva_model_assemble(&arm, &dev, pd, n_abs, M, K, C);
    fd_mass_matrix(&arm, &dev, pd, n_abs, Mfd);
    for (int i = 0; i < nd; i++)
        for (int j = 0; j < nd; j++) {
            char what[64];
            snprintf(what, sizeof what, "M[%d][%d]", i, j);
            /* scale: Cauchy-Schwarz bound of the entry */
            double scale = sqrt(Mfd[i * nd + i] * Mfd[j * nd + j]);
            tu_assert_close(M[i * nd + j], Mfd[i * nd + j], 1e-7 * scale, what);
        }
    /* The absorbers' own coordinates do not couple. */
    for (int a = 3; a < nd; a++)
        for (int b = 3; b < nd; b++)
            if (a != b)
                assert_true(M[a * nd + b] == 0.0);

    /* K and C from eq. (13)-(14): k s s^T per muscle, k_a on the diagonal */
    double Kw[36] = {0}, Cw[36] = {0};
    Kw[0] = 150 + 35; Kw[1] = Kw[6] = 35; Kw[7] = 35;
    Cw[0] = 0.3 + 0.07; Cw[1] = Cw[6] = 0.07; Cw[7] = 0.07;
    for (int i = 0; i < n_abs; i++) {
        Kw[(3 + i) * 7] = pd[i].stiffness;
        Cw[(3 + i) * 7] = pd[i].damping;
    }
    assert_matrix(K, Kw, 6, 1e-14, 0.0, "K");
    assert_matrix(C, Cw, 6, 1e-14, 0.0, "C");
}

/* Same, with the device absent: its mass must not appear. */
static void test_rigid_body_mass_no_device(void **state)
{
    (void)state;
    dva_arm arm;
    dva_device dev;
    dva_pendulum pd[DVA_MAX_ABSORBERS];
    int n_abs;
    make_test_system(&arm, &dev, pd, &n_abs);
    dev.present = 0;
    double M[36], K[36], C[36], Mfd[36];
    dva_model_assemble(&arm, &dev, pd, n_abs, M, K, C);
    fd_mass_matrix(&arm, &dev, pd, n_abs, Mfd);
    for (int i = 0; i < 36; i++) {
        int r = i / 6, c = i % 6;
        tu_assert_close(M[i], Mfd[i], 1e-7 * sqrt(Mfd[r * 7] * Mfd[c * 7]), "M");
    }
}

/* Arm alone (dva_model_arm_matrices) against the FD Hessian without
 * device or absorbers, at ld > n. */
static void test_arm_matrices_leading_dimension(void **state)
{
    (void)state;
    dva_arm arm;
    dva_device dev;
    dva_pendulum pd[DVA_MAX_ABSORBERS];
    int n_abs;
    make_test_system(&arm, &dev, pd, &n_abs);
    double M[5 * 5], K[25], C[25], Mfd[9];
    for (int i = 0; i < 25; i++)
        M[i] = K[i] = C[i] = 99.0;
    dva_model_arm_matrices(&arm, M, K, C, 5);
    fd_mass_matrix(&arm, &dev, pd, 0, Mfd);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            tu_assert_close(M[r * 5 + c], Mfd[r * 3 + c],
                            1e-7 * sqrt(Mfd[r * 4] * Mfd[c * 4]), "M");
    /* entries outside the n x n block are left alone */
    assert_true(M[3] == 99.0 && M[4] == 99.0 && M[15] == 99.0);
}

/* 4. rigid-body vs gebai2016 at the paper's posture. */
static void test_rigid_vs_gebai_palm_inertia(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_system *s = tu_problem_system(p);
    double Mg[25], Mr[25], K[25], C[25];
    dva_model_assemble(&s->arm, &s->device, s->pend, s->n_abs, Mg, K, C);
    dva_arm rigid = s->arm;
    rigid.form = &dva_formulation_rigid_body;
    dva_model_assemble(&rigid, &s->device, s->pend, s->n_abs, Mr, K, C);
    const double w[5] = {1, 1, 1, 0, 0}, e3[5] = {0, 0, 1, 0, 0};
    for (int r = 0; r < 5; r++)
        for (int c = 0; c < 5; c++) {
            double want = I4 * (w[r] * w[c] - e3[r] * e3[c]);
            tu_assert_close(Mr[r * 5 + c] - Mg[r * 5 + c], want, 1e-14, "dM");
        }
    free(s);
    free(p);
}

/* Characteristic invariants of A = M^-1 K (3x3): tr, sum of principal
 * 2x2 minors, det. */
static void invariants3(const double *M, const double *K, double *e)
{
    double a = M[0], b = M[1], c = M[2], d = M[4], f = M[5], g = M[8];
    double det = a * (d * g - f * f) - b * (b * g - f * c) + c * (b * f - d * c);
    double inv[9] = {
        (d * g - f * f) / det, (c * f - b * g) / det, (b * f - c * d) / det,
        (c * f - b * g) / det, (a * g - c * c) / det, (b * c - a * f) / det,
        (b * f - c * d) / det, (b * c - a * f) / det, (a * d - b * b) / det};
    double A[9] = {0};
    for (int r = 0; r < 3; r++)
        for (int cc = 0; cc < 3; cc++)
            for (int k = 0; k < 3; k++)
                A[r * 3 + cc] += inv[r * 3 + k] * K[k * 3 + cc];
    e[0] = A[0] + A[4] + A[8];
    e[1] = (A[0] * A[4] - A[1] * A[3]) + (A[0] * A[8] - A[2] * A[6])
         + (A[4] * A[8] - A[5] * A[7]);
    e[2] = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6])
         + A[2] * (A[3] * A[7] - A[4] * A[6]);
}

/* Roots of the monic cubic x^3 - e1 x^2 + e2 x - e3 with three real
 * positive roots, ascending: each by bisection between the stationary
 * points of the cubic (the test's own solver, no library involved). */
static double cubic_at(const double *e, double x)
{
    return ((x - e[0]) * x + e[1]) * x - e[2];
}

static double bisect_cubic(const double *e, double lo, double hi)
{
    double flo = cubic_at(e, lo);
    if (!(flo * cubic_at(e, hi) <= 0))
        fail_msg("cubic: no sign change on [%g, %g]", lo, hi);
    for (int it = 0; it < 400 && hi - lo > 1e-15 * fabs(hi); it++) {
        double m = 0.5 * (lo + hi), fm = cubic_at(e, m);
        if ((fm < 0) == (flo < 0)) {
            lo = m;
            flo = fm;
        } else
            hi = m;
    }
    return 0.5 * (lo + hi);
}

static void cubic_roots(const double *e, double *x)
{
    /* stationary points of the cubic: 3x^2 - 2 e1 x + e2 = 0 */
    double d = sqrt(e[0] * e[0] - 3 * e[1]);
    double s1 = (e[0] - d) / 3, s2 = (e[0] + d) / 3;
    x[0] = bisect_cubic(e, 0.0, s1);
    x[1] = bisect_cubic(e, s1, s2);
    x[2] = bisect_cubic(e, s2, e[0]); /* every root <= the trace */
}

/* The rigid-body third arm mode, derived here: the test's own mass matrix
 * (finite-difference Hessian of its kinetic energy) and stiffness matrix
 * (k s s^T per muscle, eq. 13), the characteristic cubic det(K - lam M) = 0
 * from its invariants, solved by bisection. dva's eigen-solver must give
 * the same three frequencies; docs/MODEL.md's "about 13.79 Hz" is a loose
 * documentation check. Also: dva's frequencies satisfy the invariants of
 * its own matrices. */
static void test_rigid_body_third_mode(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    check_dual_file_numbers(p);
    dva_arm arm = p->arm;
    arm.form = &dva_formulation_rigid_body;
    double M[9], K[9], C[9], f[3];
    dva_model_arm_matrices(&arm, M, K, C, 3);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_natural_frequencies(M, K, 3, f, NULL, &ctx),
                     DVA_OK);
    assert_true(f[0] <= f[1] && f[1] <= f[2]);

    /* the test's own matrices: FD mass matrix of the rigid-body kinetic
     * energy (kinetic_energy turns every body at its absolute rate), and
     * K from Table 1 (shoulder, elbow, biceps over both, wrist) */
    double Mfd[9], e_fd[3], lam_fd[3];
    fd_mass_matrix(&arm, NULL, NULL, 0, Mfd);
    const double Kt[9] = {k1 + k3, k3, 0, k3, k2 + k3, 0, 0, 0, k4};
    invariants3(Mfd, Kt, e_fd);
    cubic_roots(e_fd, lam_fd);
    for (int i = 0; i < 3; i++) {
        char what[64];
        double f_hand = sqrt(lam_fd[i]) / (2 * PI);
        snprintf(what, sizeof what, "rigid-body f%d vs the test's cubic", i + 1);
        tu_assert_rel(f[i], f_hand, 1e-9, what);
        /* the root is a root */
        tu_assert_close(cubic_at(e_fd, lam_fd[i]), 0.0,
                        1e-9 * e_fd[0] * e_fd[0] * e_fd[0], "cubic residual");
    }
    /* MODEL.md: "about 13.79 Hz" (documentation check) */
    tu_assert_close(sqrt(lam_fd[2]) / (2 * PI), 13.79, 0.05, "rigid f3 (MODEL.md)");

    /* dva's frequencies against the invariants of dva's own matrices */
    double lam[3], e[3];
    for (int i = 0; i < 3; i++)
        lam[i] = pow(2 * PI * f[i], 2);
    invariants3(M, K, e);
    tu_assert_close(lam[0] + lam[1] + lam[2], e[0], 1e-10 * e[0], "e1");
    tu_assert_close(lam[0] * lam[1] + lam[0] * lam[2] + lam[1] * lam[2], e[1],
                    1e-10 * e[1], "e2");
    tu_assert_close(lam[0] * lam[1] * lam[2], e[2], 1e-10 * e[2], "e3");
    free(p);
}

/* Modes are generalised eigenvectors: K v_j = lam_j M v_j, M-orthogonal,
 * and scaled as model.h promises: M-normalised (v^T M v = 1) with the
 * largest component positive. */
static void test_modes_are_eigenvectors(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_system *s = tu_problem_system(p);
    double M[25], K[25], C[25], f[5], V[25], mm[5];
    dva_model_assemble(&s->arm, &s->device, s->pend, s->n_abs, M, K, C);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_natural_frequencies(M, K, 5, f, V, &ctx), DVA_OK);
    for (int i = 0; i < 5; i++) {
        mm[i] = 0;
        for (int r = 0; r < 5; r++)
            for (int c = 0; c < 5; c++)
                mm[i] += V[r * 5 + i] * M[r * 5 + c] * V[c * 5 + i];
        /* model.h: M-normalised, largest component positive */
        tu_assert_close(mm[i], 1.0, 1e-12, "v^T M v");
        double big = 0;
        for (int r = 0; r < 5; r++)
            if (fabs(V[r * 5 + i]) > fabs(big))
                big = V[r * 5 + i];
        assert_true(big > 0);
    }
    for (int j = 0; j < 5; j++) {
        double lam = pow(2 * PI * f[j], 2), vnorm = 0;
        for (int r = 0; r < 5; r++)
            vnorm = fmax(vnorm, fabs(V[r * 5 + j]));
        for (int r = 0; r < 5; r++) {
            double kv = 0, mv = 0, scale = 0;
            for (int c = 0; c < 5; c++) {
                kv += K[r * 5 + c] * V[c * 5 + j];
                mv += M[r * 5 + c] * V[c * 5 + j];
                scale += fabs(K[r * 5 + c]) * vnorm;
            }
            tu_assert_close(kv, lam * mv, 1e-10 * scale, "K v - lam M v");
        }
        for (int i = 0; i < 5; i++) {
            if (i == j)
                continue;
            double vmv = 0;
            for (int r = 0; r < 5; r++)
                for (int c = 0; c < 5; c++)
                    vmv += V[r * 5 + i] * M[r * 5 + c] * V[c * 5 + j];
            tu_assert_close(vmv, 0.0, 1e-10 * sqrt(mm[i] * mm[j]), "v_i^T M v_j");
        }
    }
    free(s);
    free(p);
}

/* A non-positive-definite mass matrix is reported, not returned. */
static void test_natural_frequencies_indefinite(void **state)
{
    (void)state;
    const double M[4] = {1, 0, 0, -1}, K[4] = {1, 0, 0, 1};
    double f[2];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_natural_frequencies(M, K, 2, f, NULL, &ctx),
                     DVA_ECOMPUTE);
    assert_true(strlen(dva_ctx_message(&ctx)) > 0);
}

/* 5. Topology errors of the gebai2016 formulation. */
static void test_gebai_topology_errors(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DUAL);
    dva_system *s = tu_problem_system(p);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_check(&s->arm, &s->device, s->pend, s->n_abs,
                                     &ctx), DVA_OK);

    dva_arm two = s->arm;
    two.n_segments = 2;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_check(&two, &s->device, s->pend, s->n_abs, &ctx),
                     DVA_EINPUT);
    assert_int_equal(ctx.status, DVA_EINPUT);
    assert_non_null(strstr(dva_ctx_message(&ctx), "three"));
    two.form = &dva_formulation_rigid_body; /* allowed there */
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_check(&two, &s->device, s->pend, s->n_abs, &ctx),
                     DVA_OK);

    dva_pendulum pd[DVA_MAX_ABSORBERS];
    memcpy(pd, s->pend, sizeof pd);
    pd[1].segment = 2; /* on the palm */
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_check(&s->arm, &s->device, pd, s->n_abs, &ctx),
                     DVA_EINPUT);
    assert_non_null(strstr(dva_ctx_message(&ctx), "found \"palm\""));

    memcpy(pd, s->pend, sizeof pd);
    pd[0].inertia = 1e-5;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_check(&s->arm, &s->device, pd, s->n_abs, &ctx),
                     DVA_EINPUT);
    assert_non_null(strstr(dva_ctx_message(&ctx), "inertia"));

    dva_arm rigid = s->arm;
    rigid.form = &dva_formulation_rigid_body;
    pd[0].segment = 2;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_check(&rigid, &s->device, pd, s->n_abs, &ctx),
                     DVA_OK);

    /* generic checks: absorber off the arm, non-positive mass */
    memcpy(pd, s->pend, sizeof pd);
    pd[0].segment = 3;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_check(&rigid, &s->device, pd, s->n_abs, &ctx),
                     DVA_EINPUT);
    memcpy(pd, s->pend, sizeof pd);
    pd[1].mass = 0.0;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_model_check(&rigid, &s->device, pd, s->n_abs, &ctx),
                     DVA_EINPUT);
    free(s);
    free(p);
}

/* The parser reports the same rule for a two-segment gebai2016 arm. */
static void test_gebai_two_segments_rejected_by_parser(void **state)
{
    (void)state;
    static const char text[] =
        "name = \"two\";\n"
        "arm = {\n"
        "  formulation = \"gebai2016\";\n"
        "  posture_deg = [0.0, 90.0];\n"
        "  segments = (\n"
        "    { name = \"upper_arm\"; joint = \"shoulder\"; mass = 2.070; inertia = 0.0228; length = 0.34280; com = 0.14946; },\n"
        "    { name = \"forearm\";   joint = \"elbow\";    mass = 1.160; inertia = 0.0082; length = 0.31113; com = 0.13379; }\n"
        "  );\n"
        "  muscles = (\n"
        "    { name = \"shoulder\"; spans = [\"shoulder\"]; stiffness = 180.0; beta = 0.002; },\n"
        "    { name = \"elbow\";    spans = [\"elbow\"];    stiffness = 70.0;  beta = 0.002; }\n"
        "  );\n"
        "};\n"
        "excitation = ( { joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode1\"; } );\n";
    dva_problem *p = malloc(sizeof *p);
    assert_non_null(p);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_problem_parse(text, "inline.cfg", p, &ctx), DVA_EINPUT);
    assert_non_null(strstr(dva_ctx_message(&ctx), "three"));
    free(p);
}

/* 6. Point Jacobian against central differences of fk_point. */
static void test_point_jacobian_fd(void **state)
{
    (void)state;
    dva_arm arm;
    dva_device dev;
    dva_pendulum pd[DVA_MAX_ABSORBERS];
    int n_abs;
    make_test_system(&arm, &dev, pd, &n_abs);
    /* a "random" posture from a fixed LCG */
    unsigned long long st = 0x2545F4914F6CDD1DULL;
    for (int trial = 0; trial < 5; trial++) {
        for (int k = 0; k < 3; k++) {
            st = st * 6364136223846793005ULL + 1442695040888963407ULL;
            arm.posture[k] = ((double)(st >> 11) / 9007199254740992.0 - 0.5)
                           * 2 * PI;
        }
        for (int seg = 0; seg < 3; seg++) {
            double L = arm.seg[seg].length;
            const double ss[4] = {0.0, arm.seg[seg].com, 0.7 * L, L};
            for (int si = 0; si < 4; si++) {
                double jx[DVA_MAX_SEGMENTS], jy[DVA_MAX_SEGMENTS];
                dva_model_point_jacobian(&arm, seg, ss[si], jx, jy);
                for (int k = 0; k < 3; k++) {
                    double qp[3], qm[3], xp, yp, xm, ym;
                    memcpy(qp, arm.posture, sizeof qp);
                    memcpy(qm, arm.posture, sizeof qm);
                    qp[k] += FD_H;
                    qm[k] -= FD_H;
                    fk_point(&arm, qp, seg, ss[si], &xp, &yp);
                    fk_point(&arm, qm, seg, ss[si], &xm, &ym);
                    tu_assert_close(jx[k], (xp - xm) / (2 * FD_H), 1e-9, "jx");
                    tu_assert_close(jy[k], (yp - ym) / (2 * FD_H), 1e-9, "jy");
                    if (k > seg)
                        assert_true(jx[k] == 0.0 && jy[k] == 0.0);
                }
            }
        }
    }
}

/* Formulation table. */
static void test_formulation_find(void **state)
{
    (void)state;
    assert_ptr_equal(dva_formulation_find("gebai2016"), &dva_formulation_gebai2016);
    assert_ptr_equal(dva_formulation_find("rigid-body"),
                     &dva_formulation_rigid_body);
    assert_null(dva_formulation_find("rigid"));
    assert_null(dva_formulation_find(""));
    double post[4];
    dva_model_default_posture(4, post);
    assert_true(post[0] == 0.0 && post[2] == 0.0 && post[3] == 0.0);
    tu_assert_close(post[1], PI / 2, 1e-15, "posture[1]");
    dva_model_default_posture(1, post);
    assert_true(post[0] == 0.0);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_eq16_gebai_assembly),
        cmocka_unit_test(test_eq20_arm_frequencies),
        cmocka_unit_test(test_rigid_body_mass_matches_kinetic_energy),
        cmocka_unit_test(test_rigid_body_mass_no_device),
        cmocka_unit_test(test_arm_matrices_leading_dimension),
        cmocka_unit_test(test_rigid_vs_gebai_palm_inertia),
        cmocka_unit_test(test_rigid_body_third_mode),
        cmocka_unit_test(test_modes_are_eigenvectors),
        cmocka_unit_test(test_natural_frequencies_indefinite),
        cmocka_unit_test(test_gebai_topology_errors),
        cmocka_unit_test(test_gebai_two_segments_rejected_by_parser),
        cmocka_unit_test(test_point_jacobian_fd),
        cmocka_unit_test(test_formulation_find),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
