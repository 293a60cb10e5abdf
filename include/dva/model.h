/* The arm as a planar serial linkage, linearised about a posture.
 *
 * Segment i hangs from joint i; joint angles are relative (Gebai 2016 uses
 * theta1, theta2, theta4). Mass, stiffness and damping matrices are built
 * from the kinematics of every mass, M = sum m J^T J + sum I Jw^T Jw, never
 * from hand-typed entries. Matrices are dense, row-major, n x n with leading
 * dimension ld. SI units throughout (m, kg, rad, s). */
#ifndef DVA_MODEL_H
#define DVA_MODEL_H

#include "dva/context.h"
#include "dva/gravity.h"

#define DVA_NAME_MAX 64
#define DVA_MAX_SEGMENTS 12
#define DVA_MAX_MUSCLES 24
#define DVA_MAX_ABSORBERS 8
#define DVA_MAX_DOF (DVA_MAX_SEGMENTS + DVA_MAX_ABSORBERS)

typedef struct dva_arm dva_arm;
typedef struct dva_device dva_device;
typedef struct dva_pendulum dva_pendulum;

/* A kinetic-energy formulation (a table entry, GSL solver-type style). */
typedef struct {
    const char *name;
    /* Angular Jacobian of segment seg: w[k] = d(rate of seg)/d(qdot_k). */
    void (*segment_rate)(int seg, int n, double *w);
    /* Topology/validity check; NULL when any arm is allowed. */
    dva_status (*check)(const dva_arm *arm, const dva_device *dev,
                        const dva_pendulum *pend, int n_abs, dva_ctx *ctx);
} dva_formulation;

/* Exact linearisation: every body turns at its absolute rate. */
extern const dva_formulation dva_formulation_rigid_body;
/* Gebai 2016 eq. (12): the palm's inertia sees only the wrist rate. */
extern const dva_formulation dva_formulation_gebai2016;

/* The formulation named name, or NULL. */
const dva_formulation *dva_formulation_find(const char *name);
/* "gebai2016, rigid-body": for error messages. */
const char *dva_formulation_names(void);

typedef struct {
    char name[DVA_NAME_MAX];
    char joint[DVA_NAME_MAX]; /* the joint this segment hangs from */
    double mass;              /* kg */
    double inertia;           /* kg m^2 about the centre of mass */
    double length;            /* m */
    double com;               /* m from the proximal joint */
} dva_segment;

/* A muscle acts on the sum of `count` consecutive joint angles from `first`
 * (eq. 13, 14): U = k (sum q)^2 / 2, R = c (sum qdot)^2 / 2. */
typedef struct {
    char name[DVA_NAME_MAX];
    int first, count;
    double stiffness; /* N m / rad */
    double damping;   /* N m s / rad */
    int use_beta;     /* damping was given as beta k (Table 1) */
    double beta;      /* s, when use_beta */
} dva_muscle;

struct dva_arm {
    const dva_formulation *form;
    int n_segments;
    dva_segment seg[DVA_MAX_SEGMENTS];
    double posture[DVA_MAX_SEGMENTS]; /* relative joint angles, rad */
    int n_muscles;
    dva_muscle mus[DVA_MAX_MUSCLES];
    dva_gravity gravity; /* absent: the horizontal plane (gravity.h) */
};

/* The controller device: a point mass on a segment, present whenever at
 * least one absorber is (Gebai 2016 sec. 2.3, m3 = 52 g). */
struct dva_device {
    int present;
    int segment;
    double position; /* m from the host's proximal joint */
    double mass;     /* kg */
};

/* A pendulum absorber (eq. 36-37): a mass on an arm clamped at `position`
 * along its host and aligned with it at rest; its coordinate is its angle
 * relative to the host. */
struct dva_pendulum {
    int segment;
    double position;  /* clamp, m from the host's proximal joint */
    double mass;      /* kg */
    double arm;       /* clamp to mass centre, m */
    double inertia;   /* kg m^2 about the mass centre */
    double stiffness; /* k_a, N m / rad */
    double damping;   /* c_a, N m s / rad */
};

/* Default posture: 0, 90 deg, 0, ... (the paper's); 0 for one segment.
 * Cannot fail. */
void dva_model_default_posture(int n, double *posture);

/* Absolute angle of segment seg at the posture: the sum of the relative
 * joint angles up to it, rad. */
double dva_model_segment_angle(const dva_arm *arm, int seg);

/* Translational Jacobian of the point at distance s along segment seg:
 * jx[k], jy[k] = d(velocity)/d(qdot_k), k < arm->n_segments. Cannot fail. */
void dva_model_point_jacobian(const dva_arm *arm, int seg, double s,
                              double *jx, double *jy);

/* Arm alone: M, K, C of size n_segments, leading dimension ld (zeroed
 * first). Cannot fail. */
void dva_model_arm_matrices(const dva_arm *arm, double *M, double *K,
                            double *C, int ld);

/* Add a point mass m at distance s along segment seg to M. */
void dva_model_add_point_mass(const dva_arm *arm, int seg, double s, double m,
                              double *M, int ld);

/* Add a pendulum whose own coordinate is DOF `dof` (>= n_segments). */
void dva_model_add_pendulum(const dva_arm *arm, const dva_pendulum *p, int dof,
                            double *M, double *K, double *C, int ld);

/* The same, linearised about its static deflection `rest` (rad, from its
 * host; gravity.h): its mass sits at position along the host plus arm at
 * angle rest from it, and under arm->gravity K gains gravity's stiffness
 * of that mass. rest 0 without gravity is dva_model_add_pendulum. */
void dva_model_add_pendulum_at(const dva_arm *arm, const dva_pendulum *p,
                               double rest, int dof, double *M, double *K,
                               double *C, int ld);

/* Add the device: its point mass to M and, under arm->gravity, its
 * gravity stiffness to K. */
void dva_model_add_device(const dva_arm *arm, const dva_device *dev, double *M,
                          double *K, int ld);

/* Under arm->gravity, K += the second derivative of -m g.r at the
 * posture for a point mass m at distance s along segment seg; nothing
 * without gravity. */
void dva_model_add_gravity_point(const dva_arm *arm, int seg, double s,
                                 double m, double *K, int ld);

/* Check a system against its formulation and geometry (segments in range,
 * absorbers on their host). Returns DVA_EINPUT with a message on failure. */
dva_status dva_model_check(const dva_arm *arm, const dva_device *dev,
                           const dva_pendulum *pend, int n_abs, dva_ctx *ctx);

/* Full system: arm, device (when n_abs > 0 and dev present) and absorbers;
 * size n_segments + n_abs, ld = that size. Cannot fail. Under gravity use
 * dva_model_assemble_at with the static deflections (gravity.h). */
void dva_model_assemble(const dva_arm *arm, const dva_device *dev,
                        const dva_pendulum *pend, int n_abs,
                        double *M, double *K, double *C);

/* The same, each absorber i linearised about rest[i] (rad; rest NULL: all
 * 0). Cannot fail. */
void dva_model_assemble_at(const dva_arm *arm, const dva_device *dev,
                           const dva_pendulum *pend, const double *rest,
                           int n_abs, double *M, double *K, double *C);

/* Undamped natural frequencies (Hz, ascending) of K x = w^2 M x with GSL's
 * generalised symmetric-definite solver; modes (n x n, column j = mode j,
 * M-normalised, largest component positive) may be NULL. Allocates its GSL workspace; DVA_ECOMPUTE when
 * M is not positive definite or GSL fails. */
dva_status dva_model_natural_frequencies(const double *M, const double *K,
                                         int n, double *freq_hz, double *modes,
                                         dva_ctx *ctx);

#endif
