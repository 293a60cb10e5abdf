/* Complex modes of a damped linear system M q'' + C q' + K q = 0.
 *
 * The eigenvalues lambda_m and mode shapes phi_m (m < 2n) of the state
 * matrix [0 I; -M^-1 K  -M^-1 C] (GSL's gsl_eigen_nonsymmv, balanced), with
 * the modal norms a_m = v_m^T A v_m = phi_m^T (2 lambda_m M + C) phi_m
 * under A = [C M; M 0] (Foss 1958; Lancaster, Lambda-matrices and
 * Vibrating Systems, 1966, sec. 7.3). Each underdamped pair is also one
 * reduced mode (its member with Im lambda > 0), a real mode stands alone.
 *
 * A workspace remembers its last modes: when they all decayed (pairs, or
 * real modes of an overdamped absorber), the next solve refines each by
 * Ruhe's nonlinear inverse iteration on (lambda^2 M + lambda C + K) phi = 0
 * instead of a new eigen-solve (an optimiser's next design is near its
 * last), and falls back to GSL when a pair turns real or a real mode
 * complex, or the refined set is not distinct modes that rebuild a probe
 * state.
 * A cold solve first refines the undamped modes (K phi = w^2 M phi, GSL's
 * gsl_eigen_gensymmv on n instead of the QR on 2n), each started at its
 * Rayleigh damping, under the same checks, and takes the state matrix
 * only when they fail (an undamped mode, or guesses that converge on one
 * eigenvalue).
 * GSL's modes are polished by the same iteration, so that a cold and a
 * warm solve land on the same modes (to about 1e-14), and the basis check
 * is on the polished ones when they are kept (GSL's vectors of a stiff
 * system can miss it where the polished pass). Shared by the time
 * domain's closed form and the random response's spectral moments. */
#ifndef DVA_MODES_H
#define DVA_MODES_H

#include <complex.h>

#include "dva/context.h"
#include "dva/model.h"

#define DVA_MODES_MAX (2 * DVA_MAX_DOF)

/* The modes of the last solve: plain data, read by the callers. */
typedef struct {
    int n, N; /* DOFs, and modes 2 n */
    double complex lam[DVA_MODES_MAX], a[DVA_MODES_MAX];
    double complex phi[DVA_MODES_MAX][DVA_MAX_DOF];
    int n_red;                      /* reduced modes */
    int red[DVA_MODES_MAX];         /* reduced mode -> its mode */
    int partner[DVA_MODES_MAX];     /* -> the conjugate's mode, or -1 */
    double tau; /* slowest decay time 1/min(-Re lambda), s; +inf undamped */
    int warm;   /* 1: these came from the last solve's by the warm start */
    int undamped; /* 1: a cold solve from the undamped modes, refined */
} dva_modal;

/* Opaque: the GSL eigen workspace, the warm start and the last modes. */
typedef struct dva_modes dva_modes;

/* A workspace for systems of n DOFs (1 <= n <= DVA_MAX_DOF); who names
 * the caller in messages ("time domain"; kept by pointer). NULL with a
 * message on ctx when n is out of range or memory runs out. */
dva_modes *dva_modes_create(int n, const char *who, dva_ctx *ctx);

/* Free a workspace; accepts NULL. */
void dva_modes_destroy(dva_modes *md);

/* Forget the last modes: the next solve starts cold, as in a new
 * workspace. Cannot fail. */
void dva_modes_forget(dva_modes *md);

/* The modes of (M, K, C), n x n row-major symmetric, M positive definite.
 * No allocation. DVA_ECOMPUTE when M is not positive definite, the
 * eigen-solver fails, or the modes are not a basis, neither GSL's nor
 * their polished ones (a repeated eigenvalue with too few eigenvectors). */
dva_status dva_modes_solve(dva_modes *md, const double *M, const double *K,
                           const double *C, dva_ctx *ctx);

/* -M^-1 K into A and -M^-1 C into B (n x n, row-major) by Cholesky solves
 * of M, the state matrix's lower blocks. No allocation. DVA_ECOMPUTE when
 * M is not positive definite. */
dva_status dva_modes_state_blocks(dva_modes *md, const double *M,
                                  const double *K, const double *C, double *A,
                                  double *B, dva_ctx *ctx);

/* b <- M^-1 b (n entries) with the factor of M that the last
 * dva_modes_state_blocks made. -1 when the solve fails. */
int dva_modes_mass_solve(const dva_modes *md, double *b);

/* The last solve's modes. */
const dva_modal *dva_modes_result(const dva_modes *md);

/* Modal coordinates eta_m = phi_m^T (C q + lambda_m M q + M v) / a_m of the
 * state [q; v] (q, v may be NULL: zero) under the last solve's modes and
 * matrices. Cannot fail. */
void dva_modes_coordinates(const dva_modes *md, const double *q,
                           const double *v, double complex *eta);

#endif
