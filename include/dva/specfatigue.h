/*
 * dva/specfatigue.h - fatigue damage of a stationary Gaussian stress from
 * its spectral moments (narrow-band Rayleigh, Dirlik 1985), the fatigue
 * curve they share with rainflow counting, and the stress factor that
 * gives a target life.
 *
 * Moments are of a ONE-SIDED PSD in angular frequency:
 * m_k = integral_0^inf omega^k S(omega) d omega, omega in rad/s, so m0 is
 * the variance (Pa^2). Rates are per second. SI units throughout.
 *
 * Functions that can fail return DVA_STRENGTH_OK (0) or a nonzero status
 * of strength.h (DVA_STRENGTH_BAD_INPUT; TRUNCATED for a short name
 * buffer) and leave their out-pointers untouched on failure. No heap
 * allocation, no global mutable state.
 */
#ifndef DVA_SPECFATIGUE_H
#define DVA_SPECFATIGUE_H

#include <stddef.h>

#include "dva/strength.h"

/* Spectral moments of the stress: Pa^2, Pa^2 rad/s, Pa^2 (rad/s)^2,
 * Pa^2 (rad/s)^4. */
typedef struct {
    double m0, m1, m2, m4;
} dva_moments;

/* The S-N curve a cycle of amplitude s (after the mean correction) is
 * judged by: damage 1/N = (s / a)^(-1/b) (Basquin, Shigley eq. (6-13)). */
typedef struct {
    dva_strength_sn_line sn;  /* Basquin a_pa, b < 0, se_pa */
    int endurance_cutoff;     /* 1: amplitudes (after the mean correction)
                                 at or below sn.se_pa do no damage;
                                 0: the Basquin line is extended below Se
                                 (elementary Miner) */
    double mean_pa, sut_pa;   /* static mean stress and Sut: each amplitude
                                 s counts as s / (1 - mean/Sut) (modified
                                 Goodman, Shigley 9th ed. sec. 6-14); a
                                 compressive mean counts as 0 (Shigley's
                                 compressive branch, as in
                                 dva_strength_goodman_factor) */
} dva_fatigue_curve;

typedef enum {
    DVA_SPECTRAL_NARROW_BAND = 0,
    DVA_SPECTRAL_DIRLIK = 1
} dva_spectral_method;

/* Method name table: "narrow-band", "dirlik". */
typedef struct {
    const char *name;
    dva_spectral_method method;
} dva_specfatigue_method_row;

size_t dva_specfatigue_method_count(void);
/* Row i, NULL when i is out of range. */
const dva_specfatigue_method_row *dva_specfatigue_method_at(size_t i);
/* Bad input: NULL or unknown name. */
int dva_specfatigue_method_find(const char *name, dva_spectral_method *out);
/* The names, ", "-separated, into buf; TRUNCATED if buf is too small. */
int dva_specfatigue_method_names(char *buf, size_t size);

/* ---- the fatigue curve ------------------------------------------------ */

/* DVA_STRENGTH_OK when c is usable: S-N line as dva_strength_cycles_to_failure
 * accepts it, endurance_cutoff 0 or 1, Sut > 0, mean finite and < Sut. */
int dva_specfatigue_curve_check(const dva_fatigue_curve *c);

/* Miner damage 1/N of one cycle of amplitude amp_pa about the mean
 * mean_pa (a cycle's own mean; the curve's static mean is added to it):
 * (s_eq / a)^(-1/b) with s_eq = amp / (1 - max(mean, 0) / Sut), 0 at or
 * below Se with the cutoff, +inf (failure) when the total mean >= Sut.
 * Bad input: invalid curve, amp < 0 or not finite, mean not finite. */
int dva_specfatigue_cycle_damage(const dva_fatigue_curve *c, double amp_pa,
                                 double mean_pa, double *damage);

/* ---- spectral damage -------------------------------------------------- */

/* Dirlik's empirical amplitude distribution (Dirlik 1985, eqs. as in
 * Bishop & Sherratt): pdf of Z = amplitude / sqrt(m0),
 * p(Z) = D1/Q e^(-Z/Q) + D2 Z/R^2 e^(-Z^2/(2R^2)) + D3 Z e^(-Z^2/2). */
typedef struct {
    double xm, gamma;        /* mean frequency (m1/m0) sqrt(m2/m4); the
                                irregularity factor m2 / sqrt(m0 m4) */
    double d1, d2, d3, q, r;
    double peak_rate_hz;     /* nu_p = sqrt(m4/m2) / (2 pi), peaks/s */
    int narrow_band;         /* 1: D1 or 1 - R below the fallback threshold,
                                and the damage is the narrow-band one */
} dva_dirlik_coefficients;

/* The coefficients for moments mo (m0 > 0, m2 > 0 and the Cauchy-Schwarz
 * bounds m1^2 <= m0 m2, m2^2 <= m0 m4 within rounding). Bad input
 * otherwise. */
int dva_specfatigue_dirlik_coefficients(const dva_moments *mo,
                                        dva_dirlik_coefficients *out);

/* Dirlik's pdf at z >= 0 (0 for z < 0). */
double dva_specfatigue_dirlik_pdf(const dva_dirlik_coefficients *dc,
                                  double z);

/* Expected damage per second. m0 = 0 (or m2 = 0: no cycles) gives 0.
 * Bad input: NULL, negative or non-finite moments, moments that no PSD
 * has (Dirlik), invalid curve (dva_specfatigue_curve_check). */
int dva_specfatigue_damage_rate(dva_spectral_method m, const dva_moments *mo,
                                const dva_fatigue_curve *c,
                                double *damage_per_s);

/* The factor lambda on the stress (moments scaled by lambda^2, the curve's
 * mean unchanged) whose expected life is exactly life_s seconds:
 * lambda > 1 means the design survives life_s with margin. +inf when the
 * stress does no damage at any level (m0 = 0 or m2 = 0). Solved by
 * Halley's method on log D(e^u) = -log life_s, its first two derivatives
 * in closed form, from the no-cutoff closed form (life_s D(1))^(-1/k),
 * which it equals without cutoff and which lies below the root with one;
 * a step that leaves the bracket found so far is a bisection. Bad input as
 * dva_specfatigue_damage_rate, and life_s <= 0 or not finite. */
int dva_specfatigue_stress_factor(dva_spectral_method m,
                                  const dva_moments *mo,
                                  const dva_fatigue_curve *c, double life_s,
                                  double *factor);

/* The same from a guess start of the factor (an optimiser's last design's:
 * a step of 1e-6 leaves one Halley step to take); start NaN, or not above
 * the no-cutoff closed form, starts from that closed form as above. The
 * root is the same to the solver's tolerance (ln D within 1e-13), not bit
 * for bit. */
int dva_specfatigue_stress_factor_from(dva_spectral_method m,
                                       const dva_moments *mo,
                                       const dva_fatigue_curve *c,
                                       double life_s, double start,
                                       double *factor);

#endif /* DVA_SPECFATIGUE_H */
