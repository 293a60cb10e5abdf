/* Unit tests for dva/modes.h. Expected values: the damped oscillator's
 * closed form (lambda = -zeta w +- i w sqrt(1 - zeta^2), a = phi^2 (2
 * lambda m + c)), GSL's eigenvalues of the state matrix built here
 * independently (against the cold solve's refined undamped modes), the residual of (lambda^2 M + lambda C + K) phi, a state
 * rebuilt from its modal coordinates, and a new workspace's modes against
 * a warm one's and a forgotten one's. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>

#include "dva/model.h"
#include "dva/modes.h"
#include "dva/problem.h"
#include "dva/random.h"

#include "testutil.h"

#define DUAL DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg"
#define RANDOM DVA_SOURCE_ROOT "/problems/gebai2016-random.cfg"

/* The dual problem's controlled matrices (5 DOFs: 3 arm, 2 absorbers). */
typedef struct {
    int n;
    double M[DVA_MAX_DOF * DVA_MAX_DOF], K[DVA_MAX_DOF * DVA_MAX_DOF],
        C[DVA_MAX_DOF * DVA_MAX_DOF];
} matrices;

static matrices dual(double stiffness_scale)
{
    dva_problem *p = tu_load_problem_eb(DUAL);
    dva_system *s = tu_problem_system(p);
    matrices m;
    m.n = s->arm.n_segments + s->n_abs;
    for (int i = 0; i < s->n_abs; i++)
        s->pend[i].stiffness *= stiffness_scale;
    dva_model_assemble(&s->arm, &s->device, s->pend, s->n_abs, m.M, m.K, m.C);
    free(s);
    free(p);
    return m;
}

static dva_modes *solved(const matrices *m)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_modes *md = dva_modes_create(m->n, "test", &ctx);
    assert_non_null(md);
    assert_int_equal(dva_modes_solve(md, m->M, m->K, m->C, &ctx), DVA_OK);
    return md;
}

/* The eigenvalue of mo nearest z. */
static double complex nearest(const dva_modal *mo, double complex z)
{
    double complex best = mo->lam[0];
    for (int r = 1; r < mo->N; r++)
        if (cabs(mo->lam[r] - z) < cabs(best - z))
            best = mo->lam[r];
    return best;
}

/* Every eigenvalue of want has one of got within rel of it. */
static void assert_same_eigenvalues(const dva_modal *got, const dva_modal *want,
                                    double rel)
{
    for (int r = 0; r < want->N; r++) {
        double complex z = nearest(got, want->lam[r]);
        if (!(cabs(z - want->lam[r]) <= rel * cabs(want->lam[r])))
            fail_msg("eigenvalue %d: %g%+gi against %g%+gi", r, creal(z),
                     cimag(z), creal(want->lam[r]), cimag(want->lam[r]));
    }
}

static void test_oscillator_closed_form(void **state)
{
    (void)state;
    /* m = 2 kg, k = 800 N/m (w = 20 rad/s), zeta = 0.05 */
    double m = 2.0, k = 800.0, w = 20.0, zeta = 0.05, c = 2 * zeta * w * m;
    matrices s = {1, {m}, {k}, {c}};
    dva_modes *md = solved(&s);
    const dva_modal *mo = dva_modes_result(md);
    assert_int_equal(mo->N, 2);
    assert_int_equal(mo->n_red, 1);
    double complex want = -zeta * w + I * w * sqrt(1 - zeta * zeta);
    int r = mo->red[0], q = mo->partner[0];
    tu_assert_rel(creal(mo->lam[r]), creal(want), 1e-13, "decay");
    tu_assert_rel(cimag(mo->lam[r]), cimag(want), 1e-13, "frequency");
    tu_assert_rel(cimag(mo->lam[q]), -cimag(want), 1e-13, "partner");
    double complex a = mo->phi[r][0] * mo->phi[r][0] * (2 * mo->lam[r] * m + c);
    tu_assert_rel(cabs(mo->a[r]), cabs(a), 1e-13, "modal norm");
    tu_assert_rel(mo->tau, 1 / (zeta * w), 1e-13, "decay time");
    dva_modes_destroy(md);
}

/* An undamped oscillator (c = 0, w = 20 rad/s): the refined undamped
 * modes do not decay, so the cold solve is GSL's of the state matrix,
 * +-20i with no decay, and its decay time infinite. */
static void test_undamped_system_takes_state_matrix(void **state)
{
    (void)state;
    matrices s = {1, {2.0}, {800.0}, {0.0}};
    dva_modes *md = solved(&s);
    const dva_modal *mo = dva_modes_result(md);
    assert_int_equal(mo->undamped, 0);
    assert_int_equal(mo->warm, 0);
    for (int m = 0; m < 2; m++) {
        tu_assert_close(creal(mo->lam[m]), 0.0, 1e-12, "no decay");
        tu_assert_rel(fabs(cimag(mo->lam[m])), 20.0, 1e-13, "frequency");
    }
    assert_true(isinf(mo->tau));
    dva_modes_destroy(md);
}

/* The dual's ten eigenvalues are GSL's of [0 I; -M^-1 K  -M^-1 C], built
 * here by Gauss-Jordan elimination of M; each mode leaves a residual of
 * 1e-10 of its terms' size. */
/* Every mode of mo leaves a residual of (lambda^2 M + lambda C + K) phi
 * within tol of its terms' size. */
static void assert_small_residuals(const matrices *s, const dva_modal *mo,
                                   double tol)
{
    int n = s->n;
    for (int r = 0; r < mo->N; r++) {
        double complex l = mo->lam[r];
        double res = 0, size = 0;
        for (int i = 0; i < n; i++) {
            double complex q = 0;
            for (int j = 0; j < n; j++) {
                int k = i * n + j;
                q += (l * l * s->M[k] + l * s->C[k] + s->K[k]) * mo->phi[r][j];
                size = fmax(size, (cabs(l * l) * fabs(s->M[k]) + cabs(l) * fabs(s->C[k])
                                   + fabs(s->K[k])) * cabs(mo->phi[r][j]));
            }
            res = fmax(res, cabs(q));
        }
        if (!(res <= tol * size))
            fail_msg("mode %d (%g%+gi): residual %g of %g", r, creal(l),
                     cimag(l), res, size);
    }
}

static void test_dual_against_gsl(void **state)
{
    (void)state;
    matrices s = dual(1.0);
    int n = s.n, N = 2 * n;
    double Mi[DVA_MAX_DOF * DVA_MAX_DOF], A[4 * DVA_MAX_DOF * DVA_MAX_DOF] = {0};
    double W[DVA_MAX_DOF][2 * DVA_MAX_DOF];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < 2 * n; j++)
            W[i][j] = j < n ? s.M[i * n + j] : (j - n == i);
    for (int c = 0; c < n; c++) { /* M is positive definite: no pivoting */
        double d = W[c][c];
        for (int j = 0; j < 2 * n; j++)
            W[c][j] /= d;
        for (int i = 0; i < n; i++)
            if (i != c) {
                double f = W[i][c];
                for (int j = 0; j < 2 * n; j++)
                    W[i][j] -= f * W[c][j];
            }
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            Mi[i * n + j] = W[i][n + j];
    for (int i = 0; i < n; i++) {
        A[i * N + n + i] = 1.0;
        for (int j = 0; j < n; j++)
            for (int l = 0; l < n; l++) {
                A[(n + i) * N + j] -= Mi[i * n + l] * s.K[l * n + j];
                A[(n + i) * N + n + j] -= Mi[i * n + l] * s.C[l * n + j];
            }
    }
    gsl_matrix_view Av = gsl_matrix_view_array(A, N, N);
    gsl_vector_complex *ev = gsl_vector_complex_alloc(N);
    gsl_eigen_nonsymm_workspace *w = gsl_eigen_nonsymm_alloc(N);
    assert_int_equal(gsl_eigen_nonsymm(&Av.matrix, ev, w), GSL_SUCCESS);
    dva_modes *md = solved(&s);
    const dva_modal *mo = dva_modes_result(md);
    assert_int_equal(mo->undamped, 1); /* the route compared: refined undamped modes */
    assert_int_equal(mo->N, N);
    assert_int_equal(mo->n_red, n);
    for (int r = 0; r < N; r++) {
        gsl_complex g = gsl_vector_complex_get(ev, r);
        double complex z = GSL_REAL(g) + I * GSL_IMAG(g), got = nearest(mo, z);
        if (!(cabs(got - z) <= 1e-10 * cabs(z)))
            fail_msg("eigenvalue %d: %g%+gi against GSL's %g%+gi", r,
                     creal(got), cimag(got), creal(z), cimag(z));
    }
    assert_small_residuals(&s, mo, 1e-10);
    gsl_eigen_nonsymm_free(w);
    gsl_vector_complex_free(ev);
    dva_modes_destroy(md);
}

/* A state [q; v] rebuilt from its modal coordinates, sum eta_m [phi_m;
 * lambda_m phi_m]: the modes are a basis and the norms a_m are right. */
/* A state rebuilt from md's modal coordinates (n DOFs), q to tq and v to
 * tv (absolute; the state's entries are up to 0.5). */
static void assert_rebuilds(dva_modes *md, int n, double tq, double tv)
{
    const dva_modal *mo = dva_modes_result(md);
    double q[DVA_MAX_DOF], v[DVA_MAX_DOF];
    double complex eta[DVA_MODES_MAX];
    for (int j = 0; j < n; j++) {
        q[j] = 0.1 * (j + 1) * (j % 2 ? -1 : 1);
        v[j] = 0.3 - 0.2 * j;
    }
    dva_modes_coordinates(md, q, v, eta);
    for (int j = 0; j < n; j++) {
        double complex rq = 0, rv = 0;
        for (int m = 0; m < mo->N; m++) {
            rq += eta[m] * mo->phi[m][j];
            rv += eta[m] * mo->lam[m] * mo->phi[m][j];
        }
        tu_assert_close(creal(rq), q[j], tq, "q");
        tu_assert_close(creal(rv), v[j], tv, "v");
        tu_assert_close(cimag(rq), 0.0, tq, "q imaginary");
    }
}

static void test_coordinates_rebuild_a_state(void **state)
{
    (void)state;
    matrices s = dual(1.0);
    dva_modes *md = solved(&s);
    assert_rebuilds(md, s.n, 1e-12, 1e-11);
    dva_modes_destroy(md);
}

/* The dual's absorbers stiff and overdamped (c = 1e6 J, k = 20 c, the
 * second 1 % stiffer): a fast real mode near -c/J and a slow one near
 * -k/c each (their product k/J, their sum c/J), 1e5 apart. GSL's vectors
 * of the fast modes miss the basis check (a rebuild error of 2 %); the
 * refined ones pass it, leave residuals of rounding and rebuild a state.
 * A search at a bound of the mass position reaches such designs. */
static void test_stiff_overdamped_absorbers(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(DUAL);
    dva_system *sy = tu_problem_system(p);
    matrices s;
    s.n = sy->arm.n_segments + sy->n_abs;
    for (int i = 0; i < sy->n_abs; i++) {
        dva_pendulum *q = &sy->pend[i];
        q->damping = 1e6 * (q->mass * q->arm * q->arm + q->inertia);
        q->stiffness = 20 * (1 + 0.01 * i) * q->damping;
    }
    dva_model_assemble(&sy->arm, &sy->device, sy->pend, sy->n_abs, s.M, s.K, s.C);
    dva_modes *md = solved(&s);
    const dva_modal *mo = dva_modes_result(md);
    assert_small_residuals(&s, mo, 1e-13);
    for (int i = 0; i < sy->n_abs; i++) { /* the slow modes, to 1e-3 */
        double complex z = nearest(mo, -20 * (1 + 0.01 * i));
        tu_assert_rel(creal(z), -20 * (1 + 0.01 * i), 1e-3, "slow mode");
        assert_true(cimag(z) == 0);
    }
    assert_rebuilds(md, s.n, 1e-9, 1e-9);
    dva_modes_destroy(md);
    free(sy);
    free(p);
}

/* A warm solve (the modes of the dual with 5 % stiffer absorbers, refined)
 * lands on a new workspace's modes to 1e-13; after dva_modes_forget the
 * next solve is a new workspace's bit for bit. */
static void test_warm_cold_and_forget(void **state)
{
    (void)state;
    matrices a = dual(1.05), b = dual(1.0);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_modes *warm = solved(&a), *cold = solved(&b);
    assert_int_equal(dva_modes_solve(warm, b.M, b.K, b.C, &ctx), DVA_OK);
    const dva_modal *w = dva_modes_result(warm), *c = dva_modes_result(cold);
    assert_int_equal(w->warm, 1);
    assert_same_eigenvalues(w, c, 1e-13);
    dva_modes_forget(warm);
    assert_int_equal(dva_modes_solve(warm, a.M, a.K, a.C, &ctx), DVA_OK);
    dva_modes *fresh = solved(&a);
    assert_memory_equal(dva_modes_result(warm), dva_modes_result(fresh),
                        sizeof(dva_modal));
    dva_modes_destroy(fresh);
    dva_modes_destroy(warm);
    dva_modes_destroy(cold);
}

/* An overdamped oscillator (zeta = 2): two real modes, -w (zeta -+
 * sqrt(zeta^2 - 1)), each standing alone; a warm solve from zeta = 2.1
 * lands on them to 1e-13 and stays real. */
static void test_overdamped_real_modes(void **state)
{
    (void)state;
    double m = 2.0, k = 800.0, w = 20.0;
    matrices s = {1, {m}, {k}, {2 * 2.0 * w * m}}, t = {1, {m}, {k}, {2 * 2.1 * w * m}};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_modes *cold = solved(&s), *warm = solved(&t);
    assert_int_equal(dva_modes_solve(warm, s.M, s.K, s.C, &ctx), DVA_OK);
    double want[2] = {-w * (2.0 - sqrt(3.0)), -w * (2.0 + sqrt(3.0))};
    assert_int_equal(dva_modes_result(warm)->warm, 1);
    assert_int_equal(dva_modes_result(cold)->warm, 0);
    assert_int_equal(dva_modes_result(cold)->undamped, 1); /* two real guesses */
    for (int v = 0; v < 2; v++) {
        const dva_modal *mo = dva_modes_result(v ? warm : cold);
        assert_int_equal(mo->n_red, 2);
        for (int r = 0; r < 2; r++) {
            assert_int_equal(mo->partner[r], -1);
            assert_true(cimag(mo->lam[mo->red[r]]) == 0);
        }
        for (int i = 0; i < 2; i++) {
            double complex z = nearest(mo, want[i]);
            tu_assert_rel(creal(z), want[i], 1e-13, "real mode");
        }
        tu_assert_rel(mo->tau, 1 / (w * (2.0 - sqrt(3.0))), 1e-12, "decay time");
    }
    dva_modes_destroy(warm);
    dva_modes_destroy(cold);
}

/* The dual with both absorbers overdamped (each at twice its critical
 * damping 2 sqrt(k J) on its own, J = m a^2 + I): its real modes and
 * pairs from a warm solve (2.1 times) agree with a new workspace's to
 * 1e-13. */
static void test_dual_overdamped_warm(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem_eb(DUAL);
    dva_system *sy = tu_problem_system(p);
    matrices a, b;
    a.n = b.n = sy->arm.n_segments + sy->n_abs;
    double crit[DVA_MAX_ABSORBERS];
    for (int i = 0; i < sy->n_abs; i++) {
        const dva_pendulum *q = &sy->pend[i];
        crit[i] = 2 * sqrt(q->stiffness * (q->mass * q->arm * q->arm + q->inertia));
    }
    for (int i = 0; i < sy->n_abs; i++)
        sy->pend[i].damping = 2.1 * crit[i];
    dva_model_assemble(&sy->arm, &sy->device, sy->pend, sy->n_abs, a.M, a.K, a.C);
    for (int i = 0; i < sy->n_abs; i++)
        sy->pend[i].damping = 2.0 * crit[i];
    dva_model_assemble(&sy->arm, &sy->device, sy->pend, sy->n_abs, b.M, b.K, b.C);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_modes *warm = solved(&a), *cold = solved(&b);
    const dva_modal *c = dva_modes_result(cold), *w = dva_modes_result(warm);
    int real = 0;
    for (int r = 0; r < c->n_red; r++)
        real += c->partner[r] < 0;
    assert_true(real >= 2); /* the absorbers' modes are overdamped */
    assert_int_equal(dva_modes_solve(warm, b.M, b.K, b.C, &ctx), DVA_OK);
    assert_int_equal(w->warm, 1);
    assert_same_eigenvalues(w, c, 1e-13);
    dva_modes_destroy(warm);
    dva_modes_destroy(cold);
    free(sy);
    free(p);
}

/* The state matrix's lower blocks and M^-1 b against M times them. */
static void test_state_blocks(void **state)
{
    (void)state;
    matrices s = dual(1.0);
    int n = s.n;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_modes *md = dva_modes_create(n, "test", &ctx);
    double A[DVA_MAX_DOF * DVA_MAX_DOF], B[DVA_MAX_DOF * DVA_MAX_DOF],
        b[DVA_MAX_DOF], x[DVA_MAX_DOF];
    assert_int_equal(dva_modes_state_blocks(md, s.M, s.K, s.C, A, B, &ctx), DVA_OK);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double ma = 0, mb = 0;
            for (int l = 0; l < n; l++) {
                ma += s.M[i * n + l] * A[l * n + j];
                mb += s.M[i * n + l] * B[l * n + j];
            }
            tu_assert_close(ma, -s.K[i * n + j], 1e-9 * (1 + fabs(s.K[i * n + j])), "M A");
            tu_assert_close(mb, -s.C[i * n + j], 1e-9 * (1 + fabs(s.C[i * n + j])), "M B");
        }
    for (int j = 0; j < n; j++)
        b[j] = x[j] = 1.0 + j;
    assert_int_equal(dva_modes_mass_solve(md, x), 0);
    for (int i = 0; i < n; i++) {
        double mx = 0;
        for (int l = 0; l < n; l++)
            mx += s.M[i * n + l] * x[l];
        tu_assert_close(mx, b[i], 1e-12, "M x");
    }
    dva_modes_destroy(md);
}

/* A mass matrix that is not positive definite: DVA_ECOMPUTE, the caller
 * named; a size out of range: no workspace. */
static void test_refusals(void **state)
{
    (void)state;
    matrices s = {2, {1, 2, 2, 1}, {1, 0, 0, 1}, {0.1, 0, 0, 0.1}};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_modes *md = dva_modes_create(2, "checker", &ctx);
    assert_int_equal(dva_modes_solve(md, s.M, s.K, s.C, &ctx), DVA_ECOMPUTE);
    tu_assert_contains(ctx.msg, "checker");
    tu_assert_contains(ctx.msg, "positive definite");
    dva_modes_destroy(md);
    dva_ctx_init(&ctx);
    assert_null(dva_modes_create(0, "checker", &ctx));
    assert_int_equal(ctx.status, DVA_EINPUT);
    assert_null(dva_modes_create(DVA_MAX_DOF + 1, "checker", &ctx));
    dva_modes_destroy(NULL);
}

/* The random response's moments through a warm solve agree with a new
 * workspace's to 1e-12, and after dva_random_forget they are a new
 * workspace's bit for bit. */
static void test_random_warm_start(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(RANDOM);
    dva_system *s = tu_problem_system(p);
    int n = s->arm.n_segments + s->n_abs;
    matrices a, b;
    a.n = b.n = n;
    dva_model_assemble(&s->arm, &s->device, s->pend, s->n_abs, b.M, b.K, b.C);
    for (int i = 0; i < s->n_abs; i++)
        s->pend[i].stiffness *= 1.05;
    dva_model_assemble(&s->arm, &s->device, s->pend, s->n_abs, a.M, a.K, a.C);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_random *rw = dva_random_create(n, &s->exc, &ctx),
               *nw = dva_random_create(n, &s->exc, &ctx);
    double mw[DVA_MAX_DOF][4], mc[DVA_MAX_DOF][4], mf[DVA_MAX_DOF][4];
    assert_int_equal(dva_random_moments(rw, a.M, a.K, a.C, NULL, n, mw, &ctx), DVA_OK);
    assert_int_equal(dva_random_moments(rw, b.M, b.K, b.C, NULL, n, mw, &ctx), DVA_OK);
    assert_int_equal(dva_random_moments(nw, b.M, b.K, b.C, NULL, n, mc, &ctx), DVA_OK);
    for (int j = 0; j < n; j++)
        for (int k = 0; k < 4; k++)
            tu_assert_rel(mw[j][k], mc[j][k], 1e-12, "warm moment");
    dva_random_forget(rw);
    assert_int_equal(dva_random_moments(rw, b.M, b.K, b.C, NULL, n, mf, &ctx), DVA_OK);
    assert_memory_equal(mf, mc, sizeof(double) * 4 * n);
    dva_random_destroy(nw);
    dva_random_destroy(rw);
    free(s);
    free(p);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_oscillator_closed_form),
        cmocka_unit_test(test_dual_against_gsl),
        cmocka_unit_test(test_undamped_system_takes_state_matrix),
        cmocka_unit_test(test_coordinates_rebuild_a_state),
        cmocka_unit_test(test_warm_cold_and_forget),
        cmocka_unit_test(test_overdamped_real_modes),
        cmocka_unit_test(test_dual_overdamped_warm),
        cmocka_unit_test(test_stiff_overdamped_absorbers),
        cmocka_unit_test(test_state_blocks),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_random_warm_start),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
