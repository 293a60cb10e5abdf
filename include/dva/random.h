/* Random (narrow-band) tremor: spectral response of a linear system.
 *
 * Each excitation group of a dva_excitation is a process: a pure tone
 * (today's harmonic) or a band with a one-sided power spectral density of
 * the tone's variance A^2/2, shaped as a Gaussian, a Lorentzian or a
 * tabulated measured spectrum, each normalised over f > 0. Groups are
 * independent; the harmonics inside one group are fully correlated with
 * their phases (their moments add as one complex vector F).
 *
 * The response moments m_k = int_0^inf w^k S_y(w) dw (k = 0, 1, 2, 4; w in
 * rad/s) are computed in closed form: the receptance is expanded in the
 * complex modes of the state matrix (modes.h, warm-started from the
 * workspace's last system), H(jw) = sum_r phi_r phi_r^T /
 * (a_r (jw - lambda_r)), a_r = phi_r^T (2 lambda_r M + C) phi_r (Lancaster,
 * Lambda-matrices and Vibrating Systems, 1966, sec. 7.3), so that |Y(w)|^2
 * is a sum of simple fractions and each one's integral against the
 * spectrum is a Faddeeva value (Gaussian), a pair of logarithms
 * (Lorentzian, piecewise-linear table). dva_random_moments_quadrature is
 * the independent reference: adaptive quadrature of dense solves. */
#ifndef DVA_RANDOM_H
#define DVA_RANDOM_H

#include "dva/context.h"
#include "dva/response.h"

/* "tone", "gaussian", "lorentzian", "measured" (a PSD table); the shape
 * of a name, or -1. The problem file's spectrum key takes the two bands. */
const char *dva_shape_name(dva_shape s);
int dva_shape_find(const char *name);

/* Expected maximum of a stationary Gaussian process over duration T:
 * sigma (x + 0.5772/x), x = sqrt(2 ln(nu0 T)), nu0 = sqrt(m2/m0)/(2 pi)
 * the zero up-crossing rate (Davenport 1964, Proc. ICE 28:187-196). Below
 * nu0 T = e the formula is held at its value there (about 1.82 sigma).
 * 0 when m0 = 0. Cannot fail. */
double dva_random_expected_max(double m0, double m2, double duration_s);

/* Zero up-crossing rate sqrt(m2/m0)/(2 pi), Hz (0 when m0 = 0). */
double dva_random_upcrossing_hz(double m0, double m2);

/* One-sided spectral density of group k of e at w (rad/s), per unit
 * variance: int_0^inf g(w) dw = 1 (the tone's variance is |F|^2/2 times
 * this). 0 for a tone. Cannot fail. */
double dva_random_density(const dva_excitation *e, int k, double w);

typedef struct dva_random dva_random; /* opaque: modal scratch */

/* A workspace for systems of n DOF under the processes of e (copied by
 * pointer: e must outlive the workspace). NULL with a message on ctx. */
dva_random *dva_random_create(int n, const dva_excitation *e, dva_ctx *ctx);

/* Free a workspace; accepts NULL. */
void dva_random_destroy(dva_random *rw);

/* Forget the last modes (a warm start, modes.h): the next moments are a
 * new workspace's, bit for bit. Cannot fail. */
void dva_random_forget(dva_random *rw);

/* Moments of n_out outputs y = W q (W row-major n_out x n; NULL means the
 * n DOF themselves) of the system (M, K, C) of size n, summed over every
 * group of e: mom[o][0..3] = m0, m1, m2, m4 (units of q^2 times (rad/s)^k).
 * A tone group adds its line, (1/2)|Y(w0)|^2 w0^k. No allocation unless
 * a wide Gaussian band needs its part below 0 Hz (GSL's preallocated
 * quadrature). DVA_ECOMPUTE when the eigensolver fails or a mode is
 * undamped (an unbounded response). */
dva_status dva_random_moments(dva_random *rw, const double *M, const double *K,
                              const double *C, const double *W, int n_out,
                              double (*mom)[4], dva_ctx *ctx);

/* The same moments by adaptive quadrature (GSL QAGS over the band pieces,
 * the damped natural frequencies as break points) of dense complex solves:
 * the reference the closed form is tested against. epsrel is the relative
 * tolerance asked of each integral. Allocates; slow. */
dva_status dva_random_moments_quadrature(int n, const double *M, const double *K,
                                         const double *C, const dva_excitation *e,
                                         const double *W, int n_out,
                                         double epsrel, double (*mom)[4],
                                         dva_ctx *ctx);

/* Integrand evaluations of the last dva_random_moments call that needed
 * quadrature (wide Gaussian bands: the part below 0 Hz), 0 otherwise. */
long dva_random_last_quadrature_points(const dva_random *rw);

#endif
