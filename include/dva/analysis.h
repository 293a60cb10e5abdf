/* A whole design judged: natural frequencies, steady state, and every
 * absorber's angle, beam stresses, fatigue and yield factors and life. */
#ifndef DVA_ANALYSIS_H
#define DVA_ANALYSIS_H

#include "dva/problem.h"
#include "dva/response.h"

#define DVA_MAX_WARNINGS 8

typedef struct {
    dva_pendulum pend;
    double frequency_hz;       /* own pendulum frequency sqrt(k/(m a^2))/2pi */
    double angle_peak;         /* rad */
    double angle_envmin;       /* rad */
    double dominant_hz;        /* excitation frequency of its largest swing */
    int has_beam;              /* the figures below are meaningful */
    double beam_frequency_hz;  /* eq. (22), the beam alone */
    double dunkerley_frequency_hz; /* eq. (21) */
    double stress_max, stress_alt, stress_mean, endurance_limit; /* Pa */
    /* under gravity (gravity.h): the static deflection the swing is about,
     * rad from the host, and its clamp stress, Pa, a mean stress in every
     * fatigue method; 0 without gravity */
    double static_angle, static_stress;
    double fatigue_sf, yield_sf; /* eq. (46), (47); +inf unstressed */
    /* the beam as built (dva_analysis_absorber_beam; NaN until then) */
    double fixed_base_hz[2];   /* FE beam and block on a fixed base */
    double linearity_error_pct; /* elastica against linear at the peak
                                   swing; NaN beyond the elastica */
    double envelope;           /* block's swept envelope across, m */
    double life_cycles, life_hours; /* at the Goodman-equivalent reversed
                                       stress; +inf at or below Se, 0 when
                                       the mean stress reaches Sut, NaN
                                       when no S-N line exists */
    /* Under random excitation (random = 1), from the angle's spectral
     * moments: angle_peak is its expected maximum over random.duration_s;
     * with a spectral fatigue method (dirlik, narrow-band) stress_max is
     * the expected maximum over fatigue.design_life_hours (yield_sf =
     * Sy/stress_max), stress_alt the rms, fatigue_sf the factor on the
     * stress that makes the expected life the design life, life_hours
     * 1/damage_per_hour and life_cycles that many hours of peaks. */
    int random;
    double angle_rms;       /* rad */
    double stress_rms;      /* Pa */
    double damage_per_hour; /* Miner damage per hour; NaN without S-N line */
    int n_warn;
    char warn[DVA_MAX_WARNINGS][160];
    /* start-up from rest (timedomain.h): filled by dva_analysis_run and
     * dva_analysis_transient, 0 / NaN otherwise */
    double transient_peak;     /* rad */
    double transient_yield_sf; /* Sy over the clamp stress at that swing;
                                  NaN without a beam */
} dva_absorber_result;

typedef struct {
    dva_response resp;
    double arm_hz[DVA_MAX_SEGMENTS];  /* natural frequencies, arm alone */
    double ctl_hz[DVA_MAX_DOF];       /* with device and absorbers */
    double arm_modes[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS]; /* n x n, column j */
    double ctl_modes[DVA_MAX_DOF * DVA_MAX_DOF];           /* nd x nd */
    double exc_hz[DVA_MAX_FREQ];
    dva_absorber_result abs[DVA_MAX_ABSORBERS];
    /* the problem's own: values outside the plausible ranges of
     * dva_analysis_plausible (usually a unit slip) */
    int n_warn;
    char warn[DVA_MAX_WARNINGS][160];
    /* last: dva_analysis_run leaves the PSD tables it does not use
     * untouched (dva_system_copy) */
    dva_system sys;
} dva_analysis;

/* A zeroed analysis on the heap (about 0.1 MB) but for sys's PSD tables,
 * which its n_tables = 0 leaves unused (left untouched, they never fault
 * in); NULL when out of memory. dva_analysis_destroy accepts NULL. */
dva_analysis *dva_analysis_create(void);
void dva_analysis_destroy(dva_analysis *a);

/* Strength and frequency figures of absorber i of p from its pendulum and
 * the response r, and for a report the beam as built
 * (dva_analysis_absorber_beam, with a temporary workspace). */
void dva_analysis_absorber(const dva_problem *p, int i, const dva_pendulum *pend,
                           const dva_response *r, const dva_excitation *e,
                           dva_absorber_result *out);

/* dva_analysis_absorber without the warnings' text (n_warn still counts
 * them; their text is neither written nor cleared) and without the life
 * figures (life_cycles, life_hours and damage_per_hour stay NaN; no
 * constraint reads them): the optimiser's inner loop, which formats
 * nothing. */
void dva_analysis_absorber_figures(const dva_problem *p, int i,
                                   const dva_pendulum *pend,
                                   const dva_response *r,
                                   const dva_excitation *e,
                                   dva_absorber_result *out);

/* out, judged by dva_analysis_absorber_figures (and, with ws, by
 * dva_analysis_absorber_beam) at this design under tones, with the swing
 * moved to (angle_peak, angle_envmin): the swing's figures afresh (the
 * angles, stresses, safety factors and, with ws, the elastica's linearity
 * error and envelope), the design's own (frequencies, beam and FE modes,
 * endurance limit) as they stand, and the warning count not redone. The
 * optimiser's slopes in the swing alone. */
void dva_analysis_absorber_swing(const dva_problem *p, int i,
                                 double angle_peak, double angle_envmin,
                                 dva_beam_workspace *ws,
                                 dva_absorber_result *out);

/* d ln Se of beam absorber i's endurance limit (the figures' own, eq. 44-45)
 * along a step moving its beam's thickness and width by dln_t and dln_w
 * (relative). Cannot fail. */
double dva_analysis_endurance_log_slope(const dva_problem *p, int i,
                                        double dln_t, double dln_w);

/* The same figures (the beam as built included) at given angles (rad): the peak and the envelope
 * minimum of the swing, the frequency it swings at most (life) and the
 * highest excitation frequency (beam-mode warning). pend may point into
 * *out (re-judging a result in place). A given swing is judged as a
 * steady tone, whatever the excitation. */
void dva_analysis_judge(const dva_problem *p, int i, const dva_pendulum *pend,
                        double angle_peak, double angle_envmin,
                        double dominant_hz, double top_hz,
                        dva_absorber_result *out);

/* The reduction (percent) at joint j of r in measure m: eq. (39) on the
 * peaks (expected maxima under random excitation) for peak and band,
 * 100 (1 - rms/rms0) for rms; 0 where the uncontrolled figure is 0.
 * Cannot fail. */
double dva_analysis_reduction(const dva_response *r, dva_measure m, int j);

/* "rms " for the rms measure, "" otherwise: table headings name the
 * measure they report ("wrist rms reduction %"). Cannot fail. */
const char *dva_measure_label(dva_measure m);
/* The start-up figures of absorber i of p at its start-up peak (rad,
 * dva_timedomain_absorber_peaks): the clamp stress k_a theta (t/2) / I
 * (eq. 43) and the yield factor (eq. 47) on it. Pure, no allocation. */
void dva_analysis_transient(const dva_problem *p, int i, double peak,
                            dva_absorber_result *out);

/* Linearity warns above this (percent) unless the problem's
 * optimize.constraints.linearity_error_max_pct says otherwise. */
#define DVA_LINEARITY_WARN_PCT 5.0

/* The beam-as-built figures of beam-form absorber i, added to a result
 * that dva_analysis_absorber (or _figures, or _judge) made: the FE
 * fixed-base frequencies (under stiffness_model "fe" the second becomes
 * beam_frequency_hz, and the beam-mode warning uses it), the elastica's
 * linearity error at the peak swing and the block's swept envelope, with
 * warnings above the linearity limit and beyond clearance_m (worded when
 * words). ws from dva_beam_alloc; no heap allocation. Nothing to do for a
 * pendulum-form absorber. DVA_ECOMPUTE when the FE or the shooting fails. */
dva_status dva_analysis_absorber_beam(const dva_problem *p, int i,
                                      dva_beam_workspace *ws, int words,
                                      double top_hz, dva_absorber_result *out,
                                      dva_ctx *ctx);

/* The plausible range [*lo, *hi] (SI) of a problem quantity, by the last
 * part of its key: "segment.length", "segment.mass", "segment.inertia",
 * "muscle.stiffness", "beam.length", "beam.width", "beam.thickness",
 * "pendulum.mass", "pendulum.arm". A value outside is usually a unit slip
 * (mm or g for m or kg). Returns 0, or -1 for an unknown quantity. */
int dva_analysis_plausible(const char *quantity, double *lo, double *hi);

/* Analyse problem p into *out (makes and frees its own evaluator). Beside
 * each absorber's figures it warns (out->abs[i].warn) of a swing beyond
 * p->small_angle (the linear model's range), a beam thicker than it is
 * wide and a block wider than its beam at the clamp, and (out->warn) of
 * each value outside its plausible range. */
dva_status dva_analysis_run(const dva_problem *p, dva_analysis *out,
                            dva_ctx *ctx);

#endif
