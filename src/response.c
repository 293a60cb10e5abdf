#include "dva/response.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dva/random.h"

/* One dense complex system of size n, solved in place. */
typedef struct {
    int n;
    const char *what; /* for messages: "arm alone", "controlled" */
    double complex A[DVA_MAX_DOF * DVA_MAX_DOF], b[DVA_MAX_DOF];
} csolver;

struct dva_eval {
    dva_system sys;
    int n, nd;
    double M0[DVA_MAX_DOF * DVA_MAX_DOF], K0[DVA_MAX_DOF * DVA_MAX_DOF],
        C0[DVA_MAX_DOF * DVA_MAX_DOF];          /* arm + device, size nd */
    double M[DVA_MAX_DOF * DVA_MAX_DOF], K[DVA_MAX_DOF * DVA_MAX_DOF],
        C[DVA_MAX_DOF * DVA_MAX_DOF];           /* current, size nd */
    double Ma[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS],
        Ka[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS],
        Ca[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS]; /* arm alone, size n */
    csolver arm, ctl;
    dva_random *rnd; /* random excitation: the controlled system's modes */
    dva_response base; /* arm-alone part, solved once */
    dva_gravity_solver *grav; /* under gravity: the absorbers' static sag */
    double rest[DVA_MAX_ABSORBERS]; /* rad, the last assembly's */
};

/* Gaussian elimination with partial pivoting on [A | b], then back
 * substitution (Golub & Van Loan, Matrix Computations, alg. 3.4.1). GSL
 * 2.7's gsl_linalg_complex_LU_decomp allocates its pivot workspace on every
 * call, which the optimiser's inner loop must not; the tests check this
 * against GSL's complex LU. Returns -1 when a pivot is exactly zero, and
 * the smallest pivot magnitude in *min_pivot (small pivots signal
 * near-singularity: Higham, Accuracy and Stability of Numerical Algorithms,
 * 2nd ed., sec. 9.1). */
static int gauss_solve(double complex *A, double complex *b, int n,
                       double complex *x, double *min_pivot)
{
    double lo = INFINITY; /* the smallest squared pivot magnitude */
    for (int k = 0; k < n; k++) {
        int p = k;
        double best = 0.0;
        for (int i = k; i < n; i++) {
            double m = creal(A[i * n + k]) * creal(A[i * n + k])
                     + cimag(A[i * n + k]) * cimag(A[i * n + k]);
            if (m > best) {
                best = m;
                p = i;
            }
        }
        if (best == 0.0)
            return -1;
        lo = best < lo ? best : lo;
        if (p != k) {
            for (int j = k; j < n; j++) {
                double complex t = A[k * n + j];
                A[k * n + j] = A[p * n + j];
                A[p * n + j] = t;
            }
            double complex t = b[k];
            b[k] = b[p];
            b[p] = t;
        }
        double complex inv = conj(A[k * n + k]) / best; /* 1 / pivot */
        A[k * n + k] = inv; /* kept for the back substitution */
        for (int i = k + 1; i < n; i++) {
            double complex l = A[i * n + k] * inv;
            for (int j = k + 1; j < n; j++)
                A[i * n + j] -= l * A[k * n + j];
            b[i] -= l * b[k];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        double complex s = b[i];
        for (int j = i + 1; j < n; j++)
            s -= A[i * n + j] * x[j];
        x[i] = s * A[i * n + i]; /* the stored reciprocal pivot */
    }
    *min_pivot = sqrt(lo);
    return 0;
}

/* x = (K - w^2 M + j w C)^-1 b, eq. (26); b and x have s->n entries. */
static dva_status csolve(csolver *s, const double *M, const double *K,
                         const double *C, double w, const double complex *b,
                         double complex *x, dva_ctx *ctx)
{
    int n = s->n;
    double w2 = w * w, scale = 0.0, pivot = 0.0;
    for (int r = 0; r < n * n; r++)
        s->A[r] = (K[r] - w2 * M[r]) + I * (w * C[r]);
    /* the size of the terms before they cancel: M, K and C are symmetric
     * positive semi-definite, so their largest entries are on the diagonal
     * (|a_ij| <= sqrt(a_ii a_jj)) */
    for (int i = 0; i < n; i++) {
        double t = fabs(K[i * n + i]) + w2 * fabs(M[i * n + i])
                 + w * fabs(C[i * n + i]);
        scale = t > scale ? t : scale;
    }
    memcpy(s->b, b, sizeof(double complex) * n);
    /* a pivot ~1e4 eps of the terms it came from is rounding noise: an
     * undamped system driven at one of its natural frequencies */
    double ratio = 0.0;
    if (gauss_solve(s->A, s->b, n, x, &pivot) != 0
        || (ratio = pivot / scale) < DVA_PIVOT_RATIO_MIN)
        return dva_fail(ctx, DVA_ECOMPUTE,
                        "the %dx%d dynamic stiffness (%s) at %.6g Hz is "
                        "singular or nearly so (smallest pivot %.2g of the "
                        "largest term): an undamped resonance? (the "
                        "excitation sits on a natural frequency of a system "
                        "without damping there)",
                        n, n, s->what, w / (2 * M_PI), ratio);
    for (int r = 0; r < n; r++)
        if (!isfinite(creal(x[r])) || !isfinite(cimag(x[r])))
            return dva_fail(ctx, DVA_ECOMPUTE,
                            "the response at %.6g Hz is not finite (singular "
                            "system)", w / (2 * M_PI));
    return DVA_OK;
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
    *envmin = fmax(0.0, 2 * mx - sum);
    *rms = sqrt(sq / 2);
}

/* Peak, envelope minimum and rms of DOF j from complex amplitudes. */
static void summarise(const double complex *X, int stride, int n_freq,
                      double *peak, double *envmin, double *rms)
{
    double amp[DVA_MAX_FREQ];
    for (int k = 0; k < n_freq; k++)
        amp[k] = cabs(X[k * stride]);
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

dva_eval *dva_eval_create(const dva_system *sys, dva_ctx *ctx)
{
    if (dva_model_check(&sys->arm, &sys->device, sys->pend, sys->n_abs, ctx))
        return NULL;
    if (sys->exc.n_freq < 1 || sys->exc.n_freq > DVA_MAX_FREQ) {
        dva_fail(ctx, DVA_EINPUT, "the excitation needs 1 to %d frequencies, "
                 "found %d", DVA_MAX_FREQ, sys->exc.n_freq);
        return NULL;
    }
    dva_eval *ev = calloc(1, sizeof *ev);
    if (!ev) {
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        return NULL;
    }
    ev->sys = *sys;
    ev->n = sys->arm.n_segments;
    ev->nd = ev->n + sys->n_abs;
    ev->arm.n = ev->n;
    ev->ctl.n = ev->nd;
    ev->arm.what = "arm alone";
    ev->ctl.what = "with the absorbers";
    dva_model_arm_matrices(&sys->arm, ev->Ma, ev->Ka, ev->Ca, ev->n);
    /* base of the controlled system: arm + device, absorbers added per run
     * (the absorber rows stay zero from calloc) */
    dva_model_arm_matrices(&sys->arm, ev->M0, ev->K0, ev->C0, ev->nd);
    if (sys->n_abs > 0 && sys->device.present)
        dva_model_add_device(&sys->arm, &sys->device, ev->M0, ev->K0, ev->nd);
    if (dva_gravity_acts(&sys->arm.gravity)
        && !(ev->grav = dva_gravity_solver_alloc())) {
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

void dva_eval_destroy(dva_eval *ev)
{
    if (!ev)
        return;
    dva_random_destroy(ev->rnd);
    dva_gravity_solver_free(ev->grav);
    free(ev);
}

dva_system *dva_eval_system(dva_eval *ev)
{
    return &ev->sys;
}

/* Current controlled matrices: the base plus every absorber, each about
 * its static deflection under gravity (0 without). */
static dva_status assemble_current(dva_eval *ev, dva_ctx *ctx)
{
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
    return DVA_OK;
}

dva_status dva_eval_run(dva_eval *ev, dva_response *out, dva_ctx *ctx)
{
    const dva_excitation *e = &ev->sys.exc;
    const dva_response *b = &ev->base;
    int n = ev->n, nd = ev->nd;
    dva_status ast = assemble_current(ev, ctx);
    if (ast)
        return ast;
    memcpy(out->static_angle, ev->rest, sizeof ev->rest);
    out->n_arm = n;
    out->n_dof = nd;
    out->n_freq = e->n_freq;
    for (int k = 0; k < e->n_freq; k++) {
        double complex F[DVA_MAX_DOF] = {0};
        memcpy(F, e->force[k], sizeof(double complex) * n);
        dva_status st = csolve(&ev->ctl, ev->M, ev->K, ev->C, e->omega[k], F,
                               out->X[k], ctx);
        if (st)
            return st;
        memcpy(out->X0[k], b->X0[k], sizeof(double complex) * n);
    }
    out->random = e->random;
    if (e->random) {
        dva_status st = dva_random_moments(ev->rnd, ev->M, ev->K, ev->C, NULL,
                                           nd, out->mom, ctx);
        if (st)
            return st;
        random_summaries((const double (*)[4])out->mom, nd, e->duration,
                         out->peak, out->envmin, out->rms);
        memcpy(out->mom0, b->mom0, sizeof(out->mom0[0]) * n);
    } else {
        for (int j = 0; j < nd; j++)
            summarise(&out->X[0][j], DVA_MAX_DOF, e->n_freq, &out->peak[j],
                      &out->envmin[j], &out->rms[j]);
    }
    for (int j = 0; j < n; j++) {
        out->peak0[j] = b->peak0[j];
        out->envmin0[j] = b->envmin0[j];
        out->rms0[j] = b->rms0[j];
        out->reduction[j] = b->peak0[j] > 0
            ? 100.0 * (b->peak0[j] - out->peak[j]) / b->peak0[j] : 0.0;
    }
    return DVA_OK;
}

dva_status dva_eval_solve_last(dva_eval *ev, double omega,
                               const double complex *F, double complex *x,
                               dva_ctx *ctx)
{
    double complex Fd[DVA_MAX_DOF] = {0};
    memcpy(Fd, F, sizeof(double complex) * ev->n);
    return csolve(&ev->ctl, ev->M, ev->K, ev->C, omega, Fd, x, ctx);
}

dva_status dva_eval_solve(dva_eval *ev, double omega, const double complex *F,
                          double complex *x0, double complex *x, dva_ctx *ctx)
{
    dva_status st = DVA_OK;
    if (x0)
        st = csolve(&ev->arm, ev->Ma, ev->Ka, ev->Ca, omega, F, x0, ctx);
    if (!st && x)
        st = assemble_current(ev, ctx);
    if (!st && x) {
        st = dva_eval_solve_last(ev, omega, F, x, ctx);
    }
    return st;
}
