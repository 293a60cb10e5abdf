#include "dva/beam.h"
#include "elastica_table.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_roots.h>

#define MAX_DOF (2 * DVA_BEAM_MAX_NODES)

/* The elastica's ODE parameters (see elastica_rhs). */
typedef struct {
    double load;
    int strayed; /* theta left [-pi/4, 3pi/4]: not the physical branch */
} elastica_par;

/* A symmetric matrix of half-bandwidth 3 over every node's (w, theta),
 * the clamp's first, by diagonals: b[k][j] = G(j, j - k), k = 0..3 (zero
 * off the matrix). Hermite elements couple neighbouring nodes only, and the rigid
 * block is condensed onto one node, so K and M are of this form. */
typedef struct {
    double b[4][MAX_DOF + 3];
} band;

/* An LDL^T factorisation of a band over the free DOFs (j >= 2), stored
 * one row on so that row -1 exists: l[j + 1][k] = L(j, j - k) for k =
 * 1..3, d[j + 1] the pivots and dinv[j + 1] their inverses. The clamp's
 * rows (and row -1) are zero pivots with zero inverses, so that no
 * multiplier reaches into them; rows n .. n + 2 are zero (for solve). */
typedef struct {
    double l[MAX_DOF + 4][4], d[MAX_DOF + 1], dinv[MAX_DOF + 1];
} ldlt;

/* The elastica table's first-order expansion about (x, y) in table tab,
 * of its ratios q0..q1. */
typedef struct {
    int valid, tab, q0, q1;
    double x, y, r[4], rx[4], ry[4];
} table_anchor;

struct dva_beam_workspace {
    int n_flex, n_over;
    band K, M;
    ldlt k0, shifted; /* of K, and of K - sigma M */
    /* the dense route's free-DOF matrices (overwritten by gensymmv), each
     * sized for this mesh: nfree^2 */
    double *A, *B, *V;
    double eval[2 * MAX_DOF]; /* eigenvalues, then the scaling D */
    /* one gensymmv workspace per free-DOF count: without and with overhang */
    gsl_eigen_gensymmv_workspace *eig[2];
    elastica_par par;
    gsl_odeiv2_system sys, var;
    gsl_odeiv2_driver *ode, *ode_var;
    gsl_root_fsolver *inner, *outer;
    table_anchor anchor[DVA_ELASTICA_ANCHORS]; /* dva_beam_elastica_anchor */
    int anchor_slot, anchor_set;
};

static int elastica_rhs(double s, const double y[], double dy[], void *arg);
static int variational_rhs(double s, const double y[], double dy[], void *arg);

void dva_beam_free(dva_beam_workspace *ws)
{
    if (!ws)
        return;
    gsl_eigen_gensymmv_free(ws->eig[0]);
    gsl_eigen_gensymmv_free(ws->eig[1]);
    free(ws->A);
    free(ws->B);
    free(ws->V);
    if (ws->ode)
        gsl_odeiv2_driver_free(ws->ode);
    if (ws->ode_var)
        gsl_odeiv2_driver_free(ws->ode_var);
    if (ws->inner)
        gsl_root_fsolver_free(ws->inner);
    if (ws->outer)
        gsl_root_fsolver_free(ws->outer);
    free(ws);
}

dva_beam_workspace *dva_beam_alloc(int elements, int overhang)
{
    if (elements < 1 || elements > DVA_BEAM_MAX_ELEMENTS || overhang < 1
        || overhang > DVA_BEAM_MAX_ELEMENTS)
        return NULL;
    dva_beam_workspace *ws = calloc(1, sizeof *ws);
    if (!ws)
        return NULL;
    ws->anchor_slot = -1;
    ws->n_flex = elements;
    ws->n_over = overhang;
    size_t n = 2 * (size_t)(elements + overhang), nn = n * n;
    ws->A = malloc(nn * sizeof(double));
    ws->B = malloc(nn * sizeof(double));
    ws->V = malloc(nn * sizeof(double));
    ws->eig[0] = gsl_eigen_gensymmv_alloc(2 * elements);
    ws->eig[1] = gsl_eigen_gensymmv_alloc(2 * (elements + overhang));
    ws->sys = (gsl_odeiv2_system){elastica_rhs, NULL, 4, &ws->par};
    /* tolerances well below the 1e-8 the shooting asks of it */
    ws->ode = gsl_odeiv2_driver_alloc_y_new(&ws->sys, gsl_odeiv2_step_rk8pd,
                                            1e-3, 1e-13, 1e-13);
    ws->var = (gsl_odeiv2_system){variational_rhs, NULL, 10, &ws->par};
    ws->ode_var = gsl_odeiv2_driver_alloc_y_new(&ws->var, gsl_odeiv2_step_rk8pd,
                                                1e-3, 1e-12, 1e-12);
    ws->inner = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    ws->outer = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!ws->A || !ws->B || !ws->V || !ws->eig[0] || !ws->eig[1] || !ws->ode
        || !ws->ode_var || !ws->inner || !ws->outer) {
        dva_beam_free(ws);
        return NULL;
    }
    return ws;
}

double dva_beam_block_inertia(double mass, double length, double height)
{
    return mass * (length * length + height * height) / 12.0;
}

/* ---- finite elements ---------------------------------------------------- */

/* Hermite cubic beam element of length h (Przemieniecki, Theory of Matrix
 * Structural Analysis, 1968): stiffness EI/h^3 [...] and consistent mass
 * rho A h / 420 [...], DOFs (w1, theta1, w2, theta2). */
static void element(double EI, double rhoA, double h, double ke[16],
                    double me[16])
{
    double k = EI / (h * h * h), m = rhoA * h / 420.0, h2 = h * h;
    const double K[16] = {12, 6 * h, -12, 6 * h,   6 * h, 4 * h2, -6 * h, 2 * h2,
                          -12, -6 * h, 12, -6 * h, 6 * h, 2 * h2, -6 * h, 4 * h2};
    const double Mm[16] = {156, 22 * h, 54, -13 * h,  22 * h, 4 * h2, 13 * h, -3 * h2,
                           54, 13 * h, 156, -22 * h, -13 * h, -3 * h2, -22 * h, 4 * h2};
    for (int i = 0; i < 16; i++) {
        ke[i] = k * K[i];
        me[i] = m * Mm[i];
    }
}

/* Add T^T e T (T NULL: e) to G over the DOFs of nodes a and a + 1, where
 * T maps them to the element's: local = T global. */
static void scatter(band *G, int a, const double e[16], const double *T)
{
    double et[16], g[16];
    if (T) {
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double s = 0;
                for (int k = 0; k < 4; k++)
                    s += e[4 * i + k] * T[4 * k + j];
                et[4 * i + j] = s;
            }
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double s = 0;
                for (int k = 0; k < 4; k++)
                    s += T[4 * k + i] * et[4 * k + j];
                g[4 * i + j] = s;
            }
        e = g;
    }
    for (int p = 0; p < 4; p++)
        for (int q = 0; q <= p; q++)
            G->b[p - q][2 * a + p] += e[4 * p + q];
}

/* The mesh's elements and the rigid block assembled into ws->K, ws->M (node
 * 0 the clamp, node n_flex the block's near face, then the overhang's; lr
 * the beam under the block). Returns the node count. */
static int assemble(dva_beam_workspace *ws, const dva_beam_spec *sp,
                    double x1, double lr, double over, double *xs)
{
    int nf = ws->n_flex, no = over > 0 ? ws->n_over : 0;
    int nodes = nf + 1 + no;
    double EI = sp->E * sp->width * pow(sp->thickness, 3) / 12.0;
    double rhoA = sp->density * sp->width * sp->thickness, ke[16], me[16];
    for (int k = 0; k < 4; k++) { /* and 3 beyond, for bmul */
        memset(ws->K.b[k], 0, sizeof(double) * (2 * nodes + 3));
        memset(ws->M.b[k], 0, sizeof(double) * (2 * nodes + 3));
    }
    element(EI, rhoA, x1 / nf, ke, me);
    for (int e = 0; e < nf; e++) {
        scatter(&ws->K, e, ke, NULL);
        scatter(&ws->M, e, me, NULL);
    }
    for (int i = 0; i <= nf; i++)
        xs[i] = x1 * i / nf;
    /* the rigid body (block and the beam under it) about its near face:
     * [m, S; S, J + m e^2 + ...] in (w, theta) of node nf */
    double d = sp->mass_position - x1, mb = sp->block_mass, e2 = sp->block_offset;
    double m = mb + rhoA * lr, S = mb * d + rhoA * lr * lr / 2;
    double J = sp->block_inertia + mb * (d * d + e2 * e2) + rhoA * lr * lr * lr / 3;
    ws->M.b[0][2 * nf] += m;
    ws->M.b[1][2 * nf + 1] += S;
    ws->M.b[0][2 * nf + 1] += J;
    if (no == 0)
        return nodes;
    /* overhang: its first node is the block's far face, w = w_r + lr theta_r */
    element(EI, rhoA, over / no, ke, me);
    const double T[16] = {1, lr, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    for (int e = 0; e < no; e++) {
        scatter(&ws->K, nf + e, ke, e == 0 ? T : NULL);
        scatter(&ws->M, nf + e, me, e == 0 ? T : NULL);
        xs[nf + e + 1] = x1 + lr + over * (e + 1) / no;
    }
    return nodes;
}

/* y = G u over n DOFs (G's diagonals zero off the matrix up to n + 3). */
static void bmul(const band *G, int n, const double *restrict u,
                 double *restrict y)
{
    const double *b0 = G->b[0], *b1 = G->b[1], *b2 = G->b[2], *b3 = G->b[3];
    double pad[MAX_DOF + 6], *v = pad + 3;
    v[-3] = v[-2] = v[-1] = v[n] = v[n + 1] = v[n + 2] = 0;
    memcpy(v, u, sizeof(double) * n);
    for (int j = 0; j < n; j++)
        y[j] = b0[j] * v[j] + b1[j] * v[j - 1] + b2[j] * v[j - 2]
             + b3[j] * v[j - 3] + b1[j + 1] * v[j + 1] + b2[j + 2] * v[j + 2]
             + b3[j + 3] * v[j + 3];
}

static double dot(const double *restrict a, const double *restrict b, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* Mode shapes from the eigenvectors phi[k] (every node's DOFs, the clamp's
 * zero; Mphi[k] = M phi[k]) into out, the block's far face inserted after
 * its near face; the rigid-body figures and mode 1's participations from
 * the mass matrix. */
static void shapes(dva_beam_workspace *ws, int nodes, double phi[2][MAX_DOF],
                   double Mphi[2][MAX_DOF], const double *xs, double lr,
                   dva_beam_modes *out)
{
    int n = 2 * nodes, nf = ws->n_flex;
    double ru[MAX_DOF], rr[MAX_DOF], Mru[MAX_DOF], Mrr[MAX_DOF];
    for (int i = 0; i < nodes; i++) {
        ru[2 * i] = 1, ru[2 * i + 1] = 0;
        rr[2 * i] = xs[i], rr[2 * i + 1] = 1;
    }
    bmul(&ws->M, n, ru, Mru);
    bmul(&ws->M, n, rr, Mrr);
    out->mass_total = dot(ru, Mru, n);
    out->first_moment = dot(rr, Mru, n);
    out->inertia_clamp = dot(rr, Mrr, n);
    for (int k = 0; k < 2; k++) {
        double mm = dot(phi[k], Mphi[k], n);
        double sign = phi[k][2 * nf] < 0 ? -1 : 1, sc = sign / sqrt(mm);
        int o = 0;
        for (int i = 0; i < nodes; i++) {
            out->x[o] = xs[i];
            out->w[k][o] = sc * phi[k][2 * i];
            out->slope[k][o++] = sc * phi[k][2 * i + 1];
            if (i == nf) { /* the far face moves with the block */
                out->x[o] = xs[i] + lr;
                out->w[k][o] = sc * (phi[k][2 * i] + lr * phi[k][2 * i + 1]);
                out->slope[k][o++] = sc * phi[k][2 * i + 1];
            }
        }
        if (k == 0) {
            out->part_translation = sc * dot(phi[0], Mru, n);
            out->part_rotation = sc * dot(phi[0], Mrr, n);
        }
    }
    out->n_nodes = nodes + 1;
}

/* The mesh of a spec: the block's near face x1, the beam under the block
 * lr, the overhang's length (0: none). DVA_EINPUT with a message when the
 * spec is not physical. */
static dva_status mesh(const dva_beam_workspace *ws, const dva_beam_spec *sp,
                       double *x1, double *lr, double *over, dva_ctx *ctx)
{
    double half = sp->block_length / 2, L = sp->length;
    *x1 = sp->mass_position - half;
    *over = L - (sp->mass_position + half);
    /* a block running past the free end overhangs it: the beam under it is
     * only the rest of the beam */
    *lr = fmin(sp->block_length, L - *x1);
    if (!(sp->E > 0 && sp->density >= 0 && L > 0 && sp->width > 0
          && sp->thickness > 0 && sp->block_mass >= 0 && sp->block_length >= 0
          && sp->block_inertia >= 0 && sp->block_offset >= 0))
        return dva_fail(ctx, DVA_EINPUT, "beam: expected positive E, length, "
                        "width and thickness and non-negative density and "
                        "block figures");
    if (!(*x1 > 1e-9 * L && *x1 <= L))
        return dva_fail(ctx, DVA_EINPUT, "beam: expected the block on the beam "
                        "and clear of the clamp (its near face in (0, %.6g] m), "
                        "found %.6g m", L, *x1);
    /* a stub under a quarter element moves with the block: as tiny
     * elements it would make K too ill-conditioned for Cholesky */
    if (*over < *x1 / ws->n_flex / 4) {
        *lr = L - *x1;
        *over = 0;
    }
    return DVA_OK;
}

/* The dense route: M x = mu K x with mu = 1/omega^2 by gensymmv, so that
 * the lowest modes become the largest eigenvalues, which the solver gets to
 * full relative precision (the other way round their error is eps
 * omega_max^2); Jacobi-scaled by D = diag(K)^-1/2 for a well-conditioned
 * Cholesky factor of K. lambda[k] = omega_k^2, phi[k] every node's DOFs. */
static int dense_modes(dva_beam_workspace *ws, int nodes, int over,
                       double lambda[2], double phi[2][MAX_DOF])
{
    int nfree = 2 * nodes - 2;
    double *D = ws->eval + MAX_DOF;
    for (int i = 0; i < nfree; i++)
        D[i] = 1 / sqrt(ws->K.b[0][i + 2]);
    memset(ws->A, 0, sizeof(double) * nfree * nfree);
    memset(ws->B, 0, sizeof(double) * nfree * nfree);
    for (int i = 0; i < nfree; i++)
        for (int k = 0; k <= 3 && i - k >= 0; k++) {
            int j = i - k;
            ws->A[i * nfree + j] = ws->A[j * nfree + i]
                = D[i] * ws->M.b[k][i + 2] * D[j];
            ws->B[i * nfree + j] = ws->B[j * nfree + i]
                = D[i] * ws->K.b[k][i + 2] * D[j];
        }
    gsl_matrix_view A = gsl_matrix_view_array(ws->A, nfree, nfree);
    gsl_matrix_view B = gsl_matrix_view_array(ws->B, nfree, nfree);
    gsl_matrix_view V = gsl_matrix_view_array(ws->V, nfree, nfree);
    gsl_vector_view ev = gsl_vector_view_array(ws->eval, nfree);
    int gs = gsl_eigen_gensymmv(&A.matrix, &B.matrix, &ev.vector, &V.matrix,
                                ws->eig[over]);
    if (!gs)
        gs = gsl_eigen_gensymmv_sort(&ev.vector, &V.matrix,
                                     GSL_EIGEN_SORT_VAL_DESC);
    if (gs)
        return gs;
    for (int k = 0; k < 2; k++) {
        lambda[k] = 1 / ws->eval[k];
        phi[k][0] = phi[k][1] = 0;
        for (int i = 0; i < nfree; i++)
            phi[k][2 + i] = ws->V[i * nfree + k] * D[i];
    }
    return GSL_SUCCESS;
}

/* Banded LDL^T of K - sigma M over the free DOFs 2 .. n - 1 (the clamp
 * eliminated; for sigma = 0 a Cholesky of K, accurate to rounding relative
 * to each eigenvalue as the dense route's). Returns the number of negative
 * pivots, by Sylvester's law of inertia the number of eigenvalues below
 * sigma (the Sturm count; Wittrick & Williams 1971), or -1 at a zero
 * pivot. */
static int factor(const dva_beam_workspace *ws, int n, double sigma, ldlt *f)
{
    const band *K = &ws->K, *M = &ws->M;
    double (*L)[4] = f->l + 1, *d = f->d + 1, *di = f->dinv + 1;
    int neg = 0;
    memset(f->l, 0, sizeof f->l[0] * 3);
    d[-1] = d[0] = d[1] = di[-1] = di[0] = di[1] = 0;
    for (int j = 2; j < n; j++) {
        double a0 = K->b[0][j] - sigma * M->b[0][j];
        double a1 = K->b[1][j] - sigma * M->b[1][j];
        double a2 = K->b[2][j] - sigma * M->b[2][j];
        double a3 = K->b[3][j] - sigma * M->b[3][j];
        /* L(j, c) = (A(j, c) - sum_m L(j, m) d(m) L(c, m)) / d(c) over the
         * columns m < c within the band, c = j - 3, j - 2, j - 1 */
        double l3 = a3 * di[j - 3];
        double v2 = a2 - l3 * d[j - 3] * L[j - 2][1], l2 = v2 * di[j - 2];
        double v1 = a1 - l2 * d[j - 2] * L[j - 1][1]
                  - l3 * d[j - 3] * L[j - 1][2];
        double l1 = v1 * di[j - 1];
        double dj = a0 - l3 * a3 - l2 * v2 - l1 * v1;
        if (!(dj != 0 && isfinite(dj)))
            return -1;
        L[j][1] = l1, L[j][2] = l2, L[j][3] = l3;
        d[j] = dj;
        di[j] = 1 / dj;
        neg += dj < 0;
    }
    memset(L[n], 0, sizeof L[0] * 3);
    return neg;
}

/* x = (K - sigma M)^-1 b from factor's L and D over n DOFs (the clamp's
 * zero in x, and x[n .. n + 2] for the loop: x holds n + 3). */
static void solve(const ldlt *restrict f, int n, const double *restrict b,
                  double *restrict x)
{
    const double (*L)[4] = f->l + 1, *di = f->dinv + 1;
    double zb[MAX_DOF + 1], *z = zb + 1; /* z[-1] for j = 2 */
    z[-1] = z[0] = z[1] = 0;
    for (int j = 2; j < n; j++)
        z[j] = b[j] - L[j][1] * z[j - 1] - L[j][2] * z[j - 2]
             - L[j][3] * z[j - 3];
    x[0] = x[1] = x[n] = x[n + 1] = x[n + 2] = 0;
    for (int j = n - 1; j >= 2; j--)
        x[j] = z[j] * di[j] - L[j + 1][1] * x[j + 1] - L[j + 2][2] * x[j + 2]
             - L[j + 3][3] * x[j + 3];
}

/* One step of inverse iteration with f = K - sigma M factored: x
 * (M-normalised, Mx = M x) becomes y = (K - sigma M)^-1 M x normalised.
 * Returns y's Rayleigh quotient sigma + x^T M y / y^T M y (K y = sigma M y
 * + M x: no difference of large numbers). */
static double inverse_step(dva_beam_workspace *ws, int n, const ldlt *f,
                           double sigma, double *x, double *Mx)
{
    double y[MAX_DOF + 3], My[MAX_DOF];
    solve(f, n, Mx, y);
    bmul(&ws->M, n, y, My);
    double yMy = dot(y, My, n), rho = sigma + dot(y, Mx, n) / yMy;
    double s = 1 / sqrt(yMy);
    for (int i = 0; i < n; i++) {
        x[i] = s * y[i];
        Mx[i] = s * My[i];
    }
    return rho;
}

/* x (and Mx) made M-orthogonal to the M-unit q (Mq = M q). */
static void deflate(int n, double *x, double *Mx, const double *q,
                    const double *Mq)
{
    double c = dot(x, Mq, n);
    for (int i = 0; i < n; i++) {
        x[i] -= c * q[i];
        Mx[i] -= c * Mq[i];
    }
}

/* Rayleigh-quotient iteration from x at sigma (cubic: Parlett, The
 * Symmetric Eigenvalue Problem, sec. 4.6) until the shift is within 1e-6
 * of the quotient: the step at that shift leaves the vector good to
 * rounding. The quotient of a shifted solve carries eps lambda_max /
 * lambda of noise (1e-8 for a stiff short beam), so the caller takes the
 * eigenvalue from a solve with K alone. 0, or -1 when it does not
 * converge. */
static int rqi(dva_beam_workspace *ws, int n, double sigma, double *x,
               double *Mx)
{
    for (int it = 0; it < 8; it++) {
        /* a shift on an eigenvalue to the last bit: step off it */
        if (factor(ws, n, sigma, &ws->shifted) < 0
            && factor(ws, n, sigma *= 1 + 1e-12, &ws->shifted) < 0)
            return -1;
        double rho = inverse_step(ws, n, &ws->shifted, sigma, x, Mx);
        if (!isfinite(rho))
            return -1;
        if (fabs(rho - sigma) <= 1e-6 * fabs(rho))
            return 0;
        sigma = rho;
    }
    return -1;
}

/* The banded route: the two lowest eigenpairs of K x = lambda M x.
 * Two steps of inverse iteration with K from the rigid translation (mode 1
 * then to about 1e-3, its quotient to 1e-6, lambda_2 / lambda_1 being 39
 * or more) and rotation kept M-orthogonal to mode 1, Rayleigh-quotient iteration
 * for the vectors, a last step with K for the eigenvalues; then a Sturm
 * count proves them the lowest two. GSL_SUCCESS, or a failure code (the
 * caller then takes the dense route). */
static int banded_modes(dva_beam_workspace *ws, int nodes, const double *xs,
                        double lambda[2], double phi[2][MAX_DOF],
                        double Mphi[2][MAX_DOF])
{
    int n = 2 * nodes;
    if (factor(ws, n, 0, &ws->k0) != 0)
        return GSL_ESING;
    for (int k = 0; k < 2; k++) {
        double *x = phi[k], *Mx = Mphi[k], s = 0;
        for (int i = 0; i < nodes; i++) {
            x[2 * i] = k ? xs[i] : 1; /* translation; rotation */
            x[2 * i + 1] = k;
        }
        x[0] = x[1] = 0;
        bmul(&ws->M, n, x, Mx);
        for (int it = 0; it < 2; it++) {
            if (k)
                deflate(n, x, Mx, phi[0], Mphi[0]);
            s = inverse_step(ws, n, &ws->k0, 0, x, Mx);
        }
        if (k)
            deflate(n, x, Mx, phi[0], Mphi[0]);
        if (rqi(ws, n, s, x, Mx))
            return GSL_EMAXITER;
        if (k)
            deflate(n, x, Mx, phi[0], Mphi[0]);
        lambda[k] = inverse_step(ws, n, &ws->k0, 0, x, Mx);
        if (!(lambda[k] > 0))
            return GSL_EFAILED;
    }
    if (!(lambda[0] < lambda[1] * (1 - 1e-8))
        || factor(ws, n, lambda[1] * (1 + 1e-8), &ws->shifted) != 2)
        return GSL_EFAILED;
    return GSL_SUCCESS;
}

static dva_status solve_with(dva_beam_workspace *ws, const dva_beam_spec *sp,
                             int banded, dva_beam_modes *out, dva_ctx *ctx)
{
    double x1, lr, over, xs[DVA_BEAM_MAX_NODES], lambda[2];
    double phi[2][MAX_DOF], Mphi[2][MAX_DOF];
    dva_status st = mesh(ws, sp, &x1, &lr, &over, ctx);
    if (st)
        return st;
    int nodes = assemble(ws, sp, x1, lr, over, xs);
    int gs = banded ? banded_modes(ws, nodes, xs, lambda, phi, Mphi)
                    : GSL_EFAILED;
    if (gs) { /* the sure way */
        gs = dense_modes(ws, nodes, over > 0, lambda, phi);
        for (int k = 0; k < 2 && !gs; k++)
            bmul(&ws->M, 2 * nodes, phi[k], Mphi[k]);
    }
    if (gs)
        return dva_fail(ctx, DVA_ECOMPUTE, "beam: eigensolver failed (%s)",
                        gsl_strerror(gs));
    for (int k = 0; k < 2; k++) {
        if (!(lambda[k] > 0 && isfinite(lambda[k])))
            return dva_fail(ctx, DVA_ECOMPUTE, "beam: eigenvalue %d is %g, "
                            "expected positive", k + 1, lambda[k]);
        out->freq_hz[k] = sqrt(lambda[k]) / (2 * M_PI);
    }
    shapes(ws, nodes, phi, Mphi, xs, lr, out);
    return DVA_OK;
}

dva_status dva_beam_solve(dva_beam_workspace *ws, const dva_beam_spec *sp,
                          dva_beam_modes *out, dva_ctx *ctx)
{
    return solve_with(ws, sp, 1, out, ctx);
}

dva_status dva_beam_solve_dense(dva_beam_workspace *ws, const dva_beam_spec *sp,
                                dva_beam_modes *out, dva_ctx *ctx)
{
    return solve_with(ws, sp, 0, out, ctx);
}

void dva_beam_pendulum(const dva_beam_modes *md, dva_pendulum *out)
{
    double Lr = md->part_rotation, w1 = 2 * M_PI * md->freq_hz[0];
    double JO = Lr * Lr, m = md->mass_total;
    double a = md->part_translation * Lr / m;
    out->mass = m;
    out->arm = a;
    out->inertia = fmax(JO - m * a * a, 0.0);
    out->stiffness = w1 * w1 * JO;
}

/* ---- elastica ----------------------------------------------------------- */

/* y = (theta, kappa, x, y) over s / L: theta' = kappa, kappa' = -P cos theta
 * (EI theta'' = -P cos theta for a dead load across the unloaded axis,
 * Frisch-Fay, Flexible Bars, 1962, ch. 2), x' = cos theta, y' = sin theta. */
static int elastica_rhs(double s, const double y[], double dy[], void *arg)
{
    (void)s;
    elastica_par *p = arg;
    p->strayed |= y[0] < -M_PI / 4 || y[0] > 3 * M_PI / 4;
    dy[0] = y[1];
    dy[1] = -p->load * cos(y[0]);
    dy[2] = cos(y[0]);
    dy[3] = sin(y[0]);
    return GSL_SUCCESS;
}

/* The elastica (theta, kappa, y, x in y[0..2], y[9]) with its sensitivities
 * to the root curvature (y[3..5]) and to the load (y[6..8]), for Newton
 * shooting: d(kappa') = P sin theta d(theta) - cos theta dP. */
static int variational_rhs(double s, const double y[], double dy[], void *arg)
{
    (void)s;
    elastica_par *p = arg;
    double c = cos(y[0]), sn = sin(y[0]);
    p->strayed |= y[0] < -M_PI / 4 || y[0] > 3 * M_PI / 4;
    dy[0] = y[1];
    dy[1] = -p->load * c;
    dy[2] = sn;
    for (int k = 3; k <= 6; k += 3) {
        dy[k] = y[k + 1];
        dy[k + 1] = p->load * sn * y[k] - (k == 6 ? c : 0);
        dy[k + 2] = c * y[k];
    }
    dy[9] = c;
    return GSL_SUCCESS;
}

typedef struct {
    dva_beam_workspace *ws;
    double load, ext;
    double root[4]; /* state at the clamp of the last integration */
    int status;
} shot;

/* Shooting from the free end back to the clamp for tip rotation th: there
 * kappa = P e cos th (the load's moment about the flexible end); the
 * residual is theta at the clamp. The end rotation brackets it: at 0
 * theta(0) < 0, at pi/2 the beam is an equilibrium along the load. The
 * physical branch has 0 <= theta <= pi/2 all along (kappa >= 0); above a
 * load of about 50 the backward integration of a too small th can swing
 * round -pi/2 and come back to a spurious root, so a path that strays far
 * below 0 counts as negative. */
static double shoot(double th, void *arg)
{
    shot *sh = arg;
    double s = 1, *y = sh->root;
    y[0] = th, y[1] = sh->load * sh->ext * cos(th), y[2] = 0, y[3] = 0;
    sh->ws->par.load = sh->load;
    sh->ws->par.strayed = 0;
    int gs = gsl_odeiv2_driver_reset_hstart(sh->ws->ode, -1e-3);
    if (!gs)
        gs = gsl_odeiv2_driver_apply(sh->ws->ode, &s, 0.0, y);
    if (gs && !sh->status)
        sh->status = gs;
    return sh->ws->par.strayed ? -M_PI : y[0];
}

/* Brent on f over [lo, hi] to |x - x'| <= tol (relative); the root in *x. */
static int brent(gsl_root_fsolver *s, gsl_function *f, double lo, double hi,
                 double tol, double *x)
{
    int gs = gsl_root_fsolver_set(s, f, lo, hi);
    for (int it = 0; !gs && it < 200; it++) {
        gs = gsl_root_fsolver_iterate(s);
        *x = gsl_root_fsolver_root(s);
        if (!gs && gsl_root_test_interval(gsl_root_fsolver_x_lower(s),
                                          gsl_root_fsolver_x_upper(s), 1e-15,
                                          tol) == GSL_SUCCESS)
            return GSL_SUCCESS;
    }
    return gs ? gs : GSL_EMAXITER;
}

static int elastica(dva_beam_workspace *ws, double load, double ext,
                    dva_elastica *out)
{
    shot sh = {ws, load, ext, {0}, 0};
    gsl_function F = {shoot, &sh};
    double th = 0;
    int gs = GSL_SUCCESS;
    if (load > 0)
        gs = brent(ws->inner, &F, 0.0, M_PI / 2, 1e-13, &th);
    shoot(th, &sh); /* leave the converged state in sh.root */
    if (!gs)
        gs = sh.status;
    out->load = load;
    out->tip_rotation = th;
    out->root_moment = sh.root[1];
    out->tip_x = -sh.root[2] + ext * cos(th);
    out->tip_y = -sh.root[3] + ext * sin(th);
    return gs;
}

dva_status dva_beam_elastica(dva_beam_workspace *ws, double load, double ext,
                             dva_elastica *out, dva_ctx *ctx)
{
    if (!(load >= 0 && ext >= 0 && isfinite(load) && isfinite(ext)))
        return dva_fail(ctx, DVA_EINPUT, "elastica: expected load >= 0 and "
                        "extension >= 0, found %g and %g", load, ext);
    int gs = elastica(ws, load, ext, out);
    if (gs)
        return dva_fail(ctx, DVA_ECOMPUTE, "elastica at load %g: shooting "
                        "failed (%s)", load, gsl_strerror(gs));
    return DVA_OK;
}

void dva_beam_elastica_linear(double load, double ext, dva_elastica *out)
{
    /* superposed tip load and end moment P e (Roark, Table 8.1 case 1a, 3a),
     * the extension following the end slope */
    out->load = load;
    out->tip_rotation = load * (0.5 + ext);
    out->tip_y = load * (1.0 / 3 + ext + ext * ext);
    out->tip_x = 1 + ext;
    out->root_moment = load * (1 + ext);
}

/* Newton on (kappa_0, P) for the two end conditions kappa(L) = P e cos
 * theta(L) and y_load = target, from the linear solution, over the
 * variational equations; GSL_SUCCESS with the solution in *out, or a
 * failure code (the caller then brackets instead). */
static int swing_newton(dva_beam_workspace *ws, double ext, double target,
                        double lin, dva_elastica *out)
{
    double k = lin * (1 + ext), P = lin;
    for (int it = 0; it < 40; it++) {
        double y[10] = {0, k, 0, 0, 1, 0, 0, 0, 0, 0}, s = 0;
        ws->par.load = P;
        ws->par.strayed = 0;
        int gs = gsl_odeiv2_driver_reset_hstart(ws->ode_var, 1e-3);
        if (!gs)
            gs = gsl_odeiv2_driver_apply(ws->ode_var, &s, 1.0, y);
        if (!gs && ws->par.strayed)
            gs = GSL_EDOM;
        if (gs)
            return gs;
        double c = cos(y[0]), sn = sin(y[0]);
        double r1 = y[1] - P * ext * c, r2 = y[2] + ext * sn - target;
        double a11 = y[4] + P * ext * sn * y[3], a12 = y[7] + P * ext * sn * y[6]
                   - ext * c;
        double a21 = y[5] + ext * c * y[3], a22 = y[8] + ext * c * y[6];
        double det = a11 * a22 - a12 * a21;
        if (!(fabs(det) > 0))
            return GSL_ESING;
        if (fabs(r1) <= 1e-12 * k && fabs(r2) <= 1e-12 * target) {
            *out = (dva_elastica){P, y[9] + ext * c, y[2] + ext * sn, y[0], k};
            return GSL_SUCCESS;
        }
        double dk = (r1 * a22 - r2 * a12) / det, dP = (a11 * r2 - a21 * r1) / det;
        /* damped: the load stays positive, the root moment within [0, P(L+e)] */
        double t = 1;
        while (t > 1e-3 && !(P - t * dP > 0 && k - t * dk > 0
                             && k - t * dk <= (P - t * dP) * (1 + ext)))
            t /= 2;
        k -= t * dk;
        P -= t * dP;
    }
    return GSL_EMAXITER;
}

typedef struct {
    dva_beam_workspace *ws;
    double ext, target;
    dva_elastica last;
    int status;
} swing_job;

static double swing_residual(double load, void *arg)
{
    swing_job *j = arg;
    int gs = elastica(j->ws, load, j->ext, &j->last);
    if (gs && !j->status)
        j->status = gs;
    return j->last.tip_y - j->target;
}

/* The same by bracketing (Brent over the load, each step a shooting): the
 * slow sure way. */
static int swing_bracket(dva_beam_workspace *ws, double ext, double target,
                         double lin, dva_elastica *out)
{
    double hi = lin, load = lin;
    swing_job job = {.ws = ws, .ext = ext, .target = target};
    gsl_function F = {swing_residual, &job};
    /* the elastica is stiffer than linear theory: grow the load to bracket */
    int n = 0;
    while (swing_residual(hi, &job) < 0 && !job.status && n++ < 60)
        hi *= 2;
    int gs = job.status ? job.status : n > 60 ? GSL_EMAXITER : 0;
    if (!gs)
        gs = brent(ws->outer, &F, lin * 0.999, hi, 1e-12, &load);
    if (!gs)
        gs = job.status ? job.status : elastica(ws, load, ext, out);
    return gs;
}

/* The swing's errors against out->linear, linear theory at load lin. */
static void swing_errors(double lin, dva_elastica_swing *out)
{
    out->load_ratio = out->exact.load / lin;
    out->moment_error_pct = 100 * (out->exact.root_moment
                                   / out->linear.root_moment - 1);
    out->rotation_error_pct = 100 * (out->exact.tip_rotation
                                     / out->linear.tip_rotation - 1);
    out->linearity_error_pct = fabs(out->moment_error_pct)
                                   > fabs(out->rotation_error_pct)
                             ? out->moment_error_pct : out->rotation_error_pct;
}

/* Linear theory at the swing's load and how far the elastica in out->exact
 * is from it. */
static void swing_compare(double lin, double ext, dva_elastica_swing *out)
{
    dva_beam_elastica_linear(lin, ext, &out->linear);
    swing_errors(lin, out);
}

static dva_status swing_check(double phi, double ext, dva_ctx *ctx)
{
    if (!(phi > 0 && phi < 1 && ext >= 0 && isfinite(ext)))
        return dva_fail(ctx, DVA_EINPUT, "elastica: expected a swing in (0, "
                        "57.3) deg (a dead load cannot bend the beam further "
                        "across than its length), found %.4g deg",
                        phi * 180 / M_PI);
    return DVA_OK;
}

dva_status dva_beam_elastica_swing_ode(dva_beam_workspace *ws, double phi,
                                       double ext, dva_elastica_swing *out,
                                       dva_ctx *ctx)
{
    if (swing_check(phi, ext, ctx))
        return DVA_EINPUT;
    double target = (1 + ext) * phi;
    double lin = target / (1.0 / 3 + ext + ext * ext);
    int gs = swing_newton(ws, ext, target, lin, &out->exact);
    if (gs)
        gs = swing_bracket(ws, ext, target, lin, &out->exact);
    if (gs)
        return dva_fail(ctx, DVA_ECOMPUTE, "elastica at a swing of %.4g deg: "
                        "the load search failed (%s)", phi * 180 / M_PI,
                        gsl_strerror(gs));
    swing_compare(lin, ext, out);
    return DVA_OK;
}

/* T_0..T_{n-1} at x, and (d not NULL) their derivatives: T_k' = 2 T_{k-1}
 * + 2 x T_{k-1}' - T_{k-2}' from T_k = 2 x T_{k-1} - T_{k-2}. */
static void cheb_basis(double x, int n, double *t, double *d)
{
    t[0] = 1, t[1] = x;
    for (int k = 2; k < n; k++)
        t[k] = 2 * x * t[k - 1] - t[k - 2];
    if (!d)
        return;
    d[0] = 0, d[1] = 1;
    for (int k = 2; k < n; k++)
        d[k] = 2 * t[k - 1] + 2 * x * d[k - 1] - d[k - 2];
}

/* On x86-64 the table's sums also in AVX2, taken where the processor has
 * it (chosen once, at load time): twice the lanes of the SSE2 baseline,
 * and, without FMA, the same roundings, so the same figures everywhere. */
#if defined(__x86_64__) && defined(__GNUC__)
#define TABLE_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define TABLE_CLONES
#endif

/* Table tab's ratios q0..q1 (of four) at (x, y), |x|, |y| <= 1, and (rx
 * not NULL) their partial derivatives: sum_jk c[j][k] T_j(x) T_k(y) summed
 * over j first, an axpy over k that the compiler vectorises (a dot product
 * would be one chain of dependent additions). */
TABLE_CLONES
static void table_ratios(int tab, double x, double y, int q0, int q1,
                         double *r, double *rx, double *ry)
{
    double tx[DVA_ELASTICA_NPHI], ty[DVA_ELASTICA_NEXT], dx[DVA_ELASTICA_NPHI],
        dy[DVA_ELASTICA_NEXT];
    cheb_basis(x, DVA_ELASTICA_NPHI, tx, rx ? dx : NULL);
    cheb_basis(y, DVA_ELASTICA_NEXT, ty, rx ? dy : NULL);
    for (int q = q0; q <= q1; q++) {
        const double(*c)[DVA_ELASTICA_NEXT] = elastica_table[tab][q];
        double u[DVA_ELASTICA_NEXT] = {0}, du[DVA_ELASTICA_NEXT] = {0};
        for (int j = 0; j < DVA_ELASTICA_NPHI; j++)
            for (int k = 0; k < DVA_ELASTICA_NEXT; k++)
                u[k] += tx[j] * c[j][k];
        for (int j = 0; rx && j < DVA_ELASTICA_NPHI; j++)
            for (int k = 0; k < DVA_ELASTICA_NEXT; k++)
                du[k] += dx[j] * c[j][k];
        /* sums in locals: r, rx and ry might alias, so sums kept in them
         * go through memory at every term */
        double sr = 0.0, sx = 0.0, sy = 0.0;
        for (int k = 0; k < DVA_ELASTICA_NEXT; k++)
            sr += u[k] * ty[k];
        for (int k = 0; rx && k < DVA_ELASTICA_NEXT; k++) {
            sx += du[k] * ty[k];
            sy += u[k] * dy[k];
        }
        r[q] = sr;
        if (rx) {
            rx[q] = sx;
            ry[q] = sy;
        }
    }
}

/* An anchor's reach in table coordinates: central differences step 1e-6
 * or so; a swing farther off is evaluated in full. */
#define ANCHOR_SPAN 1e-4

void dva_beam_elastica_anchor(dva_beam_workspace *ws, int slot, int set)
{
    if (slot < 0 || slot >= DVA_ELASTICA_ANCHORS) {
        ws->anchor_slot = -1;
        for (int k = 0; k < DVA_ELASTICA_ANCHORS; k++)
            ws->anchor[k].valid = 0;
        return;
    }
    ws->anchor_slot = slot;
    ws->anchor_set = set;
}

/* Table tab's ratios q0..q1 at (x, y): in full, or from the current
 * anchor's expansion when it is near in the same table and holds them (or
 * made here, with the derivatives, when asked). */
static void anchored_ratios(dva_beam_workspace *ws, int tab, double x,
                            double y, int q0, int q1, double *r)
{
    if (ws->anchor_slot < 0) {
        table_ratios(tab, x, y, q0, q1, r, NULL, NULL);
        return;
    }
    table_anchor *a = &ws->anchor[ws->anchor_slot];
    if (ws->anchor_set) {
        table_ratios(tab, x, y, q0, q1, a->r, a->rx, a->ry);
        a->x = x;
        a->y = y;
        a->tab = tab;
        a->q0 = q0;
        a->q1 = q1;
        a->valid = 1;
        ws->anchor_set = 0;
    }
    if (!a->valid || a->tab != tab || a->q0 > q0 || a->q1 < q1
        || fabs(x - a->x) > ANCHOR_SPAN || fabs(y - a->y) > ANCHOR_SPAN) {
        table_ratios(tab, x, y, q0, q1, r, NULL, NULL);
        return;
    }
    for (int q = q0; q <= q1; q++)
        r[q] = a->r[q] + a->rx[q] * (x - a->x) + a->ry[q] * (y - a->y);
}

/* The table's ratios to linear theory: the load, the tip's rotation and
 * root moment, the tip's x. */
enum { RATIO_LOAD, RATIO_ROTATION, RATIO_MOMENT, RATIO_TIP_X };

/* The swing's point (x, y) in its table, which it returns: table 1 in
 * 1 / ext from EXT_MAX on, its tip_x over 1 + ext (both tend to finite
 * limits as the beam vanishes under the block). */
static int table_point(double phi, double ext, double *x, double *y)
{
    int far = ext > DVA_ELASTICA_EXT_MAX;
    *x = 2 * phi * phi / (DVA_ELASTICA_PHI_MAX * DVA_ELASTICA_PHI_MAX) - 1;
    *y = far ? 2 * DVA_ELASTICA_EXT_MAX / ext - 1
             : 2 * ext / DVA_ELASTICA_EXT_MAX - 1;
    return far;
}

dva_status dva_beam_elastica_error_slopes(const dva_beam_workspace *ws,
                                          int slot, double phi, double ext,
                                          double *d_phi, double *d_ext)
{
    double x, y;
    int far = table_point(phi, ext, &x, &y);
    const table_anchor *a = slot >= 0 && slot < DVA_ELASTICA_ANCHORS
                          ? &ws->anchor[slot] : NULL;
    if (!a || !a->valid || a->tab != far || a->x != x || a->y != y
        || a->q0 > RATIO_ROTATION || a->q1 < RATIO_MOMENT
        || !(phi > 0 && phi <= DVA_ELASTICA_PHI_MAX))
        return DVA_EINPUT;
    /* each error is 100 (ratio - 1); swing_errors keeps the larger */
    int q = fabs(a->r[RATIO_MOMENT] - 1) > fabs(a->r[RATIO_ROTATION] - 1)
          ? RATIO_MOMENT : RATIO_ROTATION;
    double dx = 4 * phi / (DVA_ELASTICA_PHI_MAX * DVA_ELASTICA_PHI_MAX);
    double dy = far ? -2 * DVA_ELASTICA_EXT_MAX / (ext * ext)
                    : 2 / DVA_ELASTICA_EXT_MAX;
    *d_phi = 100 * a->rx[q] * dx;
    *d_ext = 100 * a->ry[q] * dy;
    return DVA_OK;
}

/* dva_beam_elastica_swing's table route with ratios q0..q1 (the others
 * NaN). */
static void table_swing(dva_beam_workspace *ws, double phi, double ext,
                        int q0, int q1, dva_elastica_swing *out)
{
    double x, y, r[4] = {NAN, NAN, NAN, NAN};
    int far = table_point(phi, ext, &x, &y);
    anchored_ratios(ws, far, x, y, q0, q1, r);
    if (far)
        r[RATIO_TIP_X] *= 1 + ext;
    double target = (1 + ext) * phi;
    double lin = target / (1.0 / 3 + ext + ext * ext);
    const dva_elastica *l = &out->linear;
    dva_beam_elastica_linear(lin, ext, &out->linear);
    out->exact = (dva_elastica){lin * r[RATIO_LOAD], r[RATIO_TIP_X], target,
                                l->tip_rotation * r[RATIO_ROTATION],
                                l->root_moment * r[RATIO_MOMENT]};
    swing_errors(lin, out);
}

/* The table's route with ratios q0..q1 up to DVA_ELASTICA_PHI_MAX, the
 * ODE's beyond. */
static dva_status swing_routed(dva_beam_workspace *ws, double phi, double ext,
                               int q0, int q1, dva_elastica_swing *out,
                               dva_ctx *ctx)
{
    if (swing_check(phi, ext, ctx))
        return DVA_EINPUT;
    if (phi > DVA_ELASTICA_PHI_MAX)
        return dva_beam_elastica_swing_ode(ws, phi, ext, out, ctx);
    table_swing(ws, phi, ext, q0, q1, out);
    return DVA_OK;
}

dva_status dva_beam_elastica_swing(dva_beam_workspace *ws, double phi,
                                   double ext, dva_elastica_swing *out,
                                   dva_ctx *ctx)
{
    return swing_routed(ws, phi, ext, RATIO_LOAD, RATIO_TIP_X, out, ctx);
}

dva_status dva_beam_elastica_swing_bend(dva_beam_workspace *ws, double phi,
                                        double ext, dva_elastica_swing *out,
                                        dva_ctx *ctx)
{
    return swing_routed(ws, phi, ext, RATIO_ROTATION, RATIO_MOMENT, out, ctx);
}
