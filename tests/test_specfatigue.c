/* Unit tests for dva/specfatigue.h. Expected values: per-cycle damage by
 * hand, the narrow-band closed form with libm's tgamma, numerical
 * integrals (GSL QAGIU) of the Rayleigh and Dirlik pdfs times the S-N
 * damage, Dirlik's coefficients recomputed here from the formulas, the
 * moments of a Gaussian band in closed form, and rainflow counts
 * (dva/rainflow.h) of Gaussian histories synthesised here. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_halfcomplex.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_rng.h>

#include "dva/rainflow.h"
#include "dva/specfatigue.h"
#include "testutil.h"

#define PI 3.14159265358979323846
#define MPA 1.0e6

/* a = 1000 MPa, k = -1/b = 4, Se = 200 MPa, Sut = 1200 MPa. */
static dva_fatigue_curve curve(int cutoff, double mean_pa)
{
    return (dva_fatigue_curve){{1000 * MPA, -0.25, 200 * MPA}, cutoff,
                               mean_pa, 1200 * MPA};
}

/* Moments of the one-sided PSD v N(omega; wc, sd) (a Gaussian band of
 * variance v, wc >> sd so nothing lies below 0): the raw moments of a
 * normal distribution, E w = wc, E w^2 = wc^2 + sd^2,
 * E w^4 = wc^4 + 6 wc^2 sd^2 + 3 sd^4. */
static dva_moments gaussian_band(double v, double wc, double sd)
{
    double s2 = sd * sd;
    return (dva_moments){v, v * wc, v * (wc * wc + s2),
                         v * (wc * wc * wc * wc + 6 * wc * wc * s2 +
                              3 * s2 * s2)};
}

/* Two bands, at 1 and 5 Hz, 10 % wide each: a broad process. */
static dva_moments two_peaks(double sigma_pa)
{
    dva_moments a = gaussian_band(0.6, 2 * PI, 0.2 * PI);
    dva_moments b = gaussian_band(0.4, 10 * PI, PI);
    double s2 = sigma_pa * sigma_pa;
    return (dva_moments){(a.m0 + b.m0) * s2, (a.m1 + b.m1) * s2,
                         (a.m2 + b.m2) * s2, (a.m4 + b.m4) * s2};
}

/* ---- method table, curve, one cycle ---------------------------------- */

static void test_method_table(void **state)
{
    (void)state;
    dva_spectral_method m = (dva_spectral_method)99;
    assert_int_equal(dva_specfatigue_method_find("narrow-band", &m), 0);
    assert_int_equal(m, DVA_SPECTRAL_NARROW_BAND);
    assert_int_equal(dva_specfatigue_method_find("dirlik", &m), 0);
    assert_int_equal(m, DVA_SPECTRAL_DIRLIK);
    assert_int_not_equal(dva_specfatigue_method_find("Dirlik", &m), 0);
    assert_int_not_equal(dva_specfatigue_method_find(NULL, &m), 0);
    assert_int_equal(m, DVA_SPECTRAL_DIRLIK);
    assert_int_equal(dva_specfatigue_method_count(), 2);
    assert_null(dva_specfatigue_method_at(2));
    char buf[64], tiny[8];
    assert_int_equal(dva_specfatigue_method_names(buf, sizeof buf), 0);
    assert_string_equal(buf, "narrow-band, dirlik");
    assert_int_equal(dva_specfatigue_method_names(tiny, sizeof tiny),
                     DVA_STRENGTH_TRUNCATED);
}

/* By hand, a = 1000 MPa, k = 4: amplitude 500 MPa -> 0.5^4; with a
 * 300 MPa mean (Sut 1200) it counts as 500/0.75; a compressive mean gets
 * no credit; 150 MPa is below Se = 200 MPa (0 with the cutoff). */
static void test_cycle_damage(void **state)
{
    (void)state;
    dva_fatigue_curve c = curve(1, 0.0);
    double d = -1;
    assert_int_equal(dva_specfatigue_cycle_damage(&c, 500 * MPA, 0, &d), 0);
    tu_assert_rel(d, 0.0625, 1e-14, "no mean");
    assert_int_equal(dva_specfatigue_cycle_damage(&c, 500 * MPA, 300 * MPA, &d), 0);
    tu_assert_rel(d, pow(0.5 / 0.75, 4), 1e-14, "Goodman");
    assert_int_equal(dva_specfatigue_cycle_damage(&c, 500 * MPA, -300 * MPA, &d), 0);
    tu_assert_rel(d, 0.0625, 1e-14, "compressive mean");
    assert_int_equal(dva_specfatigue_cycle_damage(&c, 150 * MPA, 0, &d), 0);
    tu_assert_close(d, 0.0, 0.0, "below Se");
    /* the Goodman amplitude, not the raw one, meets the cutoff */
    assert_int_equal(dva_specfatigue_cycle_damage(&c, 180 * MPA, 300 * MPA, &d), 0);
    tu_assert_rel(d, pow(0.24, 4), 1e-14, "lifted over Se");
    c.endurance_cutoff = 0;
    assert_int_equal(dva_specfatigue_cycle_damage(&c, 150 * MPA, 0, &d), 0);
    tu_assert_rel(d, pow(0.15, 4), 1e-14, "Basquin extended");
    c.mean_pa = 1000 * MPA; /* 1000 + 200 = Sut: failure */
    assert_int_equal(dva_specfatigue_cycle_damage(&c, 1 * MPA, 200 * MPA, &d), 0);
    assert_true(isinf(d));
}

/* ---- narrow band ----------------------------------------------------- */

static void test_narrow_band_closed_form(void **state)
{
    (void)state;
    dva_moments mo = gaussian_band(1.0, 2 * PI * 5, 2 * PI * 0.5);
    double s2 = 150 * MPA * 150 * MPA;
    mo.m0 *= s2; mo.m1 *= s2; mo.m2 *= s2; mo.m4 *= s2;
    dva_fatigue_curve c = curve(0, 0.0);
    double d = -1, k = 4.0;
    double nu0 = sqrt(mo.m2 / mo.m0) / (2 * PI);
    assert_int_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_NARROW_BAND, &mo, &c, &d), 0);
    tu_assert_rel(d, nu0 * pow(sqrt(2 * mo.m0) / c.sn.a_pa, k) *
                         tgamma(1 + k / 2), 1e-12, "Miles");
    /* a mean scales a by (1 - mean/Sut): D grows by its k-th power */
    dva_fatigue_curve cm = curve(0, 300 * MPA);
    double dm;
    assert_int_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_NARROW_BAND, &mo, &cm, &dm), 0);
    tu_assert_rel(dm, d / pow(0.75, k), 1e-12, "mean");
}

/* The integrand of the expected damage per cycle over amplitude s:
 * pdf(s) times the S-N damage of the Goodman amplitude, by hand. */
typedef struct {
    const dva_fatigue_curve *c;
    double sigma;                 /* sqrt(m0) */
    const dva_dirlik_coefficients *dk; /* NULL: Rayleigh */
} integrand_par;

static double sn_damage(const dva_fatigue_curve *c, double s)
{
    double seq = s / (1.0 - fmax(c->mean_pa, 0.0) / c->sut_pa);
    if (c->endurance_cutoff && seq <= c->sn.se_pa)
        return 0.0;
    return pow(seq / c->sn.a_pa, -1.0 / c->sn.b);
}

/* over z = s / sigma */
static double damage_integrand(double z, void *vp)
{
    const integrand_par *p = vp;
    double pdf = p->dk ? dva_specfatigue_dirlik_pdf(p->dk, z)
                       : z * exp(-0.5 * z * z);
    return pdf * sn_damage(p->c, p->sigma * z);
}

static double pdf_only(double z, void *vp)
{
    return dva_specfatigue_dirlik_pdf(vp, z);
}

/* integral from z0 to infinity, relative 1e-10 */
static double qagiu(double (*f)(double, void *), void *par, double z0)
{
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(1000);
    assert_non_null(w);
    gsl_function fn = {f, par};
    double r, err;
    assert_int_equal(gsl_integration_qagiu(&fn, z0, 0.0, 1e-10, 1000, w, &r, &err), GSL_SUCCESS);
    gsl_integration_workspace_free(w);
    return r;
}

/* ---- Dirlik ---------------------------------------------------------- */

/* The coefficients from the formulas (Dirlik 1985; Bishop & Sherratt),
 * typed in again here. */
static void test_dirlik_coefficients(void **state)
{
    (void)state;
    dva_moments mo = two_peaks(1.0);
    double xm = mo.m1 / mo.m0 * sqrt(mo.m2 / mo.m4);
    double g = mo.m2 / sqrt(mo.m0 * mo.m4);
    double d1 = 2 * (xm - g * g) / (1 + g * g);
    double r = (g - xm - d1 * d1) / (1 - g - d1 + d1 * d1);
    double d2 = (1 - g - d1 + d1 * d1) / (1 - r);
    double d3 = 1 - d1 - d2;
    double q = 1.25 * (g - d3 - d2 * r) / d1;
    dva_dirlik_coefficients dk;
    assert_int_equal(dva_specfatigue_dirlik_coefficients(&mo, &dk), 0);
    assert_int_equal(dk.narrow_band, 0);
    tu_assert_rel(dk.gamma, g, 1e-14, "gamma");
    tu_assert_rel(dk.xm, xm, 1e-14, "xm");
    tu_assert_rel(dk.d1, d1, 1e-12, "D1");
    tu_assert_rel(dk.d2, d2, 1e-12, "D2");
    tu_assert_rel(dk.d3, d3, 1e-12, "D3");
    tu_assert_rel(dk.q, q, 1e-12, "Q");
    tu_assert_rel(dk.r, r, 1e-12, "R");
    tu_assert_rel(dk.peak_rate_hz, sqrt(mo.m4 / mo.m2) / (2 * PI), 1e-14, "nu_p");
    /* a broad process: well away from the narrow-band limit */
    assert_true(g < 0.7 && d1 > 0.1 && d2 > 0.1 && d3 > 0.1);
    /* the pdf is a density */
    tu_assert_rel(qagiu(pdf_only, &dk, 0.0), 1.0, 1e-9, "pdf integrates to 1");
}

/* The expected damage rate by quadrature: the cycle rate (nu0 for the
 * Rayleigh, nu_p for Dirlik) times the QAGIU integral of the amplitude
 * pdf times the S-N damage, from the cutoff Se (1 - mean/Sut) up. */
static double damage_by_integral(dva_spectral_method m, const dva_moments *mo,
                                 const dva_fatigue_curve *c)
{
    dva_dirlik_coefficients dk;
    assert_int_equal(dva_specfatigue_dirlik_coefficients(mo, &dk), 0);
    double sigma = sqrt(mo->m0);
    int dirlik = m == DVA_SPECTRAL_DIRLIK;
    integrand_par p = {c, sigma, dirlik ? &dk : NULL};
    double z0 = c->endurance_cutoff
                    ? c->sn.se_pa * (1 - fmax(c->mean_pa, 0) / c->sut_pa) / sigma
                    : 0.0;
    double rate = dirlik ? sqrt(mo->m4 / mo->m2) : sqrt(mo->m2 / mo->m0);
    return rate / (2 * PI) * qagiu(damage_integrand, &p, z0);
}

/* Both methods against their integrals, with and without the cutoff and
 * a mean, at stresses below, near and above Se (200 MPa). */
static void test_damage_against_integral(void **state)
{
    (void)state;
    const double sig[] = {60 * MPA, 150 * MPA, 400 * MPA};
    for (int m = 0; m <= 1; m++) {
        for (size_t i = 0; i < 3; i++) {
            for (int cut = 0; cut <= 1; cut++) {
                for (int mean = 0; mean <= 1; mean++) {
                    dva_moments mo = two_peaks(sig[i]);
                    dva_fatigue_curve c = curve(cut, mean ? 250 * MPA : 0.0);
                    double d;
                    assert_int_equal(dva_specfatigue_damage_rate((dva_spectral_method)m, &mo, &c, &d), 0);
                    tu_assert_rel(d, damage_by_integral((dva_spectral_method)m, &mo, &c),
                                  1e-8, "damage vs integral");
                }
            }
        }
    }
}

/* A Gaussian band of relative width e: as e -> 0, gamma -> 1 and Dirlik's
 * damage tends to the narrow-band one; below the fallback threshold it is
 * the narrow-band one exactly, and just above it within 1e-5 (no jump). */
static void test_dirlik_narrow_band_limit(void **state)
{
    (void)state;
    dva_fatigue_curve c = curve(1, 0.0);
    double prev_gap = HUGE_VAL, last_gap = HUGE_VAL;
    int switched = 0;
    for (double e = 0.2; e > 1e-6; e /= 1.5) {
        dva_moments mo = gaussian_band(150 * MPA * 150 * MPA, 2 * PI * 5,
                                       2 * PI * 5 * e);
        dva_dirlik_coefficients dk;
        double dd, dn;
        assert_int_equal(dva_specfatigue_dirlik_coefficients(&mo, &dk), 0);
        assert_int_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_DIRLIK, &mo, &c, &dd), 0);
        assert_int_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_NARROW_BAND, &mo, &c, &dn), 0);
        double gap = fabs(dd / dn - 1.0);
        if (dk.narrow_band) {
            tu_assert_close(gap, 0.0, 1e-15, "fallback is narrow-band");
            if (!switched)
                tu_assert_close(last_gap, 0.0, 1e-5, "continuous at the switch");
            switched = 1;
        } else {
            assert_false(switched); /* once narrow, narrower stays so */
            assert_true(gap < prev_gap || gap < 1e-6); /* converges */
            prev_gap = gap;
            last_gap = gap;
        }
    }
    assert_true(switched);
}

/* ---- against rainflow of synthesised Gaussian histories -------------- */

/* A zero-mean Gaussian history with one-sided PSD psd(omega), scaled to
 * standard deviation sigma: sum over the FFT lines omega_i = i dw of
 * sqrt(2 S dw) cos(omega_i t + phi_i), phases uniform from a seeded
 * generator, summed by GSL's inverse real FFT (halfcomplex line i holds
 * (A_i/2) e^(i phi_i)). The moments of the same lines go to *mo. */
static double *synthesise(double (*psd)(double), size_t n, double dt,
                          double sigma, unsigned long seed, dva_moments *mo)
{
    double *x = calloc(n, sizeof *x);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    assert_true(x && r);
    gsl_rng_set(r, seed);
    double dw = 2 * PI / (n * dt);
    dva_moments m = {0};
    for (size_t i = 1; i < n / 2; i++) {
        double w = i * dw, s = psd(w) * dw, ph = 2 * PI * gsl_rng_uniform(r);
        double half = 0.5 * sqrt(2 * s);
        x[i] = half * cos(ph);
        x[n - i] = half * sin(ph);
        m.m0 += s; m.m1 += w * s; m.m2 += w * w * s; m.m4 += w * w * w * w * s;
    }
    gsl_rng_free(r);
    assert_int_equal(gsl_fft_halfcomplex_radix2_backward(x, 1, n), GSL_SUCCESS);
    double scale = sigma / sqrt(m.m0), var = 0.0;
    for (size_t i = 0; i < n; i++) {
        x[i] *= scale;
        var += x[i] * x[i] / (double)n;
    }
    double s2 = scale * scale;
    *mo = (dva_moments){m.m0 * s2, m.m1 * s2, m.m2 * s2, m.m4 * s2};
    tu_assert_rel(var, mo->m0, 1e-9, "Parseval"); /* the synthesis is right */
    return x;
}

static double band(double w, double wc, double sd)
{
    return exp(-0.5 * (w - wc) * (w - wc) / (sd * sd));
}
/* 1 Hz, 5 % wide */
static double narrow_psd(double w) { return band(w, 2 * PI, 0.05 * 2 * PI); }
/* 1 Hz and 5 Hz peaks, 5 % wide each, the second half as tall */
static double broad_psd(double w)
{
    return narrow_psd(w) + 0.5 * band(w, 10 * PI, 0.05 * 10 * PI);
}

/* Rainflow damage per second of the history (k = 3, no cutoff: every
 * cycle counts, so the comparison does not hinge on a few near Se). */
static double rainflow_rate(const double *x, size_t n, double dt,
                            const dva_fatigue_curve *c)
{
    double *work = malloc(n * sizeof *work);
    dva_rainflow_cycle *cy = malloc(n * sizeof *cy);
    assert_true(work && cy);
    size_t nc;
    double d;
    assert_int_equal(dva_rainflow_count(x, n, work, cy, n, &nc), 0);
    assert_int_equal(dva_rainflow_damage(cy, nc, c, &d), 0);
    free(work);
    free(cy);
    return d / (n * dt);
}

/* Narrow band (6500 cycles, 40 samples a period): both methods within 6 %
 * of the count, the seeds' scatter being about 2 %. Broad two-peak
 * (gamma 0.85; 6500 cycles, 40 samples a period of the 5 Hz peak):
 * Dirlik within 10 % (it reads 4 % low for these seeds), narrow-band
 * conservative, by more than 10 %. */
static void test_against_rainflow(void **state)
{
    (void)state;
    dva_fatigue_curve c = {{1000 * MPA, -1.0 / 3.0, 50 * MPA}, 0, 0.0,
                           1e30};
    const size_t n = 1u << 18;
    for (unsigned long seed = 1; seed <= 2; seed++) {
        dva_moments mo;
        double dn, dd;
        double *x = synthesise(narrow_psd, n, 0.025, 100 * MPA, seed, &mo);
        double rf = rainflow_rate(x, n, 0.025, &c);
        free(x);
        assert_int_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_NARROW_BAND, &mo, &c, &dn), 0);
        assert_int_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_DIRLIK, &mo, &c, &dd), 0);
        tu_assert_rel(dn, rf, 0.06, "narrow band vs rainflow");
        tu_assert_rel(dd, rf, 0.06, "Dirlik (narrow) vs rainflow");

        x = synthesise(broad_psd, n, 0.005, 100 * MPA, seed, &mo);
        rf = rainflow_rate(x, n, 0.005, &c);
        free(x);
        assert_int_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_NARROW_BAND, &mo, &c, &dn), 0);
        assert_int_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_DIRLIK, &mo, &c, &dd), 0);
        tu_assert_rel(dd, rf, 0.10, "Dirlik (broad) vs rainflow");
        assert_true(dn >= 1.10 * rf);
        assert_true(dn > dd);
    }
}

/* ---- stress factor --------------------------------------------------- */

static double damage_at(dva_spectral_method m, dva_moments mo,
                        const dva_fatigue_curve *c, double lambda)
{
    double l2 = lambda * lambda, d;
    mo.m0 *= l2; mo.m1 *= l2; mo.m2 *= l2; mo.m4 *= l2;
    assert_int_equal(dva_specfatigue_damage_rate(m, &mo, c, &d), 0);
    return d;
}

/* The factor meets the life exactly (round trip), and without the cutoff
 * it is the closed form (life D(1))^(-1/k), D scaling as lambda^k. */
static void test_stress_factor(void **state)
{
    (void)state;
    const dva_spectral_method ms[] = {DVA_SPECTRAL_NARROW_BAND, DVA_SPECTRAL_DIRLIK};
    const double lives[] = {1e3, 3.6e6, 1e9}; /* s */
    for (size_t i = 0; i < 2; i++) {
        for (size_t j = 0; j < 3; j++) {
            for (int cut = 0; cut <= 1; cut++) {
                for (int mean = 0; mean <= 1; mean++) {
                    dva_moments mo = two_peaks(120 * MPA);
                    dva_fatigue_curve c = curve(cut, mean ? 250 * MPA : 0.0);
                    double lam = -1;
                    assert_int_equal(dva_specfatigue_stress_factor(ms[i], &mo, &c, lives[j], &lam), 0);
                    assert_true(isfinite(lam) && lam > 0);
                    tu_assert_rel(damage_at(ms[i], mo, &c, lam) * lives[j], 1.0,
                                  1e-10, "round trip");
                    if (!cut)
                        tu_assert_rel(lam, pow(lives[j] * damage_at(ms[i], mo, &c, 1.0),
                                               -0.25), 1e-12, "closed form");
                }
            }
        }
    }
    /* lambda > 1 when the design outlives the target: the life at
     * lambda = 1 times 0.5 needs a larger stress */
    dva_moments mo = two_peaks(120 * MPA);
    dva_fatigue_curve c = curve(1, 0.0);
    double life1 = 1.0 / damage_at(DVA_SPECTRAL_DIRLIK, mo, &c, 1.0), lam;
    assert_int_equal(dva_specfatigue_stress_factor(DVA_SPECTRAL_DIRLIK, &mo, &c, life1, &lam), 0);
    tu_assert_rel(lam, 1.0, 1e-11, "own life gives 1");
    assert_int_equal(dva_specfatigue_stress_factor(DVA_SPECTRAL_DIRLIK, &mo, &c, 0.5 * life1, &lam), 0);
    assert_true(lam > 1.0);
    /* zero stress: +inf */
    dva_moments zero = {0};
    assert_int_equal(dva_specfatigue_stress_factor(DVA_SPECTRAL_DIRLIK, &zero, &c, 1e6, &lam), 0);
    assert_true(isinf(lam) && lam > 0);
}

/* From a start (an optimiser's last design's factor) the factor is the
 * cold solve's to 1e-13, whether the start is near or far, above or below
 * the root, or no start at all (NaN, 0, negative, below the no-cutoff
 * closed form); without the cutoff it is that closed form bit for bit. */
static void test_stress_factor_from_start(void **state)
{
    (void)state;
    const double starts[] = {1.000001, 0.999999, 1.3, 0.7, 50.0, 1e-3, 0.0,
                             -2.0, NAN, HUGE_VAL};
    for (int cut = 0; cut <= 1; cut++)
        for (int m = 0; m <= 1; m++) {
            dva_moments mo = two_peaks(120 * MPA);
            dva_fatigue_curve c = curve(cut, 250 * MPA);
            double cold, from;
            assert_int_equal(dva_specfatigue_stress_factor((dva_spectral_method)m,
                                                           &mo, &c, 3.6e6, &cold), 0);
            for (size_t k = 0; k < sizeof starts / sizeof starts[0]; k++) {
                assert_int_equal(dva_specfatigue_stress_factor_from(
                                     (dva_spectral_method)m, &mo, &c, 3.6e6,
                                     starts[k] * cold, &from), 0);
                if (cut)
                    tu_assert_rel(from, cold, 1e-13, "from a start");
                else
                    assert_true(from == cold); /* the closed form */
            }
        }
    /* a start below Se's underflow still finds the root */
    dva_moments mo = two_peaks(1 * MPA);
    dva_fatigue_curve c = curve(1, 0.0);
    double cold, from;
    assert_int_equal(dva_specfatigue_stress_factor(DVA_SPECTRAL_DIRLIK, &mo, &c, 1e12, &cold), 0);
    assert_int_equal(dva_specfatigue_stress_factor_from(DVA_SPECTRAL_DIRLIK, &mo, &c, 1e12,
                                                        3.0 * cold, &from), 0);
    tu_assert_rel(from, cold, 1e-13, "from a start, underflow below");
}

/* A stress far below Se (1 MPa against 200): the damage underflows at
 * lambda = 1 and at the no-cutoff start, yet the factor is found. */
static void test_stress_factor_underflow(void **state)
{
    (void)state;
    dva_moments mo = two_peaks(1 * MPA);
    dva_fatigue_curve c = curve(1, 0.0);
    double d = -1, lam;
    assert_int_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_NARROW_BAND, &mo, &c, &d), 0);
    tu_assert_close(d, 0.0, 0.0, "underflow is 0");
    for (int m = 0; m <= 1; m++) {
        assert_int_equal(dva_specfatigue_stress_factor((dva_spectral_method)m, &mo, &c, 1e12, &lam), 0);
        assert_true(lam > 10.0);
        tu_assert_rel(damage_at((dva_spectral_method)m, mo, &c, lam) * 1e12, 1.0, 1e-10,
                      "round trip from underflow");
    }
}

/* ---- bad input ------------------------------------------------------- */

static void test_bad_input(void **state)
{
    (void)state;
    dva_moments good = two_peaks(100 * MPA);
    dva_fatigue_curve c = curve(1, 0.0);
    double d = 42.0, lam = 43.0;
    const dva_spectral_method dl = DVA_SPECTRAL_DIRLIK;
    dva_moments bad = good;
    bad.m0 = -1.0;
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &bad, &c, &d), 0);
    bad = good;
    bad.m2 = NAN;
    assert_int_not_equal(dva_specfatigue_damage_rate(DVA_SPECTRAL_NARROW_BAND, &bad, &c, &d), 0);
    bad = good;
    bad.m4 = HUGE_VAL;
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &bad, &c, &d), 0);
    bad = good;
    bad.m4 = 0.5 * good.m2 * good.m2 / good.m0; /* m2^2 > m0 m4: no PSD */
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &bad, &c, &d), 0);
    bad = good;
    bad.m1 = 2.0 * sqrt(good.m0 * good.m2); /* m1^2 > m0 m2 */
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &bad, &c, &d), 0);
    assert_int_not_equal(dva_specfatigue_damage_rate((dva_spectral_method)7, &good, &c, &d), 0);
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, NULL, &c, &d), 0);
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &good, NULL, &d), 0);
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &good, &c, NULL), 0);

    dva_fatigue_curve bc = c;
    bc.sn.b = 0.0;
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &good, &bc, &d), 0);
    bc = c;
    bc.sn.a_pa = -1.0;
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &good, &bc, &d), 0);
    bc = c;
    bc.endurance_cutoff = -1;
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &good, &bc, &d), 0);
    bc = c;
    bc.mean_pa = bc.sut_pa; /* mean >= Sut */
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &good, &bc, &d), 0);
    bc = c;
    bc.sut_pa = 0.0;
    assert_int_not_equal(dva_specfatigue_damage_rate(dl, &good, &bc, &d), 0);
    tu_assert_close(d, 42.0, 0.0, "damage untouched");

    assert_int_not_equal(dva_specfatigue_stress_factor(dl, &good, &c, 0.0, &lam), 0);
    assert_int_not_equal(dva_specfatigue_stress_factor(dl, &good, &c, HUGE_VAL, &lam), 0);
    assert_int_not_equal(dva_specfatigue_stress_factor(dl, &good, &c, NAN, &lam), 0);
    assert_int_not_equal(dva_specfatigue_stress_factor(dl, &good, &bc, 1e6, &lam), 0);
    bad = good;
    bad.m0 = -1.0;
    assert_int_not_equal(dva_specfatigue_stress_factor(dl, &bad, &c, 1e6, &lam), 0);
    tu_assert_close(lam, 43.0, 0.0, "factor untouched");

    dva_dirlik_coefficients dk = {.d1 = 5.0};
    dva_moments zero = {0};
    assert_int_not_equal(dva_specfatigue_dirlik_coefficients(&zero, &dk), 0);
    tu_assert_close(dk.d1, 5.0, 0.0, "coefficients untouched");
    double cd = 9.0;
    assert_int_not_equal(dva_specfatigue_cycle_damage(&c, -1.0, 0.0, &cd), 0);
    assert_int_not_equal(dva_specfatigue_cycle_damage(&c, 1.0, NAN, &cd), 0);
    tu_assert_close(cd, 9.0, 0.0, "cycle damage untouched");
}

/* m0 = 0 (and m2 = 0: a static stress, no cycles) do no damage. */
static void test_zero_stress(void **state)
{
    (void)state;
    dva_fatigue_curve c = curve(0, 0.0);
    dva_moments zero = {0}, still = {1e14, 0, 0, 0};
    double d = -1;
    for (int m = 0; m <= 1; m++) {
        assert_int_equal(dva_specfatigue_damage_rate((dva_spectral_method)m, &zero, &c, &d), 0);
        tu_assert_close(d, 0.0, 0.0, "m0 = 0");
        d = -1;
        assert_int_equal(dva_specfatigue_damage_rate((dva_spectral_method)m, &still, &c, &d), 0);
        tu_assert_close(d, 0.0, 0.0, "m2 = 0");
    }
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_method_table),
        cmocka_unit_test(test_cycle_damage),
        cmocka_unit_test(test_narrow_band_closed_form),
        cmocka_unit_test(test_dirlik_coefficients),
        cmocka_unit_test(test_damage_against_integral),
        cmocka_unit_test(test_dirlik_narrow_band_limit),
        cmocka_unit_test(test_against_rainflow),
        cmocka_unit_test(test_stress_factor),
        cmocka_unit_test(test_stress_factor_underflow),
        cmocka_unit_test(test_stress_factor_from_start),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_zero_stress),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
