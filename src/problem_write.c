/* Writing a problem back as a problem file that dva_problem_load accepts
 * and that reproduces the same numbers exactly (every real round-trips). */
#include "dva/problem.h"

#include "dva/io.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef DVA_VERSION
#define DVA_VERSION_STRING DVA_VERSION
#else
#define DVA_VERSION_STRING "?"
#endif

/* A real in the shortest text that reads back to v, always spelled as a
 * real (libconfig keeps integer literals in 32 bits). */
static void put_real(FILE *f, double v)
{
    char buf[DVA_REAL_TEXT_MAX];
    fputs(dva_format_double(buf, v, 1), f);
}

/* " key = v;" */
static void kv_real(FILE *f, const char *key, double v)
{
    fprintf(f, " %s = ", key);
    put_real(f, v);
    fputc(';', f);
}

/* Degrees that the parser (deg * M_PI / 180.0) turns back into exactly
 * rad: the plain conversion, or one of its nearest neighbours. */
static double exact_degrees(double rad)
{
    double d0 = rad * 180.0 / M_PI, d = d0;
    for (int k = 0; k < 64 && d * M_PI / 180.0 != rad; k++) {
        d = d0;
        for (int j = 0; j <= k / 2; j++)
            d = nextafter(d, k % 2 ? -INFINITY : INFINITY);
    }
    return d * M_PI / 180.0 == rad ? d : d0;
}

/* " key = "v";" with quotes and backslashes escaped. */
static void kv_str(FILE *f, const char *key, const char *v)
{
    fprintf(f, " %s = \"", key);
    for (; *v; v++)
        fprintf(f, *v == '"' || *v == '\\' ? "\\%c" : "%c", *v);
    fprintf(f, "\";");
}

static void kv_damping(FILE *f, int use_beta, double beta, double damping)
{
    if (use_beta)
        kv_real(f, "beta", beta);
    else
        kv_real(f, "damping", damping);
}

static void write_segments(FILE *f, const dva_arm *a)
{
    fprintf(f, "  segments = (\n");
    for (int i = 0; i < a->n_segments; i++) {
        const dva_segment *s = &a->seg[i];
        fprintf(f, "    {");
        kv_str(f, "name", s->name);
        kv_str(f, "joint", s->joint);
        kv_real(f, "mass", s->mass);
        kv_real(f, "inertia", s->inertia);
        kv_real(f, "length", s->length);
        kv_real(f, "com", s->com);
        fprintf(f, " }%s\n", i + 1 < a->n_segments ? "," : "");
    }
    fprintf(f, "  );\n");
}

static void write_muscles(FILE *f, const dva_arm *a)
{
    fprintf(f, "  muscles = (\n");
    for (int m = 0; m < a->n_muscles; m++) {
        const dva_muscle *mu = &a->mus[m];
        fprintf(f, "    {");
        kv_str(f, "name", mu->name);
        fprintf(f, " spans = [");
        for (int j = 0; j < mu->count; j++)
            fprintf(f, "%s\"%s\"", j ? ", " : "", a->seg[mu->first + j].joint);
        fprintf(f, "];");
        kv_real(f, "stiffness", mu->stiffness);
        kv_damping(f, mu->use_beta, mu->beta, mu->damping);
        fprintf(f, " }%s\n", m + 1 < a->n_muscles ? "," : "");
    }
    fprintf(f, "  );\n");
}

static void write_arm(FILE *f, const dva_problem *p)
{
    const dva_arm *a = &p->arm;
    char buf[40];
    fprintf(f, "arm = {\n ");
    kv_str(f, "formulation", a->form->name);
    fprintf(f, "\n  posture_deg = [");
    for (int i = 0; i < a->n_segments; i++) {
        snprintf(buf, sizeof buf, "%.17g", exact_degrees(a->posture[i]));
        if (!strpbrk(buf, ".eE"))
            strcat(buf, ".0");
        fprintf(f, "%s%s", i ? ", " : "", buf);
    }
    fprintf(f, "];\n");
    write_segments(f, a);
    write_muscles(f, a);
    fprintf(f, "};\n");
}


/* A measured spectrum inline, so that the written file stands alone
 * wherever it is put. */
static void write_psd(FILE *f, const dva_psd_table *t)
{
    for (int pass = 0; pass < 2; pass++) {
        fprintf(f, pass ? " psd = [" : "\n    psd = { frequency_hz = [");
        for (int i = 0; i < t->n; i++) {
            fprintf(f, i ? (i % 8 ? ", " : ",\n      ") : "");
            put_real(f, pass ? t->psd[i] : t->f_hz[i]);
        }
        fprintf(f, "];");
    }
    fprintf(f, " };\n ");
}

static void write_excitation(FILE *f, const dva_problem *p)
{
    fprintf(f, "excitation = (\n");
    for (int i = 0; i < p->n_exc; i++) {
        const dva_harmonic *h = &p->exc[i];
        char mode[24];
        fprintf(f, "  {");
        kv_str(f, "joint", p->arm.seg[h->joint].joint);
        kv_real(f, "amplitude", h->amplitude);
        snprintf(mode, sizeof mode, "mode%d", h->mode);
        if (h->shape == DVA_SHAPE_TABLE)
            ; /* a measured spectrum sets its own frequencies */
        else if (h->mode)
            kv_str(f, "frequency", mode);
        else
            kv_real(f, "frequency", h->freq_hz);
        kv_real(f, "phase_deg", exact_degrees(h->phase));
        if (h->shape == DVA_SHAPE_GAUSSIAN || h->shape == DVA_SHAPE_LORENTZIAN) {
            kv_real(f, "bandwidth_hz", h->bandwidth_hz);
            kv_str(f, "spectrum", h->shape == DVA_SHAPE_GAUSSIAN ? "gaussian"
                                                                : "lorentzian");
        }
        if (h->shape == DVA_SHAPE_TABLE)
            write_psd(f, &p->psd[h->psd]);
        fprintf(f, " }%s\n", i + 1 < p->n_exc ? "," : "");
    }
    fprintf(f, ");\n");
}

static void write_materials(FILE *f, const dva_problem *p)
{
    if (p->n_mat == 0)
        return;
    fprintf(f, "materials = (\n");
    for (int i = 0; i < p->n_mat; i++) {
        const dva_material *m = &p->mat[i];
        fprintf(f, "  {");
        kv_str(f, "name", m->name);
        if (m->has_E)
            kv_real(f, "E", m->E);
        if (m->has_density)
            kv_real(f, "density", m->density);
        if (m->has_strength) {
            kv_real(f, "Sut", m->Sut);
            kv_real(f, "Sy", m->Sy);
        }
        kv_str(f, "surface", m->surface);
        kv_real(f, "reliability", m->reliability);
        kv_real(f, "temperature_c", m->temperature_c);
        if (m->endurance_limit > 0)
            kv_real(f, "endurance_limit", m->endurance_limit);
        fprintf(f, " }%s\n", i + 1 < p->n_mat ? "," : "");
    }
    fprintf(f, ");\n");
}

static void write_beam_form(FILE *f, const dva_problem *p, const dva_absorber *a)
{
    fprintf(f, "    beam = {");
    kv_str(f, "material", p->mat[a->beam_material].name);
    kv_real(f, "length", a->beam_length);
    kv_real(f, "width", a->beam_width);
    kv_real(f, "thickness", a->beam_thickness);
    fprintf(f, " };\n    tip = {");
    if (a->tip_material < 0) {
        kv_real(f, "mass", a->tip_mass);
        kv_real(f, "length", a->tip_length);
    } else {
        kv_str(f, "material", p->mat[a->tip_material].name);
        kv_real(f, "length", a->tip_length);
        kv_real(f, "width", a->tip_width);
        kv_real(f, "height", a->tip_height);
        if (a->tip_on_face)
            kv_str(f, "mount", "face");
    }
    fprintf(f, " };\n   ");
    kv_real(f, "mass_position", a->mass_position);
    kv_damping(f, a->use_beta, a->beta, a->damping);
    kv_str(f, "stiffness_model", a->stiffness_model->name);
    if (a->clearance > 0)
        kv_real(f, "clearance_m", a->clearance);
}

static void write_absorbers(FILE *f, const dva_problem *p)
{
    if (p->n_abs == 0)
        return;
    fprintf(f, "absorbers = (\n");
    for (int i = 0; i < p->n_abs; i++) {
        const dva_absorber *a = &p->abs[i];
        fprintf(f, "  {");
        kv_str(f, "name", a->name);
        kv_str(f, "segment", p->arm.seg[a->segment].name);
        kv_real(f, "position", a->position);
        fprintf(f, "\n");
        if (a->form == DVA_ABSORBER_PENDULUM) {
            fprintf(f, "    pendulum = {");
            kv_real(f, "mass", a->mass);
            kv_real(f, "arm", a->arm);
            kv_real(f, "stiffness", a->stiffness);
            kv_real(f, "inertia", a->inertia);
            kv_damping(f, a->use_beta, a->beta, a->damping);
            fprintf(f, " };");
        } else
            write_beam_form(f, p, a);
        fprintf(f, " }%s\n", i + 1 < p->n_abs ? "," : "");
    }
    fprintf(f, ");\n");
}

static void write_constraints(FILE *f, const dva_limits *L)
{
    fprintf(f, "  constraints = {");
    if (L->has_fatigue_sf_min)
        kv_real(f, "fatigue_sf_min", L->fatigue_sf_min);
    if (L->has_yield_sf_min)
        kv_real(f, "yield_sf_min", L->yield_sf_min);
    if (L->has_max_angle)
        kv_real(f, "max_angle_deg", exact_degrees(L->max_angle));
    if (L->has_max_added_mass)
        kv_real(f, "max_added_mass", L->max_added_mass);
    if (L->has_beam_mode_ratio_min)
        kv_real(f, "beam_mode_ratio_min", L->beam_mode_ratio_min);
    if (L->has_transient_yield_sf_min)
        kv_real(f, "transient_yield_sf_min", L->transient_yield_sf_min);
    if (L->has_linearity_error_max_pct)
        kv_real(f, "linearity_error_max_pct", L->linearity_error_max_pct);
    fprintf(f, " };\n");
}

static void write_optimize(FILE *f, const dva_problem *p)
{
    const dva_optimize_spec *o = &p->opt;
    if (!o->present)
        return;
    fprintf(f, "optimize = {\n  objective = {");
    kv_str(f, "joint", p->arm.seg[o->joint].joint);
    kv_str(f, "measure", dva_measure_name(o->measure));
    fprintf(f, " };\n  band = {");
    kv_real(f, "half_width_hz", o->band_half_width_hz);
    fprintf(f, " points = %d; };\n  variables = (\n", o->band_points);
    for (int i = 0; i < o->n_var; i++) {
        fprintf(f, "    {");
        kv_str(f, "absorber", p->abs[o->var[i].absorber].name);
        kv_str(f, "key", o->var[i].key);
        kv_real(f, "min", o->var[i].min);
        kv_real(f, "max", o->var[i].max);
        fprintf(f, " }%s\n", i + 1 < o->n_var ? "," : "");
    }
    fprintf(f, "  );\n");
    write_constraints(f, &o->limits);
    fprintf(f, " ");
    kv_str(f, "algorithm", o->algorithm);
    fprintf(f, " starts = %d; seed = %lu; max_evaluations = %ld;", o->starts,
            o->seed, o->max_evaluations);
    kv_real(f, "xtol_rel", o->xtol_rel);
    if (o->gradient == DVA_GRADIENT_FD) /* the default is left unwritten */
        kv_str(f, "gradient", "fd");
    fprintf(f, "\n};\n");
    if (p->pareto.present) {
        fprintf(f, "pareto = {");
        kv_str(f, "constraint", p->pareto.constraint);
        kv_real(f, "from", p->pareto.from);
        kv_real(f, "to", p->pareto.to);
        fprintf(f, " points = %d; };\n", p->pareto.points);
    }
}

dva_status dva_problem_write(const dva_problem *p, FILE *f, dva_ctx *ctx)
{
    fprintf(f, "# written by dva %s from %s\n", DVA_VERSION_STRING, p->path);
    kv_str(f, "name", p->name);
    fprintf(f, "\n");
    if (p->description[0]) {
        kv_str(f, "description", p->description);
        fprintf(f, "\n");
    }
    write_arm(f, p);
    write_excitation(f, p);
    if (dva_problem_is_random(p)) {
        fprintf(f, "random = {");
        kv_real(f, "duration_s", p->random_duration);
        fprintf(f, " };\n");
    }
    if (p->device.present) {
        fprintf(f, "device = {");
        kv_str(f, "segment", p->arm.seg[p->device.segment].name);
        kv_real(f, "position", p->device.position);
        kv_real(f, "mass", p->device.mass);
        fprintf(f, " };\n");
    }
    if (p->arm.gravity.present) {
        fprintf(f, "gravity = {");
        kv_real(f, "direction_deg", exact_degrees(p->arm.gravity.direction));
        kv_real(f, "g", p->arm.gravity.g);
        fprintf(f, " };\n");
    }
    write_materials(f, p);
    fprintf(f, "fatigue = {");
    kv_str(f, "method", p->fatigue_method);
    int rainflow = dva_problem_is_rainflow(p);
    if (dva_problem_is_random(p) || rainflow)
        kv_real(f, "design_life_hours", p->design_life_hours);
    if (rainflow)
        kv_real(f, "duration_s", p->fatigue_duration_s);
    fprintf(f, " };\n");
    if (p->small_angle != DVA_DEFAULT_SMALL_ANGLE_DEG * M_PI / 180.0) {
        fprintf(f, "limits = {");
        kv_real(f, "small_angle_deg", p->small_angle * 180.0 / M_PI);
        fprintf(f, " };\n");
    }
    write_absorbers(f, p);
    write_optimize(f, p);
    return ferror(f) ? dva_fail(ctx, DVA_EIO, "cannot write the problem file")
                     : DVA_OK;
}
