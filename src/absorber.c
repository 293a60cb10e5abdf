#include "dva/absorber.h"

#include <math.h>
#include <stddef.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <string.h>

/* Numeric design keys by form (any numeric key of an absorber, by path). */
typedef struct {
    const char *key;
    dva_absorber_form form;
    size_t offset;
} field;

#define F(key, form, member) {key, form, offsetof(dva_absorber, member)}
static const field fields[] = {
    F("position", DVA_ABSORBER_PENDULUM, position),
    F("pendulum.mass", DVA_ABSORBER_PENDULUM, mass),
    F("pendulum.arm", DVA_ABSORBER_PENDULUM, arm),
    F("pendulum.stiffness", DVA_ABSORBER_PENDULUM, stiffness),
    F("pendulum.inertia", DVA_ABSORBER_PENDULUM, inertia),
    F("pendulum.beta", DVA_ABSORBER_PENDULUM, beta),
    F("pendulum.damping", DVA_ABSORBER_PENDULUM, damping),
    F("position", DVA_ABSORBER_BEAM, position),
    F("beam.length", DVA_ABSORBER_BEAM, beam_length),
    F("beam.width", DVA_ABSORBER_BEAM, beam_width),
    F("beam.thickness", DVA_ABSORBER_BEAM, beam_thickness),
    F("tip.length", DVA_ABSORBER_BEAM, tip_length),
    F("tip.width", DVA_ABSORBER_BEAM, tip_width),
    F("tip.height", DVA_ABSORBER_BEAM, tip_height),
    F("tip.mass", DVA_ABSORBER_BEAM, tip_mass),
    F("mass_position", DVA_ABSORBER_BEAM, mass_position),
    F("beta", DVA_ABSORBER_BEAM, beta),
    F("damping", DVA_ABSORBER_BEAM, damping),
};
#undef F

double *dva_absorber_field(dva_absorber *abs, const char *key)
{
    for (size_t i = 0; i < sizeof fields / sizeof *fields; i++) {
        const field *f = &fields[i];
        if (f->form != abs->form || strcmp(f->key, key) != 0)
            continue;
        const char *leaf = strrchr(key, '.') ? strrchr(key, '.') + 1 : key;
        if ((strcmp(leaf, "beta") == 0 && !abs->use_beta)
            || (strcmp(leaf, "damping") == 0 && abs->use_beta))
            return NULL;
        if (strcmp(key, "tip.mass") == 0 && abs->tip_material >= 0)
            return NULL;
        if (strncmp(key, "tip.", 4) == 0 && strcmp(key, "tip.length") != 0
            && strcmp(key, "tip.mass") != 0 && abs->tip_material < 0)
            return NULL;
        return (double *)((char *)abs + f->offset);
    }
    return NULL;
}

int dva_absorber_field_damping_only(const char *key)
{
    const char *leaf = strncmp(key, "pendulum.", 9) == 0 ? key + 9 : key;
    return strcmp(leaf, "beta") == 0 || strcmp(leaf, "damping") == 0;
}

const char *dva_absorber_field_names(dva_absorber_form form)
{
    return form == DVA_ABSORBER_PENDULUM
        ? "position, pendulum.mass, pendulum.arm, pendulum.stiffness, "
          "pendulum.inertia, pendulum.beta or pendulum.damping"
        : "position, beam.length, beam.width, beam.thickness, tip.length, "
          "tip.width, tip.height, tip.mass, mass_position, beta or damping";
}

double dva_absorber_tip_mass(const dva_absorber *abs, const dva_material *mats)
{
    if (abs->tip_material < 0)
        return abs->tip_mass;
    return mats[abs->tip_material].density * abs->tip_length * abs->tip_width
         * abs->tip_height;
}

int dva_absorber_is_fe(const dva_absorber *abs)
{
    return abs->form == DVA_ABSORBER_BEAM && abs->stiffness_model->fn == NULL;
}

void dva_absorber_beam_spec(const dva_absorber *abs, const dva_material *mats,
                            dva_beam_spec *out)
{
    const dva_material *bm = &mats[abs->beam_material];
    int dims = abs->tip_material >= 0;
    double m = dva_absorber_tip_mass(abs, mats), h = dims ? abs->tip_height : 0;
    *out = (dva_beam_spec){
        .E = bm->E, .density = bm->density, .length = abs->beam_length,
        .width = abs->beam_width, .thickness = abs->beam_thickness,
        .block_mass = m, .block_length = abs->tip_length,
        .block_inertia = dims ? dva_beam_block_inertia(m, abs->tip_length, h) : 0,
        .block_offset = abs->tip_on_face ? (h + abs->beam_thickness) / 2 : 0,
        .mass_position = abs->mass_position};
}

dva_status dva_absorber_equivalent(const dva_absorber *abs,
                                   const dva_material *mats,
                                   dva_beam_workspace *ws, dva_pendulum *out,
                                   dva_ctx *ctx)
{
    if (!dva_absorber_is_fe(abs)) {
        dva_absorber_pendulum(abs, mats, out);
        return DVA_OK;
    }
    dva_beam_spec sp;
    dva_beam_modes md;
    dva_absorber_beam_spec(abs, mats, &sp);
    dva_ctx quiet;
    dva_ctx_init(&quiet);
    dva_status st = dva_beam_solve(ws, &sp, &md, &quiet);
    if (st == DVA_EINPUT) {
        /* the block over the clamp or off the beam, which the parser and
         * the optimiser's geometry constraints reject: continued by the
         * point mass on 3EI/a^3 so that a trial design stays defined */
        dva_absorber euler = *abs;
        dva_strength_stiffness_find("euler-bernoulli", &euler.stiffness_model);
        dva_absorber_pendulum(&euler, mats, out);
        return DVA_OK;
    }
    if (st)
        return dva_fail(ctx, st, "%s: %s", abs->name, quiet.msg);
    out->segment = abs->segment;
    out->position = abs->position;
    dva_beam_pendulum(&md, out);
    if (abs->point_mass)
        dva_pendulum_fold_inertia(out);
    out->damping = dva_absorber_damping(abs, out->stiffness);
    return DVA_OK;
}

void dva_absorber_pendulum(const dva_absorber *abs, const dva_material *mats,
                           dva_pendulum *out)
{
    out->segment = abs->segment;
    out->position = abs->position;
    if (dva_absorber_is_fe(abs)) {
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        dva_beam_workspace *ws = dva_beam_alloc(DVA_BEAM_ELEMENTS,
                                                DVA_BEAM_OVERHANG_ELEMENTS);
        if (!ws || dva_absorber_equivalent(abs, mats, ws, out, &ctx))
            out->stiffness = out->damping = NAN;
        dva_beam_free(ws);
        return;
    }
    if (abs->form == DVA_ABSORBER_PENDULUM) {
        out->mass = abs->mass;
        out->arm = abs->arm;
        out->stiffness = abs->stiffness;
        out->inertia = abs->inertia;
    } else {
        const dva_material *bm = &mats[abs->beam_material];
        double t = abs->beam_thickness, a = abs->mass_position;
        double Ib = abs->beam_width * t * t * t / 12.0, kx = 0.0;
        out->mass = dva_absorber_tip_mass(abs, mats);
        out->arm = a;
        out->inertia = 0.0;
        /* validated by the parser, so the model cannot refuse */
        abs->stiffness_model->fn(bm->E, Ib, abs->beam_length, a, &kx);
        out->stiffness = kx * a * a; /* eq. (37): k_a = k_x a^2 */
    }
    out->damping = dva_absorber_damping(abs, out->stiffness);
}

double dva_absorber_damping(const dva_absorber *abs, double stiffness)
{
    return abs->use_beta ? abs->beta * stiffness : abs->damping;
}

void dva_pendulum_fold_inertia(dva_pendulum *p)
{
    p->arm = sqrt(p->arm * p->arm + p->inertia / p->mass);
    p->inertia = 0;
}

double dva_pendulum_frequency_hz(const dva_pendulum *p)
{
    return sqrt(p->stiffness / (p->mass * p->arm * p->arm + p->inertia))
         / (2 * M_PI);
}

/* dva_absorber_large_deflection; with bend_only the elastica's bend alone
 * (dva_beam_elastica_swing_bend), which the linearity and the envelope
 * read. */
static void deflection(const dva_absorber *abs, const dva_material *mats,
                       dva_beam_workspace *ws, double phi, int bend_only,
                       dva_absorber_deflection *out)
{
    dva_beam_spec sp;
    dva_absorber_beam_spec(abs, mats, &sp);
    double half = sp.block_length / 2, flex = sp.mass_position - half;
    double h = abs->tip_material >= 0 ? abs->tip_height : 0;
    double across = sp.mass_position, rot = M_PI / 2;
    dva_ctx quiet; /* a swing beyond the elastica is an answer, not an error */
    dva_ctx_init(&quiet);
    phi = fabs(phi);
    memset(out, 0, sizeof *out);
    out->exact = phi == 0;
    out->linearity_error_pct = phi == 0 ? 0 : NAN;
    if (phi > 0 && phi < 1 && flex > 0
        && (bend_only ? dva_beam_elastica_swing_bend : dva_beam_elastica_swing)(
               ws, phi, half / flex, &out->swing, &quiet) == DVA_OK) {
        out->exact = 1;
        out->linearity_error_pct = out->swing.linearity_error_pct;
        across = out->swing.exact.tip_y * flex;
        rot = out->swing.exact.tip_rotation;
    } else if (phi == 0) {
        across = rot = 0;
    }
    out->envelope = across + half * sin(rot) + h / 2 + sp.block_offset;
}

void dva_absorber_large_deflection(const dva_absorber *abs,
                                   const dva_material *mats,
                                   dva_beam_workspace *ws, double phi,
                                   dva_absorber_deflection *out)
{
    deflection(abs, mats, ws, phi, 0, out);
}

void dva_absorber_large_deflection_bounded(const dva_absorber *abs,
                                           const dva_material *mats,
                                           dva_beam_workspace *ws, double phi,
                                           double limit_pct,
                                           dva_absorber_deflection *out)
{
    double edge = DVA_ELASTICA_PHI_MAX;
    phi = fabs(phi);
    if (phi > edge) {
        deflection(abs, mats, ws, edge, 1, out);
        if (out->exact && fabs(out->linearity_error_pct) > limit_pct) {
            out->linearity_error_pct *= (phi / edge) * (phi / edge);
            return;
        }
    }
    deflection(abs, mats, ws, phi, 1, out);
}

double dva_absorber_beam_mass(const dva_absorber *abs, const dva_material *mats)
{
    return mats[abs->beam_material].density * abs->beam_length * abs->beam_width
         * abs->beam_thickness;
}

void dva_absorber_beam_modes(const dva_absorber *abs, const dva_material *mats,
                             double pend_hz, double *beam_hz,
                             double *dunkerley_hz)
{
    double t = abs->beam_thickness, Ib = abs->beam_width * t * t * t / 12.0;
    double wb = 0, w = 0;
    dva_strength_beam_first_mode(mats[abs->beam_material].E, Ib,
                                 dva_absorber_beam_mass(abs, mats),
                                 abs->beam_length, &wb);
    dva_strength_dunkerley(wb, 2 * M_PI * pend_hz, &w);
    *beam_hz = wb / (2 * M_PI);
    /* under "fe" the first mode already holds the beam's own mass, which
     * Dunkerley's eq. (21) only approximates: the estimate is that mode */
    *dunkerley_hz = dva_absorber_is_fe(abs) ? pend_hz : w / (2 * M_PI);
}

void dva_absorber_geometry(const dva_absorber *abs, double host_length,
                           double c[3])
{
    double half = abs->tip_length / 2;
    c[0] = (half - abs->mass_position) / abs->beam_length;
    c[1] = (abs->mass_position + half - abs->beam_length) / abs->beam_length;
    c[2] = (abs->position + abs->beam_length - host_length) / host_length;
}

void dva_absorber_geometry_slope(const dva_absorber *abs, double host_length,
                                 const dva_absorber_step *d, double dc[3])
{
    double L = abs->beam_length, dhalf = d->tip_length / 2, c[3];
    dva_absorber_geometry(abs, host_length, c);
    /* the quotient rule on each of dva_absorber_geometry's values */
    dc[0] = (dhalf - d->mass_position - c[0] * d->beam_length) / L;
    dc[1] = (d->mass_position + dhalf - d->beam_length - c[1] * d->beam_length) / L;
    dc[2] = (d->position + d->beam_length) / host_length;
}

double dva_absorber_mass_slope(const dva_absorber *abs,
                               const dva_material *mats,
                               const dva_absorber_step *d)
{
    /* both masses are density x length x width x thickness (height) */
    double beam = dva_absorber_beam_mass(abs, mats)
                * (d->beam_length / abs->beam_length
                   + d->beam_width / abs->beam_width
                   + d->beam_thickness / abs->beam_thickness);
    if (abs->tip_material < 0)
        return beam + d->tip_mass;
    return beam + dva_absorber_tip_mass(abs, mats)
                * (d->tip_length / abs->tip_length + d->tip_width / abs->tip_width
                   + d->tip_height / abs->tip_height);
}

double dva_absorber_beam_mode_log_slope(const dva_absorber *abs,
                                        const dva_absorber_step *d)
{
    /* eq. (22): omega ~ sqrt(E I / (m L^3)), I = w t^3 / 12, m ~ L w t */
    return d->beam_thickness / abs->beam_thickness
         - 2 * d->beam_length / abs->beam_length;
}

double dva_absorber_frequency_hz(const dva_absorber *abs,
                                 const dva_material *mats,
                                 dva_tune_frequency kind)
{
    dva_pendulum p;
    double beam_hz, dunkerley_hz;
    dva_absorber_pendulum(abs, mats, &p);
    double f = dva_pendulum_frequency_hz(&p);
    if (kind == DVA_TUNE_PENDULUM)
        return f;
    dva_absorber_beam_modes(abs, mats, f, &beam_hz, &dunkerley_hz);
    return dunkerley_hz;
}

typedef struct {
    dva_absorber *abs;
    const dva_material *mats;
    double *x;
    double target;
    dva_tune_frequency kind;
} tune_job;

static double tune_residual(double x, void *arg)
{
    tune_job *j = arg;
    *j->x = x;
    return dva_absorber_frequency_hz(j->abs, j->mats, j->kind) / j->target - 1.0;
}

dva_status dva_absorber_tune(dva_absorber *abs, const dva_material *mats,
                             const char *key, double lo, double hi,
                             double target_hz, dva_tune_frequency kind,
                             dva_ctx *ctx)
{
    static const char *const tunable[] = {"mass_position", "beam.width",
                                          "beam.length", "beam.thickness"};
    int ok = 0;
    for (size_t i = 0; i < sizeof tunable / sizeof *tunable; i++)
        ok |= strcmp(key, tunable[i]) == 0;
    double *x = abs->form == DVA_ABSORBER_BEAM ? dva_absorber_field(abs, key)
                                               : NULL;
    if (!ok || !x)
        return dva_fail(ctx, DVA_EINPUT, "%s: cannot tune \"%s\" (a beam-form "
                        "absorber tunes mass_position, beam.width, beam.length "
                        "or beam.thickness)", abs->name, key);
    double saved = *x;
    tune_job job = {abs, mats, x, target_hz, kind};
    gsl_function F = {tune_residual, &job};
    double flo = tune_residual(lo, &job), fhi = tune_residual(hi, &job);
    if (!(flo * fhi <= 0)) {
        *x = saved;
        return dva_fail(ctx, DVA_ECOMPUTE, "%s: %s in [%.6g, %.6g] reaches %.6g "
                        "to %.6g Hz, not the target %.6g Hz", abs->name, key, lo,
                        hi, (flo + 1) * target_hz, (fhi + 1) * target_hz,
                        target_hz);
    }
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s) {
        *x = saved;
        return dva_fail(ctx, DVA_ENOMEM, "out of memory");
    }
    int gs = gsl_root_fsolver_set(s, &F, lo, hi), iter = 0, done = 0;
    double root = lo;
    while (gs == GSL_SUCCESS && !done && iter++ < 200) {
        gs = gsl_root_fsolver_iterate(s);
        root = gsl_root_fsolver_root(s);
        done = gs == GSL_SUCCESS
            && gsl_root_test_interval(gsl_root_fsolver_x_lower(s),
                                      gsl_root_fsolver_x_upper(s), 0, 1e-15)
                   == GSL_SUCCESS;
    }
    gsl_root_fsolver_free(s);
    if (gs == GSL_SUCCESS && !done)
        gs = GSL_EMAXITER;
    if (gs != GSL_SUCCESS) {
        *x = saved;
        return dva_fail(ctx, DVA_ECOMPUTE, "%s: root finder failed (%s)",
                        abs->name, gsl_strerror(gs));
    }
    *x = root;
    return DVA_OK;
}
