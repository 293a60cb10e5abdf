#include "dva/random.h"

#include <cerf.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_complex_math.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_linalg.h>

#include "cmul.h"
#include "dva/model.h"
#include "dva/modes.h"

#define EULER_GAMMA 0.57721566490153286
/* Gaussian FWHM = 2 sqrt(2 ln 2) sigma */
#define FWHM_PER_SIGMA 2.3548200450309493
/* A Gaussian band's mass below 0 Hz smaller than this is left out: below
 * the rounding of the closed form itself. */
#define TAIL_NEGLIGIBLE 1e-14
#define MAX_POLES (2 * DVA_MAX_DOF)
#define QUAD_LIMIT 2000

static const char *const shape_names[] = {"tone", "gaussian", "lorentzian",
                                          "measured"};

const char *dva_shape_name(dva_shape s)
{
    return s >= DVA_SHAPE_TONE && s <= DVA_SHAPE_TABLE ? shape_names[s] : "?";
}

int dva_shape_find(const char *name)
{
    for (int i = 0; i <= DVA_SHAPE_TABLE; i++)
        if (strcmp(name, shape_names[i]) == 0)
            return i;
    return -1;
}

double dva_random_upcrossing_hz(double m0, double m2)
{
    return m0 > 0 && m2 > 0 ? sqrt(m2 / m0) / (2 * M_PI) : 0.0;
}

double dva_random_expected_max(double m0, double m2, double duration_s)
{
    if (!(m0 > 0))
        return 0.0;
    double nt = fmax(dva_random_upcrossing_hz(m0, m2) * duration_s, M_E);
    double x = sqrt(2 * log(nt));
    return sqrt(m0) * (x + EULER_GAMMA / x);
}

/* ---- spectrum shapes ------------------------------------------------- */

/* Gaussian of FWHM bw around w0 cut at 0 and renormalised: sigma and the
 * peak density. */
static void gaussian_params(double w0, double bw, double *sigma, double *norm)
{
    *sigma = bw / FWHM_PER_SIGMA;
    *norm = 1.0 / (*sigma * sqrt(2 * M_PI) * gsl_cdf_ugaussian_P(w0 / *sigma));
}

/* Lorentzian of half width gamma = bw/2 cut at 0 and renormalised:
 * int_0^inf gamma / ((w - w0)^2 + gamma^2) dw = pi/2 + atan(w0/gamma). */
static double lorentzian_norm(double w0, double gamma)
{
    return 1.0 / (M_PI / 2 + atan(w0 / gamma));
}

static double table_density(const dva_psd_shape *t, double w)
{
    if (t->n < 2 || w < t->w[0] || w > t->w[t->n - 1])
        return 0.0;
    int lo = 0, hi = t->n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (t->w[mid] <= w)
            lo = mid;
        else
            hi = mid;
    }
    double u = (w - t->w[lo]) / (t->w[hi] - t->w[lo]);
    return t->g[lo] + u * (t->g[hi] - t->g[lo]);
}

double dva_random_density(const dva_excitation *e, int k, double w)
{
    double w0 = e->omega[k], bw = e->bandwidth[k], s, nrm;
    if (w < 0)
        return 0.0;
    switch (e->shape[k]) {
    case DVA_SHAPE_GAUSSIAN:
        gaussian_params(w0, bw, &s, &nrm);
        return nrm * exp(-0.5 * (w - w0) * (w - w0) / (s * s));
    case DVA_SHAPE_LORENTZIAN:
        s = bw / 2;
        return lorentzian_norm(w0, s) * s / ((w - w0) * (w - w0) + s * s);
    case DVA_SHAPE_TABLE:
        return table_density(&e->tables[e->table[k]], w);
    case DVA_SHAPE_TONE:
        break;
    }
    return 0.0;
}

/* J(z) = int g(w) / (w - z) dw for Im z > 0, over the whole line for the
 * Gaussian (the part below 0 is taken off by quadrature, tail_part):
 * int e^{-t^2} / (t - zeta) dt = i pi w(zeta) (Abramowitz & Stegun 7.1.4). */
static double complex j_gaussian(double w0, double bw, double complex z)
{
    double s, nrm;
    gaussian_params(w0, bw, &s, &nrm);
    return nrm * I * M_PI * w_of_z((z - w0) / (M_SQRT2 * s));
}

/* int_0^inf dw / ((w - p)(w - z)) = (log(-z) - log(-p)) / (p - z), each log
 * continuous along w in [0, inf) since neither p nor z is real. */
static double complex pair_integral(double complex p, double complex z)
{
    double complex d = p - z;
    if (cabs(d) < 1e-12 * cabs(p))
        return -1.0 / p; /* the limit z -> p */
    return (clog(-z) - clog(-p)) / d;
}

/* gamma / ((w-w0)^2 + gamma^2) = (1/2i) [1/(w - p1) - 1/(w - p2)],
 * p1,2 = w0 +- i gamma: exact over [0, inf). */
static double complex j_lorentzian(double w0, double bw, double complex z)
{
    double g = bw / 2;
    double complex p1 = w0 + I * g, p2 = w0 - I * g;
    return lorentzian_norm(w0, g) / (2 * I)
        * (pair_integral(p1, z) - pair_integral(p2, z));
}

/* Piecewise-linear g: on each piece int (a + b w)/(w - z) dw =
 * b dw + (a + b z)(log(w1 - z) - log(w0 - z)), exact. */
static double complex j_table(const dva_psd_shape *t, double complex z)
{
    double complex sum = 0.0, l0 = clog(t->w[0] - z);
    for (int i = 0; i + 1 < t->n; i++) {
        double dw = t->w[i + 1] - t->w[i];
        double b = (t->g[i + 1] - t->g[i]) / dw;
        double complex l1 = clog(t->w[i + 1] - z);
        sum += b * dw + (t->g[i] + b * (z - t->w[i])) * (l1 - l0);
        l0 = l1;
    }
    return sum;
}

static double complex j_of(const dva_excitation *e, int k, double complex z)
{
    switch (e->shape[k]) {
    case DVA_SHAPE_GAUSSIAN: return j_gaussian(e->omega[k], e->bandwidth[k], z);
    case DVA_SHAPE_LORENTZIAN: return j_lorentzian(e->omega[k], e->bandwidth[k], z);
    case DVA_SHAPE_TABLE: return j_table(&e->tables[e->table[k]], z);
    case DVA_SHAPE_TONE: break;
    }
    return 0.0;
}

/* The whole-line mass of the Gaussian group k's density: 1 + its part
 * below 0 Hz (which the closed form includes and the tail takes off). */
static double gaussian_tail_mass(const dva_excitation *e, int k)
{
    double s, nrm;
    gaussian_params(e->omega[k], e->bandwidth[k], &s, &nrm);
    return nrm * s * sqrt(2 * M_PI) * gsl_cdf_ugaussian_Q(e->omega[k] / s);
}

/* ---- the workspace --------------------------------------------------- */

struct dva_random {
    int n, n2;
    const dva_excitation *e;
    dva_modes *md; /* the complex modes and their warm start (modes.h) */
    gsl_integration_workspace *iw;
    double complex z[MAX_POLES], zp[MAX_POLES][4];
    double complex phi[MAX_POLES][DVA_MAX_DOF]; /* phi_r, scaled by
                                                   1/sqrt(i a_r) */
    double complex G[MAX_POLES][MAX_POLES];     /* 1/(z_r - conj z_s) */
    double complex J[DVA_MAX_FREQ][MAX_POLES];
    long qpoints;
};

void dva_random_destroy(dva_random *rw)
{
    if (!rw)
        return;
    dva_modes_destroy(rw->md);
    gsl_integration_workspace_free(rw->iw);
    free(rw);
}

dva_random *dva_random_create(int n, const dva_excitation *e, dva_ctx *ctx)
{
    if (n < 1 || n > DVA_MAX_DOF) {
        dva_fail(ctx, DVA_EINPUT, "random response: %d DOF (1 to %d allowed)",
                 n, DVA_MAX_DOF);
        return NULL;
    }
    dva_random *rw = calloc(1, sizeof *rw);
    if (rw) {
        rw->n = n;
        rw->n2 = 2 * n;
        rw->e = e;
        rw->md = dva_modes_create(n, "random response", ctx);
        rw->iw = gsl_integration_workspace_alloc(QUAD_LIMIT);
    }
    if (!rw || !rw->md || !rw->iw) {
        dva_random_destroy(rw);
        dva_fail(ctx, DVA_ENOMEM, "out of memory (random response)");
        return NULL;
    }
    return rw;
}

void dva_random_forget(dva_random *rw)
{
    dva_modes_forget(rw->md);
}

long dva_random_last_quadrature_points(const dva_random *rw)
{
    return rw->qpoints;
}

/* Complex modes: poles z_r = -i lambda_r (upper half plane when damped)
 * and phi_r scaled so that Y(w) = sum_r phi_r (phi_r^T F) / (w - z_r),
 * i.e. by 1/sqrt(i a_r), a_r = phi_r^T (2 lambda_r M + C) phi_r. */
static dva_status modes(dva_random *rw, const double *M, const double *K,
                        const double *C, dva_ctx *ctx)
{
    int n = rw->n, n2 = rw->n2;
    dva_status st = dva_modes_solve(rw->md, M, K, C, ctx);
    if (st)
        return st;
    const dva_modal *mo = dva_modes_result(rw->md);
    for (int r = 0; r < n2; r++) {
        double complex lam = mo->lam[r], a = mo->a[r];
        const double complex *v = mo->phi[r];
        if (!(creal(lam) < 0))
            return dva_fail(ctx, DVA_ECOMPUTE, "random response: a mode at "
                            "%.6g Hz is undamped, so its response to a band "
                            "is unbounded", fabs(cimag(lam)) / (2 * M_PI));
        double complex s = csqrt(I * a);
        if (s == 0)
            return dva_fail(ctx, DVA_ECOMPUTE, "random response: a defective "
                            "mode (repeated pole)");
        rw->z[r] = -I * lam;
        for (int i = 0; i < n; i++)
            rw->phi[r][i] = v[i] / s;
        rw->zp[r][0] = 1.0;
        rw->zp[r][1] = rw->z[r];
        rw->zp[r][2] = rw->z[r] * rw->z[r];
        rw->zp[r][3] = rw->zp[r][2] * rw->zp[r][2];
    }
    for (int r = 0; r < n2; r++) /* cmul.h: no Annex G care (finite poles) */
        for (int s = 0; s < n2; s++)
            rw->G[r][s] = zinv(rw->z[r] - conj(rw->z[s]));
    return DVA_OK;
}

/* ---- moments ---------------------------------------------------------- */

/* Each mode's participation phi_r^T F in the force F of a group. */
static void participations(const dva_random *rw, const double complex *F,
                           double complex *pf)
{
    for (int r = 0; r < rw->n2; r++) {
        pf[r] = 0.0;
        for (int j = 0; j < rw->n; j++)
            pf[r] += cmul(rw->phi[r][j], F[j]);
    }
}

/* Residues of output o in a group of participations pf: Y_o(w) = sum_r
 * c_r / (w - z_r), c_r = (W phi_r)_o pf_r. */
static void residues(const dva_random *rw, const double *W, int o,
                     const double complex *pf, double complex *c)
{
    int n = rw->n;
    for (int r = 0; r < rw->n2; r++) {
        double complex b = 0.0;
        if (W)
            for (int j = 0; j < n; j++)
                b += W[o * n + j] * rw->phi[r][j];
        else
            b = rw->phi[r][o];
        c[r] = cmul(b, pf[r]);
    }
}

static const int moment_order[4] = {0, 1, 2, 4};

/* |Y|^2 = sum_rs c_r conj(c_s) G_rs [1/(w - z_r) - 1/(w - conj z_s)], so
 * m_k/2... = Re sum_r c_r u_r z_r^k J_r with u_r = sum_s conj(c_s) G_rs,
 * plus the polynomial part of w^4/(w - z), which leaves |sum c_r z_r|^2
 * mu0 (sum c_r = 0: H ~ -M^-1/w^2). The factor 1/2 of the tone's variance
 * and the 2 of Re cancel. */
static void band_moments(const dva_random *rw, const double complex *c,
                         const double complex *J, double mu0, double *m)
{
    double complex u[MAX_POLES], s1 = 0.0;
    for (int r = 0; r < rw->n2; r++) {
        u[r] = 0.0;
        for (int s = 0; s < rw->n2; s++)
            u[r] += cmul(conj(c[s]), rw->G[r][s]);
        s1 += cmul(c[r], rw->z[r]);
    }
    for (int q = 0; q < 4; q++) {
        double complex sum = 0.0;
        for (int r = 0; r < rw->n2; r++)
            sum += cmul(cmul(cmul(c[r], u[r]), rw->zp[r][q]), J[r]);
        m[q] += creal(sum);
    }
    m[3] += 0.5 * mu0 * cabs2(s1);
}

static double complex modal_y(const dva_random *rw, const double complex *c,
                              double w)
{
    double complex y = 0.0; /* cmul.h: the poles are finite, off the axis */
    for (int r = 0; r < rw->n2; r++)
        y += cmul(c[r], zinv(w - rw->z[r]));
    return y;
}

/* The part of a whole-line Gaussian below 0 Hz, mirrored: int_0^inf u^k
 * |Y(u)|^2 g(-u) du / 2 (|Y(-u)| = |Y(u)| for a real system). */
typedef struct {
    const dva_random *rw;
    const double complex *c;
    int order;
    double w0, sigma, norm;
} tail_job;

static double tail_integrand(double u, void *arg)
{
    const tail_job *t = arg;
    double complex y = modal_y(t->rw, t->c, u);
    double g = t->norm * exp(-0.5 * (u + t->w0) * (u + t->w0) / (t->sigma * t->sigma));
    return 0.5 * pow(-u, t->order) * cabs2(y) * g;
}

static dva_status tail_part(dva_random *rw, int k, const double complex *c,
                            double *m, dva_ctx *ctx)
{
    tail_job t = {rw, c, 0, rw->e->omega[k], 0, 0};
    gaussian_params(t.w0, rw->e->bandwidth[k], &t.sigma, &t.norm);
    /* beyond umax the weight is below e^-37 (1e-16) of the band's peak:
     * there even a resonance amplified 1e6 adds under 1e-10 of the total */
    double umax = 8.6 * t.sigma - t.w0;
    if (umax <= 0)
        return DVA_OK;
    gsl_function f = {tail_integrand, &t};
    for (int q = 0; q < 4; q++) {
        double v, err;
        t.order = moment_order[q];
        /* the tail is a small part (its mass, ~1e-5 at most for tremor
         * bands, times a quasi-static response): 1e-11 of the moment */
        int gs = gsl_integration_qag(&f, 0.0, umax, 1e-11 * fabs(m[q]), 1e-8,
                                     QUAD_LIMIT, GSL_INTEG_GAUSS21, rw->iw, &v,
                                     &err);
        rw->qpoints += 21 * (long)rw->iw->size;
        if (gs)
            return dva_fail(ctx, DVA_ECOMPUTE, "random response: the band's "
                            "part below 0 Hz did not converge (%s)",
                            gsl_strerror(gs));
        m[q] -= v;
    }
    return DVA_OK;
}

/* A tone's line: (1/2) |Y(w0)|^2 w0^k. */
static void tone_moments(const dva_random *rw, const double complex *c,
                         double w0, double *m)
{
    double complex y = modal_y(rw, c, w0);
    double a2 = 0.5 * cabs2(y);
    m[0] += a2;
    m[1] += a2 * w0;
    m[2] += a2 * w0 * w0;
    m[3] += a2 * w0 * w0 * w0 * w0;
}

dva_status dva_random_moments(dva_random *rw, const double *M, const double *K,
                              const double *C, const double *W, int n_out,
                              double (*mom)[4], dva_ctx *ctx)
{
    const dva_excitation *e = rw->e;
    dva_status st = modes(rw, M, K, C, ctx);
    if (st)
        return st;
    rw->qpoints = 0;
    int tail[DVA_MAX_FREQ] = {0};
    double mu0[DVA_MAX_FREQ];
    double complex pf[DVA_MAX_FREQ][MAX_POLES];
    for (int k = 0; k < e->n_freq; k++) {
        participations(rw, e->force[k], pf[k]);
        mu0[k] = 1.0;
        if (e->shape[k] == DVA_SHAPE_TONE)
            continue;
        for (int r = 0; r < rw->n2; r++)
            rw->J[k][r] = j_of(e, k, rw->z[r]);
        if (e->shape[k] == DVA_SHAPE_GAUSSIAN) {
            double t = gaussian_tail_mass(e, k);
            mu0[k] += t;
            tail[k] = t > TAIL_NEGLIGIBLE;
        }
    }
    for (int o = 0; o < n_out; o++) {
        memset(mom[o], 0, sizeof mom[o]);
        for (int k = 0; k < e->n_freq; k++) {
            double complex c[MAX_POLES];
            residues(rw, W, o, pf[k], c);
            if (e->shape[k] == DVA_SHAPE_TONE) {
                tone_moments(rw, c, e->omega[k], mom[o]);
                continue;
            }
            double m[4] = {0};
            band_moments(rw, c, rw->J[k], mu0[k], m);
            if (tail[k] && (st = tail_part(rw, k, c, m, ctx)))
                return st;
            for (int q = 0; q < 4; q++)
                mom[o][q] += m[q];
        }
    }
    return DVA_OK;
}

/* ---- the reference: quadrature of dense solves ------------------------ */

typedef struct {
    int n, order, out;
    const double *M, *K, *C, *W;
    const double complex *F;
    const dva_excitation *e;
    int group;
    gsl_matrix_complex *A;
    gsl_vector_complex *b, *x;
    gsl_permutation *perm;
    int failed;
} quad_job;

/* y(w) = W (K - w^2 M + j w C)^-1 F by GSL's complex LU; -1 if singular. */
static int dense_y(quad_job *q, double w, double complex *y)
{
    int n = q->n, sgn;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++)
            gsl_matrix_complex_set(q->A, i, j, gsl_complex_rect(
                q->K[i * n + j] - w * w * q->M[i * n + j], w * q->C[i * n + j]));
        gsl_vector_complex_set(q->b, i, gsl_complex_rect(creal(q->F[i]),
                                                         cimag(q->F[i])));
    }
    if (gsl_linalg_complex_LU_decomp(q->A, q->perm, &sgn)
        || gsl_linalg_complex_LU_solve(q->A, q->perm, q->b, q->x))
        return -1;
    *y = 0.0;
    for (int j = 0; j < n; j++) {
        gsl_complex xj = gsl_vector_complex_get(q->x, j);
        *y += (q->W ? q->W[q->out * n + j] : (j == q->out))
            * (GSL_REAL(xj) + I * GSL_IMAG(xj));
    }
    return 0;
}

/* w^k |y(w)|^2 g(w) / 2. */
static double quad_integrand(double w, void *arg)
{
    quad_job *q = arg;
    double complex y;
    if (dense_y(q, w, &y)) {
        q->failed = 1;
        return 0.0;
    }
    return 0.5 * pow(w, q->order) * cabs2(y)
         * dva_random_density(q->e, q->group, w);
}

/* The integration range of group k and its break points (the natural
 * frequencies and the table's nodes inside it), sorted. */
static int quad_points(const dva_excitation *e, int k, const double *nat,
                       int n_nat, double *pts, double *tail_from)
{
    int m = 0;
    double lo = 0.0, hi = INFINITY, w0 = e->omega[k];
    *tail_from = INFINITY;
    if (e->shape[k] == DVA_SHAPE_GAUSSIAN) {
        double s = e->bandwidth[k] / FWHM_PER_SIGMA;
        lo = fmax(0.0, w0 - 13 * s); /* e^-84 beyond */
        hi = w0 + 13 * s;
    } else if (e->shape[k] == DVA_SHAPE_TABLE) {
        const dva_psd_shape *t = &e->tables[e->table[k]];
        lo = t->w[0];
        hi = t->w[t->n - 1];
    } else { /* Lorentzian: QAGP to well past the poles, then QAGIU */
        hi = 4 * fmax(w0, nat[n_nat - 1]) + 50 * e->bandwidth[k];
        *tail_from = hi;
    }
    pts[m++] = lo;
    for (int i = 0; i < n_nat; i++)
        if (nat[i] > lo && nat[i] < hi)
            pts[m++] = nat[i];
    if (w0 > lo && w0 < hi)
        pts[m++] = w0;
    if (e->shape[k] == DVA_SHAPE_TABLE) {
        const dva_psd_shape *t = &e->tables[e->table[k]];
        for (int i = 1; i + 1 < t->n; i++)
            pts[m++] = t->w[i];
    }
    pts[m++] = hi;
    for (int a = 1; a < m; a++) /* insertion sort */
        for (int b = a; b > 0 && pts[b] < pts[b - 1]; b--) {
            double t = pts[b];
            pts[b] = pts[b - 1];
            pts[b - 1] = t;
        }
    int u = 1;
    for (int a = 1; a < m; a++)
        if (pts[a] > pts[u - 1])
            pts[u++] = pts[a];
    return u;
}

static dva_status quad_one(quad_job *q, const double *pts, int npts,
                           double tail_from, double epsrel,
                           gsl_integration_workspace *iw, double *out,
                           dva_ctx *ctx)
{
    gsl_function f = {quad_integrand, q};
    double v, err, v2 = 0.0;
    int gs = gsl_integration_qagp(&f, (double *)pts, (size_t)npts, 0.0, epsrel,
                                  QUAD_LIMIT, iw, &v, &err);
    if (!gs && isfinite(tail_from))
        gs = gsl_integration_qagiu(&f, tail_from, 0.0, epsrel, QUAD_LIMIT, iw,
                                   &v2, &err);
    if (gs || q->failed)
        return dva_fail(ctx, DVA_ECOMPUTE, "random response by quadrature: %s",
                        gs ? gsl_strerror(gs) : "a singular solve");
    *out = v + v2;
    return DVA_OK;
}

dva_status dva_random_moments_quadrature(int n, const double *M, const double *K,
                                         const double *C, const dva_excitation *e,
                                         const double *W, int n_out,
                                         double epsrel, double (*mom)[4],
                                         dva_ctx *ctx)
{
    double nat_hz[DVA_MAX_DOF], nat[DVA_MAX_DOF];
    double *pts = malloc(sizeof(double) * (DVA_PSD_MAX_POINTS + DVA_MAX_DOF + 4));
    quad_job q = {n, 0, 0, M, K, C, W, NULL, e, 0, gsl_matrix_complex_alloc(n, n),
                  gsl_vector_complex_alloc(n), gsl_vector_complex_alloc(n),
                  gsl_permutation_alloc(n), 0};
    gsl_integration_workspace *iw = gsl_integration_workspace_alloc(
        QUAD_LIMIT + DVA_PSD_MAX_POINTS);
    dva_status st = !pts || !q.A || !q.b || !q.x || !q.perm || !iw
        ? dva_fail(ctx, DVA_ENOMEM, "out of memory (quadrature)")
        : dva_model_natural_frequencies(M, K, n, nat_hz, NULL, ctx);
    for (int i = 0; i < n; i++)
        nat[i] = 2 * M_PI * nat_hz[i];
    for (int o = 0; !st && o < n_out; o++) {
        memset(mom[o], 0, sizeof mom[o]);
        for (int k = 0; !st && k < e->n_freq; k++) {
            q.out = o;
            q.group = k;
            q.F = e->force[k];
            if (e->shape[k] == DVA_SHAPE_TONE) { /* the line at w0 */
                double complex y;
                double w0 = e->omega[k];
                if (dense_y(&q, w0, &y)) {
                    st = dva_fail(ctx, DVA_ECOMPUTE, "quadrature: the system "
                                  "is singular at %.6g Hz", w0 / (2 * M_PI));
                    break;
                }
                double a2 = 0.5 * cabs2(y);
                for (int m = 0; m < 4; m++)
                    mom[o][m] += a2 * pow(w0, moment_order[m]);
                continue;
            }
            double tail_from;
            int npts = quad_points(e, k, nat, n, pts, &tail_from);
            for (int m = 0; !st && m < 4; m++) {
                double v = 0.0;
                q.order = moment_order[m];
                st = quad_one(&q, pts, npts, tail_from, epsrel, iw, &v, ctx);
                mom[o][m] += v;
            }
        }
    }
    gsl_integration_workspace_free(iw);
    gsl_permutation_free(q.perm);
    gsl_vector_complex_free(q.x);
    gsl_vector_complex_free(q.b);
    gsl_matrix_complex_free(q.A);
    free(pts);
    return st;
}
