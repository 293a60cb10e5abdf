/* Gravity (gravity.h): the pendulum's frequency hanging and inverted, the
 * static deflection as the stationary point of the potential, the chain's
 * gravity stiffness and mass matrix about it against finite differences of
 * an energy built here, and results unchanged without gravity. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <complex.h>

#include "dva/analysis.h"
#include "dva/gravity.h"
#include "dva/model.h"
#include "dva/problem.h"
#include "dva/response.h"
#include "testutil.h"

#define G 9.81
#define VERTICAL DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual-vertical.cfg"
#define PHYSICAL DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual.cfg"

/* One stiff segment (a fixed base for the pendulum) and one pendulum. */
static void one_pendulum(dva_arm *arm, dva_pendulum *p, double direction)
{
    memset(arm, 0, sizeof *arm);
    arm->form = &dva_formulation_rigid_body;
    arm->n_segments = 1;
    arm->seg[0] = (dva_segment){"upper_arm", "shoulder", 1.0, 0.01, 0.3, 0.15};
    arm->n_muscles = 1;
    arm->mus[0] = (dva_muscle){.name = "shoulder", .first = 0, .count = 1,
                               .stiffness = 1e10};
    arm->gravity = (dva_gravity){1, direction, G};
    *p = (dva_pendulum){.segment = 0, .position = 0.2, .mass = 0.1,
                        .arm = 0.08, .stiffness = 0.4, .damping = 0};
}

/* The pendulum's frequency of the assembled two-DOF system, Hz. */
static double pendulum_hz(const dva_arm *arm, const dva_pendulum *p,
                          double *rest)
{
    double M[4], K[4], C[4], f[2];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_gravity_assemble(arm, NULL, p, 1, NULL, rest, M, K, C, &ctx)
        || dva_model_natural_frequencies(M, K, 2, f, NULL, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    return f[0];
}

/* Hanging below its clamp and inverted above it: sqrt(k/(m a^2) +- g/a)
 * (no static deflection, theta0 = 0 or pi). */
static void test_pendulum_hanging_inverted(void **state)
{
    (void)state;
    dva_arm arm;
    dva_pendulum p;
    double rest;
    one_pendulum(&arm, &p, 0.0);
    double k = p.stiffness, m = p.mass, a = p.arm;
    double want = sqrt(k / (m * a * a) + G / a) / (2 * M_PI);
    tu_assert_rel(pendulum_hz(&arm, &p, &rest), want, 1e-8, "hanging");
    assert_true(rest == 0.0);
    one_pendulum(&arm, &p, M_PI);
    want = sqrt(k / (m * a * a) - G / a) / (2 * M_PI);
    tu_assert_rel(pendulum_hz(&arm, &p, &rest), want, 1e-8, "inverted");
    /* without gravity: sqrt(k/(m a^2)) */
    arm.gravity.present = 0;
    tu_assert_rel(pendulum_hz(&arm, &p, &rest), sqrt(k / (m * a * a)) / (2 * M_PI),
                  1e-8, "no gravity");
    /* inverted and too heavy for its spring (mga > k): it falls over to
     * the equilibrium k psi = mga sin psi off the vertical, and is stable
     * there (k - mga cos psi > 0) */
    one_pendulum(&arm, &p, M_PI);
    double mga = 1.25 * k;
    p.mass = mga / (G * a);
    double f = pendulum_hz(&arm, &p, &rest);
    assert_true(fabs(rest) > 0.5);
    tu_assert_close(k * fabs(rest), mga * sin(fabs(rest)), 1e-12, "fallen over");
    assert_true(k - mga * cos(rest) > 0 && f > 0);
    /* hanging it is stable for any load; a negative moment is bad input */
    dva_gravity_solver *s = dva_gravity_solver_alloc();
    double psi, klin;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_non_null(s);
    assert_int_equal(dva_gravity_pendulum_equilibrium(s, k, mga, 0.0, &psi,
                                                      &klin, &ctx), DVA_OK);
    assert_int_equal(dva_gravity_pendulum_equilibrium(s, k, -mga, 0.0, &psi,
                                                      &klin, &ctx), DVA_EINPUT);
    dva_gravity_solver_free(s);
}

/* The first root of h on (a, b), where h changes sign once between a
 * grid of n cells' first sign change: by bisection to the last bit. */
static double first_root(double (*h)(double, const double *), const double *q,
                         double a, double b, int n)
{
    double ha = h(a, q), lo = a, hi = b;
    for (int j = 1; j <= n; j++) {
        double x = a + (b - a) * j / n;
        if ((h(x, q) > 0) != (ha > 0)) {
            lo = a + (b - a) * (j - 1) / n;
            hi = x;
            break;
        }
    }
    for (int it = 0; it < 200; it++) {
        double m = 0.5 * (lo + hi);
        if (m == lo || m == hi)
            break;
        if ((h(m, q) > 0) == (h(lo, q) > 0))
            lo = m;
        else
            hi = m;
    }
    return 0.5 * (lo + hi);
}

/* q = {k, mga, theta0}: the residual k psi + mga sin(theta0 + psi) */
static double sag_residual(double psi, const double *q)
{
    return q[0] * psi + q[1] * sin(q[2] + psi);
}

/* sin(x)/x - k/mga: the fallen-over angle of an upright pendulum */
static double fallen(double x, const double *q)
{
    return sin(x) / x - q[0] / q[1];
}

/* Heavier than its spring (mga > k), an upright pendulum falls over to
 * the first root of k x = mga sin x in (0, pi), and a leaning one to the
 * first root from the unloaded beam towards hanging, never past hanging
 * (the residual's further roots wind the spring round; a bracket of width
 * mga/k once found one at -1949 deg), and is stable there. The references:
 * bisection on a grid 2000 times finer than the solver's. Near mga = k the
 * upright's residual is a small difference: its rounding noise once gave a
 * false root beside psi = 0, "unstable". */
static void test_pendulum_heavy_branch(void **state)
{
    (void)state;
    dva_gravity_solver *s = dva_gravity_solver_alloc();
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_non_null(s);
    const double ratios[] = {1.00003, 1.25, 60.0};
    for (size_t i = 0; i < sizeof ratios / sizeof ratios[0]; i++) {
        double q[3] = {0.0648, 0.0648 * ratios[i], M_PI}, psi, klin;
        assert_int_equal(dva_gravity_pendulum_equilibrium(s, q[0], q[1], M_PI,
                                                          &psi, &klin, &ctx),
                         DVA_OK);
        double want = first_root(fallen, q, 1e-9, M_PI, 128000);
        tu_assert_rel(fabs(psi), want, 1e-9, "upright, fallen over");
        tu_assert_rel(klin, q[0] - q[1] * cos(want), 1e-6, "its stiffness");
        assert_true(klin > 0);
    }
    /* leaning 0.01 rad off upright, 60 times too heavy; and held out
     * horizontally, 5 times: between the unloaded beam and hanging */
    const double lean[][3] = {{1.0, 60.0, M_PI - 0.01}, {1.0, 5.0, M_PI / 2}};
    for (size_t i = 0; i < 2; i++) {
        const double *q = lean[i];
        double psi, klin;
        assert_int_equal(dva_gravity_pendulum_equilibrium(s, q[0], q[1], q[2],
                                                          &psi, &klin, &ctx),
                         DVA_OK);
        double want = first_root(sag_residual, q, 0.0, -q[2], 128000);
        tu_assert_rel(psi, want, 1e-9, "leaning");
        assert_true(psi < 0 && psi > -q[2] && klin > 0);
    }
    dva_gravity_solver_free(s);
}

/* Held out horizontally (theta0 = pi/2): the sag solves psi = -(mga/k)
 * cos psi, here by fixed-point iteration (a contraction for mga < k), and
 * the frequency is sqrt((k + mga sin|psi|)/(m a^2)): stiffer as it sags
 * towards hanging. */
static void test_pendulum_horizontal_sag(void **state)
{
    (void)state;
    dva_arm arm;
    dva_pendulum p;
    double rest;
    one_pendulum(&arm, &p, -M_PI / 2); /* host at 0, gravity along -y */
    double k = p.stiffness, mga = p.mass * G * p.arm, psi = 0;
    for (int i = 0; i < 200; i++)
        psi = -(mga / k) * cos(psi);
    double f = pendulum_hz(&arm, &p, &rest);
    tu_assert_close(rest, psi, 1e-13, "sag");
    tu_assert_rel(f, sqrt((k + mga * sin(fabs(psi))) / (p.mass * p.arm * p.arm))
                         / (2 * M_PI), 1e-8, "frequency about the sag");
}

/* Energy: the sag is the minimum of U - W (strain energy minus the work
 * of gravity), and in the small-load limit Clapeyron's W = 2 U holds. */
static void test_static_energy_balance(void **state)
{
    (void)state;
    dva_gravity_solver *s = dva_gravity_solver_alloc();
    assert_non_null(s);
    const double th[] = {0.3, M_PI / 2, 2.0, -1.1, M_PI - 0.2};
    for (size_t i = 0; i < sizeof th / sizeof *th; i++) {
        double k = 0.4, mga = 0.08, psi, klin;
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        assert_int_equal(dva_gravity_pendulum_equilibrium(s, k, mga, th[i],
                                                          &psi, &klin, &ctx),
                         DVA_OK);
        /* the potential built here: U = k psi^2/2, W = mga (cos(th + psi)
         * - cos th), the mass's fall along gravity */
#define V(x) (0.5 * k * (x) * (x) - mga * (cos(th[i] + (x)) - cos(th[i])))
        double h = 1e-4, d1 = (V(psi + h) - V(psi - h)) / (2 * h);
        double d2 = (V(psi + h) - 2 * V(psi) + V(psi - h)) / (h * h);
        tu_assert_close(d1, 0.0, 1e-9, "stationary");
        tu_assert_rel(d2, klin, 1e-6, "its curvature is the stiffness");
        assert_true(V(psi) < V(psi + 0.01) && V(psi) < V(psi - 0.01));
        /* small load: W / (2 U) -> 1 */
        double small = 1e-5;
        assert_int_equal(dva_gravity_pendulum_equilibrium(s, k, small, th[i],
                                                          &psi, &klin, &ctx),
                         DVA_OK);
        double W = small * (cos(th[i] + psi) - cos(th[i])), U = 0.5 * k * psi * psi;
        tu_assert_rel(W, 2 * U, 1e-4, "Clapeyron");
#undef V
    }
    /* no allocation with a solver given */
    dva_arm arm;
    dva_pendulum p;
    one_pendulum(&arm, &p, 0.4);
    double rest;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    long before = tu_allocations();
    assert_int_equal(dva_gravity_rest_angles(&arm, &p, 1, s, &rest, &ctx), DVA_OK);
    assert_true(tu_allocations() == before);
    dva_gravity_solver_free(s);
    dva_gravity_solver_free(NULL);
}

/* ---- a whole chain against an energy built here ------------------------ */

typedef struct {
    dva_arm arm;
    dva_device dev;
    dva_pendulum pend[2];
    double rest[2];
} chain;

static void make_chain(chain *c)
{
    memset(c, 0, sizeof *c);
    dva_arm *a = &c->arm;
    a->form = &dva_formulation_rigid_body;
    a->n_segments = 3;
    a->seg[0] = (dva_segment){"upper_arm", "shoulder", 2.0, 0.021, 0.33, 0.145};
    a->seg[1] = (dva_segment){"forearm", "elbow", 1.2, 0.0085, 0.30, 0.13};
    a->seg[2] = (dva_segment){"palm", "wrist", 0.5, 0.0011, 0.17, 0.085};
    a->posture[0] = 0.3;
    a->posture[1] = 1.2;
    a->posture[2] = -0.4;
    a->n_muscles = 2;
    a->mus[0] = (dva_muscle){.name = "m0", .first = 0, .count = 2, .stiffness = 40};
    a->mus[1] = (dva_muscle){.name = "m1", .first = 2, .count = 1, .stiffness = 10};
    a->gravity = (dva_gravity){1, 0.7, G};
    c->dev = (dva_device){1, 1, 0.2, 0.052};
    c->pend[0] = (dva_pendulum){1, 0.2, 0.105, 0.0776, 2e-5, 0.3958, 0};
    c->pend[1] = (dva_pendulum){2, 0.05, 0.085, 0.053, 0, 0.4338, 0};
}

/* Positions (x, y) of every mass at coordinates q (3 joints, 2 pendulum
 * angles, each from its rest posture plus q), by forward kinematics; the
 * absolute angle of each body in ang. Masses: 3 segment centres, device,
 * 2 pendulum masses. */
static void fk(const chain *c, const double *q, double *x, double *y,
               double *ang)
{
    double px = 0, py = 0, phi = 0, jx[3], jy[3], phis[3];
    for (int j = 0; j < 3; j++) {
        phi += c->arm.posture[j] + q[j];
        phis[j] = phi;
        jx[j] = px; /* the joint's position */
        jy[j] = py;
        x[j] = px + c->arm.seg[j].com * cos(phi);
        y[j] = py + c->arm.seg[j].com * sin(phi);
        ang[j] = phi;
        px += c->arm.seg[j].length * cos(phi);
        py += c->arm.seg[j].length * sin(phi);
    }
    int s = c->dev.segment;
    x[3] = jx[s] + c->dev.position * cos(phis[s]);
    y[3] = jy[s] + c->dev.position * sin(phis[s]);
    ang[3] = phis[s];
    for (int i = 0; i < 2; i++) {
        const dva_pendulum *p = &c->pend[i];
        double cx = jx[p->segment] + p->position * cos(phis[p->segment]);
        double cy = jy[p->segment] + p->position * sin(phis[p->segment]);
        double th = phis[p->segment] + c->rest[i] + q[3 + i];
        x[4 + i] = cx + p->arm * cos(th);
        y[4 + i] = cy + p->arm * sin(th);
        ang[4 + i] = th;
    }
}

static double mass_of(const chain *c, int b)
{
    return b < 3 ? c->arm.seg[b].mass : b == 3 ? c->dev.mass
                                               : c->pend[b - 4].mass;
}

/* Potential: gravity -sum m g.r, the muscles' and the pendulums' springs
 * (about the posture, their static torque aside: it does not change the
 * second derivative), and the pendulums' springs from their unloaded
 * angle (rest + q). */
static double potential(const chain *c, const double *q)
{
    double x[6], y[6], ang[6], V = 0;
    const dva_gravity *g = &c->arm.gravity;
    fk(c, q, x, y, ang);
    for (int b = 0; b < 6; b++)
        V -= mass_of(c, b) * g->g * (x[b] * cos(g->direction)
                                     + y[b] * sin(g->direction));
    for (int m = 0; m < c->arm.n_muscles; m++) {
        double s = 0;
        for (int j = 0; j < c->arm.mus[m].count; j++)
            s += q[c->arm.mus[m].first + j];
        V += 0.5 * c->arm.mus[m].stiffness * s * s;
    }
    for (int i = 0; i < 2; i++) {
        double psi = c->rest[i] + q[3 + i];
        V += 0.5 * c->pend[i].stiffness * psi * psi;
    }
    return V;
}

static void test_chain_against_energy(void **state)
{
    (void)state;
    chain *c = malloc(sizeof *c);
    assert_non_null(c);
    make_chain(c);
    double M[25], K[25], C[25];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_gravity_assemble(&c->arm, &c->dev, c->pend, 2, NULL,
                                          c->rest, M, K, C, &ctx), DVA_OK);
    assert_true(c->rest[0] != 0 && c->rest[1] != 0);
    double h = 1e-4, q[5] = {0};
    /* the absorbers are in equilibrium at their sag: dV/dpsi = 0 */
    for (int i = 3; i < 5; i++) {
        q[i] = h;
        double vp = potential(c, q);
        q[i] = -h;
        double vm = potential(c, q);
        q[i] = 0;
        tu_assert_close((vp - vm) / (2 * h), 0.0, 1e-9, "absorber equilibrium");
    }
    /* K is the Hessian of the potential */
    for (int r = 0; r < 5; r++)
        for (int s = 0; s < 5; s++) {
            double v[4];
            for (int k = 0; k < 4; k++) {
                q[r] += (k & 1 ? -h : h);
                q[s] += (k & 2 ? -h : h);
                v[k] = potential(c, q);
                q[r] = q[s] = 0;
            }
            double fd = (v[0] - v[1] - v[2] + v[3]) / (4 * h * h);
            char what[32];
            snprintf(what, sizeof what, "K[%d][%d]", r, s);
            tu_assert_close(K[r * 5 + s], fd, 1e-5 * (1 + fabs(fd)), what);
        }
    /* M = sum m J^T J + sum I w^T w, J by central differences of fk */
    double Jx[6][5], Jy[6][5], W[6][5];
    for (int k = 0; k < 5; k++) {
        double xp[6], yp[6], ap[6], xm[6], ym[6], am[6];
        q[k] = h;
        fk(c, q, xp, yp, ap);
        q[k] = -h;
        fk(c, q, xm, ym, am);
        q[k] = 0;
        for (int b = 0; b < 6; b++) {
            Jx[b][k] = (xp[b] - xm[b]) / (2 * h);
            Jy[b][k] = (yp[b] - ym[b]) / (2 * h);
            W[b][k] = (ap[b] - am[b]) / (2 * h);
        }
    }
    for (int r = 0; r < 5; r++)
        for (int s = 0; s < 5; s++) {
            double m = 0;
            for (int b = 0; b < 6; b++) {
                double Ib = b < 3 ? c->arm.seg[b].inertia
                                 : b == 3 ? 0 : c->pend[b - 4].inertia;
                m += mass_of(c, b) * (Jx[b][r] * Jx[b][s] + Jy[b][r] * Jy[b][s])
                   + Ib * W[b][r] * W[b][s];
            }
            char what[32];
            snprintf(what, sizeof what, "M[%d][%d]", r, s);
            tu_assert_close(M[r * 5 + s], m, 1e-8, what);
        }
    free(c);
}

/* ---- problems ---------------------------------------------------------- */

/* Two analyses agree bit for bit in every figure a report prints. */
static void assert_same_analysis(const dva_analysis *a, const dva_analysis *b)
{
    int nd = a->sys.arm.n_segments + a->sys.n_abs;
    assert_int_equal(memcmp(a->ctl_hz, b->ctl_hz, sizeof(double) * nd), 0);
    assert_int_equal(memcmp(a->arm_hz, b->arm_hz, sizeof a->arm_hz), 0);
    assert_int_equal(memcmp(a->resp.X, b->resp.X, sizeof a->resp.X), 0);
    assert_int_equal(memcmp(a->resp.peak, b->resp.peak, sizeof a->resp.peak), 0);
    assert_int_equal(memcmp(a->resp.reduction, b->resp.reduction,
                            sizeof a->resp.reduction), 0);
    for (int i = 0; i < a->sys.n_abs; i++) {
        const dva_absorber_result *x = &a->abs[i], *y = &b->abs[i];
        assert_true(x->angle_peak == y->angle_peak);
        assert_true(x->stress_max == y->stress_max);
        assert_true(x->stress_mean == y->stress_mean);
        assert_true(x->fatigue_sf == y->fatigue_sf);
        assert_true(x->yield_sf == y->yield_sf);
        assert_true(x->transient_peak == y->transient_peak);
        assert_true(x->transient_yield_sf == y->transient_yield_sf);
        assert_true(x->linearity_error_pct == y->linearity_error_pct
                    || (isnan(x->linearity_error_pct)
                        && isnan(y->linearity_error_pct)));
        assert_true(y->static_angle == 0 && y->static_stress == 0);
    }
}

/* A bundled problem analyses bit for bit the same with gravity absent and
 * with an explicit horizontal plane (a gravity group with g = 0, in any
 * direction). */
static void test_absent_is_unchanged(void **state)
{
    (void)state;
    char *text = tu_read_file(PHYSICAL, NULL);
    size_t n = strlen(text);
    static const char add[] = "\ngravity = { direction_deg = 37.0; g = 0.0; };\n";
    char *with = malloc(n + sizeof add);
    assert_non_null(with);
    memcpy(with, text, n);
    memcpy(with + n, add, sizeof add);
    dva_problem *p0 = tu_load_problem(PHYSICAL), *p1 = tu_parse_problem(with, PHYSICAL);
    assert_int_equal(p0->arm.gravity.present, 0);
    assert_int_equal(p1->arm.gravity.present, 1);
    dva_analysis *a0 = tu_analyse(p0), *a1 = tu_analyse(p1);
    assert_same_analysis(a0, a1);
    dva_analysis_destroy(a0);
    dva_analysis_destroy(a1);
    dva_problem_destroy(p0);
    dva_problem_destroy(p1);
    free(with);
    free(text);
}

/* The vertical dual: each beam's sag gives its clamp stress k |psi0| (t/2)
 * / I (eq. 43), a mean stress that Goodman and yield add to the swing's,
 * for fully reversed and for the gebai2016 convention, whose own mean adds
 * on top. */
static void test_vertical_mean_stress(void **state)
{
    (void)state;
    static const char *const methods[] = {"fully-reversed", "gebai2016"};
    for (int m = 0; m < 2; m++) {
        dva_override ov = {"fatigue.method", methods[m]};
        dva_problem *p = dva_problem_create();
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        assert_non_null(p);
        if (dva_problem_load_with(VERTICAL, &ov, 1, p, &ctx))
            fail_msg("%s", dva_ctx_message(&ctx));
        dva_analysis *a = tu_analyse(p);
        for (int i = 0; i < p->n_abs; i++) {
            const dva_absorber *ab = &p->abs[i];
            const dva_absorber_result *r = &a->abs[i];
            const dva_material *bm = &p->mat[ab->beam_material];
            double t = ab->beam_thickness, Ib = ab->beam_width * t * t * t / 12;
            double c = (t / 2) / Ib, k = r->pend.stiffness;
            assert_true(r->static_angle < 0); /* it sags towards gravity */
            tu_assert_rel(r->static_stress, k * fabs(r->static_angle) * c,
                          1e-12, "static stress");
            double pk = k * r->angle_peak * c, mn = k * r->angle_envmin * c;
            double sa = m ? (pk - mn) / 2 : pk;
            double sm = (m ? (pk + mn) / 2 : 0) + r->static_stress;
            tu_assert_rel(r->stress_mean, sm, 1e-12, "mean");
            tu_assert_rel(r->fatigue_sf,
                          1 / (sa / r->endurance_limit + sm / bm->Sut), 1e-12,
                          "Goodman");
            tu_assert_rel(r->yield_sf, bm->Sy / (sa + sm), 1e-12, "yield");
        }
        dva_analysis_destroy(a);
        dva_problem_destroy(p);
    }
}

/* The forearm held out horizontally puts each pendulum's rest direction
 * at 90 deg to gravity: the sag psi0 solves k psi0 + m g a cos psi0 = 0,
 * and the reported own frequency is about it, with the stiffness
 * k - m g a sin psi0 (the potential's curvature) over m a^2 + J. */
static void test_vertical_own_frequency(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(VERTICAL);
    dva_analysis *a = tu_analyse(p);
    for (int i = 0; i < p->n_abs; i++) {
        const dva_absorber_result *r = &a->abs[i];
        const dva_pendulum *q = &r->pend;
        double k = q->stiffness, mga = q->mass * G * q->arm;
        double psi = r->static_angle;
        tu_assert_close(k * psi + mga * cos(psi), 0.0, 1e-12 * k,
                        "sag at 90 deg to gravity");
        double f = sqrt((k - mga * sin(psi))
                        / (q->mass * q->arm * q->arm + q->inertia)) / (2 * M_PI);
        tu_assert_rel(r->frequency_hz, f, 1e-12, "own frequency about the sag");
        assert_true(r->frequency_hz > dva_pendulum_frequency_hz(q));
    }
    dva_analysis_destroy(a);
    dva_problem_destroy(p);
}

/* Under gravity the evaluator finds the sags on every run with its own
 * solver: nothing allocated per run (the optimiser's loop), and the
 * response holds the sags the analysis reports. */
static void test_evaluator_no_allocation(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(VERTICAL);
    dva_system *s = tu_problem_system(p);
    dva_eval *ev = tu_make_eval(s);
    dva_response *r = tu_run(ev);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_eval_system(ev)->pend[0].stiffness *= 1.1;
    long before = tu_allocations();
    assert_int_equal(dva_eval_run(ev, r, &ctx), DVA_OK);
    assert_true(tu_allocations() == before);
    /* a stiffer beam sags less */
    dva_analysis *a = tu_analyse(p);
    assert_true(fabs(r->static_angle[0]) < fabs(a->abs[0].static_angle));
    assert_true(r->static_angle[1] == a->abs[1].static_angle);
    dva_analysis_destroy(a);
    free(r);
    dva_eval_destroy(ev);
    free(s);
    dva_problem_destroy(p);
}

/* The evaluator's response under gravity (the absorbers about their sags,
 * the device's and the sag's gravity stiffness) equals GSL's LU of the
 * whole system, at the problem's tones and after the pendulums change;
 * the parameter derivative, which holds no gravity terms, refuses. */
static void test_evaluator_matches_full_solve(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(VERTICAL);
    dva_system *s = tu_problem_system(p);
    dva_eval *ev = tu_make_eval(s);
    dva_system *es = dva_eval_system(ev);
    dva_response *r = malloc(sizeof *r);
    assert_non_null(r);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    for (int pass = 0; pass < 2; pass++) {
        assert_int_equal(dva_eval_run(ev, r, &ctx), DVA_OK);
        for (int k = 0; k < s->exc.n_freq; k++) {
            double complex g[DVA_MAX_DOF];
            tu_full_solve(es, s->exc.omega[k], s->exc.force[k], g);
            for (int j = 0; j < r->n_dof; j++)
                if (!(cabs(r->X[k][j] - g[j]) <= 1e-10 * cabs(g[j]) + 1e-300))
                    fail_msg("pass %d tone %d dof %d: %g%+gi, reference "
                             "%g%+gi", pass, k, j, creal(r->X[k][j]),
                             cimag(r->X[k][j]), creal(g[j]), cimag(g[j]));
        }
        double rest[DVA_MAX_ABSORBERS];
        assert_int_equal(dva_gravity_rest_angles(&es->arm, es->pend, es->n_abs,
                                                 NULL, rest, &ctx), DVA_OK);
        for (int i = 0; i < es->n_abs; i++) {
            assert_true(rest[i] != 0.0);
            assert_true(r->static_angle[i] == rest[i]);
        }
        for (int i = 0; i < es->n_abs; i++) {
            es->pend[i].stiffness *= 1.3;
            es->pend[i].mass *= 0.8;
        }
    }
    double complex dX[DVA_MAX_FREQ][DVA_MAX_DOF];
    dva_pendulum dp = {.stiffness = 1.0};
    assert_int_equal(dva_eval_derivative(ev, 0, &dp, r, dX), DVA_EINPUT);
    free(r);
    dva_eval_destroy(ev);
    free(s);
    dva_problem_destroy(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pendulum_hanging_inverted),
        cmocka_unit_test(test_pendulum_heavy_branch),
        cmocka_unit_test(test_pendulum_horizontal_sag),
        cmocka_unit_test(test_static_energy_balance),
        cmocka_unit_test(test_chain_against_energy),
        cmocka_unit_test(test_absent_is_unchanged),
        cmocka_unit_test(test_vertical_mean_stress),
        cmocka_unit_test(test_vertical_own_frequency),
        cmocka_unit_test(test_evaluator_no_allocation),
        cmocka_unit_test(test_evaluator_matches_full_solve),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
