#include "dva/report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "dva/optimise.h"
#include "dva/random.h"

#define DEG (180.0 / M_PI)

/* jansson's setters return -1, and drop the value, when the container or
 * the value is NULL: out of memory, or json_string refusing text that is
 * not UTF-8. Each failure is counted in *bad, so that a document missing a
 * field is refused whole instead of written without it. */
void dva_json_set(int *bad, json_t *obj, const char *key, json_t *value)
{
    if (json_object_set_new(obj, key, value) != 0)
        *bad = 1;
}

void dva_json_append(int *bad, json_t *arr, json_t *value)
{
    if (json_array_append_new(arr, value) != 0)
        *bad = 1;
}

json_t *dva_json_finish(json_t *doc, int bad)
{
    if (bad || !doc) {
        json_decref(doc);
        return NULL;
    }
    return doc;
}

json_t *dva_report_real(double v)
{
    if (isinf(v))
        return json_string(v > 0 ? "infinite" : "-infinite");
    return isfinite(v) ? json_real(v) : json_null();
}

/* A number that is meaningful only for beam-form absorbers. */
static json_t *beam_real(const dva_absorber_result *r, double v)
{
    return r->has_beam ? dva_report_real(v) : json_null();
}

static json_t *warnings_json(const char (*warn)[160], int n, int *bad)
{
    json_t *w = json_array();
    for (int k = 0; k < n; k++)
        dva_json_append(bad, w, json_string(warn[k]));
    return w;
}

static json_t *absorber_json(const dva_problem *p,
                             const dva_absorber_result *r, int i, int *bad)
{
    const dva_pendulum *q = &r->pend;
    json_t *o = json_object();
    dva_json_set(bad, o, "name", json_string(p->abs[i].name));
    dva_json_set(bad, o, "mass_kg", json_real(q->mass));
    dva_json_set(bad, o, "arm_m", json_real(q->arm));
    dva_json_set(bad, o, "stiffness_nm_per_rad", json_real(q->stiffness));
    dva_json_set(bad, o, "damping_nms_per_rad", json_real(q->damping));
    dva_json_set(bad, o, "frequency_hz", json_real(r->frequency_hz));
    dva_json_set(bad, o, "angle_peak_deg", json_real(r->angle_peak * DEG));
    dva_json_set(bad, o, "angle_envelope_min_deg",
                        json_real(r->angle_envmin * DEG));
    dva_json_set(bad, o, "beam_frequency_hz", beam_real(r, r->beam_frequency_hz));
    json_t *fb = r->has_beam ? json_array() : json_null();
    for (int k = 0; k < 2 && r->has_beam; k++)
        dva_json_append(bad, fb, dva_report_real(r->fixed_base_hz[k]));
    dva_json_set(bad, o, "fixed_base_frequencies_hz", fb);
    dva_json_set(bad, o, "linearity_error_pct", beam_real(r, r->linearity_error_pct));
    dva_json_set(bad, o, "block_envelope_m", beam_real(r, r->envelope));
    dva_json_set(bad, o, "dunkerley_frequency_hz",
                        beam_real(r, r->dunkerley_frequency_hz));
    dva_json_set(bad, o, "stress_max_mpa", beam_real(r, r->stress_max / 1e6));
    dva_json_set(bad, o, "stress_alt_mpa", beam_real(r, r->stress_alt / 1e6));
    dva_json_set(bad, o, "stress_mean_mpa", beam_real(r, r->stress_mean / 1e6));
    dva_json_set(bad, o, "endurance_limit_mpa",
                        beam_real(r, r->endurance_limit / 1e6));
    dva_json_set(bad, o, "fatigue_sf", beam_real(r, r->fatigue_sf));
    dva_json_set(bad, o, "yield_sf", beam_real(r, r->yield_sf));
    dva_json_set(bad, o, "life_cycles", beam_real(r, r->life_cycles));
    dva_json_set(bad, o, "life_hours", beam_real(r, r->life_hours));
    if (r->random) { /* spectral figures (analysis.h) */
        dva_json_set(bad, o, "angle_rms_deg", dva_report_real(r->angle_rms * DEG));
        dva_json_set(bad, o, "stress_rms_mpa", beam_real(r, r->stress_rms / 1e6));
    }
    if (r->random || dva_problem_is_rainflow(p))
        dva_json_set(bad, o, "damage_per_hour", beam_real(r, r->damage_per_hour));
    if (p->arm.gravity.present) { /* gravity.h: the sag the swing is about */
        dva_json_set(bad, o, "static_deflection_deg",
                     json_real(r->static_angle * DEG));
        dva_json_set(bad, o, "static_stress_mpa",
                     beam_real(r, r->static_stress / 1e6));
    }
    dva_json_set(bad, o, "transient_peak_deg",
                 dva_report_real(r->transient_peak * DEG));
    dva_json_set(bad, o, "transient_yield_sf", beam_real(r, r->transient_yield_sf));
    dva_json_set(bad, o, "warnings", warnings_json(r->warn, r->n_warn, bad));
    return o;
}

static json_t *reals(const double *v, int n, double scale, int *bad)
{
    json_t *a = json_array();
    for (int i = 0; i < n; i++)
        dva_json_append(bad, a, json_real(v[i] * scale));
    return a;
}

static json_t *joint_json(const dva_problem *p, const dva_response *r, int j, int *bad)
{
    json_t *o = json_object();
    dva_json_set(bad, o, "name", json_string(p->arm.seg[j].joint));
    dva_json_set(bad, o, "uncontrolled_peak_deg", json_real(r->peak0[j] * DEG));
    dva_json_set(bad, o, "controlled_peak_deg", json_real(r->peak[j] * DEG));
    dva_json_set(bad, o, "reduction_pct", json_real(r->reduction[j]));
    dva_json_set(bad, o, "uncontrolled_rms_deg", json_real(r->rms0[j] * DEG));
    dva_json_set(bad, o, "controlled_rms_deg", json_real(r->rms[j] * DEG));
    dva_json_set(bad, o, "uncontrolled_envelope_min_deg",
                        json_real(r->envmin0[j] * DEG));
    dva_json_set(bad, o, "controlled_envelope_min_deg",
                        json_real(r->envmin[j] * DEG));
    if (r->random) {
        dva_json_set(bad, o, "uncontrolled_upcrossing_hz", json_real(
            dva_random_upcrossing_hz(r->mom0[j][0], r->mom0[j][2])));
        dva_json_set(bad, o, "controlled_upcrossing_hz", json_real(
            dva_random_upcrossing_hz(r->mom[j][0], r->mom[j][2])));
    }
    return o;
}

/* The excitation's processes: what the peaks and rms figures are of. */
static json_t *processes_json(const dva_excitation *e, int *bad)
{
    json_t *a = json_array();
    for (int k = 0; k < e->n_freq; k++) {
        json_t *o = json_object();
        dva_json_set(bad, o, "frequency_hz", json_real(e->omega[k] / (2 * M_PI)));
        dva_json_set(bad, o, "spectrum", json_string(dva_shape_name(e->shape[k])));
        dva_json_set(bad, o, "bandwidth_hz", json_real(e->bandwidth[k] / (2 * M_PI)));
        dva_json_append(bad, a, o);
    }
    return a;
}

/* Modes as rows: mode j's components over the n coordinates. */
static json_t *modes_json(const double *modes, int n, int *bad)
{
    json_t *all = json_array();
    for (int j = 0; j < n; j++) {
        json_t *m = json_array();
        for (int r = 0; r < n; r++)
            dva_json_append(bad, m, json_real(modes[r * n + j]));
        dva_json_append(bad, all, m);
    }
    return all;
}

json_t *dva_report_absorber_json(const dva_problem *p,
                                 const dva_absorber_result *r, int i)
{
    int bad = 0;
    json_t *o = absorber_json(p, r, i, &bad);
    return dva_json_finish(o, bad);
}

json_t *dva_report_analysis_json(const dva_problem *p, const dva_analysis *a)
{
    const dva_response *r = &a->resp;
    int ok = 0, *bad = &ok;
    json_t *doc = json_object(), *nf = json_object(), *joints = json_array(),
           *abs = json_array();
    dva_json_set(bad, doc, "name", json_string(p->name));
    dva_json_set(bad, doc, "formulation", json_string(p->arm.form->name));
    dva_json_set(bad, doc, "fatigue_method", json_string(p->fatigue_method));
    if (dva_problem_is_rainflow(p)) { /* the synthesised history counted (analysis.c) */
        dva_json_set(bad, doc, "fatigue_duration_s", json_real(p->fatigue_duration_s));
        dva_json_set(bad, doc, "realisation_seed",
                     r->random ? json_integer(1) : json_null());
    }
    dva_json_set(bad, doc, "excitation_hz", reals(a->exc_hz, r->n_freq, 1, bad));
    /* "tone": peaks are sums of harmonic amplitudes; "random": rms is the
     * spectral standard deviation, peak its expected maximum over
     * duration_s (Davenport) */
    dva_json_set(bad, doc, "excitation_kind", json_string(r->random ? "random" : "tone"));
    dva_json_set(bad, doc, "processes", processes_json(&a->sys.exc, bad));
    if (r->random)
        dva_json_set(bad, doc, "random_duration_s", json_real(a->sys.exc.duration));
    dva_json_set(bad, nf, "arm", reals(a->arm_hz, r->n_arm, 1, bad));
    dva_json_set(bad, nf, "controlled", reals(a->ctl_hz, r->n_dof, 1, bad));
    dva_json_set(bad, doc, "natural_frequencies_hz", nf);
    json_t *ms = json_object();
    dva_json_set(bad, ms, "arm", modes_json(a->arm_modes, r->n_arm, bad));
    dva_json_set(bad, ms, "controlled", modes_json(a->ctl_modes, r->n_dof, bad));
    dva_json_set(bad, doc, "mode_shapes", ms); /* M-normalised, rad */
    for (int j = 0; j < r->n_arm; j++)
        dva_json_append(bad, joints, joint_json(p, r, j, bad));
    dva_json_set(bad, doc, "joints", joints);
    for (int i = 0; i < a->sys.n_abs; i++)
        dva_json_append(bad, abs, absorber_json(p, &a->abs[i], i, bad));
    dva_json_set(bad, doc, "absorbers", abs);
    dva_json_set(bad, doc, "warnings", warnings_json(a->warn, a->n_warn, bad));
    return dva_json_finish(doc, ok);
}

static void print_freqs(FILE *out, const char *label, const double *f, int n)
{
    fprintf(out, "  %-12s", label);
    for (int i = 0; i < n; i++)
        fprintf(out, " %9.4f", f[i]);
    fprintf(out, "  Hz\n");
}

static void print_absorber(FILE *out, const dva_problem *p,
                           const dva_absorber_result *r, int i)
{
    const dva_pendulum *q = &r->pend;
    fprintf(out, "  %s on %s at %.4f m: m = %.6g kg, a = %.6g m, k_a = %.6g "
            "N m/rad, c_a = %.6g N m s/rad\n", p->abs[i].name,
            p->arm.seg[q->segment].name, q->position, q->mass, q->arm,
            q->stiffness, q->damping);
    char pk[32], env[32];
    if (r->random)
        fprintf(out, "    own frequency %.4f Hz; angle rms %s deg, expected "
                "maximum %s deg\n", r->frequency_hz,
                dva_report_fixed(env, sizeof env, 0, 3, r->angle_rms * DEG),
                dva_report_fixed(pk, sizeof pk, 0, 3, r->angle_peak * DEG));
    else
        fprintf(out, "    own frequency %.4f Hz; angle peak %s deg, envelope "
                "minimum %s deg\n", r->frequency_hz,
                dva_report_fixed(pk, sizeof pk, 0, 3, r->angle_peak * DEG),
                dva_report_fixed(env, sizeof env, 0, 3, r->angle_envmin * DEG));
    if (p->arm.gravity.present)
        fprintf(out, "    under gravity: static deflection %.3f deg, clamp "
                "stress %.1f MPa (a mean stress)\n", r->static_angle * DEG,
                r->static_stress / 1e6);
    if (r->has_beam) {
        fprintf(out, "    beam mode %.2f Hz, Dunkerley %.4f Hz\n",
                r->beam_frequency_hz, r->dunkerley_frequency_hz);
        fprintf(out, "    as built (FE, fixed base) %.4f and %.2f Hz; linearity "
                "error %.3g %%; block envelope %.2f mm\n", r->fixed_base_hz[0],
                r->fixed_base_hz[1], r->linearity_error_pct, r->envelope * 1e3);
        fprintf(out, "    stress max %.1f MPa, alternating %.1f, mean %.1f; "
                "Se %.1f MPa\n", r->stress_max / 1e6, r->stress_alt / 1e6,
                r->stress_mean / 1e6, r->endurance_limit / 1e6);
        fprintf(out, "    fatigue SF %.3f (%s), yield SF %.3f", r->fatigue_sf,
                p->fatigue_method, r->yield_sf);
        if (dva_problem_is_rainflow(p))
            fprintf(out, "; rainflow over %g s%s: life %.4g h, %.4g damage per "
                    "hour (design life %.4g h)\n", p->fatigue_duration_s,
                    r->random ? " (realisation seed 1)" : "", r->life_hours,
                    r->damage_per_hour, p->design_life_hours);
        else if (r->random && isfinite(r->stress_rms))
            fprintf(out, "; stress rms %.1f MPa, life %.4g h (design life "
                    "%.4g h)\n", r->stress_rms / 1e6, r->life_hours,
                    p->design_life_hours);
        else if (isfinite(r->life_cycles))
            fprintf(out, "; life %.4g cycles = %.4g h at %.3f Hz\n",
                    r->life_cycles, r->life_hours, r->dominant_hz);
        else
            fprintf(out, "; infinite life\n");
    }
    fprintf(out, "    switched on from rest: start-up peak %.3f deg", r->transient_peak * DEG);
    if (r->has_beam)
        fprintf(out, ", yield SF %.3f", r->transient_yield_sf);
    fputc('\n', out);
    for (int k = 0; k < r->n_warn; k++)
        fprintf(out, "    warning: %s\n", r->warn[k]);
}

const char *dva_report_fixed(char *buf, size_t n, int width, int decimals,
                             double v)
{
    int fits = width > 0 ? snprintf(buf, n, "%*.*f", width, decimals, v) <= width
                         : fabs(v) < 1e7 && snprintf(buf, n, "%.*f", decimals, v) > 0;
    if (!fits)
        snprintf(buf, n, "%*.*e", width, decimals, v);
    return buf;
}

/* Random tremor: rms (spectral) and the expected maximum over the
 * duration, each with its reduction. */
static void print_random_joints(FILE *out, const dva_problem *p,
                                const dva_analysis *a)
{
    const dva_response *r = &a->resp;
    const dva_excitation *e = &a->sys.exc;
    fprintf(out, "\nrandom tremor:");
    for (int k = 0; k < e->n_freq; k++)
        fprintf(out, "%s %s %.4f Hz", k ? "," : "", dva_shape_name(e->shape[k]),
                e->omega[k] / (2 * M_PI));
    fprintf(out, "\n  (bandwidths");
    for (int k = 0; k < e->n_freq; k++)
        fprintf(out, " %.4g", e->bandwidth[k] / (2 * M_PI));
    fprintf(out, " Hz; expected maxima over %.4g s)\n", e->duration);
    fprintf(out, "\n  %-10s %28s %11s %28s %9s\n", "joint",
            "rms uncontrolled/controlled", "reduction",
            "expected max unc./contr.", "reduction");
    for (int j = 0; j < r->n_arm; j++)
        fprintf(out, "  %-10s %11.4f / %8.4f deg %9.2f %% %11.4f / %8.4f deg "
                "%7.2f %%\n", p->arm.seg[j].joint, r->rms0[j] * DEG,
                r->rms[j] * DEG, 100 * (1 - r->rms[j] / r->rms0[j]),
                r->peak0[j] * DEG, r->peak[j] * DEG, r->reduction[j]);
}

void dva_report_analysis_text(const dva_problem *p, const dva_analysis *a,
                              FILE *out)
{
    const dva_response *r = &a->resp;
    fprintf(out, "%s (%s formulation)\n", p->name, p->arm.form->name);
    if (p->description[0])
        fprintf(out, "  %s\n", p->description);
    fprintf(out, "\nexcitation frequencies:");
    for (int k = 0; k < r->n_freq; k++)
        fprintf(out, " %.4f", a->exc_hz[k]);
    fprintf(out, " Hz\n\nnatural frequencies\n");
    print_freqs(out, "arm", a->arm_hz, r->n_arm);
    print_freqs(out, "controlled", a->ctl_hz, r->n_dof);
    fprintf(out, "\n  arm mode shapes (M-normalised, rad):\n");
    for (int j = 0; j < r->n_arm; j++) {
        fprintf(out, "    mode %d:", j + 1);
        for (int k = 0; k < r->n_arm; k++)
            fprintf(out, " %s %+.4f", p->arm.seg[k].joint, a->arm_modes[k * r->n_arm + j]);
        fprintf(out, "\n");
    }
    if (r->random)
        print_random_joints(out, p, a);
    else {
        fprintf(out, "\n  %-12s %14s %14s %11s\n", "joint", "uncontrolled",
                "controlled", "reduction");
        for (int j = 0; j < r->n_arm; j++) {
            char a0[32], a1[32];
            fprintf(out, "  %-12s %s deg %s deg %9.2f %%\n", p->arm.seg[j].joint,
                    dva_report_fixed(a0, sizeof a0, 10, 4, r->peak0[j] * DEG),
                    dva_report_fixed(a1, sizeof a1, 10, 4, r->peak[j] * DEG),
                    r->reduction[j]);
        }
    }
    if (a->sys.n_abs)
        fprintf(out, "\nabsorbers\n");
    for (int i = 0; i < a->sys.n_abs; i++)
        print_absorber(out, p, &a->abs[i], i);
    if (a->n_warn)
        fprintf(out, "\nproblem\n");
    for (int k = 0; k < a->n_warn; k++)
        fprintf(out, "    warning: %s\n", a->warn[k]);
}

/* ---- simulate ---------------------------------------------------------- */

static void set_deg(int *bad, json_t *o, const char *key, double rad)
{
    dva_json_set(bad, o, key, dva_report_real(rad * DEG));
}

/* prefix + the window figures of one DOF. */
static void dof_json(int *bad, json_t *o, const char *prefix,
                     const dva_td_dof_summary *d)
{
    static const char *const keys[] = {"peak_deg", "local_peak_min_deg",
        "local_peak_max_deg", "rms_deg", "transient_peak_deg",
        "steady_peak_deg"};
    const double v[] = {d->peak, d->lpk_min, d->lpk_max, d->rms,
                        d->transient_peak, d->steady_peak};
    char key[64];
    for (size_t k = 0; k < sizeof keys / sizeof *keys; k++) {
        snprintf(key, sizeof key, "%s%s", prefix, keys[k]);
        set_deg(bad, o, key, v[k]);
    }
}

static json_t *sim_joint_json(const dva_problem *p, const dva_td_summary *s,
                              int j, int *bad)
{
    json_t *o = json_object();
    dva_json_set(bad, o, "name", json_string(p->arm.seg[j].joint));
    dof_json(bad, o, "uncontrolled_", &s->arm[j]);
    dof_json(bad, o, "controlled_", &s->ctl[j]);
    dva_json_set(bad, o, "reduction_pct", dva_report_real(s->reduction[j]));
    return o;
}

static json_t *sim_absorber_json(const dva_problem *p, const dva_td_summary *s,
                                 int i, int *bad)
{
    const dva_td_dof_summary *d = &s->ctl[s->n_arm + i];
    json_t *o = json_object();
    dva_json_set(bad, o, "name", json_string(p->abs[i].name));
    set_deg(bad, o, "angle_peak_deg", d->peak);
    set_deg(bad, o, "local_peak_min_deg", d->lpk_min);
    set_deg(bad, o, "local_peak_max_deg", d->lpk_max);
    set_deg(bad, o, "rms_deg", d->rms);
    set_deg(bad, o, "steady_peak_deg", d->steady_peak);
    set_deg(bad, o, "transient_peak_deg", d->transient_peak);
    dva_json_set(bad, o, "transient_peak_time_s",
                        dva_report_real(d->transient_time));
    dva_json_set(bad, o, "transient_ratio", dva_report_real(d->transient_ratio));
    return o;
}

json_t *dva_report_simulate_json(const dva_problem *p, const dva_td_options *o,
                                 const dva_td_summary *s)
{
    json_t *doc = json_object(), *win = json_array(), *joints = json_array(),
           *abs = json_array();
    int failed = 0, *bad = &failed;
    dva_json_set(bad, doc, "name", json_string(p->name));
    dva_json_set(bad, doc, "method", json_string(dva_td_method_name(o->method)));
    dva_json_set(bad, doc, "duration_s", json_real(o->duration_s));
    dva_json_set(bad, doc, "rate_hz", json_real(o->rate_hz));
    dva_json_set(bad, doc, "ramp_s", json_real(o->ramp_s));
    dva_json_set(bad, doc, "realisation_seed", dva_problem_is_random(p)
                 ? json_integer((json_int_t)o->seed) : json_null());
    dva_json_append(bad, win, json_real(s->t0));
    dva_json_append(bad, win, json_real(s->t1));
    dva_json_set(bad, doc, "window_s", win);
    for (int j = 0; j < s->n_arm; j++)
        dva_json_append(bad, joints, sim_joint_json(p, s, j, bad));
    dva_json_set(bad, doc, "joints", joints);
    for (int i = 0; i < s->n_dof - s->n_arm; i++)
        dva_json_append(bad, abs, sim_absorber_json(p, s, i, bad));
    dva_json_set(bad, doc, "absorbers", abs);
    return dva_json_finish(doc, failed);
}

void dva_report_simulate_text(const dva_problem *p, const dva_td_options *o,
                              const dva_td_summary *s, FILE *out)
{
    fprintf(out, "%s: from rest, %g s at %g Hz (%s%s), window %g to %g s\n\n",
            p->name, o->duration_s, o->rate_hz, dva_td_method_name(o->method),
            o->ramp_s > 0 ? ", ramped" : "", s->t0, s->t1);
    if (dva_problem_is_random(p))
        fprintf(out, "random tremor: one realisation, seed %lu; the start-up "
                "figures are this realisation's, steady is the expected "
                "maximum over %g s\n\n", o->seed, p->random_duration);
    fprintf(out, "  %-12s %13s %13s %10s   %s\n", "joint", "uncontrolled",
            "controlled", "reduction", "local peaks (controlled)");
    for (int j = 0; j < s->n_arm; j++)
        fprintf(out, "  %-12s %9.4f deg %9.4f deg %8.2f %%   %.4f to %.4f deg\n",
                p->arm.seg[j].joint, s->arm[j].peak * DEG, s->ctl[j].peak * DEG,
                s->reduction[j], s->ctl[j].lpk_min * DEG, s->ctl[j].lpk_max * DEG);
    if (s->n_dof > s->n_arm)
        fprintf(out, "\n  %-12s %10s %22s %10s   %s\n", "absorber", "peak",
                "local peaks", "steady", "start-up peak");
    for (int i = 0; i < s->n_dof - s->n_arm; i++) {
        const dva_td_dof_summary *d = &s->ctl[s->n_arm + i];
        fprintf(out, "  %-12s %6.3f deg %7.3f to %7.3f deg %6.3f deg   %.3f deg "
                "at %.3f s (%.3f x steady)\n", p->abs[i].name, d->peak * DEG,
                d->lpk_min * DEG, d->lpk_max * DEG, d->steady_peak * DEG,
                d->transient_peak * DEG, d->transient_time, d->transient_ratio);
    }
}

int dva_report_active(double c)
{
    return c > -1e-5;
}

/* The design variables at x; with fr (dva_free_range, may be NULL), each
 * one's free stretch ([lo, hi], or null where the design fixes it). */
static json_t *variables_json(const dva_problem *p, const double *x,
                              const dva_free_range *fr, int *bad)
{
    json_t *a = json_array();
    for (int i = 0; i < p->opt.n_var; i++) {
        json_t *v = json_object();
        dva_json_set(bad, v, "absorber",
                            json_string(p->abs[p->opt.var[i].absorber].name));
        dva_json_set(bad, v, "key", json_string(p->opt.var[i].key));
        dva_json_set(bad, v, "value", json_real(x[i]));
        if (fr && fr[i].free) {
            json_t *s = json_array();
            dva_json_append(bad, s, json_real(fr[i].lo));
            dva_json_append(bad, s, json_real(fr[i].hi));
            dva_json_set(bad, v, "free_range", s);
        } else if (fr)
            dva_json_set(bad, v, "free_range", json_null());
        dva_json_append(bad, a, v);
    }
    return a;
}

static json_t *best_json(const dva_problem *p, const dva_opt_result *r,
                         const dva_problem *bp, const dva_analysis *a,
                         const double *c, int *bad)
{
    const dva_start_result *b = &r->starts[r->best];
    json_t *o = json_object(), *joints = json_array(), *abs = json_array(),
           *act = json_array();
    int wrist = dva_problem_joint(p, "wrist");
    dva_json_set(bad, o, "wrist_reduction_pct", wrist >= 0
        ? json_real(a->resp.reduction[wrist]) : json_null());
    dva_json_set(bad, o, "objective_joint", json_string(p->arm.seg[p->opt.joint].joint));
    dva_json_set(bad, o, "objective", json_real(b->objective));
    dva_json_set(bad, o, "variables",
                 variables_json(p, b->x, r->has_free ? r->free : NULL, bad));
    for (int j = 0; j < a->resp.n_arm; j++)
        dva_json_append(bad, joints, joint_json(bp, &a->resp, j, bad));
    dva_json_set(bad, o, "joints", joints);
    for (int i = 0; i < a->sys.n_abs; i++)
        dva_json_append(bad, abs, absorber_json(bp, &a->abs[i], i, bad));
    dva_json_set(bad, o, "absorbers", abs);
    dva_json_set(bad, o, "added_mass_kg", json_real(dva_optimise_added_mass(bp)));
    for (int k = 0; k < r->n_con; k++)
        if (dva_report_active(c[k]))
            dva_json_append(bad, act, json_string(r->con_name[k]));
    dva_json_set(bad, o, "active_constraints", act);
    dva_json_set(bad, o, "start", json_integer(b->start));
    return o;
}

static json_t *stop_reasons_json(const dva_opt_result *r, int *bad)
{
    json_t *o = json_object();
    for (int s = 0; s < r->n_starts; s++) {
        const char *name = nlopt_result_to_string((nlopt_result)r->starts[s].nlopt_result);
        json_t *n = json_object_get(o, name ? name : "?");
        dva_json_set(bad, o, name ? name : "?",
                            json_integer(n ? json_integer_value(n) + 1 : 1));
    }
    return o;
}

/* The starts that failed (a design they could not evaluate), and why. */
static json_t *start_errors_json(const dva_opt_result *r, int *bad)
{
    json_t *a = json_array();
    for (int s = 0; s < r->n_starts; s++) {
        const dva_start_result *x = &r->starts[s];
        if (!x->error[0])
            continue;
        json_t *o = json_object();
        dva_json_set(bad, o, "start", json_integer(x->start));
        dva_json_set(bad, o, "error", json_string(x->error));
        dva_json_append(bad, a, o);
    }
    return a;
}

json_t *dva_report_optimum_json(const dva_problem *p, const dva_opt_result *r,
                                const dva_problem *bp, const dva_analysis *a,
                                const double *c)
{
    int ok = 0, *bad = &ok;
    json_t *doc = json_object(), *opt = json_array();
    dva_json_set(bad, doc, "name", json_string(p->name));
    dva_json_set(bad, doc, "algorithm", json_string(p->opt.algorithm));
    dva_json_set(bad, doc, "feasible", json_boolean(r->feasible));
    if (!r->feasible)
        dva_json_set(bad, doc, "least_violated", json_string(r->least_violated));
    dva_json_set(bad, doc, "best", best_json(p, r, bp, a, c, bad));
    for (int k = 0; k < r->n_optima; k++) {
        json_t *o = json_object();
        dva_json_set(bad, o, "objective", json_real(r->optima[k].objective));
        dva_json_set(bad, o, "count", json_integer(r->optima[k].count));
        dva_json_set(bad, o, "start", json_integer(r->optima[k].start));
        dva_json_set(bad, o, "variables",
                     variables_json(p, r->optima[k].x, NULL, bad));
        dva_json_append(bad, opt, o);
    }
    dva_json_set(bad, doc, "local_optima", opt);
    dva_json_set(bad, doc, "local_optima_tolerance", json_real(DVA_OPTIMA_TOL));
    dva_json_set(bad, doc, "local_optima_not_kept", json_integer(r->n_optima_dropped));
    dva_json_set(bad, doc, "starts", json_integer(r->n_starts));
    dva_json_set(bad, doc, "evaluations", json_integer(r->evaluations));
    dva_json_set(bad, doc, "seconds", json_real(r->seconds));
    dva_json_set(bad, doc, "stop_reasons", stop_reasons_json(r, bad));
    dva_json_set(bad, doc, "start_errors", start_errors_json(r, bad));
    return dva_json_finish(doc, ok);
}

/* Indented, reals to 17 digits (they read back exactly). */
#define DVA_JSON_FLAGS (JSON_INDENT(2) | JSON_REAL_PRECISION(17))

dva_status dva_report_dump_json(json_t *doc, FILE *out, dva_ctx *ctx)
{
    if (!doc)
        return dva_fail(ctx, DVA_ENOMEM, "the JSON document cannot be built "
                        "(out of memory, or text that is not UTF-8)");
    if (json_dumpf(doc, out, DVA_JSON_FLAGS) != 0
        || fputc('\n', out) == EOF)
        return dva_fail(ctx, DVA_EIO, "cannot write the JSON document");
    return DVA_OK;
}

/* doc as text with a final newline, then released; NULL on OOM. */
static char *take_text(json_t *doc)
{
    char *s = doc ? json_dumps(doc, DVA_JSON_FLAGS) : NULL, *t = NULL;
    json_decref(doc);
    if (s && (t = realloc(s, strlen(s) + 2)))
        strcat(t, "\n");
    else
        free(s);
    return t;
}

char *dva_report_analysis_string(const dva_problem *p, const dva_analysis *a)
{
    return take_text(dva_report_analysis_json(p, a));
}

char *dva_report_optimum_string(const dva_problem *p,
                                const struct dva_opt_result *r,
                                const dva_problem *bp, const dva_analysis *a,
                                const double *c)
{
    return take_text(dva_report_optimum_json(p, r, bp, a, c));
}
