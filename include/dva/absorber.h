/* Absorber designs and their pendulum equivalents.
 *
 * An absorber is given either directly as a pendulum (mass, arm, stiffness)
 * or physically as a steel cantilever carrying a tip block (Gebai 2016
 * Table 2, eq. 21-25, 36-37); dva_absorber_pendulum turns either into the
 * dva_pendulum the dynamics needs. */
#ifndef DVA_ABSORBER_H
#define DVA_ABSORBER_H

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
    const dva_strength_stiffness_model *stiffness_model;
} dva_absorber;

/* The pendulum equivalent of an absorber: m_a = block mass, a =
 * mass_position, k_a = k_x a^2 (eq. 37), c_a = beta k_a or the damping
 * given. mats is the problem's material table. Cannot fail for an absorber
 * the problem parser accepted. */
void dva_absorber_pendulum(const dva_absorber *abs, const dva_material *mats,
                           dva_pendulum *out);

/* Tip block mass, kg (given, or density x volume). */
double dva_absorber_tip_mass(const dva_absorber *abs, const dva_material *mats);

/* Own frequency of the pendulum, sqrt(k_a / (m a^2)) / 2 pi, Hz. */
double dva_pendulum_frequency_hz(const dva_pendulum *p);

#endif
