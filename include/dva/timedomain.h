/* The time domain: tremor switched on from rest, and the absorbers'
 * start-up overshoot.
 *
 * M q'' + C q' + K q = f(t), q(0) = q'(0) = 0, with f the harmonic joint
 * moments of a dva_excitation, each Re(F e^{j w t}) = A cos(w t + phase)
 * (Gebai 2016 eq. 27) switched on at t = 0 or raised over ramp_s.
 *
 * Exact method: complex modal superposition. The eigenvectors v = [phi;
 * lambda phi] of the state matrix [0 I; -M^-1 K  -M^-1 C] (GSL's
 * gsl_eigen_nonsymmv) are orthogonal under A = [C M; M 0] (v_m^T A v_n = 0,
 * m != n; Foss 1958, Veletsos & Ventura 1986), so every mode obeys its own
 * first-order equation and the solution is the steady-state particular part
 * (the same complex amplitudes as response.c) plus the homogeneous part that
 * the initial state fixes, in closed form at any t. A raised-cosine onset
 * r(t) e^{jwt} = e^{jwt}/2 - e^{j(w+pi/T)t}/4 - e^{j(w-pi/T)t}/4 on [0, T]
 * is again a sum of harmonics, so the ramp is exact too: two closed-form
 * pieces joined by the modal state at T.
 *
 * Independent check: GSL's adaptive embedded Runge-Kutta-Prince-Dormand
 * (8,9) driver, or fixed-step classical RK4, on the same equations.
 *
 * Random tremor (dva_timedomain_simulate only): a seeded realisation of
 * the bands (synth.h), whose lines are harmonics, so the response is still
 * exact: the sum of each line's steady state, plus the free response of
 * the modes from the initial state that makes the total start from rest,
 * plus the tones' closed form. The exact route only: the ODE's right-hand
 * side would sum thousands of cosines per evaluation. */
#ifndef DVA_TIMEDOMAIN_H
#define DVA_TIMEDOMAIN_H

#include "dva/context.h"
#include "dva/response.h"

/* A linear system and its input. Plain data owned by the caller. */
typedef struct {
    int n;                     /* DOFs */
    const double *M, *K, *C;   /* n x n row-major, symmetric, M pos. def. */
    const dva_excitation *exc; /* NULL: free response */
    int n_force;               /* exc->force[k][j] acts on DOF j < n_force */
    double ramp_s;             /* raised-cosine onset over ramp_s; 0: a step */
    const double *q0, *v0;     /* initial angles and rates; NULL: rest */
} dva_td_linear;

typedef enum { DVA_TD_EXACT, DVA_TD_ODE, DVA_TD_RK4 } dva_td_method;

/* "exact", "ode", "rk4"; the method of a name, or -1. */
const char *dva_td_method_name(dva_td_method m);
int dva_td_method_find(const char *name);

/* ---- the closed form ------------------------------------------------- */

/* Opaque: the GSL eigen workspace and the modal solution of one system. */
typedef struct dva_timedomain dva_timedomain;

/* A workspace for systems of n DOFs (1 <= n <= DVA_MAX_DOF). NULL with a
 * message on ctx when n is out of range or memory runs out. */
dva_timedomain *dva_timedomain_create(int n, dva_ctx *ctx);

/* Free a workspace; accepts NULL. */
void dva_timedomain_destroy(dva_timedomain *td);

/* Forget the last set's modes: the next dva_timedomain_set starts cold, as
 * in a new workspace. For a caller whose result must not depend on what the
 * workspace solved before (a warm start lands a few ulps from a cold one).
 * Cannot fail. */
void dva_timedomain_forget(dva_timedomain *td);

/* Build the closed-form solution of sys (sys->n must be the workspace's n).
 * The modes are modes.h's: GSL's nonsymmv on the balanced state matrix or,
 * when the last set's modes all decayed, those refined by Ruhe's
 * nonlinear inverse iteration on (lam^2 M + lam C + K) phi = 0 (an
 * optimiser's next design is near its last); a warm start that does not
 * give distinct modes that rebuild a probe state falls back to GSL.
 * No allocation. DVA_ECOMPUTE when M is not positive definite, the
 * eigen-solver fails, or the modes are not a basis (a repeated eigenvalue
 * with too few eigenvectors); DVA_EINPUT for a bad size or ramp. */
dva_status dva_timedomain_set(dva_timedomain *td, const dva_td_linear *sys,
                              dva_ctx *ctx);

/* Angles q (rad) and rates v (rad/s, may be NULL) at time t >= 0 from the
 * last dva_timedomain_set. Cannot fail. */
void dva_timedomain_state(const dva_timedomain *td, double t, double *q,
                          double *v);

/* The same at t_i = t0 + i dt, i < n_t, into q[i * ld + j] (and v, which
 * may be NULL), by exact recurrence of the exponentials (re-anchored every
 * few hundred steps). No allocation; cannot fail. */
void dva_timedomain_sample(const dva_timedomain *td, double t0, double dt,
                           int n_t, double *q, double *v, int ld);

/* Steady-state peak of DOF j (sum of its harmonic amplitudes, rad; 0 for a
 * free response) and the slowest decay time constant 1/min(-Re lambda) (s,
 * +inf when a mode is undamped). Cannot fail. */
double dva_timedomain_steady_peak(const dva_timedomain *td, int j);
double dva_timedomain_decay_time(const dva_timedomain *td);

/* The start-up swing of DOFs first .. first + count - 1: max over t >= 0 of
 * |q_j(t)| (rad) and its time (s), from the closed form of the last set.
 * q and q' are walked on a grid of step h (exact recurrences of the
 * exponentials) with the cubic Hermite error h^4 / 384 max|q^(4)| at most
 * 0.1 % of the steady peak, so each interval's interpolated maximum is
 * within that of the true one; every interval maximum within twice that of
 * the best is refined by Newton's method on q'(t) = 0 on the closed form.
 * The horizon: the walk stops once the homogeneous part's bound
 * sum |h_m| e^{Re(lambda_m) t} can no longer lift the steady peak above the
 * best maximum found, or has fallen below 1e-3 of the steady peak (by
 * t = tau ln(sum |h_m| / 1e-3 peak) at the latest, tau the slowest decay
 * time). No allocation. DVA_EINPUT for a bad DOF range, DVA_ECOMPUTE when a
 * mode is undamped (the start-up never ends). */
dva_status dva_timedomain_transient_peak(const dva_timedomain *td, int first,
                                         int count, double *peak,
                                         double *time, dva_ctx *ctx);

/* The absorbers of sys (current parameters) switched on from rest: their
 * start-up peaks peak[i] (rad) and times time[i] (s), i < sys->n_abs. td
 * must have been made for n_segments + n_abs DOFs. No allocation: the
 * design quantity an optimiser may call for every design. */
dva_status dva_timedomain_absorber_peaks(dva_timedomain *td,
                                         const dva_system *sys, double *peak,
                                         double *time, dva_ctx *ctx);

/* The slope of |q_j| at a time t in every entry of the system's M, C and
 * K (n x n, row-major): a change dM, dC, dK moves it by
 * dva_td_sensitivity_dot. */
typedef struct {
    double M[DVA_MAX_DOF * DVA_MAX_DOF], C[DVA_MAX_DOF * DVA_MAX_DOF],
        K[DVA_MAX_DOF * DVA_MAX_DOF];
} dva_td_sensitivity;

/* The sensitivities out[d] of |q_j| (j = first + d) at times t[d] of the
 * start-up from rest that td holds (no ramp): a change of M, C, K moves q
 * by s, which solves M s'' + C s' + K s = -(dM q'' + dC q' + dK q) from
 * rest; each modal coordinate is a Duhamel integral in closed form over
 * td's modes, and s_j(t) is linear in the entries of dM, dC, dK. At a
 * maximum of |q_j| (q_j' = 0) it is the start-up peak's slope (Danskin's
 * theorem; where two maxima tie, the one at t[d]). The excitation does not
 * move. want (n x n, NULL: every entry) names the entries a caller's dM
 * (DVA_TD_WANT_M) or dC and dK (DVA_TD_WANT_CK) can have; the others are
 * left 0 (a design variable moves one absorber's few). No allocation. */
enum { DVA_TD_WANT_M = 1, DVA_TD_WANT_CK = 2 };
dva_status dva_timedomain_peak_sensitivity(const dva_timedomain *td,
                                           int first, int count,
                                           const double *t,
                                           const unsigned char *want,
                                           dva_td_sensitivity *out,
                                           dva_ctx *ctx);

/* sum over the entries of s.M dM + s.C dC + s.K dK (n x n). */
double dva_td_sensitivity_dot(const dva_td_sensitivity *s, int n,
                              const double *dM, const double *dC,
                              const double *dK);

/* ---- integration ------------------------------------------------------ */

/* Integrate sys on the grid t_i = i dt, i < n_t (q[i * ld + j], v may be
 * NULL) with GSL's rk8pd driver (DVA_TD_ODE: local error per step below
 * tol in absolute (rad, rad/s) and relative terms) or fixed-step RK4
 * (DVA_TD_RK4: step tol seconds, shortened to divide dt). Allocates GSL's
 * driver. DVA_ECOMPUTE when the driver fails; DVA_EINPUT for bad options. */
dva_status dva_timedomain_integrate(const dva_td_linear *sys,
                                    dva_td_method method, double tol,
                                    double dt, int n_t, double *q, double *v,
                                    int ld, dva_ctx *ctx);

/* ---- a simulation of the arm alone and with the absorbers ------------- */

typedef struct {
    dva_td_method method;
    double duration_s; /* > 0 */
    double rate_hz;    /* output samples per second, > 0 */
    double ramp_s;     /* >= 0 */
    double tol;        /* ode: per-step error; rk4: step (s), 1e-7 s to
                          1/rate_hz; exact: unused */
    unsigned long seed; /* random tremor: the realisation's seed */
} dva_td_options;

/* Defaults: exact, 20 s at 1 kHz, no ramp, tol 1e-10 (the ode's; an rk4
 * run sets its step), seed 1. */
dva_td_options dva_td_options_default(void);

typedef struct {
    int n_t, n_arm, n_dof; /* samples; joints; joints + absorbers */
    double dt;             /* s: sample i is at t = i dt */
    double *q0;            /* n_t x n_arm: the arm alone, rad */
    double *q;             /* n_t x n_dof: with device and absorbers, rad */
} dva_td_run;

/* Simulate sys from rest both without the device and absorbers and with
 * them, into *out (allocated; free with dva_td_run_free). Under random
 * tremor (sys->exc.random) both see one realisation of the bands, seed
 * o->seed, DVA_SYNTH_LINES_PER_BAND lines a band; the exact method and no
 * ramp only. DVA_EINPUT for bad options, DVA_ECOMPUTE when a method
 * fails, DVA_ENOMEM. */
dva_status dva_timedomain_simulate(const dva_system *sys,
                                   const dva_td_options *o, dva_td_run *out,
                                   dva_ctx *ctx);

/* Free a run's arrays (the struct itself is the caller's); accepts NULL. */
void dva_td_run_free(dva_td_run *r);

/* ---- summaries ------------------------------------------------------- */

/* One DOF's figures. A local peak is a local maximum of |q| (a swing's
 * turning point, on either side), refined by a parabola through the three
 * samples around it. */
typedef struct {
    double peak;             /* max |q| in the window, rad */
    double lpk_min, lpk_max; /* smallest and largest local peak in the
                                window (the paper's Theta_min, Theta_max);
                                NaN when the window has none */
    double rms;              /* over the window, rad */
    double transient_peak;   /* max |q| over the whole run, rad */
    double transient_time;   /* its time, s */
    double steady_peak;      /* sum of harmonic amplitudes, rad */
    double transient_ratio;  /* transient_peak / steady_peak */
} dva_td_dof_summary;

typedef struct {
    int n_arm, n_dof;
    double t0, t1;                      /* the window, s */
    dva_td_dof_summary arm[DVA_MAX_SEGMENTS]; /* uncontrolled joints */
    dva_td_dof_summary ctl[DVA_MAX_DOF];      /* joints, then absorbers */
    double reduction[DVA_MAX_SEGMENTS]; /* eq. (39) on window peaks, % */
} dva_td_summary;

/* Summarise run over the window [t0, t1] (clipped to the run; t1 < 0 means
 * the end) against the steady state ss (dva_eval_run of the same system).
 * DVA_EINPUT when the window holds fewer than 3 samples. */
dva_status dva_timedomain_summarise(const dva_td_run *run,
                                    const dva_response *ss, double t0,
                                    double t1, dva_td_summary *out,
                                    dva_ctx *ctx);

#endif
