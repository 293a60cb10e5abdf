/* strength.c - fatigue strength and cantilever formulas (see dva/strength.h).
 * References: Shigley's Mechanical Engineering Design, 9th ed. ("Shigley");
 * Gebai et al. 2016, DVA on a forearm ("Gebai 2016"). */
#include "dva/strength.h"

#include <math.h>
#include <string.h>

#include <gsl/gsl_cdf.h>

#define MPA 1.0e6
#define PA_PER_KPSI 6.894757e6
#define PI 3.14159265358979323846

static bool positive(double x) { return isfinite(x) && x > 0.0; }

/* Append s to buf (capacity size, *len used). Returns false on truncation. */
static bool append(char *buf, size_t size, size_t *len, const char *s)
{
    size_t n = strlen(s);
    size_t room = size - 1 - *len;
    size_t k = n < room ? n : room;
    memcpy(buf + *len, s, k);
    *len += k;
    buf[*len] = '\0';
    return k == n;
}

/* Join names[i] (stride bytes apart) with ", " into buf. */
static int join_names(char *buf, size_t size, const void *rows, size_t count,
                      size_t stride)
{
    if (buf == NULL || size == 0)
        return DVA_STRENGTH_BAD_INPUT;
    size_t len = 0;
    bool ok = true;
    buf[0] = '\0';
    for (size_t i = 0; i < count && ok; i++) {
        const char *name =
            *(const char *const *)((const char *)rows + i * stride);
        ok = (i == 0 || append(buf, size, &len, ", ")) &&
             append(buf, size, &len, name);
    }
    return ok ? DVA_STRENGTH_OK : DVA_STRENGTH_TRUNCATED;
}

/* ---- Marin endurance limit ------------------------------------------- */

/* Shigley eq. (6-8). */
int dva_strength_endurance_unmodified(double sut_pa, double *se_prime_pa)
{
    if (!positive(sut_pa) || se_prime_pa == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    *se_prime_pa = sut_pa <= 1400.0 * MPA ? 0.5 * sut_pa : 700.0 * MPA;
    return DVA_STRENGTH_OK;
}

/* Shigley Table 6-2 (Sut in MPa); cold-drawn shares the machined row. */
static const dva_strength_surface surfaces[] = {
    {"ground", 1.58, -0.085},
    {"machined", 4.51, -0.265},
    {"cold-drawn", 4.51, -0.265},
    {"hot-rolled", 57.7, -0.718},
    {"as-forged", 272.0, -0.995},
};
#define N_SURFACES (sizeof surfaces / sizeof surfaces[0])

size_t dva_strength_surface_count(void) { return N_SURFACES; }

const dva_strength_surface *dva_strength_surface_at(size_t i)
{
    return i < N_SURFACES ? &surfaces[i] : NULL;
}

int dva_strength_surface_find(const char *name,
                              const dva_strength_surface **out)
{
    if (name == NULL || out == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    for (size_t i = 0; i < N_SURFACES; i++) {
        if (strcmp(surfaces[i].name, name) == 0) {
            *out = &surfaces[i];
            return DVA_STRENGTH_OK;
        }
    }
    return DVA_STRENGTH_BAD_INPUT;
}

int dva_strength_surface_names(char *buf, size_t size)
{
    return join_names(buf, size, surfaces, N_SURFACES, sizeof surfaces[0]);
}

/* Shigley eq. (6-19): k_a = a Sut^b, Sut in MPa. */
int dva_strength_surface_factor(const dva_strength_surface *surface,
                                double sut_pa, double *ka)
{
    if (surface == NULL || !positive(sut_pa) || ka == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    /* the last answer per thread: the optimiser asks the same material's
     * factor dozens of times a gradient, and pow was 6 % of it */
    static _Thread_local const dva_strength_surface *last;
    static _Thread_local double last_sut, last_ka;
    if (surface != last || sut_pa != last_sut) {
        last_ka = surface->a * pow(sut_pa / MPA, surface->b);
        last = surface;
        last_sut = sut_pa;
    }
    *ka = last_ka;
    return DVA_STRENGTH_OK;
}

/* Shigley eq. (6-25), Table 6-3: non-rotating rectangle in bending. */
int dva_strength_equivalent_diameter(double h_m, double b_m, double *de_m)
{
    if (!positive(h_m) || !positive(b_m) || de_m == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    *de_m = 0.808 * sqrt(h_m * b_m);
    return DVA_STRENGTH_OK;
}

/* Shigley eq. (6-20), d in mm: k_b = c d^e up to `upto`; no credit below
 * 7.62 mm (0.3 in). */
static const struct {
    double upto, c, e;
} size_law[] = {{7.62, 1.0, 0.0}, {51.0, 1.24, -0.107}, {254.0, 1.51, -0.157}};

/* The piece of eq. (6-20) for d_mm (<= 254). */
static int size_piece(double d_mm)
{
    int k = 0;
    while (d_mm > size_law[k].upto)
        k++;
    return k;
}

int dva_strength_size_factor(double d_m, double *kb)
{
    double d_mm = d_m * 1.0e3;
    if (!positive(d_m) || d_mm > 254.0 || kb == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    int k = size_piece(d_mm);
    *kb = size_law[k].e == 0.0 ? size_law[k].c
                               : size_law[k].c * pow(d_mm, size_law[k].e);
    return DVA_STRENGTH_OK;
}

double dva_strength_endurance_log_slope(const dva_strength_material *material,
                                        double h_m, double b_m,
                                        dva_strength_load load, double dln_h,
                                        double dln_b)
{
    double de;
    if (material->endurance_limit_pa > 0.0 || load == DVA_STRENGTH_LOAD_AXIAL
        || dva_strength_equivalent_diameter(h_m, b_m, &de) || de * 1e3 > 254.0)
        return 0.0;
    /* only k_b moves: k_b ~ d_e^e, d_e ~ sqrt(h b) */
    return size_law[size_piece(de * 1e3)].e * 0.5 * (dln_h + dln_b);
}

/* Shigley eq. (6-26). */
int dva_strength_load_factor(dva_strength_load load, double *kc)
{
    if (kc == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    switch (load) {
    case DVA_STRENGTH_LOAD_BENDING: *kc = 1.0; return DVA_STRENGTH_OK;
    case DVA_STRENGTH_LOAD_AXIAL: *kc = 0.85; return DVA_STRENGTH_OK;
    case DVA_STRENGTH_LOAD_TORSION: *kc = 0.59; return DVA_STRENGTH_OK;
    }
    return DVA_STRENGTH_BAD_INPUT;
}

/* Shigley eq. (6-27), T in deg F (fit valid 70..1000 F); 1 at/below 20 C. */
int dva_strength_temperature_factor(double temperature_c, double *kd)
{
    if (!isfinite(temperature_c) || temperature_c < -50.0 ||
        temperature_c > 537.0 || kd == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    if (temperature_c <= 20.0) {
        *kd = 1.0;
        return DVA_STRENGTH_OK;
    }
    double t = temperature_c * 1.8 + 32.0;
    *kd = 0.975 +
          t * (0.432e-3 + t * (-0.115e-5 + t * (0.104e-8 + t * -0.595e-12)));
    return DVA_STRENGTH_OK;
}

/* Shigley Table 6-5. */
static const struct {
    double reliability;
    double ke;
} reliability_table[] = {
    {0.5, 1.000},      {0.9, 0.897},     {0.95, 0.868},
    {0.99, 0.814},     {0.999, 0.753},   {0.9999, 0.702},
    {0.99999, 0.659},  {0.999999, 0.620},
};

/* Table 6-5 value when listed, else Shigley eq. (6-29) k_e = 1 - 0.08 z_a. */
int dva_strength_reliability_factor(double reliability, double *ke)
{
    if (!isfinite(reliability) || reliability < 0.5 || reliability >= 1.0 ||
        ke == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    size_t n = sizeof reliability_table / sizeof reliability_table[0];
    for (size_t i = 0; i < n; i++) {
        if (fabs(reliability - reliability_table[i].reliability) <= 1e-9) {
            *ke = reliability_table[i].ke;
            return DVA_STRENGTH_OK;
        }
    }
    *ke = 1.0 - 0.08 * gsl_cdf_ugaussian_Pinv(reliability);
    return DVA_STRENGTH_OK;
}

/* All Marin factors of a rectangular section. */
static int marin_factors(const dva_strength_material *m, double h_m,
                         double b_m, dva_strength_load load,
                         dva_strength_marin *r)
{
    const dva_strength_surface *surface;
    double de;
    if (dva_strength_surface_find(m->surface, &surface) ||
        dva_strength_surface_factor(surface, m->sut_pa, &r->ka) ||
        dva_strength_equivalent_diameter(h_m, b_m, &de) ||
        dva_strength_size_factor(de, &r->kb) ||
        dva_strength_load_factor(load, &r->kc) ||
        dva_strength_temperature_factor(m->temperature_c, &r->kd) ||
        dva_strength_reliability_factor(m->reliability, &r->ke) ||
        dva_strength_endurance_unmodified(m->sut_pa, &r->se_prime_pa))
        return DVA_STRENGTH_BAD_INPUT;
    if (load == DVA_STRENGTH_LOAD_AXIAL)
        r->kb = 1.0; /* Shigley 9th ed. eq. (6-21): no size effect in axial */
    return DVA_STRENGTH_OK;
}

/* Shigley eq. (6-18) without k_f (notch handled elsewhere). */
int dva_strength_endurance_limit(const dva_strength_material *material,
                                 double h_m, double b_m,
                                 dva_strength_load load,
                                 dva_strength_marin *out)
{
    if (material == NULL || out == NULL || !positive(material->sut_pa) ||
        isnan(material->endurance_limit_pa))
        return DVA_STRENGTH_BAD_INPUT;
    dva_strength_marin r = {0};
    if (material->endurance_limit_pa > 0.0) {
        if (!isfinite(material->endurance_limit_pa))
            return DVA_STRENGTH_BAD_INPUT;
        r = (dva_strength_marin){material->endurance_limit_pa, 1.0, 1.0, 1.0,
                                 1.0, 1.0, material->endurance_limit_pa, true};
        *out = r;
        return DVA_STRENGTH_OK;
    }
    if (marin_factors(material, h_m, b_m, load, &r))
        return DVA_STRENGTH_BAD_INPUT;
    r.se_pa = r.ka * r.kb * r.kc * r.kd * r.ke * r.se_prime_pa;
    r.overridden = false;
    *out = r;
    return DVA_STRENGTH_OK;
}

/* ---- Stresses and safety factors -------------------------------------- */

int dva_strength_rect_inertia(double width_m, double thickness_m,
                              double *i_m4)
{
    if (!positive(width_m) || !positive(thickness_m) || i_m4 == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    *i_m4 = width_m * thickness_m * thickness_m * thickness_m / 12.0;
    return DVA_STRENGTH_OK;
}

/* Gebai 2016 eq. (43): sigma = Mr (t/2) / I, Mr = k_a theta. */
int dva_strength_root_stress(double moment_nm, double width_m,
                             double thickness_m, double *sigma_pa)
{
    double i;
    if (!isfinite(moment_nm) || sigma_pa == NULL ||
        dva_strength_rect_inertia(width_m, thickness_m, &i))
        return DVA_STRENGTH_BAD_INPUT;
    *sigma_pa = moment_nm * (0.5 * thickness_m) / i;
    return DVA_STRENGTH_OK;
}

/* Modified Goodman, Shigley Sec. 6-12; Gebai 2016 eq. (46). sm < 0 uses the
 * compressive-mean branch sa = Se/n (Shigley Sec. 6-12). */
int dva_strength_goodman_factor(double sa_pa, double sm_pa, double se_pa,
                                double sut_pa, double *n)
{
    if (!isfinite(sa_pa) || sa_pa < 0.0 || !isfinite(sm_pa) ||
        !positive(se_pa) || !positive(sut_pa) || se_pa > sut_pa || n == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    double inv = sa_pa / se_pa + (sm_pa > 0.0 ? sm_pa / sut_pa : 0.0);
    *n = inv > 0.0 ? 1.0 / inv : HUGE_VAL;
    return DVA_STRENGTH_OK;
}

/* Gebai 2016 eq. (47): n_y = Sy / smax. */
int dva_strength_yield_factor(double sy_pa, double smax_pa, double *n)
{
    if (!positive(sy_pa) || !isfinite(smax_pa) || n == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    *n = smax_pa != 0.0 ? sy_pa / fabs(smax_pa) : HUGE_VAL;
    return DVA_STRENGTH_OK;
}

/* Fully reversed bending at the peak angle: sm = 0. */
int dva_strength_method_fully_reversed(double sigma_peak_pa,
                                       double sigma_envmin_pa,
                                       dva_strength_stress_state *out)
{
    (void)sigma_envmin_pa;
    if (!isfinite(sigma_peak_pa) || sigma_peak_pa < 0.0 || out == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    *out = (dva_strength_stress_state){sigma_peak_pa, 0.0, sigma_peak_pa};
    return DVA_STRENGTH_OK;
}

/* Gebai 2016 method: stress cycles between envelope min and peak;
 * sa, sm per Shigley eq. (6-36). */
int dva_strength_method_gebai2016(double sigma_peak_pa,
                                  double sigma_envmin_pa,
                                  dva_strength_stress_state *out)
{
    if (!isfinite(sigma_peak_pa) || !isfinite(sigma_envmin_pa) ||
        sigma_envmin_pa < 0.0 || sigma_envmin_pa > sigma_peak_pa ||
        out == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    *out = (dva_strength_stress_state){
        0.5 * (sigma_peak_pa - sigma_envmin_pa),
        0.5 * (sigma_peak_pa + sigma_envmin_pa), sigma_peak_pa};
    return DVA_STRENGTH_OK;
}

int dva_strength_add_static_mean(double static_pa,
                                 dva_strength_stress_state *s)
{
    if (!isfinite(static_pa) || s == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    s->sm_pa += fabs(static_pa);
    s->smax_pa += fabs(static_pa);
    return DVA_STRENGTH_OK;
}

static const dva_strength_method methods[] = {
    {"fully-reversed", dva_strength_method_fully_reversed, 1},
    {"gebai2016", dva_strength_method_gebai2016, 0},
};
#define N_METHODS (sizeof methods / sizeof methods[0])

size_t dva_strength_method_count(void) { return N_METHODS; }

const dva_strength_method *dva_strength_method_at(size_t i)
{
    return i < N_METHODS ? &methods[i] : NULL;
}

int dva_strength_method_find(const char *name,
                             const dva_strength_method **out)
{
    if (name == NULL || out == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    for (size_t i = 0; i < N_METHODS; i++) {
        if (strcmp(methods[i].name, name) == 0) {
            *out = &methods[i];
            return DVA_STRENGTH_OK;
        }
    }
    return DVA_STRENGTH_BAD_INPUT;
}

int dva_strength_method_names(char *buf, size_t size)
{
    return join_names(buf, size, methods, N_METHODS, sizeof methods[0]);
}

/* ---- S-N life and damage ---------------------------------------------- */

/* Fit of Shigley Fig. 6-18, Sut in kpsi, 70..200 kpsi; 0.9 below. */
int dva_strength_fatigue_fraction(double sut_pa, double *f)
{
    if (!positive(sut_pa) || f == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    double s = sut_pa / PA_PER_KPSI;
    if (s < 70.0) {
        *f = 0.9;
        return DVA_STRENGTH_OK;
    }
    if (s > 200.0)
        s = 200.0;
    *f = 1.06 - 2.8e-3 * s + 6.9e-6 * s * s;
    return DVA_STRENGTH_OK;
}

/* Shigley eqs. (6-13)..(6-15): a = (f Sut)^2 / Se, b = -log10(f Sut/Se)/3. */
int dva_strength_sn_line_from_f(double sut_pa, double se_pa, double f,
                                dva_strength_sn_line *out)
{
    if (!positive(sut_pa) || !positive(se_pa) || !positive(f) || f > 1.0 ||
        f * sut_pa <= se_pa || out == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    double fs = f * sut_pa;
    *out = (dva_strength_sn_line){fs * fs / se_pa, -log10(fs / se_pa) / 3.0,
                                  se_pa};
    return DVA_STRENGTH_OK;
}

int dva_strength_sn_line_from_sut(double sut_pa, double se_pa,
                                  dva_strength_sn_line *out)
{
    double f;
    if (dva_strength_fatigue_fraction(sut_pa, &f))
        return DVA_STRENGTH_BAD_INPUT;
    return dva_strength_sn_line_from_f(sut_pa, se_pa, f, out);
}

/* Shigley eq. (6-16): N = (sigma_rev / a)^(1/b). Above f Sut (N < 10^3) the
 * line is extrapolated as is (low-cycle region, outside its fit range). */
int dva_strength_cycles_to_failure(const dva_strength_sn_line *sn,
                                   double sigma_rev_pa, double *cycles)
{
    if (sn == NULL || !positive(sn->a_pa) || !isfinite(sn->b) ||
        sn->b >= 0.0 || !positive(sn->se_pa) || !isfinite(sigma_rev_pa) ||
        cycles == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    *cycles = sigma_rev_pa <= sn->se_pa
                  ? HUGE_VAL
                  : pow(sigma_rev_pa / sn->a_pa, 1.0 / sn->b);
    return DVA_STRENGTH_OK;
}

int dva_strength_life_hours(double cycles, double f_hz, double *hours)
{
    if (isnan(cycles) || cycles < 0.0 || !positive(f_hz) || hours == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    *hours = isinf(cycles) ? HUGE_VAL : cycles / (f_hz * 3600.0);
    return DVA_STRENGTH_OK;
}

/* Palmgren-Miner rule, Shigley Sec. 6-15: D = sum n_i / N_i. */
int dva_strength_miner_damage(const double *applied, const double *to_failure,
                              size_t count, double *damage)
{
    if (damage == NULL || (count > 0 && (applied == NULL || to_failure == NULL)))
        return DVA_STRENGTH_BAD_INPUT;
    double d = 0.0;
    for (size_t i = 0; i < count; i++) {
        double n = applied[i], nf = to_failure[i];
        if (!isfinite(n) || n < 0.0 || isnan(nf) || nf <= 0.0)
            return DVA_STRENGTH_BAD_INPUT;
        d += isinf(nf) ? 0.0 : n / nf;
    }
    *damage = d;
    return DVA_STRENGTH_OK;
}

bool dva_strength_miner_failed(double damage) { return damage >= 1.0; }

/* ---- Cantilever beam formulas ----------------------------------------- */

/* Gebai 2016 eq. (22): omega = 1.8751^2 sqrt(EI / (m L^3)). */
int dva_strength_beam_first_mode(double e_pa, double i_m4, double mass_kg,
                                 double length_m, double *omega_rad_s)
{
    if (!positive(e_pa) || !positive(i_m4) || !positive(mass_kg) ||
        !positive(length_m) || omega_rad_s == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    double l3 = length_m * length_m * length_m;
    *omega_rad_s = 3.5160 * sqrt(e_pa * i_m4 / (mass_kg * l3));
    return DVA_STRENGTH_OK;
}

/* A load beyond the tip (a > L) lies outside the geometry, which the
 * parser and the optimiser's geometry constraints rule out; the formulas
 * are continued there (see each) so that an optimiser's trial steps see a
 * continuous function rather than a refusal. */
static bool beam_ok(double e_pa, double i_m4, double length_m, double a_m)
{
    return positive(e_pa) && positive(i_m4) && positive(length_m) &&
           positive(a_m);
}

/* Shigley Table A-9-2: deflection at the load y(a) = P a^3 / (3EI). */
int dva_strength_stiffness_euler_bernoulli(double e_pa, double i_m4,
                                           double length_m, double a_m,
                                           double *k_n_per_m)
{
    if (!beam_ok(e_pa, i_m4, length_m, a_m) || k_n_per_m == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    *k_n_per_m = 3.0 * e_pa * i_m4 / (a_m * a_m * a_m);
    return DVA_STRENGTH_OK;
}

/* Gebai 2016 eq. (23): tip deflection P a^2 (3L - a) / (6EI). */
int dva_strength_stiffness_gebai2016(double e_pa, double i_m4,
                                     double length_m, double a_m,
                                     double *k_n_per_m)
{
    if (!beam_ok(e_pa, i_m4, length_m, a_m) || k_n_per_m == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    /* beyond the tip, continued by 3EI/a^3, its value at a = L */
    double tail = a_m <= length_m ? 3.0 * length_m - a_m : 2.0 * a_m;
    *k_n_per_m = 6.0 * e_pa * i_m4 / (a_m * a_m * tail);
    return DVA_STRENGTH_OK;
}

static const dva_strength_stiffness_model stiffness_models[] = {
    {"euler-bernoulli", dva_strength_stiffness_euler_bernoulli},
    {"gebai2016", dva_strength_stiffness_gebai2016},
    /* no closed form: the finite-element beam of beam.h (absorber.c) */
    {"fe", NULL},
};
#define N_STIFFNESS (sizeof stiffness_models / sizeof stiffness_models[0])

size_t dva_strength_stiffness_count(void) { return N_STIFFNESS; }

const dva_strength_stiffness_model *dva_strength_stiffness_at(size_t i)
{
    return i < N_STIFFNESS ? &stiffness_models[i] : NULL;
}

int dva_strength_stiffness_find(const char *name,
                                const dva_strength_stiffness_model **out)
{
    if (name == NULL || out == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    for (size_t i = 0; i < N_STIFFNESS; i++) {
        if (strcmp(stiffness_models[i].name, name) == 0) {
            *out = &stiffness_models[i];
            return DVA_STRENGTH_OK;
        }
    }
    return DVA_STRENGTH_BAD_INPUT;
}

int dva_strength_stiffness_names(char *buf, size_t size)
{
    return join_names(buf, size, stiffness_models, N_STIFFNESS,
                      sizeof stiffness_models[0]);
}

/* Dunkerley, Shigley Sec. 7-6: 1/w^2 = 1/w1^2 + 1/w2^2. */
int dva_strength_dunkerley(double omega1, double omega2, double *omega)
{
    if (!positive(omega1) || !positive(omega2) || omega == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    double inv = 1.0 / (omega1 * omega1) + 1.0 / (omega2 * omega2);
    *omega = 1.0 / sqrt(inv);
    return DVA_STRENGTH_OK;
}

/* Rayleigh: tip mass plus 33/140 of the beam mass on k = 3EI/L^3
 * (Timoshenko, Vibration Problems in Engineering). */
int dva_strength_rayleigh_tip_mass_hz(double e_pa, double i_m4,
                                      double tip_mass_kg, double beam_mass_kg,
                                      double length_m, double *f_hz)
{
    if (!positive(e_pa) || !positive(i_m4) || !positive(length_m) ||
        !isfinite(tip_mass_kg) || tip_mass_kg < 0.0 ||
        !isfinite(beam_mass_kg) || beam_mass_kg < 0.0 || f_hz == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    double m = tip_mass_kg + 33.0 / 140.0 * beam_mass_kg;
    if (!(m > 0.0))
        return DVA_STRENGTH_BAD_INPUT;
    double l3 = length_m * length_m * length_m;
    *f_hz = sqrt(3.0 * e_pa * i_m4 / (m * l3)) / (2.0 * PI);
    return DVA_STRENGTH_OK;
}
