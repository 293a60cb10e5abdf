/* Steady-state harmonic response of the arm with and without absorbers.
 *
 * Solves (K - w^2 M + j w C) X = F (Gebai 2016 eq. 26) at every excitation
 * frequency. Each absorber's coordinate couples to the arm only, so its 1x1
 * block is eliminated (Schur complement): an n_arm x n_arm complex LU with
 * partial pivoting plus scalar absorber terms, for any number of segments
 * and absorbers (GSL 2.7's complex LU allocates on every call; the tests
 * check ours against it on the full assembled system).
 * The evaluator is a workspace made once and reused: dva_eval_run touches
 * no allocator, so an optimiser may call it millions of times. */
#ifndef DVA_RESPONSE_H
#define DVA_RESPONSE_H

#include <complex.h>

#include "dva/context.h"
#include "dva/model.h"

#define DVA_MAX_FREQ 16

/* A solve whose smallest pivot is below this fraction of the largest term
 * of K, w^2 M and w C is
 * refused as singular (DVA_ECOMPUTE): its response would be rounding
 * noise, such as an undamped arm driven exactly at a natural frequency. */
#define DVA_PIVOT_RATIO_MIN 1e-12

/* The spectrum shape of an excitation group (random.h): a pure tone, or a
 * band of the tone's variance. */
typedef enum {
    DVA_SHAPE_TONE = 0,
    DVA_SHAPE_GAUSSIAN,
    DVA_SHAPE_LORENTZIAN,
    DVA_SHAPE_TABLE /* a measured PSD, piecewise linear */
} dva_shape;

#define DVA_MAX_PSD_TABLES 2
#define DVA_PSD_MAX_POINTS 1024

/* A measured spectrum shape in angular frequency: g(w) piecewise linear
 * through (w[i], g[i]), zero outside, int g dw = 1. */
typedef struct {
    int n;
    double w[DVA_PSD_MAX_POINTS]; /* rad/s, increasing */
    double g[DVA_PSD_MAX_POINTS]; /* s/rad */
} dva_psd_shape;

/* Harmonics grouped into processes: one complex joint-moment vector each.
 * A group is a tone at omega, or a band around it (shape, full width at
 * half maximum `bandwidth`, or a table); bands of one group are fully
 * correlated, different groups independent. Zeroed: all tones. */
typedef struct {
    int n_freq;
    double omega[DVA_MAX_FREQ];                            /* rad/s */
    double complex force[DVA_MAX_FREQ][DVA_MAX_SEGMENTS];  /* N m */
    dva_shape shape[DVA_MAX_FREQ];
    double bandwidth[DVA_MAX_FREQ]; /* FWHM, rad/s */
    int table[DVA_MAX_FREQ];        /* DVA_SHAPE_TABLE: index into tables */
    int random;      /* 1 when some group is a band: figures are spectral */
    double duration; /* s: the expected maxima of random figures are over
                        this (random.duration_s) */
    int n_tables;
    /* last (and exc last in dva_system): dva_system_copy stops after the
     * n_tables in use, 32 kB of a system's 41 kB when there are none */
    dva_psd_shape tables[DVA_MAX_PSD_TABLES];
} dva_excitation;

/* Everything the evaluator needs: the arm, the device, the absorbers (their
 * current parameters) and the excitation. Plain data owned by the caller. */
typedef struct {
    dva_arm arm;
    dva_device device;
    int n_abs;
    dva_pendulum pend[DVA_MAX_ABSORBERS];
    dva_excitation exc; /* last: see dva_system_copy */
} dva_system;

/* *dst = *src, except the excitation's PSD tables beyond src's n_tables,
 * which dst keeps as they were: a copy that leaves untouched the pages no
 * reader needs (each fresh page costs a fault; 10 us on a VM). */
void dva_system_copy(dva_system *dst, const dva_system *src);

/* Per-DOF summaries of a sum of harmonics with amplitudes A_k (rad):
 * peak = sum A_k (the supremum over time for incommensurate frequencies),
 * envelope minimum = max(0, 2 max A_k - sum A_k), rms = sqrt(sum A_k^2 / 2). */
/* Under random excitation (exc.random) peak is the expected maximum over
 * exc.duration (Davenport), rms the spectral standard deviation, envmin 0,
 * and mom/mom0 hold each DOF's spectral moments m0, m1, m2, m4 (random.h);
 * X and X0 stay the complex responses at the groups' centre frequencies. */
typedef struct {
    int n_arm, n_dof, n_freq;
    int random;
    double complex X[DVA_MAX_FREQ][DVA_MAX_DOF];   /* controlled, rad */
    double complex X0[DVA_MAX_FREQ][DVA_MAX_SEGMENTS]; /* arm alone, rad */
    double peak[DVA_MAX_DOF], envmin[DVA_MAX_DOF], rms[DVA_MAX_DOF];
    double peak0[DVA_MAX_SEGMENTS], envmin0[DVA_MAX_SEGMENTS],
        rms0[DVA_MAX_SEGMENTS];
    double reduction[DVA_MAX_SEGMENTS]; /* eq. (39) on peaks, percent */
    /* each absorber's static deflection under gravity (gravity.h), rad
     * from its host, the angle the response is about; 0 without gravity */
    double static_angle[DVA_MAX_ABSORBERS];
    double mom[DVA_MAX_DOF][4], mom0[DVA_MAX_SEGMENTS][4]; /* random only */
} dva_response;

typedef struct dva_eval dva_eval; /* opaque: matrices and solver scratch */

/* Make an evaluator for sys (copied) and solve the arm-alone response once.
 * Returns NULL with a message on ctx when the system is invalid or the
 * arm-alone system is singular. */
dva_eval *dva_eval_create(const dva_system *sys, dva_ctx *ctx);

/* Free an evaluator; accepts NULL. */
void dva_eval_destroy(dva_eval *ev);

/* Forget what a run leaves for the next (the random response's modes, a
 * warm start): the next run is a new evaluator's, bit for bit. Cannot
 * fail. */
void dva_eval_forget(dva_eval *ev);

/* The evaluator's copy of the system; change pend[] parameters in place
 * between runs (count, hosts and the arm are fixed at creation). */
dva_system *dva_eval_system(dva_eval *ev);

/* Solve the controlled system at every excitation frequency and fill out
 * (arm-alone figures included). No allocation. DVA_ECOMPUTE when the system
 * is singular at an excitation frequency. */
dva_status dva_eval_run(dva_eval *ev, dva_response *out, dva_ctx *ctx);

/* Receptance at omega: X = (K - w^2 M + j w C)^-1 F for the arm alone
 * (x0, n_arm entries) and the controlled system (x, n_dof entries); either
 * output may be NULL. F has n_arm entries (joint moments). No allocation. */
dva_status dva_eval_solve(dva_eval *ev, double omega, const double complex *F,
                          double complex *x0, double complex *x, dva_ctx *ctx);

/* Controlled response at omega to F (n_arm entries) with the matrices of
 * the last dva_eval_run (no reassembly): for many frequencies per design.
 * No allocation. */
dva_status dva_eval_solve_last(dva_eval *ev, double omega,
                               const double complex *F, double complex *x,
                               dva_ctx *ctx);

/* Derivative of the last dva_eval_run's response r with respect to one
 * parameter of absorber i: dp holds d(mass, arm, inertia, stiffness,
 * damping, position) along it (segment ignored). Fills dX[k][0..n_dof-1]
 * for every excitation frequency: dX = -A^-1 (dA) X, reusing the run's
 * factorisation (tone responses; r->X, not the random moments). No
 * allocation; cannot fail after a successful run, except under gravity
 * (DVA_EINPUT: the sag's dependence on the parameters is not held; central
 * differences of dva_eval_run instead). */
dva_status dva_eval_derivative(dva_eval *ev, int i, const dva_pendulum *dp,
                               const dva_response *r,
                               double complex (*dX)[DVA_MAX_DOF]);

/* Rows rows[0..n_rows-1] of A^-1 at every excitation frequency of the last
 * dva_eval_run, into Y[(k * n_rows + r) * n_dof + c]: A is complex
 * symmetric (M, K and C are, without gravity), so row j of A^-1 solves
 * A y = e_j, from the run's factors. With them, dva_eval_derivative_rows
 * gives those rows of dX for any number of parameters at one solve per
 * row, not per parameter (the adjoint method). No allocation; DVA_EINPUT
 * under gravity, as dva_eval_derivative. */
dva_status dva_eval_adjoint(dva_eval *ev, const int *rows, int n_rows,
                            double complex *Y);

/* dva_eval_derivative's dX at the n_rows rows of Y (dva_eval_adjoint):
 * dX_j = -(row j of A^-1) (dA X), into dXr[r][k] for row r, frequency k.
 * No allocation; cannot fail after a successful run, except under gravity
 * (DVA_EINPUT). */
dva_status dva_eval_derivative_rows(dva_eval *ev, int i,
                                    const dva_pendulum *dp,
                                    const dva_response *r,
                                    const double complex *Y, int n_rows,
                                    double complex (*dXr)[DVA_MAX_FREQ]);

/* b = A^-1 b in place for a dense complex A (n x n, n <= DVA_MAX_DOF,
 * row-major; destroyed: its LU factors) by partial pivoting, the
 * evaluator's own solver; the smallest pivot magnitude in *min_pivot (may
 * be NULL). -1 on an exactly zero pivot. No allocation. */
int dva_complex_solve(double complex *A, double complex *b, int n,
                      double *min_pivot);

/* b = A^-1 b in place for a dense complex A (n x n, n <= DVA_MAX_DOF,
 * row-major, kept) whose last m rows and columns couple none of those m
 * DOFs to each other (A[i][k] = 0 for i != k, both >= n - m: the
 * absorbers, each on the arm alone), through the Schur complement of that
 * diagonal block (1 <= m < n): the leading (n - m) x (n - m) system, then
 * the m DOFs one by one. -1 and b untouched when a leaf's pivot A[i][i] is
 * under 1e-3 of its largest coupling (the elimination would grow: solve
 * densely instead), when m is out of range, or when the complement has
 * an exactly zero pivot. No allocation. */
int dva_complex_solve_leaves(const double complex *A, double complex *b,
                             int n, int m);

/* The three summaries above for amplitudes amp[0..n-1]. Cannot fail. */
void dva_response_summary(const double *amp, int n, double *peak,
                          double *envmin, double *rms);

#endif
