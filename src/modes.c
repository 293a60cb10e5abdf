#include "dva/modes.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>

#include "cmul.h"
#include "dva/response.h"

/* modes are a basis when they rebuild a probe state to this (relative):
 * three orders below the start-up peak's 1e-3 interpolation margin
 * (timedomain.c), loose enough for the nearly repeated pairs of heavily
 * damped absorbers that the optimiser meets with beta near its bound
 * (rebuild errors about 1e-7) */
#define BASIS_TOL 1e-6

/* The system of one solve. */
typedef struct {
    int n;
    const double *M, *K, *C;
} qsys;

struct dva_modes {
    dva_modal o;
    const char *who;
    int warm; /* the last modes all decay (pairs, real modes): a warm start */
    double M[DVA_MAX_DOF * DVA_MAX_DOF], C[DVA_MAX_DOF * DVA_MAX_DOF];
    gsl_matrix *S, *L;
    gsl_vector *x;
    gsl_vector_complex *eval;
    gsl_matrix_complex *evec;
    gsl_eigen_nonsymmv_workspace *ews;
    /* the undamped problem K phi = w^2 M phi (undamped_start) */
    gsl_matrix *uK, *uM, *uvec;
    gsl_vector *uval;
    gsl_eigen_gensymmv_workspace *uws;
};

dva_modes *dva_modes_create(int n, const char *who, dva_ctx *ctx)
{
    if (n < 1 || n > DVA_MAX_DOF) {
        dva_fail(ctx, DVA_EINPUT, "%s: expected 1 to %d DOFs, found %d", who,
                 DVA_MAX_DOF, n);
        return NULL;
    }
    /* calloc: the entries beyond a small system's stay 0, so two
     * workspaces' results compare whole (the tests' memcmp) */
    dva_modes *md = calloc(1, sizeof *md);
    if (md) {
        md->who = who;
        md->o.n = n;
        md->o.N = 2 * n;
        md->S = gsl_matrix_alloc(md->o.N, md->o.N);
        md->L = gsl_matrix_alloc(n, n);
        md->x = gsl_vector_alloc(n);
        md->eval = gsl_vector_complex_alloc(md->o.N);
        md->evec = gsl_matrix_complex_alloc(md->o.N, md->o.N);
        md->ews = gsl_eigen_nonsymmv_alloc(md->o.N);
        /* balance: the blocks of the state matrix differ by w^2 ~ 1e4 */
        if (md->ews)
            gsl_eigen_nonsymmv_params(1, md->ews);
        md->uK = gsl_matrix_alloc(n, n);
        md->uM = gsl_matrix_alloc(n, n);
        md->uvec = gsl_matrix_alloc(n, n);
        md->uval = gsl_vector_alloc(n);
        md->uws = gsl_eigen_gensymmv_alloc(n);
    }
    if (!md || !md->S || !md->L || !md->x || !md->eval || !md->evec || !md->ews
        || !md->uK || !md->uM || !md->uvec || !md->uval || !md->uws) {
        dva_modes_destroy(md);
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        return NULL;
    }
    return md;
}

void dva_modes_destroy(dva_modes *md)
{
    if (!md)
        return;
    gsl_matrix_free(md->S);
    gsl_matrix_free(md->L);
    gsl_vector_free(md->x);
    gsl_vector_complex_free(md->eval);
    gsl_matrix_complex_free(md->evec);
    gsl_eigen_nonsymmv_free(md->ews);
    gsl_matrix_free(md->uK);
    gsl_matrix_free(md->uM);
    gsl_matrix_free(md->uvec);
    gsl_vector_free(md->uval);
    gsl_eigen_gensymmv_free(md->uws);
    free(md);
}

void dva_modes_forget(dva_modes *md)
{
    md->warm = 0;
}

const dva_modal *dva_modes_result(const dva_modes *md)
{
    return &md->o;
}

/* ---- M^-1 products -------------------------------------------------- */

/* Cholesky factor of M into L; DVA_ECOMPUTE when M is not positive definite. */
static dva_status factor_mass(gsl_matrix *L, const double *M, int n,
                              const char *who, dva_ctx *ctx)
{
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++)
            gsl_matrix_set(L, r, c, M[r * n + c]);
    if (gsl_linalg_cholesky_decomp1(L) != GSL_SUCCESS)
        return dva_fail(ctx, DVA_ECOMPUTE, "%s: the %dx%d mass matrix is "
                        "not positive definite", who, n, n);
    return DVA_OK;
}

/* out = -M^-1 A (n x n, leading dimension ld) with L = chol(M); x scratch. */
static dva_status minus_minv(const gsl_matrix *L, gsl_vector *x,
                             const double *A, int n, double *out, int ld,
                             const char *who, dva_ctx *ctx)
{
    for (int c = 0; c < n; c++) {
        for (int r = 0; r < n; r++)
            gsl_vector_set(x, r, A[r * n + c]);
        if (gsl_linalg_cholesky_svx(L, x) != GSL_SUCCESS)
            return dva_fail(ctx, DVA_ECOMPUTE, "%s: M^-1 failed", who);
        for (int r = 0; r < n; r++)
            out[r * ld + c] = -gsl_vector_get(x, r);
    }
    return DVA_OK;
}

/* ---- modes ------------------------------------------------------------ */

/* x^T A y with A n x n row-major (no conjugation). */
static double complex bilinear(const double complex *x, const double *A,
                               const double complex *y, int n)
{
    double complex s = 0;
    for (int r = 0; r < n; r++) {
        double complex ay = 0;
        for (int c = 0; c < n; c++)
            ay += A[r * n + c] * y[c];
        s += x[r] * ay;
    }
    return s;
}

/* a_m = v^T A v = phi^T C phi + 2 lambda phi^T M phi, the modal norm under
 * A = [C M; M 0]; 0 when it is not (a defective eigenvalue). */
static int modal_norm(dva_modes *md, const qsys *s, int m)
{
    md->o.a[m] = bilinear(md->o.phi[m], s->C, md->o.phi[m], md->o.n)
               + 2 * md->o.lam[m] * bilinear(md->o.phi[m], s->M, md->o.phi[m], md->o.n);
    return zabs(md->o.a[m]) > 0;
}

static dva_status modal_norms(dva_modes *md, const qsys *s,
                              dva_ctx *ctx)
{
    for (int m = 0; m < md->o.N; m++)
        if (!modal_norm(md, s, m))
            return dva_fail(ctx, DVA_ECOMPUTE, "%s: mode %d has a zero "
                            "modal norm (a defective eigenvalue)", md->who, m);
    return DVA_OK;
}

/* modal_norms after warm_modes, whose partners are their pairs'
 * conjugates exactly: a partner's norm is its pair's conjugate (the same
 * products, conjugated), half the bilinear forms. */
static int paired_norms(dva_modes *md, const qsys *s)
{
    for (int r = 0; r < md->o.n_red; r++) {
        int m = md->o.red[r], p = md->o.partner[r];
        if (!modal_norm(md, s, m))
            return -1;
        if (p >= 0)
            md->o.a[p] = conj(md->o.a[m]);
    }
    return 0;
}

/* Eigenvalues and mode shapes of the state matrix (GSL), and their norms. */
static dva_status state_modes(dva_modes *md, const qsys *s,
                              dva_ctx *ctx)
{
    int n = md->o.n, N = md->o.N;
    double *S = md->S->data;
    size_t ld = md->S->tda;
    dva_status st = factor_mass(md->L, s->M, n, md->who, ctx);
    gsl_matrix_set_zero(md->S);
    for (int r = 0; r < n; r++)
        S[r * ld + n + r] = 1.0;
    if (!st) st = minus_minv(md->L, md->x, s->K, n, S + n * ld, (int)ld, md->who, ctx);
    if (!st) st = minus_minv(md->L, md->x, s->C, n, S + n * ld + n, (int)ld, md->who, ctx);
    if (st)
        return st;
    if (gsl_eigen_nonsymmv(md->S, md->eval, md->evec, md->ews) != GSL_SUCCESS)
        return dva_fail(ctx, DVA_ECOMPUTE, "%s: the %dx%d state matrix's "
                        "eigen-decomposition did not converge", md->who, N, N);
    for (int m = 0; m < N; m++) {
        gsl_complex l = gsl_vector_complex_get(md->eval, m);
        md->o.lam[m] = GSL_REAL(l) + I * GSL_IMAG(l);
        for (int j = 0; j < n; j++) {
            gsl_complex z = gsl_matrix_complex_get(md->evec, j, m);
            md->o.phi[m][j] = GSL_REAL(z) + I * GSL_IMAG(z);
        }
    }
    return modal_norms(md, s, ctx);
}

/* ---- warm start ---------------------------------------------------------- */

/* Q(lam) = lam^2 M + lam C + K into A; Q'(lam) phi = 2 lam (M phi) + C phi
 * into b (when b is not NULL). */
static void quadratic(const qsys *s, double complex lam,
                      const double complex *phi, double complex *A,
                      double complex *b)
{
    int n = s->n;
    double complex l2 = cmul(lam, lam);
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++) {
            int k = r * n + c;
            A[k] = l2 * s->M[k] + lam * s->C[k] + s->K[k];
        }
    for (int r = 0; b && r < n; r++) {
        double complex mp = 0, cp = 0;
        for (int c = 0; c < n; c++) {
            mp += s->M[r * n + c] * phi[c];
            cp += s->C[r * n + c] * phi[c];
        }
        b[r] = cmul(2 * lam, mp) + cp;
    }
}

/* Trailing DOFs of s that no entry of M, C or K couples to each other
 * (the absorbers; a last arm segment beyond them too), fewer than n:
 * Q(lam) solves through their Schur complement (dva_complex_solve_leaves,
 * a 2x2 instead of a 5x5 elimination on the design problem). */
static int leaf_count(const qsys *s)
{
    int n = s->n, m = n > 1;
    for (int j = n - 2; j >= 1; j--) {
        int alone = 1;
        for (int i = j + 1; i < n && alone; i++) {
            int k = j * n + i, t = i * n + j; /* both triangles */
            alone = s->M[k] == 0 && s->C[k] == 0 && s->K[k] == 0
                 && s->M[t] == 0 && s->C[t] == 0 && s->K[t] == 0;
        }
        if (!alone)
            break;
        m++;
    }
    return m;
}

/* Ruhe's nonlinear inverse iteration (SIAM J. Numer. Anal. 10, 1973) on
 * Q(lam) phi = 0 from a nearby (lam, phi): solve Q(lam) x = Q'(lam) phi,
 * lam -= 1 / (u^H x), phi = x / (u^H x), with u^H phi = 1; quadratic
 * convergence; leaves: leaf_count(s). 0 when it converged to a small
 * residual. */
static int refine_mode(const qsys *s, int leaves, double complex *lam,
                       double complex *phi)
{
    double complex A[DVA_MAX_DOF * DVA_MAX_DOF], x[DVA_MAX_DOF], u[DVA_MAX_DOF];
    int n = s->n;
    double norm = 0, scale = 0, res = 0;
    for (int j = 0; j < n; j++)
        norm += creal(phi[j] * conj(phi[j]));
    for (int j = 0; j < n; j++)
        u[j] = phi[j] / sqrt(norm);
    for (int j = 0; j < n; j++)
        phi[j] = u[j];
    for (int it = 0; it < 12; it++) {
        quadratic(s, *lam, phi, A, x);
        if (dva_complex_solve_leaves(A, x, n, leaves)
            && dva_complex_solve(A, x, n, NULL))
            break; /* Q(lam) exactly singular: lam is exact */
        double complex ux = 0;
        for (int j = 0; j < n; j++)
            ux += conj(u[j]) * x[j];
        if (ux == 0)
            return -1;
        double complex step = zinv(ux);
        *lam -= step;
        for (int j = 0; j < n; j++)
            phi[j] = x[j] * step;
        /* quadratic convergence: after a step of 1e-8 |lam| the error is
         * about 1e-16 |lam| (one more solve would only confirm it; the
         * residual check below still guards) */
        if (zabs(step) <= 1e-8 * zabs(*lam))
            break;
    }
    quadratic(s, *lam, phi, A, NULL);
    double l = zabs(*lam), pa[DVA_MAX_DOF];
    for (int c = 0; c < n; c++)
        pa[c] = zabs(phi[c]);
    for (int r = 0; r < n; r++) {
        double complex q = 0;
        for (int c = 0; c < n; c++) {
            q += A[r * n + c] * phi[c];
            scale = max2(scale, (l * l * fabs(s->M[r * n + c]) + l * fabs(s->C[r * n + c])
                                 + fabs(s->K[r * n + c])) * pa[c]);
        }
        res = max2(res, zabs(q));
    }
    return res <= 1e-10 * scale ? 0 : -1;
}

/* The last modes refined for this system (an optimiser moves its designs a
 * little at a time): every underdamped pair and every overdamped (real)
 * mode, then the checks that they are distinct, so the whole set. A real
 * mode's iteration stays real (real Q(lam) and start). -1 when a cold
 * start is needed: a pair that turned real or a real mode that turned
 * complex (they meet at critical damping), or one that did not converge. */
static int warm_modes(dva_modes *md, const qsys *s)
{
    if (!md->warm)
        return -1;
    int leaves = leaf_count(s);
    for (int r = 0; r < md->o.n_red; r++) {
        int m = md->o.red[r], p = md->o.partner[r];
        if (refine_mode(s, leaves, &md->o.lam[m], md->o.phi[m])
            || (p >= 0 ? !(cimag(md->o.lam[m]) > 0) : cimag(md->o.lam[m]) != 0))
            return -1;
        for (int j = 0; p >= 0 && j < md->o.n; j++)
            md->o.phi[p][j] = conj(md->o.phi[m][j]);
        if (p >= 0)
            md->o.lam[p] = conj(md->o.lam[m]);
    }
    for (int r = 0; r < md->o.n_red; r++)
        for (int q = r + 1; q < md->o.n_red; q++)
            if (zabs(md->o.lam[md->o.red[r]] - md->o.lam[md->o.red[q]])
                <= 1e-8 * zabs(md->o.lam[md->o.red[r]]))
                return -1;
    return 0;
}

/* Reduced modes: Re[h e^{lam t} + h' e^{conj(lam) t}] = Re[(h + conj h')
 * e^{lam t}], so each conjugate pair is one term (its partner the mode
 * closest to conj(lam)); a real mode stands alone. */
static void pair_modes(dva_modes *md)
{
    md->o.n_red = 0;
    md->o.tau = 0.0;
    for (int m = 0; m < md->o.N; m++) {
        double sigma = -creal(md->o.lam[m]);
        md->o.tau = sigma > 0 && isfinite(md->o.tau) ? fmax(md->o.tau, 1.0 / sigma)
                                                 : INFINITY;
        if (cimag(md->o.lam[m]) < 0)
            continue;
        int best = -1;
        double dist = INFINITY;
        for (int p = 0; cimag(md->o.lam[m]) > 0 && p < md->o.N; p++) {
            double complex e = md->o.lam[p] - conj(md->o.lam[m]);
            double d2 = cabs2(e);
            if (cimag(md->o.lam[p]) < 0 && d2 < dist) {
                dist = d2;
                best = p;
            }
        }
        md->o.red[md->o.n_red] = m;
        md->o.partner[md->o.n_red++] = best;
    }
}

/* eta_m = v_m^T A y / a_m = phi_m^T (C q + lam_m M q + M v) / a_m, the
 * real products once. */
void dva_modes_coordinates(const dva_modes *md, const double *q,
                           const double *v, double complex *eta)
{
    int n = md->o.n;
    double cq[DVA_MAX_DOF], mq[DVA_MAX_DOF], mv[DVA_MAX_DOF];
    for (int r = 0; r < n; r++) {
        cq[r] = mq[r] = mv[r] = 0.0;
        for (int c = 0; c < n; c++) {
            double qc = q ? q[c] : 0.0, vc = v ? v[c] : 0.0;
            cq[r] += md->C[r * n + c] * qc;
            mq[r] += md->M[r * n + c] * qc;
            mv[r] += md->M[r * n + c] * vc;
        }
    }
    for (int m = 0; m < md->o.N; m++) {
        double complex s = 0;
        for (int r = 0; r < n; r++)
            s += md->o.phi[m][r] * (cq[r] + mv[r] + md->o.lam[m] * mq[r]);
        eta[m] = s * zinv(md->o.a[m]);
    }
}

/* The modes rebuild a probe state (1, 2, ..., n; -1, ..., -n) from its
 * modal coordinates: they are a basis and the a_m are right. */
static dva_status check_basis(const dva_modes *md, dva_ctx *ctx)
{
    int n = md->o.n;
    double q[DVA_MAX_DOF] = {0}, v[DVA_MAX_DOF] = {0}, err = 0, size = 0;
    double complex eta[DVA_MODES_MAX];
    for (int j = 0; j < n; j++) {
        q[j] = j + 1.0;
        v[j] = -(j + 1.0);
    }
    dva_modes_coordinates(md, q, v, eta);
    for (int j = 0; j < n; j++) {
        double complex rq = 0, rv = 0;
        for (int m = 0; m < md->o.N; m++) {
            rq += eta[m] * md->o.phi[m][j];
            rv += eta[m] * md->o.lam[m] * md->o.phi[m][j];
        }
        err = fmax(err, fmax(zabs(rq - q[j]), zabs(rv - v[j])));
        size = fmax(size, fabs(q[j]));
    }
    if (!(err <= BASIS_TOL * size))
        return dva_fail(ctx, DVA_ECOMPUTE, "%s: the modes are not a basis "
                        "(rebuild error %.3g; repeated eigenvalues?)", md->who,
                        err);
    return DVA_OK;
}

/* The modes decay, and each is a pair with its partner or a real mode
 * standing alone (GSL's real eigenvalues have an imaginary part of 0
 * exactly): the set a warm start refines. */
static int refinable(const dva_modes *md)
{
    int ok = 1, modes = 0;
    for (int r = 0; r < md->o.n_red; r++) {
        int m = md->o.red[r];
        ok = ok && (md->o.partner[r] >= 0 || cimag(md->o.lam[m]) == 0);
        modes += md->o.partner[r] >= 0 ? 2 : 1;
    }
    for (int m = 0; m < md->o.N; m++)
        ok = ok && creal(md->o.lam[m]) < 0;
    return ok && modes == md->o.N;
}

/* The modes in md refined by the warm start's Newton (warm_modes) and
 * checked as a warm start's are: converged, distinct, decaying, paired, a
 * basis. 1 when they pass; otherwise md's modes are spoilt. */
static int refine_checked(dva_modes *md, const qsys *s)
{
    md->warm = 1;
    int ok = warm_modes(md, s) == 0 && paired_norms(md, s) == 0;
    for (int m = 0; ok && m < md->o.N; m++)
        ok = creal(md->o.lam[m]) < 0;
    if (ok) {
        pair_modes(md);
        ok = refinable(md) && check_basis(md, NULL) == DVA_OK;
    }
    return ok;
}

/* GSL's modes of s refined (refine_checked), kept only when they pass: a
 * cold and a warm start then land on the same modes (GSL's vectors alone
 * left start-up peaks up to 4e-11 apart, so an optimiser's result hung on
 * which start a thread had run before). 1 when the refined modes are
 * kept. */
static int polish_modes(dva_modes *md, const qsys *s)
{
    static const size_t lam_b = sizeof md->o.lam, phi_b = sizeof md->o.phi,
                        a_b = sizeof md->o.a;
    double complex lam[DVA_MODES_MAX], a[DVA_MODES_MAX];
    double complex phi[DVA_MODES_MAX][DVA_MAX_DOF];
    if (!refinable(md)) /* an undamped mode stays GSL's, its decay exactly 0 */
        return 0;
    memcpy(lam, md->o.lam, lam_b);
    memcpy(phi, md->o.phi, phi_b);
    memcpy(a, md->o.a, a_b);
    int ok = refine_checked(md, s);
    if (!ok) {
        memcpy(md->o.lam, lam, lam_b);
        memcpy(md->o.phi, phi, phi_b);
        memcpy(md->o.a, a, a_b);
        pair_modes(md);
    }
    return ok;
}

/* x^T A x for a real x. */
static double quad_form(const double *x, const double *A, int n)
{
    double s = 0.0;
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++)
            s += x[r] * A[r * n + c] * x[c];
    return s;
}

/* A cold start without the state matrix: the undamped modes (K phi = w^2
 * M phi, GSL's symmetric-definite solver on n, not the QR on 2n), each
 * with its own Rayleigh damping, lam = -c/2 + j sqrt(w^2 - c^2/4), c =
 * phi^T C phi / phi^T M phi (exact when C is proportional to M and K;
 * two real modes where c^2/4 > w^2), then refine_checked. 0 when an
 * undamped mode does not oscillate (w^2 <= 0) or the refined set fails a
 * check: GSL's state matrix then. */
static int undamped_start(dva_modes *md, const qsys *s)
{
    int n = s->n;
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++) {
            gsl_matrix_set(md->uK, r, c, s->K[r * n + c]);
            gsl_matrix_set(md->uM, r, c, s->M[r * n + c]);
        }
    if (gsl_eigen_gensymmv(md->uK, md->uM, md->uval, md->uvec, md->uws)
        != GSL_SUCCESS)
        return 0;
    for (int j = 0; j < n; j++) {
        double x[DVA_MAX_DOF];
        for (int r = 0; r < n; r++)
            x[r] = gsl_matrix_get(md->uvec, r, j);
        double m = quad_form(x, s->M, n), half = 0.5 * quad_form(x, s->C, n) / m,
               w2 = gsl_vector_get(md->uval, j), d2 = w2 - half * half;
        if (!(w2 > 0) || !(m > 0) || !isfinite(d2))
            return 0;
        if (d2 > 0) {
            md->o.lam[2 * j] = -half + I * sqrt(d2);
            md->o.lam[2 * j + 1] = conj(md->o.lam[2 * j]);
        } else { /* overdamped: two real modes, each alone */
            md->o.lam[2 * j] = -half + sqrt(-d2);
            md->o.lam[2 * j + 1] = -half - sqrt(-d2);
        }
        for (int r = 0; r < n; r++)
            md->o.phi[2 * j][r] = md->o.phi[2 * j + 1][r] = x[r];
    }
    pair_modes(md);
    return refine_checked(md, s);
}

dva_status dva_modes_solve(dva_modes *md, const double *M, const double *K,
                           const double *C, dva_ctx *ctx)
{
    int n = md->o.n;
    qsys s = {n, M, K, C};
    memcpy(md->M, M, sizeof(double) * n * n);
    memcpy(md->C, C, sizeof(double) * n * n);
    /* a warm start from the last modes, checked like a cold one */
    int warm = warm_modes(md, &s) == 0 && paired_norms(md, &s) == 0;
    dva_status st = DVA_OK;
    if (warm) {
        pair_modes(md);
        warm = check_basis(md, NULL) == DVA_OK;
    }
    md->o.warm = warm;
    md->o.undamped = 0;
    if (!warm)
        md->o.undamped = undamped_start(md, &s);
    if (!warm && !md->o.undamped) {
        md->warm = 0;
        if ((st = state_modes(md, &s, ctx)))
            return st;
        pair_modes(md);
        /* GSL's vectors of a stiff system (an overdamped absorber's fast
         * mode 1e3 times its slow one or more) can miss the basis check
         * where the refined ones pass it: the check is on the modes used */
        int raw = check_basis(md, NULL) == DVA_OK;
        if (!polish_modes(md, &s) && !raw && (st = check_basis(md, ctx)))
            return st;
    }
    md->warm = refinable(md);
    return DVA_OK;
}

dva_status dva_modes_state_blocks(dva_modes *md, const double *M,
                                  const double *K, const double *C, double *A,
                                  double *B, dva_ctx *ctx)
{
    int n = md->o.n;
    dva_status st = factor_mass(md->L, M, n, md->who, ctx);
    if (!st)
        st = minus_minv(md->L, md->x, K, n, A, n, md->who, ctx);
    if (!st)
        st = minus_minv(md->L, md->x, C, n, B, n, md->who, ctx);
    return st;
}

int dva_modes_mass_solve(const dva_modes *md, double *b)
{
    gsl_vector_view x = gsl_vector_view_array(b, (size_t)md->o.n);
    return gsl_linalg_cholesky_svx(md->L, &x.vector) == GSL_SUCCESS ? 0 : -1;
}
