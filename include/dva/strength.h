/*
 * dva/strength.h - fatigue strength (Marin factors, Goodman, S-N line,
 * Miner) and cantilever beam formulas for a dynamic vibration absorber.
 *
 * SI units throughout: Pa, m, kg, s, rad, N. Every function that can fail
 * returns DVA_STRENGTH_OK (0) or a nonzero status and writes its result
 * through out-pointers; on failure the out-pointers are left untouched.
 * No heap allocation, no global mutable state.
 */
#ifndef DVA_STRENGTH_H
#define DVA_STRENGTH_H

#include <stdbool.h>
#include <stddef.h>

/* Status codes. */
enum {
    DVA_STRENGTH_OK = 0,
    DVA_STRENGTH_BAD_INPUT = 1, /* argument out of range, NaN, NULL, unknown name */
    DVA_STRENGTH_TRUNCATED = 2  /* name list did not fit the buffer */
};

/* Load kind for the Marin load factor k_c. */
typedef enum {
    DVA_STRENGTH_LOAD_BENDING = 0,
    DVA_STRENGTH_LOAD_AXIAL = 1,
    DVA_STRENGTH_LOAD_TORSION = 2
} dva_strength_load;

/* Surface-finish row: k_a = a * Sut_MPa^b. */
typedef struct {
    const char *name;
    double a;
    double b;
} dva_strength_surface;

/* Strength inputs of one material. */
typedef struct {
    double sut_pa;            /* ultimate tensile strength */
    double sy_pa;             /* yield strength */
    const char *surface;      /* surface-finish name, e.g. "machined" */
    double reliability;       /* fraction in [0.5, 1), e.g. 0.90 */
    double temperature_c;     /* operating temperature, deg C */
    double endurance_limit_pa; /* > 0 overrides the Marin estimate */
} dva_strength_material;

/* Marin factors and resulting endurance limit. */
typedef struct {
    double se_prime_pa; /* unmodified endurance limit S'e */
    double ka, kb, kc, kd, ke;
    double se_pa;       /* corrected endurance limit Se */
    bool overridden;    /* true: se_pa is the material override, k* = 1 */
} dva_strength_marin;

/* Alternating / mean / maximum stress of a fatigue load case. */
typedef struct {
    double sa_pa;
    double sm_pa;
    double smax_pa;
} dva_strength_stress_state;

/* Fatigue method: stresses at the peak and envelope-minimum angles -> state. */
typedef int (*dva_strength_method_fn)(double sigma_peak_pa,
                                      double sigma_envmin_pa,
                                      dva_strength_stress_state *out);
typedef struct {
    const char *name;
    dva_strength_method_fn fn;
    int ignores_envmin; /* fn never reads sigma_envmin_pa (0: it may) */
} dva_strength_method;

/* Stiffness model: cantilever (E, I, length L, load point a) -> k in N/m;
 * fn is NULL for a model with no closed form ("fe", the finite-element
 * beam that absorber.c builds with beam.h). */
typedef int (*dva_strength_stiffness_fn)(double e_pa, double i_m4,
                                         double length_m, double a_m,
                                         double *k_n_per_m);
typedef struct {
    const char *name;
    dva_strength_stiffness_fn fn;
} dva_strength_stiffness_model;

/* Basquin S-N line Sf = a N^b between 10^3 and 10^6 cycles. */
typedef struct {
    double a_pa;
    double b;
    double se_pa; /* endurance limit (infinite life at or below) */
} dva_strength_sn_line;

/* ---- Marin endurance limit ------------------------------------------- */

/* S'e = 0.5 Sut for Sut <= 1400 MPa, else 700 MPa. Pa. Bad input: Sut <= 0
 * or not finite. */
int dva_strength_endurance_unmodified(double sut_pa, double *se_prime_pa);

/* Number of surface-finish rows, and row i (NULL when i is out of range). */
size_t dva_strength_surface_count(void);
const dva_strength_surface *dva_strength_surface_at(size_t i);

/* Find a surface-finish row by exact name ("ground", "machined",
 * "cold-drawn", "hot-rolled", "as-forged"). Bad input: NULL or unknown. */
int dva_strength_surface_find(const char *name,
                              const dva_strength_surface **out);

/* Write the valid surface names, ", "-separated, NUL-terminated, into buf.
 * TRUNCATED if buf is too small (output still terminated); BAD_INPUT if
 * buf is NULL or size is 0. */
int dva_strength_surface_names(char *buf, size_t size);

/* Surface factor k_a = a Sut_MPa^b (dimensionless). Bad input: surface NULL,
 * Sut <= 0 or not finite. */
int dva_strength_surface_factor(const dva_strength_surface *surface,
                                double sut_pa, double *ka);

/* Equivalent diameter of a non-rotating h x b rectangle in bending,
 * d_e = 0.808 sqrt(h b), m. Bad input: h or b <= 0 or not finite. */
int dva_strength_equivalent_diameter(double h_m, double b_m, double *de_m);

/* Size factor k_b from the (equivalent) diameter in m: 1 up to 7.62 mm,
 * 1.24 d_mm^-0.107 up to 51 mm, 1.51 d_mm^-0.157 up to 254 mm. Bad input:
 * d <= 0, d > 254 mm, not finite. */
int dva_strength_size_factor(double d_m, double *kb);

/* d ln Se of dva_strength_endurance_limit along a step moving h and b by
 * dln_h and dln_b (relative): the size factor's, 0 where k_b is flat, on an
 * override or under axial load (one-sided at the pieces' joins). */
double dva_strength_endurance_log_slope(const dva_strength_material *material,
                                        double h_m, double b_m,
                                        dva_strength_load load, double dln_h,
                                        double dln_b);

/* Load factor k_c: bending 1, axial 0.85, torsion 0.59. Bad input: unknown
 * enum value. */
int dva_strength_load_factor(dva_strength_load load, double *kc);

/* Temperature factor k_d from deg C: 1 at or below 20 C, Shigley polynomial
 * above. Bad input: outside -50..537 C or not finite. */
int dva_strength_temperature_factor(double temperature_c, double *kd);

/* Reliability factor k_e for a reliability fraction in [0.5, 1): table value
 * when within 1e-9 of a table row, else 1 - 0.08 z. Bad input otherwise. */
int dva_strength_reliability_factor(double reliability, double *ke);

/* Corrected endurance limit Se = ka kb kc kd ke S'e (Pa) of a rectangular
 * section h x b (m) under the given load, with every factor. A material
 * endurance_limit_pa > 0 is used as Se directly (factors set to 1). Bad
 * input: any invalid field or argument (Sut is always checked). */
int dva_strength_endurance_limit(const dva_strength_material *material,
                                 double h_m, double b_m,
                                 dva_strength_load load,
                                 dva_strength_marin *out);

/* ---- Stresses and safety factors -------------------------------------- */

/* Second moment of area of a w x t rectangle about its neutral axis,
 * I = w t^3 / 12, m^4. Bad input: w or t <= 0 or not finite. */
int dva_strength_rect_inertia(double width_m, double thickness_m,
                              double *i_m4);

/* Root bending stress sigma = Mr (t/2) / I, Pa, for root moment Mr (N m,
 * e.g. Mr = k_a theta). Bad input: w, t <= 0, Mr not finite. */
int dva_strength_root_stress(double moment_nm, double width_m,
                             double thickness_m, double *sigma_pa);

/* Modified Goodman factor n = 1 / (sa/Se + sm/Sut); +inf if sa = sm = 0.
 * For sm < 0 the compressive branch n = Se/sa is used. Bad input: sa < 0,
 * Se <= 0, Sut <= 0, Se > Sut, NaN. */
int dva_strength_goodman_factor(double sa_pa, double sm_pa, double se_pa,
                                double sut_pa, double *n);

/* Yield factor n_y = Sy / |smax|; +inf if smax = 0. Bad input: Sy <= 0,
 * NaN. */
int dva_strength_yield_factor(double sy_pa, double smax_pa, double *n);

/* Fatigue methods table: "fully-reversed", "gebai2016". */
size_t dva_strength_method_count(void);
const dva_strength_method *dva_strength_method_at(size_t i);
int dva_strength_method_find(const char *name,
                             const dva_strength_method **out);
int dva_strength_method_names(char *buf, size_t size);

/* "fully-reversed": sa = smax = sigma_peak, sm = 0 (envmin ignored).
 * Bad input: sigma_peak < 0 or not finite. */
int dva_strength_method_fully_reversed(double sigma_peak_pa,
                                       double sigma_envmin_pa,
                                       dva_strength_stress_state *out);

/* "gebai2016": smax = sigma_peak, smin = sigma_envmin, sa = (smax-smin)/2,
 * sm = (smax+smin)/2. Bad input: unless 0 <= envmin <= peak, finite. */
int dva_strength_method_gebai2016(double sigma_peak_pa,
                                  double sigma_envmin_pa,
                                  dva_strength_stress_state *out);

/* A static stress (a dead load's, such as a beam's sag under gravity, Pa)
 * added to a load case: on the face it puts in tension the mean and the
 * maximum grow by |static_pa| (a fluctuation's own mean, as gebai2016's,
 * adds on that face in the worst case), the amplitude is unchanged. Bad
 * input: non-finite. */
int dva_strength_add_static_mean(double static_pa,
                                 dva_strength_stress_state *s);

/* ---- S-N life and damage ---------------------------------------------- */

/* Fatigue strength fraction f (at 10^3 cycles) from Sut: 0.9 below 70 kpsi,
 * fit of Shigley Fig. 6-18 up to 200 kpsi, clamped above. Bad input: Sut
 * <= 0 or not finite. */
int dva_strength_fatigue_fraction(double sut_pa, double *f);

/* S-N line through (10^3, f Sut) and (10^6, Se). Bad input: Sut, Se <= 0,
 * f outside (0, 1], or f Sut <= Se. */
int dva_strength_sn_line_from_f(double sut_pa, double se_pa, double f,
                                dva_strength_sn_line *out);

/* As above with f from dva_strength_fatigue_fraction. */
int dva_strength_sn_line_from_sut(double sut_pa, double se_pa,
                                  dva_strength_sn_line *out);

/* Cycles to failure N = (sigma_rev / a)^(1/b); +inf if sigma_rev <= Se.
 * Bad input: sn NULL or invalid, sigma_rev not finite. */
int dva_strength_cycles_to_failure(const dva_strength_sn_line *sn,
                                   double sigma_rev_pa, double *cycles);

/* Life in hours N / (f_hz 3600); +inf if N is +inf. Bad input: N < 0 or
 * NaN, f_hz <= 0 or not finite. */
int dva_strength_life_hours(double cycles, double f_hz, double *hours);

/* Miner damage D = sum n_i / N_i over count entries (N_i = +inf adds 0).
 * Bad input: NULL arrays (count > 0), n_i < 0, N_i <= 0, NaN. */
int dva_strength_miner_damage(const double *applied, const double *to_failure,
                              size_t count, double *damage);

/* Miner failure criterion: true when damage >= 1. */
bool dva_strength_miner_failed(double damage);

/* ---- Cantilever beam formulas ----------------------------------------- */

/* First bending mode of a uniform cantilever, omega = 3.5160
 * sqrt(E I / (m_beam L^3)), rad/s. Bad input: any argument <= 0 or NaN. */
int dva_strength_beam_first_mode(double e_pa, double i_m4, double mass_kg,
                                 double length_m, double *omega_rad_s);

/* Stiffness models table: "euler-bernoulli", "gebai2016", "fe". */
size_t dva_strength_stiffness_count(void);
const dva_strength_stiffness_model *dva_strength_stiffness_at(size_t i);
int dva_strength_stiffness_find(const char *name,
                                const dva_strength_stiffness_model **out);
int dva_strength_stiffness_names(char *buf, size_t size);

/* "euler-bernoulli": load / deflection at the load point, k = 3EI/a^3, N/m.
 * Bad input: E, I <= 0, a outside (0, 3L) (a > L is continued), NaN. */
int dva_strength_stiffness_euler_bernoulli(double e_pa, double i_m4,
                                           double length_m, double a_m,
                                           double *k_n_per_m);

/* "gebai2016": load at a / deflection at the tip,
 * k = 6EI / (a^2 (3L - a)), N/m. Bad input as above. */
int dva_strength_stiffness_gebai2016(double e_pa, double i_m4,
                                     double length_m, double a_m,
                                     double *k_n_per_m);

/* Dunkerley combination 1/w^2 = 1/w1^2 + 1/w2^2 (lower bound), same unit
 * as the inputs. Bad input: w1 or w2 <= 0 or NaN. */
int dva_strength_dunkerley(double omega1, double omega2, double *omega);

/* Rayleigh tip-mass cantilever f = sqrt(3EI / ((M + 33/140 m_beam) L^3))
 * / (2 pi), Hz. Bad input: E, I, L <= 0, M or m_beam < 0, M + m_beam = 0. */
int dva_strength_rayleigh_tip_mass_hz(double e_pa, double i_m4,
                                      double tip_mass_kg, double beam_mass_kg,
                                      double length_m, double *f_hz);

#endif /* DVA_STRENGTH_H */
