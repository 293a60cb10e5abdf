/* Absorber designs and their pendulum equivalents.
 *
 * An absorber is given either directly as a pendulum (mass, arm, stiffness)
 * or physically as a steel cantilever carrying a tip block (Gebai 2016
 * Table 2, eq. 21-25, 36-37); dva_absorber_pendulum turns either into the
 * dva_pendulum the dynamics needs. */
#ifndef DVA_ABSORBER_H
#define DVA_ABSORBER_H

#include "dva/beam.h"
#include "dva/context.h"
#include "dva/model.h"
#include "dva/strength.h"

#define DVA_MAX_MATERIALS 16

typedef enum { DVA_ABSORBER_PENDULUM, DVA_ABSORBER_BEAM } dva_absorber_form;

/* A material; a field is meaningful when its has_ flag is set. */
typedef struct {
    char name[DVA_NAME_MAX];
    int has_E, has_density, has_strength;
    double E;               /* Pa */
    double density;         /* kg/m^3 */
    double Sut, Sy;         /* Pa */
    char surface[DVA_NAME_MAX];
    double reliability;     /* fraction, default 0.5 */
    double temperature_c;   /* default 20 */
    double endurance_limit; /* Pa; > 0 overrides Marin */
} dva_material;

typedef struct {
    char name[DVA_NAME_MAX];
    int segment;
    double position;  /* clamp, m from the host's proximal joint */
    dva_absorber_form form;
    int use_beta;     /* c_a = beta k_a (eq. 31) rather than damping */
    double beta;      /* s */
    double damping;   /* N m s / rad */
    /* pendulum form */
    double mass, arm, stiffness, inertia;
    /* beam form: beam, tip block and where the block sits */
    int beam_material;
    double beam_length, beam_width, beam_thickness;
    int tip_material;  /* -1 when tip_mass is given */
    double tip_mass, tip_length, tip_width, tip_height;
    double mass_position; /* clamp to the block's centre, m */
    int tip_on_face;      /* tip.mount = "face": the block sits on one face
                             of the beam, its centroid (h + t)/2 off the axis;
                             0: "centred" on the axis (the default) */
    double clearance;     /* clearance_m: room for the block to swing, m
                             (0: not given) */
    int point_mass;       /* "fe" folds its pendulum into a point mass
                             (dva_pendulum_fold_inertia): set by the parser
                             under a formulation with no place for absorber
                             inertia (gebai2016, eq. 12) */
    const dva_strength_stiffness_model *stiffness_model;
} dva_absorber;

/* The pendulum equivalent of an absorber: m_a = block mass, a =
 * mass_position, k_a = k_x a^2 (eq. 37), c_a = beta k_a or the damping
 * given. Under stiffness_model "fe" the pendulum is the finite-element
 * beam's first mode instead (dva_beam_pendulum: the beam's own mass, the
 * block's rotary inertia and where it sits), made with a temporary
 * workspace; use dva_absorber_equivalent in a loop. mats is the problem's
 * material table. Cannot fail for an absorber the problem parser accepted
 * (under "fe", out of memory or a failed eigensolver leaves a NaN
 * stiffness, which the evaluator refuses). */
void dva_absorber_pendulum(const dva_absorber *abs, const dva_material *mats,
                           dva_pendulum *out);

/* dva_absorber_pendulum with the workspace that "fe" needs (ws may be NULL
 * for the other models and pendulum-form absorbers). No heap allocation.
 * DVA_EINPUT or DVA_ECOMPUTE from dva_beam_solve. */
dva_status dva_absorber_equivalent(const dva_absorber *abs,
                                   const dva_material *mats,
                                   dva_beam_workspace *ws, dva_pendulum *out,
                                   dva_ctx *ctx);

/* True when abs uses stiffness_model "fe". */
int dva_absorber_is_fe(const dva_absorber *abs);

/* The beam as built of a beam-form absorber, for beam.h: the block rigid
 * over tip.length, with rotary inertia m (l^2 + h^2)/12 when it has
 * dimensions (none for a tip given by mass alone), centred or on a face.
 * Cannot fail. */
void dva_absorber_beam_spec(const dva_absorber *abs, const dva_material *mats,
                            dva_beam_spec *out);

/* Large deflection of a beam-form absorber at swing phi (rad): the
 * elastica of the beam flexible to the block's near face, the block a rigid
 * extension to its centre, the load there (dva_beam_elastica_swing), and
 * the block's swept envelope across the beam, m: the displacement of the
 * block's far face plus its half-height and offset (the elastica's, or,
 * where no dead load reaches the swing, the whole arm). */
typedef struct {
    int exact;                  /* the elastica was found */
    dva_elastica_swing swing;   /* when exact */
    double linearity_error_pct; /* NaN when not exact */
    double envelope;            /* m */
} dva_absorber_deflection;

/* A swing beyond the elastica (1 rad and up, or where the load search
 * gives up, above about 55 deg) has exact 0 and the whole arm as its
 * displacement. No swing: exact, error 0. Cannot fail; no heap
 * allocation. */
void dva_absorber_large_deflection(const dva_absorber *abs,
                                   const dva_material *mats,
                                   dva_beam_workspace *ws, double phi,
                                   dva_absorber_deflection *out);

/* dva_absorber_large_deflection for an optimiser's constraint at limit_pct:
 * a swing beyond the elastica table (DVA_ELASTICA_PHI_MAX) whose error at
 * the table's edge already exceeds the limit is infeasible whatever the
 * exact figure, so it gets the edge's figures with the error continued as
 * phi^2 (monotone, continuous at the edge) instead of the ODE route, which
 * costs up to milliseconds. Anything else: the exact route. Either way
 * the elastica's bend alone (dva_beam_elastica_swing_bend: the swing's
 * exact load and tip_x are NaN), which the error and the envelope read. */
void dva_absorber_large_deflection_bounded(const dva_absorber *abs,
                                           const dva_material *mats,
                                           dva_beam_workspace *ws, double phi,
                                           double limit_pct,
                                           dva_absorber_deflection *out);

/* The numeric design field of abs named by its problem-file key
 * ("beam.length", "mass_position", "beta", "pendulum.stiffness", ...), or
 * NULL when abs's form has no such key (or beta/damping is not the one it
 * uses). Cannot fail otherwise. */
double *dva_absorber_field(dva_absorber *abs, const char *key);

/* The equivalent pendulum's damping c_a at its stiffness: beta k_a, or the
 * damping given (eq. 25). Cannot fail. */
double dva_absorber_damping(const dva_absorber *abs, double stiffness);

/* 1 when key's field moves the equivalent pendulum's damping alone (beta,
 * damping, pendulum.beta, pendulum.damping): no strength, geometry, mass
 * or beam figure reads the damping, only the response does. */
int dva_absorber_field_damping_only(const char *key);

/* The keys dva_absorber_field knows for a form, for messages. */
const char *dva_absorber_field_names(dva_absorber_form form);

/* Beam mass of a beam-form absorber, kg (density x volume). */
double dva_absorber_beam_mass(const dva_absorber *abs, const dva_material *mats);

/* The beam's own first bending mode (eq. 22) and its Dunkerley combination
 * with the pendulum's own frequency pend_hz (eq. 21), Hz. Under "fe" the
 * Dunkerley figure is pend_hz itself: the FE first mode already holds the
 * beam's mass, which eq. (21) approximates. */
void dva_absorber_beam_modes(const dva_absorber *abs, const dva_material *mats,
                             double pend_hz, double *beam_hz,
                             double *dunkerley_hz);

/* The geometry of a beam-form absorber on a host of length host_length as
 * three scaled values, each <= 0 when met: the block's clamp-side end on
 * the beam, its free-side end on the beam (both over the beam length), and
 * the beam on its host (over the host length). */
void dva_absorber_geometry(const dva_absorber *abs, double host_length,
                           double c[3]);

/* Tip block mass, kg (given, or density x volume). */
double dva_absorber_tip_mass(const dva_absorber *abs, const dva_material *mats);

/* A direction of a beam-form absorber's design fields: each field's
 * derivative along it (SI units per unit step). */
typedef struct {
    double position, beam_length, beam_width, beam_thickness;
    double tip_length, tip_width, tip_height, tip_mass, mass_position;
} dva_absorber_step;

/* The derivatives along d of dva_absorber_geometry's three values, of the
 * tip and beam masses' sum, and (relative: d ln f) of the beam's own first
 * mode of dva_absorber_beam_modes (eq. 22, f ~ t / L^2 with the beam's
 * mass). Cannot fail. */
void dva_absorber_geometry_slope(const dva_absorber *abs, double host_length,
                                 const dva_absorber_step *d, double dc[3]);
double dva_absorber_mass_slope(const dva_absorber *abs,
                               const dva_material *mats,
                               const dva_absorber_step *d);
double dva_absorber_beam_mode_log_slope(const dva_absorber *abs,
                                        const dva_absorber_step *d);

/* Which frequency tuning puts on the target: the pendulum's own
 * sqrt(k_a/(m a^2)), or Dunkerley's combination with the beam mode
 * (eq. 21), the paper's way. */
typedef enum { DVA_TUNE_PENDULUM, DVA_TUNE_DUNKERLEY } dva_tune_frequency;

/* The chosen frequency of a beam-form absorber, Hz. */
double dva_absorber_frequency_hz(const dva_absorber *abs,
                                 const dva_material *mats,
                                 dva_tune_frequency kind);

/* Solve for the value of field `key` (mass_position, beam.width,
 * beam.length or beam.thickness) that puts the frequency `kind` of the
 * beam-form absorber *abs on target_hz, with GSL's bracketed Brent solver
 * over [lo, hi] (the geometry's own limits). On success abs holds the tuned
 * value. DVA_EINPUT when the key is not tunable; DVA_ECOMPUTE when the
 * target is not bracketed (no design in [lo, hi] reaches it; the message
 * gives the reachable range) or the solver does not converge. */
dva_status dva_absorber_tune(dva_absorber *abs, const dva_material *mats,
                             const char *key, double lo, double hi,
                             double target_hz, dva_tune_frequency kind,
                             dva_ctx *ctx);

/* The point mass with p's mass, inertia about the clamp and stiffness:
 * a = sqrt(a^2 + J/m), J = 0 (so its own frequency stays; its coupling to
 * the host's translation, m a, grows by the factor sqrt(1 + J/(m a^2))).
 * Cannot fail. */
void dva_pendulum_fold_inertia(dva_pendulum *p);

/* Own frequency of the pendulum, sqrt(k_a / (m a^2 + J)) / 2 pi, Hz (J,
 * the inertia about the mass centre, is 0 unless given or from "fe"). */
double dva_pendulum_frequency_hz(const dva_pendulum *p);

#endif
