#include "dva/analysis.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmul.h"
#include "dva/gravity.h"
#include "dva/rainflow.h"
#include "dva/random.h"
#include "dva/specfatigue.h"
#include "dva/strength.h"
#include "dva/synth.h"
#include "dva/timedomain.h"

/* Beam mode below this multiple of the highest excitation frequency breaks
 * the pendulum idealisation (the beam's own dynamics join in). */
#define BEAM_MODE_RATIO_WARN 5.0

/* Count a warning, and word it when asked to (formatting costs more than
 * the rest of an evaluation). */
static void warn(dva_absorber_result *r, int words, const char *fmt, double a,
                 double b)
{
    if (r->n_warn < DVA_MAX_WARNINGS && words)
        snprintf(r->warn[r->n_warn], sizeof r->warn[0], fmt, a, b);
    if (r->n_warn < DVA_MAX_WARNINGS)
        r->n_warn++;
}

/* Plausible SI ranges of the quantities a unit slip usually spoils.
 * Segments: an adult's upper arm, forearm and hand are 0.08-0.4 m and
 * 0.3-3 kg (Winter, Biomechanics and Motor Control of Human Movement, 4th
 * ed., Table 4.1), widened tenfold; joint stiffness tens to hundreds of
 * N m/rad (Gebai 2016 Table 1: 10-180); absorbers worn on a forearm. */
static const struct {
    const char *quantity, *unit;
    double lo, hi;
} plausible[] = {
    {"segment.length", "m", 0.02, 1.0},
    {"segment.mass", "kg", 0.03, 20.0},
    {"segment.inertia", "kg m^2", 1e-6, 1.0},
    {"muscle.stiffness", "N m/rad", 0.1, 5000.0},
    {"beam.length", "m", 0.005, 0.5},
    {"beam.width", "m", 5e-4, 0.1},
    {"beam.thickness", "m", 1e-5, 0.01},
    {"pendulum.mass", "kg", 1e-3, 2.0},
    {"pendulum.arm", "m", 0.005, 0.5},
};

int dva_analysis_plausible(const char *quantity, double *lo, double *hi)
{
    for (size_t k = 0; k < sizeof plausible / sizeof plausible[0]; k++)
        if (strcmp(plausible[k].quantity, quantity) == 0) {
            *lo = plausible[k].lo;
            *hi = plausible[k].hi;
            return 0;
        }
    return -1;
}

/* A warning on out when v (key: where it is in the file) is outside the
 * quantity's plausible range. */
static void check_plausible(dva_analysis *out, const char *key,
                            const char *quantity, double v)
{
    for (size_t k = 0; k < sizeof plausible / sizeof plausible[0]; k++) {
        if (strcmp(plausible[k].quantity, quantity) != 0
            || (v >= plausible[k].lo && v <= plausible[k].hi)
            || out->n_warn >= DVA_MAX_WARNINGS)
            continue;
        snprintf(out->warn[out->n_warn++], sizeof out->warn[0], "%s = %.6g %s "
                 "is outside the plausible %g to %g %s (a unit slip?)", key, v,
                 plausible[k].unit, plausible[k].lo, plausible[k].hi,
                 plausible[k].unit);
    }
}

/* Every value of p that has a plausible range, checked. */
static void plausibility(const dva_problem *p, dva_analysis *out)
{
    char key[160];
    for (int j = 0; j < p->arm.n_segments; j++) {
        const dva_segment *sg = &p->arm.seg[j];
        static const char *const q[] = {"length", "mass", "inertia"};
        const double v[] = {sg->length, sg->mass, sg->inertia};
        for (int k = 0; k < 3; k++) {
            char quantity[32];
            snprintf(key, sizeof key, "arm.segments.%s.%s", sg->name, q[k]);
            snprintf(quantity, sizeof quantity, "segment.%s", q[k]);
            check_plausible(out, key, quantity, v[k]);
        }
    }
    for (int m = 0; m < p->arm.n_muscles; m++) {
        snprintf(key, sizeof key, "arm.muscles.%s.stiffness", p->arm.mus[m].name);
        check_plausible(out, key, "muscle.stiffness", p->arm.mus[m].stiffness);
    }
    for (int i = 0; i < p->n_abs; i++) {
        const dva_absorber *a = &p->abs[i];
        int beam = a->form == DVA_ABSORBER_BEAM;
        static const char *const qb[] = {"beam.length", "beam.width",
                                         "beam.thickness"};
        static const char *const qp[] = {"pendulum.mass", "pendulum.arm"};
        const double vb[] = {a->beam_length, a->beam_width, a->beam_thickness};
        const double vp[] = {a->mass, a->arm};
        for (int k = 0; k < (beam ? 3 : 2); k++) {
            const char *q = beam ? qb[k] : qp[k];
            snprintf(key, sizeof key, "absorbers.%s.%s", a->name, q);
            check_plausible(out, key, q, beam ? vb[k] : vp[k]);
        }
    }
}

/* The swing against the model's small-angle range, and the beam's
 * proportions: thicker than wide bends it about its stiff axis (the width
 * and thickness swapped?); a block wider than the beam at the clamp
 * overhangs it, which the beam model (bending only) does not carry. */
static void validity_warnings(const dva_problem *p, const dva_absorber *a,
                              int words, dva_absorber_result *out)
{
    if (out->angle_peak > p->small_angle)
        warn(out, words, "the swing (%.4g deg) is beyond the small-angle range "
             "of the linear model (%.4g deg, limits.small_angle_deg)",
             out->angle_peak * 180 / M_PI, p->small_angle * 180 / M_PI);
    if (a->form != DVA_ABSORBER_BEAM)
        return;
    if (a->beam_thickness > a->beam_width)
        warn(out, words, "the beam is thicker (%.4g mm) than it is wide (%.4g "
             "mm): width and thickness swapped?", a->beam_thickness * 1e3,
             a->beam_width * 1e3);
    if (a->tip_width > a->beam_width)
        warn(out, words, "the block (%.4g mm wide) is wider than its beam's "
             "clamp (%.4g mm)", a->tip_width * 1e3, a->beam_width * 1e3);
}

/* Cycles and hours on the Basquin line at the fully reversed stress that
 * Goodman makes equivalent to (sa, sm), sa / (1 - sm/Sut) (Shigley 9th ed.
 * sec. 6-14; sa itself when fully reversed): +inf at or below Se, 0 when
 * the mean reaches Sut, NaN when no S-N line exists (Se >= f Sut). */
static void beam_life(const dva_material *bm, double se,
                      const dva_strength_stress_state *s, dva_absorber_result *r)
{
    dva_strength_sn_line sn;
    r->life_cycles = r->life_hours = NAN;
    if (s->sm_pa >= bm->Sut) {
        r->life_cycles = r->life_hours = 0.0;
        return;
    }
    double s_rev = s->sa_pa / (1.0 - s->sm_pa / bm->Sut);
    if (s_rev <= se) { /* at or below the endurance limit, S-N line or not */
        r->life_cycles = r->life_hours = INFINITY;
        return;
    }
    if (dva_strength_sn_line_from_sut(bm->Sut, se, &sn) == 0
        && dva_strength_cycles_to_failure(&sn, s_rev, &r->life_cycles) == 0)
        dva_strength_life_hours(r->life_cycles, r->dominant_hz, &r->life_hours);
}

/* The beam material as the strength module takes it. */
static dva_strength_material strength_material(const dva_material *bm)
{
    return (dva_strength_material){bm->Sut, bm->Sy, bm->surface,
                                   bm->reliability, bm->temperature_c,
                                   bm->endurance_limit};
}

/* Stresses (eq. 43), Se (eq. 44-45), Goodman (eq. 46), yield (eq. 47) and
 * life. A figure whose formula refuses its inputs stays NaN (reported as
 * null), never a reassuring infinity. */

/* The beam's corrected endurance limit Se (eq. 44-45) in bending; NaN when
 * a Marin factor refuses its input. */
static double beam_endurance(const dva_material *bm, const dva_absorber *a)
{
    dva_strength_material sm = strength_material(bm);
    dva_strength_marin marin = {.se_pa = NAN};
    dva_strength_endurance_limit(&sm, a->beam_thickness, a->beam_width,
                                 DVA_STRENGTH_LOAD_BENDING, &marin);
    return marin.se_pa;
}

double dva_analysis_endurance_log_slope(const dva_problem *p, int i,
                                        double dln_t, double dln_w)
{
    const dva_absorber *a = &p->abs[i];
    dva_strength_material sm = strength_material(&p->mat[a->beam_material]);
    return dva_strength_endurance_log_slope(&sm, a->beam_thickness,
                                            a->beam_width,
                                            DVA_STRENGTH_LOAD_BENDING, dln_t,
                                            dln_w);
}

/* se: the beam's endurance limit (beam_endurance, a design figure). */
static void beam_strength(const dva_problem *p, const dva_absorber *a,
                          double se, int life, dva_absorber_result *r)
{
    const dva_material *bm = &p->mat[a->beam_material];
    dva_strength_stress_state s = {NAN, NAN, NAN};
    const dva_strength_method *method = NULL;
    double k = r->pend.stiffness, sig_pk = NAN, sig_min = NAN;
    r->fatigue_sf = r->yield_sf = NAN;
    if (dva_strength_method_find(dva_problem_is_rainflow(p) ? "fully-reversed"
                                 : p->fatigue_method, &method)
        || dva_strength_root_stress(k * r->angle_peak, a->beam_width,
                                 a->beam_thickness, &sig_pk)
        || dva_strength_root_stress(k * r->angle_envmin, a->beam_width,
                                    a->beam_thickness, &sig_min)
        || method->fn(sig_pk, sig_min, &s)
        || dva_strength_add_static_mean(r->static_stress, &s))
        s = (dva_strength_stress_state){NAN, NAN, NAN};
    r->stress_max = s.smax_pa;
    r->stress_alt = s.sa_pa;
    r->stress_mean = s.sm_pa;
    r->endurance_limit = se;
    dva_strength_goodman_factor(s.sa_pa, s.sm_pa, se, bm->Sut, &r->fatigue_sf);
    dva_strength_yield_factor(bm->Sy, s.smax_pa, &r->yield_sf);
    r->life_cycles = r->life_hours = NAN;
    if (life)
        beam_life(bm, se, &s, r);
}

/* Under random excitation with a spectral method: the clamp stress is
 * k_a theta (t/2)/I, so its moments are the angle's times that factor
 * squared. Fatigue by Dirlik or narrow band on the S-N line with its
 * endurance limit (a cycle at or below Se does no damage, as for a tone);
 * yield at the expected maximum over the design life (Davenport). start:
 * a guess of the fatigue factor (NaN: none). */
static void random_strength(const dva_problem *p, const dva_absorber *a,
                            const double *mom, int life, double start,
                            dva_absorber_result *r)
{
    const dva_material *bm = &p->mat[a->beam_material];
    dva_spectral_method method;
    dva_fatigue_curve curve = {.endurance_cutoff = 1,
                               .mean_pa = r->static_stress, .sut_pa = bm->Sut};
    double s1 = NAN, life_s = p->design_life_hours * 3600.0, rate = NAN;
    r->fatigue_sf = r->yield_sf = r->damage_per_hour = NAN;
    r->life_cycles = r->life_hours = NAN;
    dva_strength_root_stress(r->pend.stiffness, a->beam_width, a->beam_thickness, &s1);
    dva_moments sm_ = {s1 * s1 * mom[0], s1 * s1 * mom[1], s1 * s1 * mom[2],
                       s1 * s1 * mom[3]};
    r->endurance_limit = beam_endurance(bm, a);
    r->stress_rms = r->stress_alt = sqrt(sm_.m0);
    r->stress_mean = r->static_stress;
    r->stress_max = dva_random_expected_max(sm_.m0, sm_.m2, life_s)
                  + r->static_stress;
    dva_strength_yield_factor(bm->Sy, r->stress_max, &r->yield_sf);
    if (dva_specfatigue_method_find(p->fatigue_method, &method)
        || dva_strength_sn_line_from_sut(bm->Sut, r->endurance_limit, &curve.sn))
        return;
    if (life && dva_specfatigue_damage_rate(method, &sm_, &curve, &rate) == 0) {
        r->damage_per_hour = rate * 3600.0;
        r->life_hours = rate > 0 ? 1.0 / r->damage_per_hour : INFINITY;
        r->life_cycles = r->life_hours * 3600.0
                       * dva_random_upcrossing_hz(sm_.m2, sm_.m4);
    }
    dva_specfatigue_stress_factor_from(method, &sm_, &curve, life_s, start,
                                       &r->fatigue_sf);
}

static void beam_mode_warning(dva_absorber_result *out, int words,
                              double top_hz)
{
    if (out->beam_frequency_hz < BEAM_MODE_RATIO_WARN * top_hz)
        warn(out, words, "the beam's own mode (%.4g Hz) is below 5 times the highest "
             "excitation frequency (%.4g Hz): the pendulum idealisation fails",
             out->beam_frequency_hz, top_hz);
}

/* dva_analysis_absorber_beam with a temporary workspace; on failure (out
 * of memory, a failed eigensolver) its figures stay NaN, reported null. */
static void beam_as_built(const dva_problem *p, int i, double top_hz,
                          dva_absorber_result *out)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_beam_workspace *ws = dva_beam_alloc(DVA_BEAM_ELEMENTS,
                                            DVA_BEAM_OVERHANG_ELEMENTS);
    if (ws)
        dva_analysis_absorber_beam(p, i, ws, 1, top_hz, out, &ctx);
    dva_beam_free(ws);
}

/* The pendulum's own frequency about its rest angle: under gravity its
 * stiffness is the potential's curvature there, k + m g a cos(theta0 +
 * psi0) (gravity.h), against the same inertia m a^2 + J. */
static double own_frequency_hz(const dva_problem *p, const dva_pendulum *q,
                               double rest)
{
    const dva_gravity *g = &p->arm.gravity;
    if (!dva_gravity_acts(g))
        return dva_pendulum_frequency_hz(q);
    double V, dV, d2V;
    dva_gravity_pendulum_potential(q->stiffness, q->mass * g->g * q->arm,
                                   dva_gravity_pendulum_theta0(&p->arm, q),
                                   rest, &V, &dV, &d2V);
    dva_pendulum lin = *q;
    lin.stiffness = d2V;
    return dva_pendulum_frequency_hz(&lin);
}

/* Every figure of out zeroed; the warnings' text too only where it will be
 * written (words): the optimiser's judgements count warnings and never
 * read their text, which is 1280 of the result's 1560 bytes. */
static void clear_result(dva_absorber_result *out, int words)
{
    if (words) {
        memset(out, 0, sizeof *out);
        return;
    }
    size_t text = offsetof(dva_absorber_result, warn),
           after = text + sizeof out->warn;
    memset(out, 0, text);
    memset((char *)out + after, 0, sizeof *out - after);
}

static void judge(const dva_problem *p, int i, const dva_pendulum *pend,
                  double angle_peak, double angle_envmin, double dominant_hz,
                  double top_hz, const double *mom, double rest, int words,
                  dva_absorber_result *out)
{
    const dva_absorber *a = &p->abs[i];
    dva_pendulum q = *pend; /* pend may point into *out */
    /* the optimiser's judgement starts the fatigue factor's solve from the
     * last design's (its workspace's out; 0 after dva_objective_forget) */
    double start = !words && out->fatigue_sf > 0 ? out->fatigue_sf : NAN;
    clear_result(out, words);
    out->pend = q;
    out->random = mom != NULL;
    out->angle_rms = mom ? sqrt(mom[0]) : NAN;
    out->stress_rms = out->damage_per_hour = NAN;
    out->frequency_hz = own_frequency_hz(p, &q, rest);
    out->angle_peak = angle_peak;
    out->angle_envmin = angle_envmin;
    out->dominant_hz = dominant_hz;
    out->has_beam = a->form == DVA_ABSORBER_BEAM;
    out->static_angle = rest;
    validity_warnings(p, a, words, out);
    if (!out->has_beam)
        return;
    /* eq. (43) at the static deflection: the beam bends by rest */
    if (rest != 0
        && dva_strength_root_stress(q.stiffness * fabs(rest), a->beam_width,
                                    a->beam_thickness, &out->static_stress))
        out->static_stress = NAN;
    dva_absorber_beam_modes(a, p->mat, out->frequency_hz,
                            &out->beam_frequency_hz, &out->dunkerley_frequency_hz);
    out->fixed_base_hz[0] = out->fixed_base_hz[1] = NAN;
    out->linearity_error_pct = out->envelope = NAN;
    dva_spectral_method method;
    if (mom && (dva_problem_is_rainflow(p)
                || dva_specfatigue_method_find(p->fatigue_method, &method) == 0))
        random_strength(p, a, mom, words, start, out);
    else
        beam_strength(p, a, beam_endurance(&p->mat[a->beam_material], a),
                      words, out);
    if (!dva_absorber_is_fe(a)) /* "fe": its second FE mode, below */
        beam_mode_warning(out, words, top_hz);
    if (words) /* a report, not the optimiser's loop: a workspace of its own */
        beam_as_built(p, i, top_hz, out);
}

/* The analysis's threshold for linearity: the problem's limit or 5 %. */
static double linearity_limit(const dva_problem *p)
{
    const dva_limits *L = &p->opt.limits;
    return L->has_linearity_error_max_pct ? L->linearity_error_max_pct
                                          : DVA_LINEARITY_WARN_PCT;
}

/* The beam as built's swing figures: the elastica at the largest bend
 * (its linearity error and the block's envelope) and their warnings. */
static void beam_swing(const dva_problem *p, const dva_absorber *a,
                       dva_beam_workspace *ws, int words,
                       dva_absorber_result *out)
{
    dva_absorber_deflection d;
    /* under gravity the beam swings about its sag: its largest bend is the
     * static deflection plus the swing (+ 0 without gravity) */
    double bend = out->angle_peak + fabs(out->static_angle),
           lim = linearity_limit(p);
    if (words) /* a report: the exact figures */
        dva_absorber_large_deflection(a, p->mat, ws, bend, &d);
    else
        dva_absorber_large_deflection_bounded(a, p->mat, ws, bend, lim, &d);
    out->linearity_error_pct = d.linearity_error_pct;
    out->envelope = d.envelope;
    if (!d.exact && out->static_angle != 0)
        warn(out, words, "the bend (a swing of %.4g deg on a static "
             "deflection of %.4g deg) is beyond any dead-load elastica (about "
             "55 deg): no beam model holds there",
             out->angle_peak * 180 / M_PI, out->static_angle * 180 / M_PI);
    else if (!d.exact)
        warn(out, words, "the swing (%.4g deg) is beyond what any dead-load "
             "elastica of this beam reaches (about %.3g deg): no beam model holds "
             "there", out->angle_peak * 180 / M_PI, 55.0);
    else if (fabs(d.linearity_error_pct) > lim)
        warn(out, words, "large deflection: at the peak swing the elastica's root "
             "moment or tip rotation differs from linear theory by %.3g %% "
             "(limit %.3g %%)", d.linearity_error_pct, lim);
    if (a->clearance > 0 && d.envelope > a->clearance)
        warn(out, words, "the block sweeps %.4g mm across, beyond its clearance "
             "of %.4g mm", d.envelope * 1e3, a->clearance * 1e3);
}

dva_status dva_analysis_absorber_beam(const dva_problem *p, int i,
                                      dva_beam_workspace *ws, int words,
                                      double top_hz, dva_absorber_result *out,
                                      dva_ctx *ctx)
{
    const dva_absorber *a = &p->abs[i];
    if (a->form != DVA_ABSORBER_BEAM)
        return DVA_OK;
    dva_beam_spec sp;
    dva_beam_modes md;
    dva_absorber_beam_spec(a, p->mat, &sp);
    /* a trial design with the block off the beam (the geometry constraints
     * reject it) has no FE figures */
    dva_ctx quiet;
    dva_ctx_init(&quiet);
    /* the optimiser reads FE figures only of an "fe" beam (its beam mode);
     * of the closed forms they are for the report */
    dva_status st = words || dva_absorber_is_fe(a)
        ? dva_beam_solve(ws, &sp, &md, &quiet) : DVA_EINPUT;
    if (st && st != DVA_EINPUT)
        return dva_fail(ctx, st, "%s: %s", a->name, quiet.msg);
    out->fixed_base_hz[0] = st ? NAN : md.freq_hz[0];
    out->fixed_base_hz[1] = st ? NAN : md.freq_hz[1];
    if (dva_absorber_is_fe(a) && !st) {
        out->beam_frequency_hz = md.freq_hz[1];
        beam_mode_warning(out, words, top_hz);
    }
    beam_swing(p, a, ws, words, out);
    return DVA_OK;
}

void dva_analysis_judge(const dva_problem *p, int i, const dva_pendulum *pend,
                        double angle_peak, double angle_envmin,
                        double dominant_hz, double top_hz,
                        dva_absorber_result *out)
{
    judge(p, i, pend, angle_peak, angle_envmin, dominant_hz, top_hz, NULL, 0.0,
          1, out);
}

/* The swing of absorber i in r, then its figures. */
static void from_response(const dva_problem *p, int i, const dva_pendulum *pend,
                          const dva_response *r, const dva_excitation *e,
                          int words, dva_absorber_result *out)
{
    int dof = r->n_arm + i, kmax = 0;
    double top = 0.0;
    for (int k = 0; k < r->n_freq; k++) { /* |X|^2 compared, no hypot */
        if (cabs2(r->X[k][dof]) > cabs2(r->X[kmax][dof]))
            kmax = k;
        top = fmax(top, e->omega[k]);
    }
    judge(p, i, pend, r->peak[dof], r->envmin[dof], e->omega[kmax] / (2 * M_PI),
          top / (2 * M_PI), r->random ? r->mom[dof] : NULL,
          r->static_angle[i], words, out);
}

void dva_analysis_absorber(const dva_problem *p, int i, const dva_pendulum *pend,
                           const dva_response *r, const dva_excitation *e,
                           dva_absorber_result *out)
{
    from_response(p, i, pend, r, e, 1, out);
}

void dva_analysis_absorber_figures(const dva_problem *p, int i,
                                   const dva_pendulum *pend,
                                   const dva_response *r,
                                   const dva_excitation *e,
                                   dva_absorber_result *out)
{
    from_response(p, i, pend, r, e, 0, out);
}

void dva_analysis_absorber_swing(const dva_problem *p, int i,
                                 double angle_peak, double angle_envmin,
                                 dva_beam_workspace *ws,
                                 dva_absorber_result *out)
{
    const dva_absorber *a = &p->abs[i];
    out->angle_peak = angle_peak;
    out->angle_envmin = angle_envmin;
    if (!out->has_beam || out->random)
        return;
    beam_strength(p, a, out->endurance_limit, 0, out);
    if (ws)
        beam_swing(p, a, ws, 0, out);
}

double dva_analysis_reduction(const dva_response *r, dva_measure m, int j)
{
    if (m != DVA_MEASURE_RMS)
        return r->reduction[j];
    return r->rms0[j] > 0 ? 100.0 * (1.0 - r->rms[j] / r->rms0[j]) : 0.0;
}

const char *dva_measure_label(dva_measure m)
{
    return m == DVA_MEASURE_RMS ? "rms " : "";
}

void dva_analysis_transient(const dva_problem *p, int i, double peak,
                            dva_absorber_result *out)
{
    const dva_absorber *a = &p->abs[i];
    double sigma = NAN;
    out->transient_peak = peak;
    out->transient_yield_sf = NAN;
    if (a->form == DVA_ABSORBER_BEAM
        && dva_strength_root_stress(out->pend.stiffness * peak, a->beam_width,
                                    a->beam_thickness, &sigma) == 0)
        /* the start-up swings about the static deflection */
        dva_strength_yield_factor(p->mat[a->beam_material].Sy,
                                  sigma + out->static_stress,
                                  &out->transient_yield_sf);
}

/* Every absorber's start-up peak from rest, and its figures. A start-up
 * that never settles (an undamped mode) leaves them NaN with a warning: the
 * steady state stands without them. */
static dva_status transients(const dva_problem *p, dva_analysis *out,
                             dva_ctx *ctx)
{
    double peak[DVA_MAX_ABSORBERS], time[DVA_MAX_ABSORBERS];
    const dva_system *s = &out->sys;
    dva_ctx local;
    dva_ctx_init(&local);
    if (s->n_abs == 0)
        return DVA_OK;
    if (s->exc.random) { /* a realisation's start-up (simulate), no figure */
        for (int i = 0; i < s->n_abs; i++)
            dva_analysis_transient(p, i, NAN, &out->abs[i]);
        return DVA_OK;
    }
    dva_timedomain *td = dva_timedomain_create(s->arm.n_segments + s->n_abs, ctx);
    if (!td)
        return ctx->status;
    dva_status st = dva_timedomain_absorber_peaks(td, s, peak, time, &local);
    dva_timedomain_destroy(td);
    for (int i = 0; i < s->n_abs; i++) {
        dva_absorber_result *r = &out->abs[i];
        dva_analysis_transient(p, i, st ? NAN : peak[i], r);
        if (st && r->n_warn < DVA_MAX_WARNINGS)
            snprintf(r->warn[r->n_warn++], sizeof r->warn[0], "no start-up "
                     "peak: %.120s", local.msg);
    }
    return st == DVA_ECOMPUTE ? DVA_OK : st;
}

/* Rainflow on the clamp stress history of absorber i with line
 * coefficients c (Pa): counted, Miner with Goodman per cycle on the S-N
 * line and its endurance cutoff (as beam_life), the factor on the stress
 * for the design life. rel_err: the turning points' accuracy. */
static dva_status rainflow_one(const dva_problem *p, int i,
                               const dva_synth_lines *l,
                               const double complex *c, double rel_err,
                               dva_absorber_result *r, dva_ctx *ctx)
{
    const dva_material *bm = &p->mat[p->abs[i].beam_material];
    dva_fatigue_curve curve = {.endurance_cutoff = 1,
                               .mean_pa = r->static_stress, .sut_pa = bm->Sut};
    double *tp = NULL, *work = NULL, damage, T = p->fatigue_duration_s;
    dva_rainflow_cycle *cyc = NULL;
    size_t n_tp = 0, n_c = 0;
    r->fatigue_sf = r->damage_per_hour = r->life_hours = r->life_cycles = NAN;
    dva_status st = dva_synth_extrema(l->n, l->w, c, T, rel_err, &tp, &n_tp, ctx);
    if (st || dva_strength_sn_line_from_sut(bm->Sut, r->endurance_limit, &curve.sn))
        goto done;
    work = malloc(sizeof *work * (n_tp + 1));
    cyc = malloc(sizeof *cyc * (n_tp + 1));
    if (!work || !cyc) {
        st = dva_fail(ctx, DVA_ENOMEM, "out of memory");
        goto done;
    }
    if (dva_rainflow_count(tp, n_tp, work, cyc, n_tp + 1, &n_c)
        || dva_rainflow_damage(cyc, n_c, &curve, &damage)
        || dva_rainflow_life(damage, T, &r->damage_per_hour, &r->life_hours)
        || dva_rainflow_stress_factor(cyc, n_c, &curve, T,
                                      p->design_life_hours * 3600.0,
                                      &r->fatigue_sf)) {
        st = dva_fail(ctx, DVA_ECOMPUTE, "rainflow: absorber %s: the counted "
                      "history was refused", p->abs[i].name);
        goto done;
    }
    double per_s = 0.0;
    for (size_t k = 0; k < n_c; k++)
        per_s += cyc[k].count / T;
    r->life_cycles = r->life_hours * 3600.0 * per_s;
done:
    free(cyc);
    free(work);
    free(tp);
    return st;
}

/* fatigue.method = rainflow: each beam absorber's steady clamp stress
 * k_a theta(t) (t/2)/I (eq. 43) over fatigue.duration_s, theta the sum
 * of its harmonics (X) or, under random tremor, of the responses to the
 * lines of the seed-1 realisation (synth.h), each solved exactly. */
static dva_status rainflow(const dva_problem *p, dva_eval *ev,
                           dva_analysis *out, dva_ctx *ctx)
{
    const dva_system *s = &out->sys;
    const dva_excitation *e = &s->exc;
    int n = s->arm.n_segments, na = s->n_abs;
    dva_synth_lines l;
    double complex x[DVA_MAX_DOF], *c = NULL;
    dva_status st = dva_synth_lines_make(e, DVA_SYNTH_LINES_FATIGUE, 1, &l, ctx);
    if (!st && !(c = malloc(sizeof *c * (size_t)l.n * (na ? na : 1))))
        st = dva_fail(ctx, DVA_ENOMEM, "out of memory");
    for (int m = 0; !st && m < l.n; m++) {
        int k = l.group[m];
        if (e->shape[k] == DVA_SHAPE_TONE)
            memcpy(x, out->resp.X[k], sizeof x);
        else
            st = dva_eval_solve_last(ev, l.w[m], e->force[k], x, ctx);
        for (int i = 0; i < na; i++) {
            const dva_absorber *a = &p->abs[i];
            double s1 = NAN;
            dva_strength_root_stress(s->pend[i].stiffness, a->beam_width,
                                     a->beam_thickness, &s1);
            c[(size_t)i * l.n + m] = l.a[m] * x[n + i] * s1;
        }
    }
    for (int i = 0; !st && i < na; i++)
        if (out->abs[i].has_beam)
            st = rainflow_one(p, i, &l, c + (size_t)i * l.n,
                              e->random ? 1e-5 : 1e-10, &out->abs[i], ctx);
    free(c);
    dva_synth_lines_free(&l);
    return st;
}

dva_status dva_analysis_run(const dva_problem *p, dva_analysis *out,
                            dva_ctx *ctx)
{
    double M[DVA_MAX_DOF * DVA_MAX_DOF], K[DVA_MAX_DOF * DVA_MAX_DOF],
        C[DVA_MAX_DOF * DVA_MAX_DOF];
    memset(out, 0, offsetof(dva_analysis, sys)); /* sys: dva_problem_system */
    dva_status st = dva_problem_system(p, &out->sys, ctx);
    if (st)
        return st;
    const dva_system *s = &out->sys;
    int n = s->arm.n_segments, nd = n + s->n_abs;
    plausibility(p, out);
    dva_model_arm_matrices(&s->arm, M, K, C, n);
    if ((st = dva_model_natural_frequencies(M, K, n, out->arm_hz,
                                            out->arm_modes, ctx)))
        return st;
    if ((st = dva_gravity_assemble(&s->arm, &s->device, s->pend, s->n_abs,
                                   NULL, NULL, M, K, C, ctx))
        || (st = dva_model_natural_frequencies(M, K, nd, out->ctl_hz,
                                            out->ctl_modes, ctx)))
        return st;
    for (int k = 0; k < s->exc.n_freq; k++)
        out->exc_hz[k] = s->exc.omega[k] / (2 * M_PI);
    dva_eval *ev = dva_eval_create(s, ctx);
    if (!ev)
        return ctx->status;
    st = dva_eval_run(ev, &out->resp, ctx);
    for (int i = 0; !st && i < s->n_abs; i++)
        dva_analysis_absorber(p, i, &s->pend[i], &out->resp, &s->exc,
                              &out->abs[i]);
    if (!st && dva_problem_is_rainflow(p))
        st = rainflow(p, ev, out, ctx);
    dva_eval_destroy(ev);
    return st ? st : transients(p, out, ctx);
}

dva_analysis *dva_analysis_create(void)
{
    dva_analysis *a = malloc(sizeof *a);
    if (a) /* the PSD tables of sys stay untouched: see analysis.h */
        memset(a, 0, offsetof(dva_analysis, sys.exc.tables));
    return a;
}

void dva_analysis_destroy(dva_analysis *a)
{
    free(a);
}
