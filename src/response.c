#include "dva/response.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "dva/random.h"

#include "cmul.h" /* finite operands: all_finite checks the solutions */

/* One dense complex system of size n, factored in place in storage the
 * evaluator owns (n x n, sized to the problem). */
typedef struct {
    int n;
    const char *what; /* for messages: "arm alone", "with the absorbers" */
    double complex *A;
    int *piv;
} csolver;

/* An absorber's fixed geometry on its host (Gebai 2016 eq. 5-8 in the
 * Lagrangian form of model.c): the mass point at distance s = position +
 * arm along host segment `seg` has Jacobian J0 + s e', with J0 the host's
 * proximal joint's and e' = (-sin, cos)(phi_host), over coordinates
 * 0..seg; its own coordinate's column is arm e'. So every term the absorber
 * adds is a polynomial in (m, I, s, arm): computed once here, posture
 * trigonometry and Jacobians included, and not per evaluation. */
typedef struct {
    int seg;
    double Q0[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS]; /* J0x J0x^T + J0y J0y^T */
    double G0[DVA_MAX_SEGMENTS];                    /* J0 . e' */
} abs_geom;

/* What absorber i adds at the current parameters: to the arm block of M
 * (m (Q0 + s (G0 1^T + 1 G0^T) + s^2) + I, rows and columns 0..seg), the
 * coupling column b of M, and its own 1x1 terms. */
typedef struct {
    double b[DVA_MAX_SEGMENTS];
    double mbb, k, c;
} abs_terms;

/* The controlled system at one frequency, reduced to the arm: the Schur
 * complement S = A_aa - sum_i a_i a_i^T / d_i of the absorbers' 1x1 blocks
 * d_i (each absorber couples to the arm only, a_i = -w^2 b_i), LU-factored
 * for the solve and for the gradients' further solves. When some d_i is
 * (nearly) zero, an undamped absorber tuned exactly to the tone, the
 * elimination order fails though the system may be regular (the arm then
 * stands still: Den Hartog, Mechanical Vibrations, sec. 3.2): that
 * frequency is factored whole, densely, in `full` instead. */
typedef struct {
    double w;
    double complex S[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS];
    int piv[DVA_MAX_SEGMENTS];
    double complex d[DVA_MAX_ABSORBERS], inv_d[DVA_MAX_ABSORBERS];
    int dense;    /* factored in full, not S */
    csolver full; /* the dense factors when dense */
} schur;

struct dva_eval {
    int n, nd;
    double M0[DVA_MAX_DOF * DVA_MAX_DOF], K0[DVA_MAX_DOF * DVA_MAX_DOF],
        C0[DVA_MAX_DOF * DVA_MAX_DOF];          /* arm + device, size nd */
    double M[DVA_MAX_DOF * DVA_MAX_DOF], K[DVA_MAX_DOF * DVA_MAX_DOF],
        C[DVA_MAX_DOF * DVA_MAX_DOF];           /* current, size nd (random) */
    double Ma[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS],
        Ka[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS],
        Ca[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS]; /* arm alone, size n */
    abs_geom geom[DVA_MAX_ABSORBERS];
    abs_terms terms[DVA_MAX_ABSORBERS];
    double Mc[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS]; /* current arm block */
    /* per excitation frequency, last run, then dva_eval_solve_last's
     * scratch: n_freq + 1, not DVA_MAX_FREQ in place (37 kB that calloc
     * clears, and so faults in, in a worker thread's arena: 10 us a page
     * on a VM) */
    schur *fac, *scratch;
    csolver arm;
    double complex arm_A[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS];
    int arm_piv[DVA_MAX_SEGMENTS];
    double complex *full_A; /* fac[] and scratch's dense factors, nd x nd */
    int *full_piv;
    dva_random *rnd; /* random excitation: the controlled system's modes */
    dva_response base; /* arm-alone part, solved once */
    dva_gravity_solver *grav; /* under gravity: the absorbers' static sag */
    double rest[DVA_MAX_ABSORBERS]; /* rad, the last assembly's */
    int assembled; /* M, K, C, rest are the current parameters' */
    int gravity;   /* gravity acts (the arm is fixed at creation) */
    /* last: dva_eval_create clears what comes before and copies the
     * system without the PSD tables it does not use (dva_system_copy) */
    dva_system sys;
};


/* LU factorisation with partial pivoting in place (Golub & Van Loan,
 * Matrix Computations, alg. 3.4.1), the reciprocal pivots kept on the
 * diagonal. Ours, not GSL's: GSL 2.7's gsl_linalg_complex_LU_decomp
 * allocates its pivot workspace on every call, which the optimiser's inner
 * loop must not, and the systems here are at most 10x10; the tests check
 * this against GSL's complex LU. Returns -1 when a pivot is exactly zero,
 * and the smallest pivot magnitude in *min_pivot (small pivots signal
 * near-singularity: Higham, Accuracy and Stability of Numerical Algorithms,
 * 2nd ed., sec. 9.1). */
static int lu_factor(double complex *A, int n, int *piv, double *min_pivot)
{
    double lo = INFINITY; /* the smallest squared pivot magnitude */
    for (int k = 0; k < n; k++) {
        int p = k;
        double best = 0.0;
        for (int i = k; i < n; i++) {
            double m = cabs2(A[i * n + k]);
            if (m > best) {
                best = m;
                p = i;
            }
        }
        if (best == 0.0)
            return -1;
        lo = best < lo ? best : lo;
        piv[k] = p;
        if (p != k)
            for (int j = 0; j < n; j++) {
                double complex t = A[k * n + j];
                A[k * n + j] = A[p * n + j];
                A[p * n + j] = t;
            }
        double complex inv = conj(A[k * n + k]) / best; /* 1 / pivot */
        A[k * n + k] = inv;
        for (int i = k + 1; i < n; i++) {
            double complex l = cmul(A[i * n + k], inv);
            A[i * n + k] = l;
            for (int j = k + 1; j < n; j++)
                A[i * n + j] -= cmul(l, A[k * n + j]);
        }
    }
    *min_pivot = sqrt(lo);
    return 0;
}

/* x = A^-1 b from lu_factor's factors; b and x may be the same. */
static void lu_solve(const double complex *A, const int *piv, int n,
                     const double complex *b, double complex *x)
{
    double complex y[DVA_MAX_DOF];
    /* loops, not memcpy: a call costs more than these few entries */
    for (int k = 0; k < n; k++)
        y[k] = b[k];
    for (int k = 0; k < n; k++) /* y = P b: lu_factor swapped whole rows */
        if (piv[k] != k) {
            double complex t = y[k];
            y[k] = y[piv[k]];
            y[piv[k]] = t;
        }
    for (int k = 0; k < n; k++) /* L y = P b */
        for (int i = k + 1; i < n; i++)
            y[i] -= cmul(A[i * n + k], y[k]);
    for (int i = n - 1; i >= 0; i--) { /* U x = y */
        double complex s = y[i];
        for (int j = i + 1; j < n; j++)
            s -= cmul(A[i * n + j], y[j]);
        y[i] = cmul(s, A[i * n + i]); /* the stored reciprocal pivot */
    }
    for (int k = 0; k < n; k++)
        x[k] = y[k];
}

static int all_finite(const double complex *x, int n)
{
    for (int r = 0; r < n; r++)
        if (!isfinite(creal(x[r])) || !isfinite(cimag(x[r])))
            return 0;
    return 1;
}

int dva_complex_solve(double complex *A, double complex *b, int n,
                      double *min_pivot)
{
    int piv[DVA_MAX_DOF];
    double lo;
    if (lu_factor(A, n, piv, &lo) != 0)
        return -1;
    lu_solve(A, piv, n, b, b);
    if (min_pivot)
        *min_pivot = lo;
    return 0;
}

int dva_complex_solve_leaves(const double complex *A, double complex *b,
                             int n, int m)
{
    int na = n - m, piv[DVA_MAX_DOF];
    double complex S[DVA_MAX_DOF * DVA_MAX_DOF], inv[DVA_MAX_DOF],
        y[DVA_MAX_DOF];
    double lo;
    if (m < 1 || na < 1)
        return -1;
    for (int i = 0; i < m; i++) { /* every pivot checked before b moves */
        int q = na + i;
        double complex d = A[q * n + q];
        double big = 0.0, d2 = cabs2(d);
        for (int r = 0; r < na; r++) { /* squared magnitudes: no hypot */
            double u2 = cabs2(A[r * n + q]), v2 = cabs2(A[q * n + r]);
            big = u2 > big ? u2 : big;
            big = v2 > big ? v2 : big;
        }
        if (!(d2 > 1e-6 * big))
            return -1;
        inv[i] = conj(d) / d2;
    }
    /* S = A_aa - sum_i A_ai A_ia / d_i, y_a = b_a - sum_i A_ai b_i / d_i */
    for (int r = 0; r < na; r++) {
        y[r] = b[r];
        for (int c = 0; c < na; c++)
            S[r * na + c] = A[r * n + c];
        for (int i = 0; i < m; i++) {
            int q = na + i;
            double complex t = cmul(A[r * n + q], inv[i]);
            for (int c = 0; c < na; c++)
                S[r * na + c] -= cmul(t, A[q * n + c]);
            y[r] -= cmul(t, b[q]);
        }
    }
    if (lu_factor(S, na, piv, &lo) != 0)
        return -1;
    lu_solve(S, piv, na, y, y);
    for (int i = 0; i < m; i++) { /* x_i = (b_i - A_ia x_a) / d_i */
        int q = na + i;
        double complex t = b[q];
        for (int c = 0; c < na; c++)
            t -= cmul(A[q * n + c], y[c]);
        y[q] = cmul(t, inv[i]);
    }
    for (int k = 0; k < n; k++)
        b[k] = y[k];
    return 0;
}

/* The size of the terms of K - w^2 M + j w C before they cancel: M, K and
 * C are symmetric positive semi-definite, so their largest entries are on
 * the diagonal (|a_ij| <= sqrt(a_ii a_jj)). */
static double term_scale(double k, double m, double c, double w, double scale)
{
    double t = fabs(k) + w * w * fabs(m) + w * fabs(c);
    return t > scale ? t : scale;
}

/* The refusal of a (nearly) singular dynamic stiffness: a pivot ~1e4 eps
 * of the terms it came from is rounding noise, an undamped system driven
 * at one of its natural frequencies. */
static dva_status singular(dva_ctx *ctx, int n, const char *what, double w,
                           double ratio)
{
    return dva_fail(ctx, DVA_ECOMPUTE,
                    "the %dx%d dynamic stiffness (%s) at %.6g Hz is "
                    "singular or nearly so (smallest pivot %.2g of the "
                    "largest term): an undamped resonance? (the "
                    "excitation sits on a natural frequency of a system "
                    "without damping there)", n, n, what, w / (2 * M_PI),
                    ratio);
}

/* Factor (K - w^2 M + j w C), eq. (26), densely into s (size s->n),
 * refusing it when singular or nearly so. */
static dva_status cfactor(csolver *s, const double *M, const double *K,
                          const double *C, double w, dva_ctx *ctx)
{
    int n = s->n;
    double w2 = w * w, scale = 0.0, pivot = 0.0, ratio = 0.0;
    for (int r = 0; r < n * n; r++)
        s->A[r] = (K[r] - w2 * M[r]) + I * (w * C[r]);
    for (int i = 0; i < n; i++)
        scale = term_scale(K[i * n + i], M[i * n + i], C[i * n + i], w, scale);
    if (lu_factor(s->A, n, s->piv, &pivot) != 0
        || (ratio = pivot / scale) < DVA_PIVOT_RATIO_MIN)
        return singular(ctx, n, s->what, w, ratio);
    return DVA_OK;
}

static dva_status not_finite(dva_ctx *ctx, double w)
{
    return dva_fail(ctx, DVA_ECOMPUTE, "the response at %.6g Hz is not "
                    "finite (singular system)", w / (2 * M_PI));
}

/* x = (K - w^2 M + j w C)^-1 b, eq. (26), dense; b and x have s->n
 * entries. The arm alone's solver. */
static dva_status csolve(csolver *s, const double *M, const double *K,
                         const double *C, double w, const double complex *b,
                         double complex *x, dva_ctx *ctx)
{
    dva_status st = cfactor(s, M, K, C, w, ctx);
    if (st)
        return st;
    lu_solve(s->A, s->piv, s->n, b, x);
    return all_finite(x, s->n) ? DVA_OK : not_finite(ctx, w);
}

void dva_response_summary(const double *amp, int n, double *peak,
                          double *envmin, double *rms)
{
    double sum = 0.0, mx = 0.0, sq = 0.0;
    for (int k = 0; k < n; k++) {
        sum += amp[k];
        sq += amp[k] * amp[k];
        if (amp[k] > mx)
            mx = amp[k];
    }
    *peak = sum;
    *envmin = 2 * mx - sum > 0.0 ? 2 * mx - sum : 0.0;
    *rms = sqrt(sq / 2);
}

/* Peak, envelope minimum and rms of DOF j from complex amplitudes. */
static void summarise(const double complex *X, int stride, int n_freq,
                      double *peak, double *envmin, double *rms)
{
    double amp[DVA_MAX_FREQ];
    for (int k = 0; k < n_freq; k++) /* |X|, without hypot's care */
        amp[k] = zabs(X[k * stride]);
    dva_response_summary(amp, n_freq, peak, envmin, rms);
}

/* Random figures of n DOF from their moments: rms, the expected maximum
 * over the excitation's duration (Davenport), no envelope. */
static void random_summaries(const double (*mom)[4], int n, double duration,
                             double *peak, double *envmin, double *rms)
{
    for (int j = 0; j < n; j++) {
        rms[j] = sqrt(mom[j][0]);
        peak[j] = dva_random_expected_max(mom[j][0], mom[j][2], duration);
        envmin[j] = 0.0;
    }
}

/* The arm alone under random excitation, once per evaluator. */
static dva_status random_base(dva_eval *ev, dva_ctx *ctx)
{
    dva_response *b = &ev->base;
    dva_random *rw = dva_random_create(ev->n, &ev->sys.exc, ctx);
    dva_status st = rw ? dva_random_moments(rw, ev->Ma, ev->Ka, ev->Ca, NULL,
                                            ev->n, b->mom0, ctx)
                       : ctx->status;
    dva_random_destroy(rw);
    if (!st)
        random_summaries((const double (*)[4])b->mom0, ev->n,
                         ev->sys.exc.duration, b->peak0, b->envmin0, b->rms0);
    return st;
}

/* The absorbers' fixed geometry (abs_geom), from model.c's Jacobian. */
static void geometry_setup(dva_eval *ev)
{
    const dva_arm *arm = &ev->sys.arm;
    int n = ev->n;
    for (int i = 0; i < ev->sys.n_abs; i++) {
        abs_geom *g = &ev->geom[i];
        double jx[DVA_MAX_SEGMENTS], jy[DVA_MAX_SEGMENTS], phi = 0.0;
        g->seg = ev->sys.pend[i].segment;
        for (int j = 0; j <= g->seg; j++)
            phi += arm->posture[j];
        dva_model_point_jacobian(arm, g->seg, 0.0, jx, jy);
        for (int r = 0; r < n; r++) {
            g->G0[r] = r <= g->seg ? -jx[r] * sin(phi) + jy[r] * cos(phi) : 0.0;
            for (int c = 0; c < n; c++)
                g->Q0[r * n + c] = jx[r] * jx[c] + jy[r] * jy[c];
        }
    }
}

void dva_system_copy(dva_system *dst, const dva_system *src)
{
    int n = src->exc.n_tables < 0 ? 0 : src->exc.n_tables;
    memcpy(dst, src, offsetof(dva_system, exc.tables)
                         + (size_t)(n < DVA_MAX_PSD_TABLES ? n : DVA_MAX_PSD_TABLES)
                               * sizeof src->exc.tables[0]);
}

dva_eval *dva_eval_create(const dva_system *sys, dva_ctx *ctx)
{
    if (dva_model_check(&sys->arm, &sys->device, sys->pend, sys->n_abs, ctx))
        return NULL;
    if (sys->exc.n_freq < 1 || sys->exc.n_freq > DVA_MAX_FREQ) {
        dva_fail(ctx, DVA_EINPUT, "the excitation needs 1 to %d frequencies, "
                 "found %d", DVA_MAX_FREQ, sys->exc.n_freq);
        return NULL;
    }
    dva_eval *ev = malloc(sizeof *ev);
    if (!ev) {
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        return NULL;
    }
    memset(ev, 0, offsetof(dva_eval, sys));
    dva_system_copy(&ev->sys, sys);
    ev->n = sys->arm.n_segments;
    ev->nd = ev->n + sys->n_abs;
    ev->arm.n = ev->n;
    ev->arm.what = "arm alone";
    ev->arm.A = ev->arm_A;
    ev->arm.piv = ev->arm_piv;
    int nf = sys->exc.n_freq, nd = ev->nd;
    ev->full_A = malloc(sizeof(double complex) * (nf + 1) * nd * nd);
    ev->full_piv = malloc(sizeof(int) * (nf + 1) * nd);
    ev->fac = calloc(nf + 1, sizeof *ev->fac);
    ev->scratch = ev->fac ? ev->fac + nf : NULL;
    if (!ev->full_A || !ev->full_piv || !ev->fac) {
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        dva_eval_destroy(ev);
        return NULL;
    }
    for (int k = 0; k <= nf; k++) { /* fac[0..nf-1] and the scratch */
        schur *f = &ev->fac[k];
        f->full = (csolver){nd, "with the absorbers", ev->full_A + k * nd * nd,
                            ev->full_piv + k * nd};
    }
    dva_model_arm_matrices(&sys->arm, ev->Ma, ev->Ka, ev->Ca, ev->n);
    /* base of the controlled system: arm + device, absorbers added per run
     * (the absorber rows stay zero from calloc) */
    dva_model_arm_matrices(&sys->arm, ev->M0, ev->K0, ev->C0, ev->nd);
    if (sys->n_abs > 0 && sys->device.present)
        dva_model_add_device(&sys->arm, &sys->device, ev->M0, ev->K0, ev->nd);
    geometry_setup(ev);
    ev->gravity = dva_gravity_acts(&sys->arm.gravity);
    if (ev->gravity && !(ev->grav = dva_gravity_solver_alloc())) {
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        goto fail;
    }
    dva_response *b = &ev->base;
    b->n_arm = ev->n;
    b->n_freq = sys->exc.n_freq;
    for (int k = 0; k < b->n_freq; k++)
        if (csolve(&ev->arm, ev->Ma, ev->Ka, ev->Ca, sys->exc.omega[k],
                   sys->exc.force[k], b->X0[k], ctx))
            goto fail;
    for (int j = 0; j < ev->n; j++)
        summarise(&b->X0[0][j], DVA_MAX_SEGMENTS, b->n_freq, &b->peak0[j],
                  &b->envmin0[j], &b->rms0[j]);
    if (sys->exc.random) {
        b->random = 1;
        if (random_base(ev, ctx)
            || !(ev->rnd = dva_random_create(ev->nd, &ev->sys.exc, ctx)))
            goto fail;
    }
    return ev;
fail:
    dva_eval_destroy(ev);
    return NULL;
}

void dva_eval_forget(dva_eval *ev)
{
    if (ev->rnd)
        dva_random_forget(ev->rnd);
}

void dva_eval_destroy(dva_eval *ev)
{
    if (!ev)
        return;
    dva_random_destroy(ev->rnd);
    free(ev->full_A);
    free(ev->full_piv);
    free(ev->fac);
    dva_gravity_solver_free(ev->grav);
    free(ev);
}

dva_system *dva_eval_system(dva_eval *ev)
{
    return &ev->sys;
}

/* Current controlled matrices, dense: the base plus every absorber, each
 * about its static deflection under gravity (0 without); the random
 * response's modes, the dense factors and every gravity run need them
 * whole. Once per design: ev->assembled. */
static dva_status assemble_current(dva_eval *ev, dva_ctx *ctx)
{
    if (ev->assembled)
        return DVA_OK;
    size_t bytes = sizeof(double) * ev->nd * ev->nd;
    dva_status st = dva_gravity_rest_angles(&ev->sys.arm, ev->sys.pend,
                                            ev->sys.n_abs, ev->grav, ev->rest,
                                            ctx);
    if (st)
        return st;
    memcpy(ev->M, ev->M0, bytes);
    memcpy(ev->K, ev->K0, bytes);
    memcpy(ev->C, ev->C0, bytes);
    for (int i = 0; i < ev->sys.n_abs; i++)
        dva_model_add_pendulum_at(&ev->sys.arm, &ev->sys.pend[i], ev->rest[i],
                                  ev->n + i, ev->M, ev->K, ev->C, ev->nd);
    ev->assembled = 1;
    return DVA_OK;
}

/* The absorbers' terms at their current parameters (abs_terms) and the
 * current arm block of M; the dense matrices are stale from here on. */
static void update_terms(dva_eval *ev)
{
    int n = ev->n, nd = ev->nd;
    ev->assembled = 0;
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++)
            ev->Mc[r * n + c] = ev->M0[r * nd + c];
    for (int i = 0; i < ev->sys.n_abs; i++) {
        const dva_pendulum *p = &ev->sys.pend[i];
        const abs_geom *g = &ev->geom[i];
        abs_terms *t = &ev->terms[i];
        double m = p->mass, a = p->arm, s = p->position + p->arm;
        for (int r = 0; r <= g->seg; r++) {
            for (int c = 0; c <= g->seg; c++)
                ev->Mc[r * n + c] += m * (g->Q0[r * n + c]
                                          + s * (g->G0[r] + g->G0[c]) + s * s)
                                   + p->inertia;
            t->b[r] = m * a * (g->G0[r] + s) + p->inertia;
        }
        for (int r = g->seg + 1; r < n; r++)
            t->b[r] = 0.0;
        t->mbb = m * a * a + p->inertia;
        t->k = p->stiffness;
        t->c = p->damping;
    }
}

/* Factor the reduced system at w into f:
 * S = (K - w^2 Mc + j w C)_arm - sum_i w^4 b_i b_i^T / d_i,
 * d_i = k_i - w^2 mbb_i + j w c_i. The pivots of the whole system in this
 * elimination order are the d_i and then S's: the smallest is held to the
 * dense solver's bound (DVA_PIVOT_RATIO_MIN of the largest diagonal term);
 * a tiny d_i alone sends the frequency to the dense factors instead. */
static dva_status schur_factor(dva_eval *ev, double w, schur *f, dva_ctx *ctx)
{
    int n = ev->n, nd = ev->nd;
    double w2 = w * w, scale = 0.0, pivot = 0.0, dmin = INFINITY;
    f->w = w;
    f->dense = 0;
    for (int r = 0; r < n; r++) {
        for (int c = 0; c < n; c++)
            f->S[r * n + c] = (ev->K0[r * nd + c] - w2 * ev->Mc[r * n + c])
                            + I * (w * ev->C0[r * nd + c]);
        scale = term_scale(ev->K0[r * nd + r], ev->Mc[r * n + r],
                           ev->C0[r * nd + r], w, scale);
    }
    for (int i = 0; i < ev->sys.n_abs; i++) {
        const abs_terms *t = &ev->terms[i];
        f->d[i] = (t->k - w2 * t->mbb) + I * (w * t->c);
        scale = term_scale(t->k, t->mbb, t->c, w, scale);
        /* squared, without hypot's care */
        double m2 = cabs2(f->d[i]);
        dmin = m2 < dmin ? m2 : dmin;
    }
    if (ev->gravity
        || !(sqrt(dmin) >= DVA_PIVOT_RATIO_MIN * scale)) {
        f->dense = 1;
        dva_status st = assemble_current(ev, ctx);
        return st ? st : cfactor(&f->full, ev->M, ev->K, ev->C, w, ctx);
    }
    for (int i = 0; i < ev->sys.n_abs; i++) {
        const abs_terms *t = &ev->terms[i];
        int seg = ev->geom[i].seg;
        f->inv_d[i] = zinv(f->d[i]);
        double complex q = w2 * w2 * f->inv_d[i];
        for (int r = 0; r <= seg; r++)
            for (int c = 0; c <= seg; c++)
                f->S[r * n + c] -= q * (t->b[r] * t->b[c]);
    }
    double ratio = 0.0;
    if (lu_factor(f->S, n, f->piv, &pivot) != 0
        || (ratio = pivot / scale) < DVA_PIVOT_RATIO_MIN)
        return singular(ctx, nd, "with the absorbers", w, ratio);
    return DVA_OK;
}

/* The absorbers' entries of y = A^-1 r from its arm entries y_a:
 * y_i = (r_i + w^2 b_i . y_a) / d_i, r_i the absorbers' loads rb (NULL:
 * none). */
static void absorber_amplitudes(const dva_eval *ev, const schur *f,
                                const double complex *rb, double complex *y)
{
    int n = ev->n;
    double w2 = f->w * f->w;
    for (int i = 0; i < ev->sys.n_abs; i++) {
        double complex s = 0.0;
        for (int k = 0; k <= ev->geom[i].seg; k++)
            s += ev->terms[i].b[k] * y[k];
        y[n + i] = cmul((rb ? rb[i] : 0.0) + w2 * s, f->inv_d[i]);
    }
}

/* y = A^-1 r for the full controlled A (nd entries) from its reduced
 * factors: S y_a = r_a + sum_i w^2 b_i r_i / d_i, then
 * y_i = (r_i + w^2 b_i . y_a) / d_i. y may be r. */
static void schur_solve(const dva_eval *ev, const schur *f,
                        const double complex *r, double complex *y)
{
    int n = ev->n;
    double w2 = f->w * f->w;
    double complex ra[DVA_MAX_SEGMENTS], rb[DVA_MAX_ABSORBERS];
    if (f->dense) {
        lu_solve(f->full.A, f->full.piv, ev->nd, r, y);
        return;
    }
    for (int k = 0; k < n; k++)
        ra[k] = r[k];
    for (int i = 0; i < ev->sys.n_abs; i++)
        rb[i] = r[n + i];
    for (int i = 0; i < ev->sys.n_abs; i++) {
        double complex q = cmul(w2 * rb[i], f->inv_d[i]);
        for (int k = 0; k <= ev->geom[i].seg; k++)
            ra[k] += q * ev->terms[i].b[k];
    }
    lu_solve(f->S, f->piv, n, ra, y);
    absorber_amplitudes(ev, f, rb, y);
}

/* The controlled response to arm moments F at f's frequency: schur_solve
 * with no moments on the absorbers (r_i = 0). */
static dva_status schur_response(const dva_eval *ev, const schur *f,
                                 const double complex *F, double complex *x,
                                 dva_ctx *ctx)
{
    if (f->dense) {
        double complex r[DVA_MAX_DOF];
        for (int k = 0; k < ev->nd; k++)
            r[k] = k < ev->n ? F[k] : 0.0;
        lu_solve(f->full.A, f->full.piv, ev->nd, r, x);
    } else {
        lu_solve(f->S, f->piv, ev->n, F, x);
        absorber_amplitudes(ev, f, NULL, x);
    }
    return all_finite(x, ev->nd) ? DVA_OK : not_finite(ctx, f->w);
}

/* Tone summaries of every DOF (unless random), the arm-alone figures and
 * the reductions of out, from out->X. */
static void eval_summarise(const dva_eval *ev, dva_response *out)
{
    const dva_response *b = &ev->base;
    int n = ev->n;
    if (!out->random)
        for (int j = 0; j < ev->nd; j++)
            summarise(&out->X[0][j], DVA_MAX_DOF, out->n_freq, &out->peak[j],
                      &out->envmin[j], &out->rms[j]);
    for (int j = 0; j < n; j++) {
        out->peak0[j] = b->peak0[j];
        out->envmin0[j] = b->envmin0[j];
        out->rms0[j] = b->rms0[j];
        out->reduction[j] = b->peak0[j] > 0
            ? 100.0 * (b->peak0[j] - out->peak[j]) / b->peak0[j] : 0.0;
    }
}

/* Set up a run at the current parameters. Without gravity the Schur
 * terms alone (the rest angles stay 0). Under gravity each absorber sits
 * at its sag, with gravity's stiffness coupling it to the arm (model.c's
 * dva_model_add_pendulum_at), which abs_terms do not hold: the run goes
 * through the dense matrices, about the rest angles, and every frequency
 * is factored whole (schur_factor). */
static dva_status prepare(dva_eval *ev, dva_ctx *ctx)
{
    update_terms(ev);
    return ev->gravity ? assemble_current(ev, ctx)
                                                  : DVA_OK;
}

dva_status dva_eval_run(dva_eval *ev, dva_response *out, dva_ctx *ctx)
{
    const dva_excitation *e = &ev->sys.exc;
    const dva_response *b = &ev->base;
    int n = ev->n, nd = ev->nd;
    dva_status ast = prepare(ev, ctx);
    if (ast)
        return ast;
    for (int i = 0; i < DVA_MAX_ABSORBERS; i++) /* a loop: cheaper than a call */
        out->static_angle[i] = ev->rest[i];
    out->n_arm = n;
    out->n_dof = nd;
    out->n_freq = e->n_freq;
    for (int k = 0; k < e->n_freq; k++) {
        dva_status st = schur_factor(ev, e->omega[k], &ev->fac[k], ctx);
        if (!st)
            st = schur_response(ev, &ev->fac[k], e->force[k], out->X[k], ctx);
        if (st)
            return st;
        for (int j = 0; j < n; j++)
            out->X0[k][j] = b->X0[k][j];
    }
    out->random = e->random;
    if (e->random) {
        dva_status st = assemble_current(ev, ctx);
        if (!st)
            st = dva_random_moments(ev->rnd, ev->M, ev->K, ev->C, NULL, nd,
                                    out->mom, ctx);
        if (st)
            return st;
        random_summaries((const double (*)[4])out->mom, nd, e->duration,
                         out->peak, out->envmin, out->rms);
        memcpy(out->mom0, b->mom0, sizeof(out->mom0[0]) * n);
    }
    eval_summarise(ev, out);
    return DVA_OK;
}

/* (dA) x for absorber i's parameter derivative dp: dA = -w^2 dM + dK +
 * j w dC, all of whose terms are abs_terms' polynomials differentiated
 * (ds = dposition + darm). r has nd entries. */
static void d_system_times(const dva_eval *ev, int i, const dva_pendulum *dp,
                           double w, const double complex *x,
                           double complex *r)
{
    const dva_pendulum *p = &ev->sys.pend[i];
    const abs_geom *g = &ev->geom[i];
    int n = ev->n, dof = n + i;
    double m = p->mass, a = p->arm, s = p->position + p->arm;
    double dm = dp->mass, da = dp->arm, ds = dp->position + dp->arm;
    double db[DVA_MAX_SEGMENTS], w2 = w * w;
    double complex sb = 0.0;
    for (int k = 0; k < ev->nd; k++)
        r[k] = 0.0;
    for (int rr = 0; rr <= g->seg; rr++) {
        double complex acc = 0.0;
        for (int c = 0; c <= g->seg; c++) {
            double dM = dm * (g->Q0[rr * n + c] + s * (g->G0[rr] + g->G0[c])
                              + s * s)
                      + m * ds * (g->G0[rr] + g->G0[c] + 2 * s) + dp->inertia;
            acc += dM * x[c];
        }
        db[rr] = (dm * a + m * da) * (g->G0[rr] + s) + m * a * ds + dp->inertia;
        r[rr] = -w2 * (acc + db[rr] * x[dof]);
        sb += db[rr] * x[rr];
    }
    double dmbb = dm * a * a + 2 * m * a * da + dp->inertia;
    r[dof] = -w2 * (sb + dmbb * x[dof])
           + (dp->stiffness + I * (w * dp->damping)) * x[dof];
}

dva_status dva_eval_derivative(dva_eval *ev, int i, const dva_pendulum *dp,
                               const dva_response *r,
                               double complex (*dX)[DVA_MAX_DOF])
{
    /* d_system_times holds no sag and no gravity stiffness */
    if (ev->gravity)
        return DVA_EINPUT;
    for (int k = 0; k < r->n_freq; k++) {
        double complex v[DVA_MAX_DOF];
        d_system_times(ev, i, dp, ev->fac[k].w, r->X[k], v);
        schur_solve(ev, &ev->fac[k], v, dX[k]);
        for (int j = 0; j < ev->nd; j++)
            dX[k][j] = -dX[k][j];
    }
    return DVA_OK;
}

dva_status dva_eval_adjoint(dva_eval *ev, const int *rows, int n_rows,
                            double complex *Y)
{
    int nd = ev->nd, nf = ev->sys.exc.n_freq;
    if (ev->gravity)
        return DVA_EINPUT;
    for (int k = 0; k < nf; k++)
        for (int q = 0; q < n_rows; q++) {
            double complex *y = Y + (k * n_rows + q) * nd;
            for (int c = 0; c < nd; c++)
                y[c] = c == rows[q] ? 1.0 : 0.0;
            schur_solve(ev, &ev->fac[k], y, y);
        }
    return DVA_OK;
}

dva_status dva_eval_derivative_rows(dva_eval *ev, int i,
                                    const dva_pendulum *dp,
                                    const dva_response *r,
                                    const double complex *Y, int n_rows,
                                    double complex (*dXr)[DVA_MAX_FREQ])
{
    int n = ev->n, nd = ev->nd, seg = ev->geom[i].seg;
    if (ev->gravity)
        return DVA_EINPUT;
    for (int k = 0; k < r->n_freq; k++) {
        double complex v[DVA_MAX_DOF];
        d_system_times(ev, i, dp, ev->fac[k].w, r->X[k], v);
        /* (dA) X lives on the host's rows 0..seg and the absorber's own */
        for (int q = 0; q < n_rows; q++) {
            const double complex *y = Y + (k * n_rows + q) * nd;
            double complex s = cmul(y[n + i], v[n + i]);
            for (int c = 0; c <= seg; c++)
                s += cmul(y[c], v[c]);
            dXr[q][k] = -s;
        }
    }
    return DVA_OK;
}

dva_status dva_eval_solve_last(dva_eval *ev, double omega,
                               const double complex *F, double complex *x,
                               dva_ctx *ctx)
{
    dva_status st = schur_factor(ev, omega, ev->scratch, ctx);
    return st ? st : schur_response(ev, ev->scratch, F, x, ctx);
}

dva_status dva_eval_solve(dva_eval *ev, double omega, const double complex *F,
                          double complex *x0, double complex *x, dva_ctx *ctx)
{
    dva_status st = DVA_OK;
    if (x0)
        st = csolve(&ev->arm, ev->Ma, ev->Ka, ev->Ca, omega, F, x0, ctx);
    if (!st && x)
        st = prepare(ev, ctx);
    if (!st && x)
        st = dva_eval_solve_last(ev, omega, F, x, ctx);
    return st;
}
