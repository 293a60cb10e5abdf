/* Unit tests for dva/beam.h: the finite-element absorber beam and the
 * elastica.
 *
 * Expected values come from outside the module: the exact frequency
 * equation of a cantilever carrying a rigid body at its end (derived below
 * from the Euler-Bernoulli solution and the body's boundary conditions, as
 * in Laura, Pombo & Susemihl 1974 and Blevins' Table 8-1), the bare
 * cantilever's 1.87510 and 4.69409, the static 3EI/L^3, the rigid-body
 * mass of the absorber by hand, the elliptic-integral solution of the
 * tip-loaded elastica (Bisshopp & Drucker 1945; Frisch-Fay 1962) and the
 * Bisshopp-Drucker table. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_sf_ellint.h>

#include "dva/beam.h"

#include "testutil.h"

#ifndef DVA_SOURCE_ROOT
#define DVA_SOURCE_ROOT "."
#endif

#define PI 3.14159265358979323846

#define PHYSICAL DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual.cfg"

/* a steel strip of eq. (24), 24 x 0.3 mm, and copper */
static const double E_STEEL = 189.6e9, RHO_STEEL = 7800.0, RHO_CU = 8900.0;
static const double BEAM_T = 0.0003;

/* ---- root finding for the test's own equations ------------------------- */

static double root(double (*f)(double, void *), void *arg, double lo,
                   double hi)
{
    gsl_function F = {f, arg};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    assert_non_null(s);
    assert_int_equal(gsl_root_fsolver_set(s, &F, lo, hi), GSL_SUCCESS);
    double x = lo;
    for (int i = 0; i < 200; i++) {
        assert_int_equal(gsl_root_fsolver_iterate(s), GSL_SUCCESS);
        x = gsl_root_fsolver_root(s);
        if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s),
                                   gsl_root_fsolver_x_upper(s), 0, 1e-14)
            == GSL_SUCCESS)
            break;
    }
    gsl_root_fsolver_free(s);
    return x;
}

/* ---- exact cantilever with a rigid body at its end --------------------- */

/* A uniform cantilever of length L (clamped at 0) carries at x = L a rigid
 * body of mass m, first moment S and inertia J about the beam's end, all
 * made dimensionless by rho A: mu = m / (rho A L), s = S / (rho A L^2),
 * j = J / (rho A L^3). W = A (cosh - cos) + B (sinh - sin) of beta x meets
 * the clamp; at the end the body's inertia loads are
 *   EI W''  =  omega^2 (S W + J W')    (moment)
 *   EI W''' = -omega^2 (m W + S W')    (shear),
 * with omega^2 = EI beta^4 / (rho A). Over beta^2 and beta^3, with
 * lambda = beta L, their 2 x 2 determinant in (A, B) is the frequency
 * equation; for s = 0 it is Laura, Pombo & Susemihl's (1974), and for
 * mu = s = j = 0 it is 1 + cos cosh = 0. */
typedef struct {
    double mu, s, j;
} body;

static double frequency_equation(double lam, void *arg)
{
    const body *b = arg;
    double c = cos(lam), sn = sin(lam), ch = cosh(lam), sh = sinh(lam);
    double l2 = lam * lam, l3 = l2 * lam;
    /* rows: [W, W'/beta, W''/beta^2, W'''/beta^3] coefficients of A and B */
    double W[2] = {ch - c, sh - sn}, W1[2] = {sh + sn, ch - c};
    double W2[2] = {ch + c, sh + sn}, W3[2] = {sh - sn, ch + c};
    double r1[2], r2[2];
    for (int k = 0; k < 2; k++) {
        r1[k] = W2[k] - b->s * l2 * W[k] - b->j * l3 * W1[k];
        r2[k] = W3[k] + b->mu * lam * W[k] + b->s * l2 * W1[k];
    }
    /* scaled by cosh so that high roots stay representable */
    return (r1[0] * r2[1] - r1[1] * r2[0]) / (ch * ch);
}

/* The n-th root of the frequency equation (n = 1, 2), by scanning for a
 * sign change and polishing with Brent. */
static double exact_lambda(const body *b, int n)
{
    double step = 1e-3, lo = 1e-3, flo = frequency_equation(lo, (void *)b);
    for (double x = lo + step; x < 20; x += step) {
        double fx = frequency_equation(x, (void *)b);
        if (flo * fx <= 0 && --n == 0)
            return root(frequency_equation, (void *)b, x - step, x);
        flo = fx;
    }
    fail_msg("no root of the frequency equation below 20");
    return 0;
}

static double hz(double lam, double EI, double rhoA, double L)
{
    return lam * lam * sqrt(EI / (rhoA * pow(L, 4))) / (2 * PI);
}

static dva_beam_spec strip(double L)
{
    dva_beam_spec sp = {E_STEEL, RHO_STEEL, L, 0.024, BEAM_T, 0, 0, 0, 0, L};
    return sp;
}

static void solve(int n, int over, const dva_beam_spec *sp, dva_beam_modes *m)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(n, over);
    assert_non_null(ws);
    dva_status st = dva_beam_solve(ws, sp, m, &ctx);
    if (st)
        fail_msg("%s", ctx.msg);
    dva_beam_free(ws);
}

static double ei(const dva_beam_spec *sp)
{
    return sp->E * sp->width * pow(sp->thickness, 3) / 12;
}

static double rho_a(const dva_beam_spec *sp)
{
    return sp->density * sp->width * sp->thickness;
}

/* ---- finite elements ----------------------------------------------------- */

static void test_bare_cantilever(void **state)
{
    (void)state;
    dva_beam_spec sp = strip(0.09);
    dva_beam_modes m;
    /* a bare beam carries its mass all along: 16 elements for 1e-6 (8 give
     * 2e-6 and 9e-5, 16 5e-6 in mode 2); a heavy block converges faster (test_convergence) */
    solve(16, 1, &sp, &m);
    double EI = ei(&sp), rA = rho_a(&sp);
    /* Blevins Table 8-1: lambda_1 = 1.87510407, lambda_2 = 4.69409113 */
    tu_assert_rel(m.freq_hz[0], hz(1.87510407, EI, rA, 0.09), 1e-6, "mode 1");
    tu_assert_rel(m.freq_hz[1], hz(4.69409113, EI, rA, 0.09), 1e-5, "mode 2");
    solve(8, 1, &sp, &m);
    tu_assert_rel(m.freq_hz[1], hz(4.69409113, EI, rA, 0.09), 1e-4, "mode 2, 8");
    solve(64, 1, &sp, &m);
    tu_assert_rel(m.freq_hz[1], hz(4.69409113, EI, rA, 0.09), 1e-7, "mode 2, 64");
    /* the test's own equation gives the same roots */
    body b = {0, 0, 0};
    tu_assert_close(exact_lambda(&b, 1), 1.87510407, 1e-7, "lambda 1");
    tu_assert_close(exact_lambda(&b, 2), 4.69409113, 1e-7, "lambda 2");
}

/* A block of no length at the very tip: mass ratio mu, inertia ratio j. */
static void test_tip_mass_and_inertia(void **state)
{
    (void)state;
    static const double mus[] = {0.1, 1.0, 5.0, 20.0, 1.0, 5.0};
    static const double js[] = {0.0, 0.0, 0.0, 0.0, 0.05, 0.5};
    for (size_t i = 0; i < sizeof mus / sizeof *mus; i++) {
        dva_beam_spec sp = strip(0.08);
        double rA = rho_a(&sp), L = sp.length;
        sp.block_mass = mus[i] * rA * L;
        sp.block_inertia = js[i] * rA * L * L * L;
        dva_beam_modes m;
        solve(DVA_BEAM_ELEMENTS, DVA_BEAM_OVERHANG_ELEMENTS, &sp, &m);
        body b = {mus[i], 0, js[i]};
        for (int k = 0; k < 2; k++) {
            char what[64];
            snprintf(what, sizeof what, "mu %g j %g mode %d", mus[i], js[i],
                     k + 1);
            tu_assert_rel(m.freq_hz[k], hz(exact_lambda(&b, k + 1), ei(&sp),
                                           rA, L), 1e-4, what);
        }
    }
}

/* A block with length, bonded over it, its centroid off the axis, flush
 * with the free end or overhanging it by 5 mm: the cantilever to its near
 * face carries a rigid body (block + the beam under it) with first moment
 * and inertia about that face computed here by hand. */
static void test_rigid_block(void **state)
{
    (void)state;
    static const double offsets[] = {0.0, 0.0115, 0.0115};
    static const double overhang[] = {0.0, 0.0, 0.005};
    for (int i = 0; i < 3; i++) {
        double l = 0.02, h = 0.023, L = 0.09, x1 = L - l + overhang[i];
        double lr = l - overhang[i]; /* the beam under the block */
        dva_beam_spec sp = strip(L);
        double rA = rho_a(&sp), mb = RHO_CU * l * 0.023 * h;
        sp.block_mass = mb;
        sp.block_length = l;
        sp.block_inertia = mb * (l * l + h * h) / 12;
        sp.block_offset = offsets[i];
        sp.mass_position = x1 + l / 2;
        double m = mb + rA * lr, S = mb * l / 2 + rA * lr * lr / 2;
        double J = mb * (l * l / 3 + h * h / 12 + offsets[i] * offsets[i])
                 + rA * lr * lr * lr / 3;
        body b = {m / (rA * x1), S / (rA * x1 * x1), J / (rA * pow(x1, 3))};
        dva_beam_modes md;
        solve(DVA_BEAM_ELEMENTS, DVA_BEAM_OVERHANG_ELEMENTS, &sp, &md);
        for (int k = 0; k < 2; k++)
            tu_assert_rel(md.freq_hz[k], hz(exact_lambda(&b, k + 1), ei(&sp),
                                            rA, x1), 1e-4, "rigid block");
        /* rigid-body mass about the clamp, by hand */
        double mbeam = rA * L, c = sp.mass_position;
        tu_assert_rel(md.mass_total, mbeam + mb, 1e-12, "total mass");
        tu_assert_rel(md.first_moment, mbeam * L / 2 + mb * c, 1e-12,
                      "first moment");
        tu_assert_rel(md.inertia_clamp, mbeam * L * L / 3 + mb * c * c
                      + sp.block_inertia + mb * offsets[i] * offsets[i],
                      1e-12, "inertia about the clamp");
    }
}

/* A heavy point mass on a light beam is the static spring 3EI/L^3; the
 * next term is Rayleigh's 33/140 of the beam mass. */
static void test_heavy_point_mass(void **state)
{
    (void)state;
    dva_beam_spec sp = strip(0.08);
    double mbeam = rho_a(&sp) * sp.length, L = sp.length;
    sp.block_mass = 1e4 * mbeam;
    dva_beam_modes m;
    solve(DVA_BEAM_ELEMENTS, DVA_BEAM_OVERHANG_ELEMENTS, &sp, &m);
    double k = 3 * ei(&sp) / (L * L * L);
    tu_assert_rel(m.freq_hz[0], sqrt(k / sp.block_mass) / (2 * PI), 2e-5,
                  "3EI/L^3");
    tu_assert_rel(m.freq_hz[0],
                  sqrt(k / (sp.block_mass + 33.0 / 140 * mbeam)) / (2 * PI),
                  1e-8, "Rayleigh");
    /* the pendulum of that mode is the point mass on a spring 3EI/L */
    dva_pendulum p;
    dva_beam_pendulum(&m, &p);
    tu_assert_rel(p.stiffness, k * L * L, 1e-4, "k_a = k_x a^2");
    tu_assert_rel(p.arm, L, 1e-4, "arm");
}

/* Absorber i of the bundled physical dual (Gebai 2016 Table 2), its block
 * centred (offset 0) or on a face (offset (h + t) / 2). */
static dva_beam_spec bundled(int i, int face)
{
    dva_problem *p = tu_load_problem(PHYSICAL);
    const dva_absorber *a = &p->abs[i];
    const dva_material *bm = &p->mat[a->beam_material];
    const dva_material *tm = &p->mat[a->tip_material];
    double l = a->tip_length, h = a->tip_height;
    double mb = tm->density * l * a->tip_width * h;
    dva_beam_spec sp = {bm->E, bm->density, a->beam_length, a->beam_width,
                        a->beam_thickness, mb, l,
                        dva_beam_block_inertia(mb, l, h),
                        face ? (h + a->beam_thickness) / 2 : 0,
                        a->mass_position};
    free(p);
    return sp;
}

/* Frequencies converge with the element count: 8 + 2 elements are within
 * 1e-6 of 64 + 2 for both modes of both bundled absorbers, and the bare
 * cantilever's first frequency falls monotonically onto the exact one (a
 * consistent-mass Ritz bound). */
static void test_convergence(void **state)
{
    (void)state;
    for (int i = 0; i < 2; i++) {
        dva_beam_spec sp = bundled(i, 0);
        dva_beam_modes c, f;
        solve(DVA_BEAM_ELEMENTS, DVA_BEAM_OVERHANG_ELEMENTS, &sp, &c);
        solve(64, 2, &sp, &f);
        tu_assert_rel(c.freq_hz[0], f.freq_hz[0], 1e-6, "mode 1 converged");
        tu_assert_rel(c.freq_hz[1], f.freq_hz[1], 1e-6, "mode 2 converged");
    }
    dva_beam_spec sp = strip(0.09);
    double exact = hz(1.87510407, ei(&sp), rho_a(&sp), 0.09), last = INFINITY;
    for (int n = 1; n <= 16; n *= 2) {
        dva_beam_modes m;
        solve(n, 1, &sp, &m);
        assert_true(m.freq_hz[0] >= exact * (1 - 1e-9));
        assert_true(m.freq_hz[0] <= last);
        last = m.freq_hz[0];
    }
}

/* The independent FE model of docs/MODEL.md sec. 6: 3.900 / 6.559 Hz
 * centred, 3.80 / 6.33 Hz on a face, second modes 51 / 77 Hz (within about
 * 1 %: that model's details are not known). */
static void test_bundled_cross_check(void **state)
{
    (void)state;
    static const double centred[2] = {3.900, 6.559}, face[2] = {3.80, 6.33};
    static const double second[2] = {51, 77};
    for (int i = 0; i < 2; i++) {
        dva_beam_spec sp = bundled(i, 0);
        dva_beam_modes m;
        solve(DVA_BEAM_ELEMENTS, DVA_BEAM_OVERHANG_ELEMENTS, &sp, &m);
        tu_assert_rel(m.freq_hz[0], centred[i], 0.01, "centred");
        tu_assert_rel(m.freq_hz[1], second[i], 0.01, "second mode");
        sp = bundled(i, 1);
        solve(DVA_BEAM_ELEMENTS, DVA_BEAM_OVERHANG_ELEMENTS, &sp, &m);
        tu_assert_rel(m.freq_hz[0], face[i], 0.01, "on a face");
    }
}

/* The pendulum keeps mode 1's frequency, the whole mass, and mode 1's
 * participations; its inertia is >= 0 (Cauchy-Schwarz). Participations
 * are checked against sums over the mode shape of the test's own. */
static void test_pendulum_reduction(void **state)
{
    (void)state;
    for (int i = 0; i < 2; i++) {
        dva_beam_spec sp = bundled(i, i);
        dva_beam_modes m;
        solve(DVA_BEAM_ELEMENTS, DVA_BEAM_OVERHANG_ELEMENTS, &sp, &m);
        dva_pendulum p;
        dva_beam_pendulum(&m, &p);
        double f = sqrt(p.stiffness / (p.mass * p.arm * p.arm + p.inertia))
                 / (2 * PI);
        tu_assert_rel(f, m.freq_hz[0], 1e-12, "own frequency");
        tu_assert_rel(p.mass, sp.block_mass + rho_a(&sp) * sp.length, 1e-12,
                      "mass");
        assert_true(p.inertia >= 0);
        /* coupling: rotation m a^2 + J = L_r^2, translation m a = L_u L_r */
        tu_assert_rel(p.mass * p.arm * p.arm + p.inertia,
                      m.part_rotation * m.part_rotation, 1e-12, "rotation");
        tu_assert_rel(p.mass * p.arm, m.part_translation * m.part_rotation,
                      1e-12, "translation");
        /* one mode holds most but not all of the absorber's inertia */
        double frac = m.part_rotation * m.part_rotation / m.inertia_clamp;
        assert_true(frac > 0.95 && frac <= 1);
    }
}

/* A reproducible uniform in [0, 1) (a 64-bit LCG, Knuth MMIX). */
static double uniform(uint64_t *state)
{
    *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*state >> 11) / 9007199254740992.0;
}

/* The banded route (dva_beam_solve) against the dense gensymmv route
 * (dva_beam_solve_dense) over random absorbers: beams 40-140 mm long,
 * 0.2-1 mm thick, blocks of 1 g to 0.3 kg, 5-35 mm long, centred or on a
 * face, anywhere from near the clamp to overhanging the free end. Both
 * solve the same discrete problem, so they agree to rounding: 1e-9 in the
 * frequencies and in the pendulum. An overhang shorter than one element of
 * the flexible part (its elements under half as long) makes K
 * ill-conditioned enough that each route is only good to about 1e-7
 * (against a long-double Sturm bisection): there 1e-7. */
static void test_banded_matches_dense(void **state)
{
    (void)state;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(DVA_BEAM_ELEMENTS,
                                            DVA_BEAM_OVERHANG_ELEMENTS);
    assert_non_null(ws);
    uint64_t seed = 20261215;
    int compared = 0;
    for (int t = 0; t < 3000; t++) {
        double u[8];
        for (int i = 0; i < 8; i++)
            u[i] = uniform(&seed);
        double L = 0.04 + 0.1 * u[0], l = 0.005 + 0.03 * u[1];
        double h = 0.005 + 0.03 * u[2], mb = pow(10, -3 + 2.5 * u[3]);
        dva_beam_spec sp = strip(L);
        sp.thickness = 0.0002 + 0.0008 * u[6];
        sp.width = 0.01 + 0.02 * u[5];
        sp.block_mass = mb;
        sp.block_length = l;
        sp.block_inertia = dva_beam_block_inertia(mb, l, h);
        sp.block_offset = u[7] < 0.5 ? 0 : (h + sp.thickness) / 2;
        sp.mass_position = l / 2 + 1.1 * L * (0.05 + 0.95 * u[4]);
        double x1 = sp.mass_position - l / 2, over = L - x1 - l;
        double tol = over > 0 && over < x1 / DVA_BEAM_ELEMENTS ? 1e-7 : 1e-9;
        dva_beam_modes a, b;
        dva_status sa = dva_beam_solve(ws, &sp, &a, &ctx);
        dva_status sb = dva_beam_solve_dense(ws, &sp, &b, &ctx);
        assert_int_equal(sa, sb);
        if (sa) /* the block off the beam: both refuse */
            continue;
        compared++;
        tu_assert_rel(a.freq_hz[0], b.freq_hz[0], tol, "mode 1");
        tu_assert_rel(a.freq_hz[1], b.freq_hz[1], tol, "mode 2");
        dva_pendulum pa, pb;
        dva_beam_pendulum(&a, &pa);
        dva_beam_pendulum(&b, &pb);
        double J = pb.mass * pb.arm * pb.arm + pb.inertia;
        tu_assert_rel(pa.mass, pb.mass, 1e-12, "mass");
        tu_assert_rel(pa.arm, pb.arm, tol, "arm");
        tu_assert_close(pa.inertia / J, pb.inertia / J, tol, "inertia");
        tu_assert_rel(pa.stiffness, pb.stiffness, tol, "stiffness");
        /* the shapes are the same mode: unit modal mass, same sign */
        for (int i = 0; i < a.n_nodes; i++)
            tu_assert_close(a.w[0][i], b.w[0][i],
                            1e-6 * fabs(b.w[0][a.n_nodes - 1]), "shape 1");
    }
    assert_true(compared > 2000);
    dva_beam_free(ws);
}

static void test_bad_spec(void **state)
{
    (void)state;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(8, 2);
    assert_non_null(ws);
    dva_beam_spec sp = bundled(0, 0);
    dva_beam_modes m;
    sp.mass_position = 0.005; /* the block over the clamp */
    assert_int_equal(dva_beam_solve(ws, &sp, &m, &ctx), DVA_EINPUT);
    sp = bundled(0, 0);
    sp.mass_position = 0.1023; /* past the free end, near face and all */
    assert_int_equal(dva_beam_solve(ws, &sp, &m, &ctx), DVA_EINPUT);
    sp = bundled(0, 0);
    sp.thickness = 0;
    assert_int_equal(dva_beam_solve(ws, &sp, &m, &ctx), DVA_EINPUT);
    dva_beam_free(ws);
    dva_beam_free(NULL);
    assert_null(dva_beam_alloc(0, 2));
    assert_null(dva_beam_alloc(8, DVA_BEAM_MAX_ELEMENTS + 1));
}

/* ---- elastica -------------------------------------------------------------- */

/* Tip-loaded cantilever by elliptic integrals (Bisshopp & Drucker 1945):
 * with tip slope theta0, k^2 = (1 + sin theta0) / 2, sin phi1 = 1/(k sqrt 2),
 *   sqrt(P L^2/EI) = K(k) - F(phi1, k),
 *   y / L = 1 - 2 (E(k) - E(phi1, k)) / sqrt(P L^2/EI),
 *   x / L = sqrt(2 sin theta0 / (P L^2/EI)). */
typedef struct {
    double alpha, y, x;
} ellip;

static ellip elliptic(double theta0)
{
    double k = sqrt((1 + sin(theta0)) / 2), phi1 = asin(1 / (k * sqrt(2)));
    ellip e;
    double sa = gsl_sf_ellint_Kcomp(k, GSL_PREC_DOUBLE)
              - gsl_sf_ellint_F(phi1, k, GSL_PREC_DOUBLE);
    e.alpha = sa * sa;
    e.y = 1 - 2 * (gsl_sf_ellint_Ecomp(k, GSL_PREC_DOUBLE)
                   - gsl_sf_ellint_E(phi1, k, GSL_PREC_DOUBLE)) / sa;
    e.x = sqrt(2 * sin(theta0) / e.alpha);
    return e;
}

typedef struct {
    int which; /* 0: alpha, 1: y */
    double target;
} ellip_job;

static double ellip_residual(double theta0, void *arg)
{
    ellip_job *j = arg;
    ellip e = elliptic(theta0);
    return (j->which ? e.y : e.alpha) - j->target;
}

static void test_elastica_elliptic(void **state)
{
    (void)state;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(8, 2);
    assert_non_null(ws);
    /* 100: above about 50 the backward shooting once found spurious roots
     * (paths swinging round -pi/2) */
    static const double loads[] = {0.25, 1, 2, 3, 5, 10, 100};
    for (size_t i = 0; i < sizeof loads / sizeof *loads; i++) {
        ellip_job j = {0, loads[i]};
        double th = root(ellip_residual, &j, 1e-3, PI / 2 - 1e-6);
        ellip e = elliptic(th);
        dva_elastica el;
        assert_int_equal(dva_beam_elastica(ws, loads[i], 0, &el, &ctx), DVA_OK);
        tu_assert_close(el.tip_rotation, th, 1e-8, "tip rotation");
        tu_assert_close(el.tip_y, e.y, 1e-8, "vertical");
        tu_assert_close(el.tip_x, e.x, 1e-8, "horizontal");
        /* root moment = P times the load's lever arm x */
        tu_assert_close(el.root_moment, loads[i] * e.x, 1e-8, "root moment");
    }
    dva_beam_free(ws);
}

/* Bisshopp & Drucker (1945), Table 1: vertical and horizontal tip
 * deflection over L at P L^2/EI = 1, 2, 3. */
static void test_elastica_table(void **state)
{
    (void)state;
    static const double alpha[] = {1, 2, 3};
    static const double dv[] = {0.30172, 0.49346, 0.60325};
    static const double dh[] = {0.05643, 0.16064, 0.25442};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(8, 2);
    assert_non_null(ws);
    for (int i = 0; i < 3; i++) {
        dva_elastica el;
        assert_int_equal(dva_beam_elastica(ws, alpha[i], 0, &el, &ctx), DVA_OK);
        tu_assert_close(el.tip_y, dv[i], 6e-6, "vertical (table)");
        tu_assert_close(1 - el.tip_x, dh[i], 6e-6, "horizontal (table)");
    }
    dva_beam_free(ws);
}

/* A small load is linear theory, extension or not (Roark's tip load plus
 * end moment, derived in the comment of dva_beam_elastica_linear and here:
 * y = P/EI (L^3/3 + e L^2 + e^2 L), theta = P/EI (L^2/2 + e L)). */
static void test_elastica_small_load(void **state)
{
    (void)state;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(8, 2);
    assert_non_null(ws);
    static const double exts[] = {0, 0.15, 0.5};
    for (int i = 0; i < 3; i++) {
        double p = 1e-4, e = exts[i];
        dva_elastica el;
        assert_int_equal(dva_beam_elastica(ws, p, e, &el, &ctx), DVA_OK);
        tu_assert_rel(el.tip_y, p * (1.0 / 3 + e + e * e), 1e-4, "y");
        tu_assert_rel(el.tip_rotation, p * (0.5 + e), 1e-4, "rotation");
        tu_assert_rel(el.root_moment, p * (1 + e), 1e-4, "moment");
    }
    dva_beam_free(ws);
}

/* At a swing of 33.7 deg on the 77.6 mm arm the linear deflection is
 * 45.6 mm; the elastica needs 60 % more load for it and its root moment is
 * 22 % higher, and at the linear load 14 % lower (docs/MODEL.md sec. 6).
 * Checked exactly against the elliptic route for the same deflection. */
static void test_elastica_swing(void **state)
{
    (void)state;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(8, 2);
    assert_non_null(ws);
    double phi = 33.7 * PI / 180;
    dva_elastica_swing s;
    assert_int_equal(dva_beam_elastica_swing(ws, phi, 0, &s, &ctx), DVA_OK);
    tu_assert_close(0.0776 * phi * 1e3, 45.64, 0.01, "linear deflection mm");
    ellip_job j = {1, phi};
    double th = root(ellip_residual, &j, 1e-3, PI / 2 - 1e-6);
    ellip e = elliptic(th);
    tu_assert_rel(s.exact.load, e.alpha, 1e-7, "load for the swing");
    tu_assert_rel(s.linear.load, 3 * phi, 1e-12, "linear load");
    tu_assert_rel(s.exact.root_moment, e.alpha * e.x, 1e-7, "moment");
    tu_assert_rel(s.exact.tip_rotation, th, 1e-7, "rotation");
    tu_assert_close(s.moment_error_pct, 100 * (e.alpha * e.x / (3 * phi) - 1),
                    1e-5, "moment error");
    tu_assert_close(s.rotation_error_pct, 100 * (th / (1.5 * phi) - 1), 1e-5,
                    "rotation error");
    tu_assert_close(s.linearity_error_pct, s.moment_error_pct, 0,
                    "the larger");
    /* the brief's rounded figures */
    tu_assert_close(s.load_ratio, 1.60, 0.01, "60 % more load");
    tu_assert_close(s.moment_error_pct, 22, 0.5, "+22 %");
    dva_elastica same;
    assert_int_equal(dva_beam_elastica(ws, 3 * phi, 0, &same, &ctx), DVA_OK);
    tu_assert_close(100 * (same.root_moment / (3 * phi) - 1), -14, 0.5,
                    "-14 % at the linear load");
    /* a swing where Newton from the linear load gives up and the bracketing
     * takes over: still the elliptic route's load */
    double big = 53 * PI / 180;
    assert_int_equal(dva_beam_elastica_swing(ws, big, 0, &s, &ctx), DVA_OK);
    ellip_job jb = {1, big};
    tu_assert_rel(s.exact.load,
                  elliptic(root(ellip_residual, &jb, 1e-3, PI / 2 - 1e-6)).alpha,
                  1e-6, "load at 53 deg");
    /* beyond 1 rad no dead load reaches the linear deflection */
    assert_int_equal(dva_beam_elastica_swing(ws, 1.0, 0, &s, &ctx), DVA_EINPUT);
    assert_int_equal(dva_beam_elastica_swing(ws, 0.0, 0, &s, &ctx), DVA_EINPUT);
    /* with an extension: the load point reaches (1 + e) phi */
    assert_int_equal(dva_beam_elastica_swing(ws, phi, 0.2, &s, &ctx), DVA_OK);
    tu_assert_rel(s.exact.tip_y, 1.2 * phi, 1e-9, "extension swing");
    dva_beam_free(ws);
}

/* The tabulated swing (dva_beam_elastica_swing) against the ODE route it
 * was built from (dva_beam_elastica_swing_ode) at random swings and
 * extension ratios inside the table's domain, off its Chebyshev points,
 * in both series (ratios up to 1, and from 1 to a vanishing beam): 1e-6 in
 * the linearity error (percent) and the tip rotation (relative), the rest
 * alike; the two series agree where they meet; beyond the swing it is
 * that route. A stale table (the elastica or the domain changed without
 * rerunning the generator) fails here. */
static void test_elastica_table_matches_ode(void **state)
{
    (void)state;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(8, 2);
    assert_non_null(ws);
    uint64_t seed = 1945;
    for (int t = 0; t < 600; t++) {
        double phi = DVA_ELASTICA_PHI_MAX * (1e-3 + 0.999 * uniform(&seed));
        /* a third beyond the ratio 1, up to 1e5 and two huge ones */
        double ext = t % 3 ? DVA_ELASTICA_EXT_MAX * uniform(&seed)
                   : DVA_ELASTICA_EXT_MAX * pow(10, 5 * uniform(&seed));
        if (t == 0 || t == 3)
            ext = t ? 1e12 : 1e7;
        dva_elastica_swing a, b;
        assert_int_equal(dva_beam_elastica_swing(ws, phi, ext, &a, &ctx), DVA_OK);
        assert_int_equal(dva_beam_elastica_swing_ode(ws, phi, ext, &b, &ctx),
                         DVA_OK);
        tu_assert_close(a.linearity_error_pct, b.linearity_error_pct, 1e-6,
                        "linearity error");
        tu_assert_close(a.moment_error_pct, b.moment_error_pct, 1e-6, "moment");
        tu_assert_rel(a.exact.tip_rotation, b.exact.tip_rotation, 1e-6,
                      "tip rotation");
        tu_assert_rel(a.exact.load, b.exact.load, 1e-6, "load");
        tu_assert_rel(a.exact.tip_y, b.exact.tip_y, 1e-9, "tip y");
        tu_assert_rel(a.exact.tip_x, b.exact.tip_x, 1e-6, "tip x");
    }
    /* the series where they meet, from either side */
    for (int t = 0; t < 20; t++) {
        double phi = DVA_ELASTICA_PHI_MAX * (1e-3 + 0.999 * uniform(&seed));
        dva_elastica_swing a, b;
        assert_int_equal(dva_beam_elastica_swing(ws, phi, DVA_ELASTICA_EXT_MAX,
                                                 &a, &ctx), DVA_OK);
        assert_int_equal(dva_beam_elastica_swing(ws, phi,
                                                 nextafter(DVA_ELASTICA_EXT_MAX, 2),
                                                 &b, &ctx), DVA_OK);
        tu_assert_close(a.linearity_error_pct, b.linearity_error_pct, 1e-8,
                        "across the seam");
        tu_assert_rel(a.exact.tip_x, b.exact.tip_x, 1e-10, "tip x across");
    }
    /* beyond the table: the ODE route itself */
    static const double out[][2] = {{0.85, 0.1}, {0.9, 3.0}};
    for (int i = 0; i < 2; i++) {
        dva_elastica_swing a, b;
        assert_int_equal(dva_beam_elastica_swing(ws, out[i][0], out[i][1], &a,
                                                 &ctx), DVA_OK);
        assert_int_equal(dva_beam_elastica_swing_ode(ws, out[i][0], out[i][1],
                                                     &b, &ctx), DVA_OK);
        tu_assert_close(a.linearity_error_pct, b.linearity_error_pct, 0,
                        "outside the table");
    }
    assert_int_equal(dva_beam_elastica_swing(ws, 1.0, 0, &(dva_elastica_swing){0},
                                             &ctx), DVA_EINPUT);
    dva_beam_free(ws);
}

/* The bend alone (dva_beam_elastica_swing_bend) is the full swing's bend
 * bit for bit, with the load and tip_x left NaN on the table's route (and
 * given beyond it, on the ODE's); an anchor made by it holds only the bend,
 * so a full swing at its centre is the full swing of a workspace without
 * an anchor, bit for bit. */
static void test_elastica_bend_alone(void **state)
{
    (void)state;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(8, 2), *fresh = dva_beam_alloc(8, 2);
    assert_non_null(ws);
    assert_non_null(fresh);
    uint64_t seed = 4242;
    for (int t = 0; t < 200; t++) {
        double phi = DVA_ELASTICA_PHI_MAX * (1e-3 + 0.999 * uniform(&seed));
        double ext = t % 3 ? DVA_ELASTICA_EXT_MAX * uniform(&seed)
                   : DVA_ELASTICA_EXT_MAX / (1e-3 + uniform(&seed));
        dva_elastica_swing a, b, c;
        assert_int_equal(dva_beam_elastica_swing(ws, phi, ext, &a, &ctx), DVA_OK);
        assert_int_equal(dva_beam_elastica_swing_bend(ws, phi, ext, &b, &ctx),
                         DVA_OK);
        assert_memory_equal(&a.linear, &b.linear, sizeof a.linear);
        assert_true(a.exact.tip_rotation == b.exact.tip_rotation);
        assert_true(a.exact.root_moment == b.exact.root_moment);
        assert_true(a.exact.tip_y == b.exact.tip_y);
        assert_true(a.moment_error_pct == b.moment_error_pct);
        assert_true(a.rotation_error_pct == b.rotation_error_pct);
        assert_true(a.linearity_error_pct == b.linearity_error_pct);
        assert_true(isnan(b.exact.load) && isnan(b.exact.tip_x)
                    && isnan(b.load_ratio));
        dva_beam_elastica_anchor(ws, 2, 1);
        assert_int_equal(dva_beam_elastica_swing_bend(ws, phi, ext, &b, &ctx),
                         DVA_OK);
        dva_beam_elastica_anchor(ws, 2, 0);
        assert_int_equal(dva_beam_elastica_swing(ws, phi, ext, &c, &ctx), DVA_OK);
        assert_memory_equal(&a, &c, sizeof a);
        dva_beam_elastica_anchor(ws, -1, 0);
    }
    dva_elastica_swing a, b;
    assert_int_equal(dva_beam_elastica_swing(fresh, 0.85, 0.1, &a, &ctx), DVA_OK);
    assert_int_equal(dva_beam_elastica_swing_bend(fresh, 0.85, 0.1, &b, &ctx),
                     DVA_OK);
    assert_memory_equal(&a, &b, sizeof a);
    dva_beam_free(ws);
    dva_beam_free(fresh);
}

/* The linearity error and tip rotation of a table swing. */
static void swing_pair(dva_beam_workspace *ws, double phi, double ext,
                       double *v)
{
    dva_elastica_swing o;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_beam_elastica_swing(ws, phi, ext, &o, &ctx), DVA_OK);
    v[0] = o.linearity_error_pct;
    v[1] = o.exact.tip_rotation;
}

/* An anchor (dva_beam_elastica_anchor): at its centre the full value
 * (1e-15); central differences through it in the swing and the extension
 * equal the table's own central differences without it (steps 1e-6: to
 * 1e-7 and those differences' rounding); a swing beyond its reach, or after it ends,
 * is the full evaluation bit for bit. */
static void test_elastica_anchor(void **state)
{
    (void)state;
    dva_beam_workspace *ws = dva_beam_alloc(8, 2);
    assert_non_null(ws);
    uint64_t seed = 77;
    for (int t = 0; t < 60; t++) {
        double phi = DVA_ELASTICA_PHI_MAX * (0.05 + 0.9 * uniform(&seed));
        /* every third in the series beyond the ratio 1 (to 20) */
        double v = 0.05 + 0.9 * uniform(&seed);
        double ext = t % 3 ? DVA_ELASTICA_EXT_MAX * v : DVA_ELASTICA_EXT_MAX / v;
        double full[2], at[2], far[2], farfull[2], d[2][2][2], da[2][2][2];
        double h[2] = {1e-6 * phi, 1e-6 * ext};
        swing_pair(ws, phi, ext, full);
        for (int v = 0; v < 2; v++)
            for (int s = 0; s < 2; s++)
                swing_pair(ws, phi + (v == 0) * (s ? -h[0] : h[0]),
                           ext + (v == 1) * (s ? -h[1] : h[1]), d[v][s]);
        swing_pair(ws, 0.5 * phi, ext, farfull);
        dva_beam_elastica_anchor(ws, 3, 1);
        swing_pair(ws, phi, ext, at);
        dva_beam_elastica_anchor(ws, 3, 0);
        for (int v = 0; v < 2; v++)
            for (int s = 0; s < 2; s++)
                swing_pair(ws, phi + (v == 0) * (s ? -h[0] : h[0]),
                           ext + (v == 1) * (s ? -h[1] : h[1]), da[v][s]);
        swing_pair(ws, 0.5 * phi, ext, far);
        dva_beam_elastica_anchor(ws, -1, 0);
        for (int q = 0; q < 2; q++) {
            tu_assert_rel(at[q], full[q], 1e-15, "at the centre");
            assert_true(far[q] == farfull[q]);
            for (int v = 0; v < 2; v++) {
                double want = (d[v][0][q] - d[v][1][q]) / (2 * h[v]);
                double got = (da[v][0][q] - da[v][1][q]) / (2 * h[v]);
                /* want's rounding: ~1e-14 of the figure's scale (100 for
                 * a percentage of a ratio near 1) over the step */
                double noise = 1e-13 * (q == 0 ? 100.0 : fabs(full[1])) / h[v];
                tu_assert_close(got, want, 1e-7 * fabs(want) + noise,
                                "slope through the anchor");
            }
        }
        double after[2];
        swing_pair(ws, phi + h[0], ext, after);
        assert_true(after[0] == d[0][0][0] && after[1] == d[0][0][1]);
    }
    /* an anchor serves its own series only: the seam's two sides have
     * nearly the same coordinate in theirs */
    double below = DVA_ELASTICA_EXT_MAX * (1 - 1e-7),
           above = DVA_ELASTICA_EXT_MAX * (1 + 1e-7), full[2], got[2];
    swing_pair(ws, 0.3, above, full);
    dva_beam_elastica_anchor(ws, 0, 1);
    swing_pair(ws, 0.3, below, got);
    dva_beam_elastica_anchor(ws, 0, 0);
    swing_pair(ws, 0.3, above, got);
    dva_beam_elastica_anchor(ws, -1, 0);
    assert_true(got[0] == full[0] && got[1] == full[1]);
    dva_beam_free(ws);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bare_cantilever),
        cmocka_unit_test(test_tip_mass_and_inertia),
        cmocka_unit_test(test_rigid_block),
        cmocka_unit_test(test_heavy_point_mass),
        cmocka_unit_test(test_convergence),
        cmocka_unit_test(test_bundled_cross_check),
        cmocka_unit_test(test_pendulum_reduction),
        cmocka_unit_test(test_banded_matches_dense),
        cmocka_unit_test(test_bad_spec),
        cmocka_unit_test(test_elastica_elliptic),
        cmocka_unit_test(test_elastica_table),
        cmocka_unit_test(test_elastica_small_load),
        cmocka_unit_test(test_elastica_swing),
        cmocka_unit_test(test_elastica_table_matches_ode),
        cmocka_unit_test(test_elastica_anchor),
        cmocka_unit_test(test_elastica_bend_alone),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
