/* specfatigue.c - spectral fatigue damage (see dva/specfatigue.h).
 * References: Miles 1954 (J. Aero. Sci. 21) and Bendat 1964 (NASA CR-33)
 * for the narrow-band Rayleigh damage; Dirlik 1985 (Application of
 * computers in fatigue analysis, PhD thesis, University of Warwick) and
 * Bishop & Sherratt (1989, Proc. IMechE) for Dirlik's distribution;
 * Shigley's Mechanical Engineering Design, 9th ed. ("Shigley") for the
 * S-N line and the modified Goodman correction.
 *
 * Both methods share one form: the damage rate is a cycle rate times a sum
 * of terms w (c sigma / a')^k Gamma(alpha, (s_e / (c sigma))^p), each the
 * expected (s / a')^k over one component of the amplitude distribution
 * (an exponential, p = 1, alpha = 1 + k, or a Rayleigh, p = 2,
 * alpha = 1 + k/2), cut at s_e. It is evaluated in logarithms so that
 * steep S-N lines (large k) neither overflow nor underflow. */
#include "dva/specfatigue.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_gamma.h>

#define PI 3.14159265358979323846
#define SQRT2 1.41421356237309504880

/* Below these D1 and 1 - R, Dirlik's Q and D2 are 0/0 (the narrow-band
 * limit gamma -> 1, where Dirlik's distribution tends to the Rayleigh):
 * the narrow-band form is used. Continuity is checked in
 * tests/test_specfatigue.c. */
#define DIRLIK_NB_D1 1e-6
#define DIRLIK_NB_1MR 1e-6
/* Relative slack on the Cauchy-Schwarz bounds of the moments (rounding
 * in the caller's quadrature). */
#define MOMENT_SLACK 1e-9

static int finite_nonneg(double x) { return isfinite(x) && x >= 0.0; }

/* ---- method table ----------------------------------------------------- */

static const dva_specfatigue_method_row methods[] = {
    {"narrow-band", DVA_SPECTRAL_NARROW_BAND},
    {"dirlik", DVA_SPECTRAL_DIRLIK},
};
#define N_METHODS (sizeof methods / sizeof methods[0])

size_t dva_specfatigue_method_count(void) { return N_METHODS; }

const dva_specfatigue_method_row *dva_specfatigue_method_at(size_t i)
{
    return i < N_METHODS ? &methods[i] : NULL;
}

int dva_specfatigue_method_find(const char *name, dva_spectral_method *out)
{
    if (name == NULL || out == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    for (size_t i = 0; i < N_METHODS; i++) {
        if (strcmp(methods[i].name, name) == 0) {
            *out = methods[i].method;
            return DVA_STRENGTH_OK;
        }
    }
    return DVA_STRENGTH_BAD_INPUT;
}

int dva_specfatigue_method_names(char *buf, size_t size)
{
    if (buf == NULL || size == 0)
        return DVA_STRENGTH_BAD_INPUT;
    size_t len = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < N_METHODS; i++) {
        int n = snprintf(buf + len, size - len, "%s%s", i ? ", " : "",
                         methods[i].name);
        if (n < 0 || (size_t)n >= size - len)
            return DVA_STRENGTH_TRUNCATED;
        len += (size_t)n;
    }
    return DVA_STRENGTH_OK;
}

/* ---- the fatigue curve ------------------------------------------------ */

int dva_specfatigue_curve_check(const dva_fatigue_curve *c)
{
    double n;
    if (c == NULL || dva_strength_cycles_to_failure(&c->sn, c->sn.se_pa, &n) ||
        (c->endurance_cutoff != 0 && c->endurance_cutoff != 1) ||
        !isfinite(c->sut_pa) || c->sut_pa <= 0.0 || !isfinite(c->mean_pa) ||
        c->mean_pa >= c->sut_pa)
        return DVA_STRENGTH_BAD_INPUT;
    return DVA_STRENGTH_OK;
}

/* The modified Goodman line (Shigley sec. 6-12) solved for the
 * equivalent fully reversed amplitude (sec. 6-14):
 * s_eq = s_a / (1 - s_m / Sut); no credit for s_m < 0 (the compressive
 * branch, as in dva_strength_goodman_factor). This returns the divisor. */
static double goodman_divisor(double mean_pa, double sut_pa)
{
    return 1.0 - (mean_pa > 0.0 ? mean_pa / sut_pa : 0.0);
}

int dva_specfatigue_cycle_damage(const dva_fatigue_curve *c, double amp_pa,
                                 double mean_pa, double *damage)
{
    if (dva_specfatigue_curve_check(c) || !finite_nonneg(amp_pa) ||
        !isfinite(mean_pa) || damage == NULL)
        return DVA_STRENGTH_BAD_INPUT;
    double sm = mean_pa + c->mean_pa;
    if (sm >= c->sut_pa) {
        *damage = HUGE_VAL;
        return DVA_STRENGTH_OK;
    }
    double seq = amp_pa / goodman_divisor(sm, c->sut_pa);
    if (c->endurance_cutoff && seq <= c->sn.se_pa) {
        *damage = 0.0;
        return DVA_STRENGTH_OK;
    }
    /* 1/N with N = (s/a)^(1/b), Shigley eq. (6-16) */
    *damage = pow(seq / c->sn.a_pa, -1.0 / c->sn.b);
    return DVA_STRENGTH_OK;
}

/* ---- Dirlik's coefficients -------------------------------------------- */

/* Moments every method can use: finite, >= 0. */
static int moments_ok(const dva_moments *mo)
{
    return mo != NULL && finite_nonneg(mo->m0) && finite_nonneg(mo->m1) &&
           finite_nonneg(mo->m2) && finite_nonneg(mo->m4);
}

/* Dirlik 1985 as quoted by Bishop & Sherratt. */
int dva_specfatigue_dirlik_coefficients(const dva_moments *mo,
                                        dva_dirlik_coefficients *out)
{
    if (!moments_ok(mo) || out == NULL || !(mo->m0 > 0.0) ||
        !(mo->m2 > 0.0) ||
        mo->m1 * mo->m1 > mo->m0 * mo->m2 * (1.0 + MOMENT_SLACK) ||
        mo->m2 * mo->m2 > mo->m0 * mo->m4 * (1.0 + MOMENT_SLACK))
        return DVA_STRENGTH_BAD_INPUT;
    dva_dirlik_coefficients d = {0};
    d.gamma = fmin(mo->m2 / sqrt(mo->m0 * mo->m4), 1.0);
    d.xm = fmin(mo->m1 / mo->m0 * sqrt(mo->m2 / mo->m4), d.gamma);
    d.peak_rate_hz = sqrt(mo->m4 / mo->m2) / (2.0 * PI);
    double g = d.gamma, g2 = g * g;
    d.d1 = 2.0 * (d.xm - g2) / (1.0 + g2);
    double den = 1.0 - g - d.d1 + d.d1 * d.d1;
    d.r = den > 0.0 ? (g - d.xm - d.d1 * d.d1) / den : 1.0;
    if (!(d.d1 >= DIRLIK_NB_D1) || !(1.0 - d.r >= DIRLIK_NB_1MR)) {
        /* narrow-band limit: all weight on the unit Rayleigh */
        d = (dva_dirlik_coefficients){d.xm, g, 0.0, 0.0, 1.0, 1.0, 1.0,
                                      d.peak_rate_hz, 1};
        *out = d;
        return DVA_STRENGTH_OK;
    }
    d.d2 = den / (1.0 - d.r);
    d.d3 = 1.0 - d.d1 - d.d2;
    d.q = 1.25 * (g - d.d3 - d.d2 * d.r) / d.d1;
    if (!(d.q > 0.0) || !(d.d2 >= 0.0) || !(d.d3 >= 0.0) || !isfinite(d.q))
        return DVA_STRENGTH_BAD_INPUT; /* no PSD of ours gets here */
    *out = d;
    return DVA_STRENGTH_OK;
}

double dva_specfatigue_dirlik_pdf(const dva_dirlik_coefficients *dc,
                                  double z)
{
    if (dc == NULL || !(z >= 0.0))
        return 0.0;
    double p = dc->d3 * z * exp(-0.5 * z * z);
    if (dc->d1 > 0.0)
        p += dc->d1 / dc->q * exp(-z / dc->q);
    if (dc->d2 > 0.0 && dc->r != 0.0)
        p += dc->d2 * z / (dc->r * dc->r) *
             exp(-0.5 * z * z / (dc->r * dc->r));
    return p;
}

/* ---- the damage kernel ------------------------------------------------ */

/* One component of the amplitude distribution: weight w, amplitude scale
 * c (amplitude = c sigma y), shape alpha and power p of the cutoff;
 * lg = ln Gamma(alpha), set once by kernel_make. */
typedef struct {
    double w, c, alpha, p, lg;
} component;

/* The damage rate of one stress process as a function of the factor on
 * its stress: cycles/s, sigma = sqrt(m0), the curve's k = -1/b, a' and
 * cutoff amplitude s_e (both through the Goodman divisor). */
typedef struct {
    double rate;
    double sigma;
    double k, a, s_e;
    size_t n;
    component comp[3];
} kernel;

/* ln(w (c sigma lambda / a)^k Gamma(alpha, x)), x the cutoff in this
 * component's gamma variable; -inf when the term is 0 or underflows. With
 * d (not NULL), its first two derivatives in u = ln lambda: x = x1 e^(-p u)
 * moves Q(alpha, x) by x^(alpha-1) e^(-x) / Gamma(alpha) per unit of -x
 * (DLMF 8.8.13), so with E = x^alpha e^(-x) / (Gamma(alpha) Q) the slope
 * is k + p E, and E' = -p E (alpha - x + E). */
static int log_term(const kernel *kn, const component *cp, double u,
                    double *out, double *d)
{
    if (d)
        d[0] = d[1] = 0.0;
    if (!(cp->w > 0.0) || !(cp->c > 0.0)) {
        *out = -HUGE_VAL;
        return DVA_STRENGTH_OK;
    }
    double log_scale = log(cp->c * kn->sigma / kn->a) + u;
    double x = pow(kn->s_e / (cp->c * kn->sigma) * exp(-u), cp->p);
    gsl_sf_result q;
    int st = isinf(x) ? GSL_EUNDRFLW : gsl_sf_gamma_inc_Q_e(cp->alpha, x, &q);
    if (st == GSL_EUNDRFLW || (st == GSL_SUCCESS && q.val <= 0.0)) {
        *out = -HUGE_VAL;
        return DVA_STRENGTH_OK;
    }
    if (st != GSL_SUCCESS)
        return DVA_STRENGTH_BAD_INPUT;
    *out = log(cp->w) + kn->k * log_scale + cp->lg + log(q.val);
    if (d) {
        double e = x > 0.0 ? exp(cp->alpha * log(x) - x - cp->lg - log(q.val))
                           : 0.0;
        d[0] = kn->k + cp->p * e;
        d[1] = -cp->p * cp->p * e * (cp->alpha - x + e);
    }
    return DVA_STRENGTH_OK;
}

/* ln D(lambda = e^u), -inf for no damage; with d (not NULL), its first
 * two derivatives in u: over the terms' shares w_i, f' = sum w_i t_i' and
 * f'' = sum w_i (t_i'' + t_i'^2) - f'^2 (of a log-sum-exp). */
static int kernel_log_damage(const kernel *kn, double u, double *out,
                             double *d)
{
    double t[3], dt[3][2], top = -HUGE_VAL;
    for (size_t i = 0; i < kn->n; i++) {
        if (log_term(kn, &kn->comp[i], u, &t[i], d ? dt[i] : NULL))
            return DVA_STRENGTH_BAD_INPUT;
        top = fmax(top, t[i]);
    }
    if (d)
        d[0] = d[1] = 0.0;
    if (isinf(top) || !(kn->rate > 0.0)) {
        *out = -HUGE_VAL;
        return DVA_STRENGTH_OK;
    }
    double sum = 0.0, s1 = 0.0, s2 = 0.0; /* log-sum-exp */
    for (size_t i = 0; i < kn->n; i++) {
        double e = exp(t[i] - top);
        sum += e;
        if (d) {
            s1 += e * dt[i][0];
            s2 += e * (dt[i][1] + dt[i][0] * dt[i][0]);
        }
    }
    *out = log(kn->rate) + top + log(sum);
    if (d) {
        d[0] = s1 / sum;
        d[1] = s2 / sum - d[0] * d[0];
    }
    return DVA_STRENGTH_OK;
}

/* Miles 1954: Rayleigh amplitudes at the zero up-crossing rate
 * nu0 = sqrt(m2/m0) / (2 pi) (Rice); with Z = s / sigma the pdf is
 * Z e^(-Z^2/2), the Rayleigh component c = sqrt 2. */
static void narrow_band_kernel(const dva_moments *mo, kernel *kn)
{
    kn->rate = sqrt(mo->m2 / mo->m0) / (2.0 * PI);
    kn->n = 1;
    kn->comp[0] = (component){1.0, SQRT2, 1.0 + 0.5 * kn->k, 2.0, 0.0};
}

/* Dirlik 1985 at the peak rate: E[(sigma Z / a)^k] over his pdf is
 * D1 Q^k Gamma(1+k, z_e/Q) + D2 (sqrt2 R)^k Gamma(1+k/2, z_e^2/(2R^2))
 * + D3 sqrt2^k Gamma(1+k/2, z_e^2/2), times (sigma/a)^k. */
static int dirlik_kernel(const dva_moments *mo, kernel *kn)
{
    dva_dirlik_coefficients d;
    if (dva_specfatigue_dirlik_coefficients(mo, &d))
        return DVA_STRENGTH_BAD_INPUT;
    if (d.narrow_band) {
        narrow_band_kernel(mo, kn);
        return DVA_STRENGTH_OK;
    }
    kn->rate = d.peak_rate_hz;
    kn->n = 3;
    kn->comp[0] = (component){d.d1, d.q, 1.0 + kn->k, 1.0, 0.0};
    kn->comp[1] = (component){d.d2, SQRT2 * fabs(d.r), 1.0 + 0.5 * kn->k,
                              2.0, 0.0};
    kn->comp[2] = (component){d.d3, SQRT2, 1.0 + 0.5 * kn->k, 2.0, 0.0};
    return DVA_STRENGTH_OK;
}

/* Validate and build the kernel; *zero set when the process does no
 * damage at any level (no variance or no cycles). */
static int kernel_make(dva_spectral_method m, const dva_moments *mo,
                       const dva_fatigue_curve *c, kernel *kn, int *zero)
{
    if (!moments_ok(mo) || dva_specfatigue_curve_check(c) ||
        (m != DVA_SPECTRAL_NARROW_BAND && m != DVA_SPECTRAL_DIRLIK))
        return DVA_STRENGTH_BAD_INPUT;
    memset(kn, 0, sizeof *kn);
    *zero = !(mo->m0 > 0.0) || !(mo->m2 > 0.0);
    if (*zero)
        return DVA_STRENGTH_OK;
    double div = goodman_divisor(c->mean_pa, c->sut_pa);
    kn->sigma = sqrt(mo->m0);
    kn->k = -1.0 / c->sn.b;
    kn->a = c->sn.a_pa * div;
    kn->s_e = c->endurance_cutoff ? c->sn.se_pa * div : 0.0;
    if (m == DVA_SPECTRAL_DIRLIK) {
        if (dirlik_kernel(mo, kn))
            return DVA_STRENGTH_BAD_INPUT;
    } else {
        narrow_band_kernel(mo, kn);
    }
    for (size_t i = 0; i < kn->n; i++) {
        gsl_sf_result lg;
        if (gsl_sf_lngamma_e(kn->comp[i].alpha, &lg) != GSL_SUCCESS)
            return DVA_STRENGTH_BAD_INPUT;
        kn->comp[i].lg = lg.val;
    }
    return DVA_STRENGTH_OK;
}

int dva_specfatigue_damage_rate(dva_spectral_method m, const dva_moments *mo,
                                const dva_fatigue_curve *c,
                                double *damage_per_s)
{
    kernel kn;
    int zero;
    double logd;
    if (damage_per_s == NULL || kernel_make(m, mo, c, &kn, &zero))
        return DVA_STRENGTH_BAD_INPUT;
    if (zero) {
        *damage_per_s = 0.0;
        return DVA_STRENGTH_OK;
    }
    if (kernel_log_damage(&kn, 0.0, &logd, NULL))
        return DVA_STRENGTH_BAD_INPUT;
    *damage_per_s = exp(logd);
    return DVA_STRENGTH_OK;
}

/* ---- stress factor ---------------------------------------------------- */

/* f(u) = ln D(e^u) + ln life: increasing in u, root where life is met;
 * with d (not NULL) its first two derivatives. */
static int residual(const kernel *kn, double u, double log_life, double *f,
                    double *d)
{
    double logd;
    if (kernel_log_damage(kn, u, &logd, d))
        return DVA_STRENGTH_BAD_INPUT;
    *f = logd + log_life;
    return DVA_STRENGTH_OK;
}

#define BRACKET_STEPS 200 /* e^200 on the stress: beyond any real design */
#define ROOT_STEPS 200
#define ROOT_TOL_U 1e-14
#define ROOT_TOL_F 1e-13

/* Halley's method on f from x (f(x) = fx, derivatives dx) inside the
 * bracket [a, b] (f(a) < 0 < f(b); b may be +inf), which it narrows:
 * cubic convergence where f is smooth (Newton's step where Halley's
 * denominator is not positive). A step that leaves the bracket, or a
 * point where f = -inf (damage underflow) or its slope vanishes, is
 * replaced by a bisection of the bracket, or by a step of 1 in u while no
 * upper end is known. */
static int halley(const kernel *kn, double log_life, double a, double b,
                  double x, double fx, const double *dx, double *root)
{
    double d[2] = {dx[0], dx[1]};
    for (int i = 0; i < BRACKET_STEPS + ROOT_STEPS; i++) {
        double den = 2 * d[0] * d[0] - fx * d[1];
        double next = !isfinite(fx) || !(d[0] > 0.0) ? NAN
                    : den > 0.0 ? x - 2 * fx * d[0] / den : x - fx / d[0];
        if (!(next > a && next < b))
            next = isfinite(b) ? 0.5 * (a + b) : a + 1.0;
        double fn;
        if (residual(kn, next, log_life, &fn, d))
            return DVA_STRENGTH_BAD_INPUT;
        if (fabs(fn) <= ROOT_TOL_F || fabs(next - x) <= ROOT_TOL_U
            || b - a <= ROOT_TOL_U) {
            *root = next;
            return DVA_STRENGTH_OK;
        }
        if (fn > 0.0)
            b = next;
        else
            a = next;
        x = next;
        fx = fn;
    }
    return DVA_STRENGTH_BAD_INPUT;
}

int dva_specfatigue_stress_factor_from(dva_spectral_method m,
                                       const dva_moments *mo,
                                       const dva_fatigue_curve *c,
                                       double life_s, double start,
                                       double *factor)
{
    kernel kn;
    int zero;
    if (factor == NULL || !isfinite(life_s) || !(life_s > 0.0) ||
        kernel_make(m, mo, c, &kn, &zero))
        return DVA_STRENGTH_BAD_INPUT;
    if (zero) {
        *factor = HUGE_VAL;
        return DVA_STRENGTH_OK;
    }
    /* Without the cutoff ln D is ln D(1) + k u: the root is the closed
     * form. The cutoff only removes damage, so that root is a lower end. */
    double log_life = log(life_s), f0, u0, u;
    kernel open = kn;
    open.s_e = 0.0;
    if (residual(&open, 0.0, log_life, &f0, NULL))
        return DVA_STRENGTH_BAD_INPUT;
    u0 = -f0 / kn.k;
    /* Halley from a start above that lower end (the bracket's upper end
     * when it overshoots), else from the lower end itself */
    int from_start = kn.s_e > 0.0 && isfinite(start) && log(start) > u0;
    double a = u0, b = HUGE_VAL, x = from_start ? log(start) : u0, fx, dx[2];
    if (residual(&kn, x, log_life, &fx, dx))
        return DVA_STRENGTH_BAD_INPUT;
    if (from_start ? fabs(fx) <= ROOT_TOL_F : fx >= -ROOT_TOL_F) {
        *factor = from_start ? start : exp(u0);
        return DVA_STRENGTH_OK;
    }
    if (fx > 0.0)
        b = x;
    else
        a = x;
    if (halley(&kn, log_life, a, b, x, fx, dx, &u))
        return DVA_STRENGTH_BAD_INPUT;
    *factor = exp(u);
    return DVA_STRENGTH_OK;
}

int dva_specfatigue_stress_factor(dva_spectral_method m,
                                  const dva_moments *mo,
                                  const dva_fatigue_curve *c, double life_s,
                                  double *factor)
{
    return dva_specfatigue_stress_factor_from(m, mo, c, life_s, NAN, factor);
}
