/* Gravity in the plane of the model, and the static equilibrium dva
 * linearises about.
 *
 * Absent (present = 0) the model is the paper's horizontal plane: no
 * gravity, and every matrix is what it was without this module. Present, the
 * plane is vertical and gravity points along `direction` in it (measured
 * like the absolute segment angles: 0 along a segment at absolute angle 0,
 * so direction 0 with the paper's posture hangs the upper arm and holds the
 * forearm out horizontally).
 *
 * The posture is given and held by the muscles: their static torque is not
 * a model variable, so gravity enters the arm only through its stiffness,
 * the second derivative of the potential V = -sum m g.r at the posture.
 * An absorber is free to sag: its static deflection psi0 solves
 *   k psi + m g a sin(theta0 + psi) = 0,  theta0 = phi_host - direction
 * (theta0 = 0 hanging below its clamp, pi inverted above it), and about it
 * its stiffness is k + m g a cos(theta0 + psi0). */
#ifndef DVA_GRAVITY_H
#define DVA_GRAVITY_H

#include "dva/context.h"

/* g when the group gives none, m/s^2 (the figure the independent
 * model used; standard gravity is 9.80665). */
#define DVA_GRAVITY_DEFAULT_G 9.81

typedef struct {
    int present;      /* 0: horizontal plane, no gravity */
    double direction; /* rad, in [-pi, pi] (direction_deg in the file) */
    double g;         /* m/s^2, >= 0 */
} dva_gravity;

/* A root finder (GSL's Brent) allocated once, for the optimiser's loop. */
typedef struct dva_gravity_solver dva_gravity_solver;

/* NULL when out of memory; free accepts NULL. */
dva_gravity_solver *dva_gravity_solver_alloc(void);
void dva_gravity_solver_free(dva_gravity_solver *s);

/* The pendulum's potential about its clamp, k psi^2 / 2 - mga cos(theta0 +
 * psi) (J; mga = m g a, N m), and its first two derivatives in psi. */
void dva_gravity_pendulum_potential(double k, double mga, double theta0,
                                    double psi, double *V, double *dV,
                                    double *d2V);

/* The static deflection psi0 (rad) of a pendulum of stiffness k (N m/rad)
 * and gravity moment mga at angle theta0 from hanging, on the branch that
 * grows from psi = 0 as gravity does (towards hanging, never past it;
 * |psi0| <= mga / k), by GSL's Brent solver to 1e-14 rad; and its
 * linearised stiffness k_lin = k + mga cos(theta0 + psi0). An inverted
 * pendulum heavier than its spring (mga > k) falls over on that branch,
 * to the side its offset from upright (or rounding) gives. No heap
 * allocation. DVA_ECOMPUTE when the equilibrium is not stable (k_lin <= 0)
 * or the solver fails; DVA_EINPUT for k <= 0 or mga < 0 or non-finite
 * input. */
dva_status dva_gravity_pendulum_equilibrium(dva_gravity_solver *s, double k,
                                            double mga, double theta0,
                                            double *psi0, double *k_lin,
                                            dva_ctx *ctx);

/* theta0 of a pendulum aligned with a host at absolute angle phi (rad). */
double dva_gravity_theta0(const dva_gravity *g, double phi);

/* The static deflection rest[i] (rad) of each of the n_abs pendulums on
 * arm under arm->gravity (0 for every one without it), with solver s
 * (NULL: a temporary one). Errors as dva_gravity_pendulum_equilibrium,
 * naming the absorber. No heap allocation when s is given. */
struct dva_arm;
struct dva_pendulum;
/* dva_gravity_theta0 of pendulum p's host segment at arm's posture. */
double dva_gravity_pendulum_theta0(const struct dva_arm *arm,
                                   const struct dva_pendulum *p);
dva_status dva_gravity_rest_angles(const struct dva_arm *arm,
                                   const struct dva_pendulum *pend, int n_abs,
                                   dva_gravity_solver *s, double *rest,
                                   dva_ctx *ctx);

/* dva_model_assemble_at about the static deflections under arm->gravity
 * (dva_model_assemble without it), found with solver s (NULL: a temporary
 * one; no heap allocation when given); rest (n_abs entries, may be NULL)
 * receives them. Errors as dva_gravity_rest_angles. */
struct dva_device;
dva_status dva_gravity_assemble(const struct dva_arm *arm,
                                const struct dva_device *dev,
                                const struct dva_pendulum *pend, int n_abs,
                                dva_gravity_solver *s, double *rest, double *M,
                                double *K, double *C, dva_ctx *ctx);

/* 1 when g is present with g > 0 (anything else leaves the model as it
 * was). */
int dva_gravity_acts(const dva_gravity *g);

#endif
