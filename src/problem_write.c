/* Writing a problem back as a problem file that dva_problem_load accepts
 * and that reproduces the same numbers exactly (%.17g round-trips). */
#include "dva/problem.h"

#include <math.h>
#include <stdio.h>

#define R "%.17g"

static void write_string(FILE *f, const char *key, const char *v)
{
    fprintf(f, "%s = \"", key);
    for (; *v; v++)
        fprintf(f, *v == '"' || *v == '\\' ? "\\%c" : "%c", *v);
    fprintf(f, "\";");
}

static void write_damping(FILE *f, int use_beta, double beta, double damping)
{
    if (use_beta)
        fprintf(f, " beta = " R ";", beta);
    else
        fprintf(f, " damping = " R ";", damping);
}

static void write_arm(FILE *f, const dva_problem *p)
{
    const dva_arm *a = &p->arm;
    fprintf(f, "arm = {\n  formulation = \"%s\";\n  posture_deg = [", a->form->name);
    for (int i = 0; i < a->n_segments; i++)
        fprintf(f, "%s" R, i ? ", " : "", a->posture[i] * 180.0 / M_PI);
    fprintf(f, "];\n  segments = (\n");
    for (int i = 0; i < a->n_segments; i++) {
        const dva_segment *s = &a->seg[i];
        fprintf(f, "    { ");
        write_string(f, "name", s->name);
        fprintf(f, " ");
        write_string(f, "joint", s->joint);
        fprintf(f, " mass = " R "; inertia = " R "; length = " R "; com = " R
                "; }%s\n", s->mass, s->inertia, s->length, s->com,
                i + 1 < a->n_segments ? "," : "");
    }
    fprintf(f, "  );\n  muscles = (\n");
    for (int m = 0; m < a->n_muscles; m++) {
        const dva_muscle *mu = &a->mus[m];
        fprintf(f, "    { ");
        write_string(f, "name", mu->name);
        fprintf(f, " spans = [");
        for (int j = 0; j < mu->count; j++)
            fprintf(f, "%s\"%s\"", j ? ", " : "", a->seg[mu->first + j].joint);
        fprintf(f, "]; stiffness = " R ";", mu->stiffness);
        write_damping(f, mu->use_beta, mu->beta, mu->damping);
        fprintf(f, " }%s\n", m + 1 < a->n_muscles ? "," : "");
    }
    fprintf(f, "  );\n};\n");
}

static void write_excitation(FILE *f, const dva_problem *p)
{
    fprintf(f, "excitation = (\n");
    for (int i = 0; i < p->n_exc; i++) {
        const dva_harmonic *h = &p->exc[i];
        fprintf(f, "  { joint = \"%s\"; amplitude = " R "; ",
                p->arm.seg[h->joint].joint, h->amplitude);
        if (h->mode)
            fprintf(f, "frequency = \"mode%d\";", h->mode);
        else
            fprintf(f, "frequency = " R ";", h->freq_hz);
        fprintf(f, " phase_deg = " R "; }%s\n", h->phase * 180.0 / M_PI,
                i + 1 < p->n_exc ? "," : "");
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
        fprintf(f, "  { ");
        write_string(f, "name", m->name);
        if (m->has_E)
            fprintf(f, " E = " R ";", m->E);
        if (m->has_density)
            fprintf(f, " density = " R ";", m->density);
        if (m->has_strength)
            fprintf(f, " Sut = " R "; Sy = " R ";", m->Sut, m->Sy);
        fprintf(f, " surface = \"%s\"; reliability = " R "; temperature_c = "
                R ";", m->surface, m->reliability, m->temperature_c);
        if (m->endurance_limit > 0)
            fprintf(f, " endurance_limit = " R ";", m->endurance_limit);
        fprintf(f, " }%s\n", i + 1 < p->n_mat ? "," : "");
    }
    fprintf(f, ");\nfatigue = { method = \"%s\"; };\n", p->fatigue_method);
}

static void write_absorber(FILE *f, const dva_problem *p, const dva_absorber *a)
{
    fprintf(f, "  { ");
    write_string(f, "name", a->name);
    fprintf(f, " segment = \"%s\"; position = " R ";\n",
            p->arm.seg[a->segment].name, a->position);
    if (a->form == DVA_ABSORBER_PENDULUM) {
        fprintf(f, "    pendulum = { mass = " R "; arm = " R "; stiffness = " R
                "; inertia = " R ";", a->mass, a->arm, a->stiffness, a->inertia);
        write_damping(f, a->use_beta, a->beta, a->damping);
        fprintf(f, " }; }");
        return;
    }
    fprintf(f, "    beam = { material = \"%s\"; length = " R "; width = " R
            "; thickness = " R "; };\n", p->mat[a->beam_material].name,
            a->beam_length, a->beam_width, a->beam_thickness);
    if (a->tip_material < 0)
        fprintf(f, "    tip = { mass = " R "; length = " R "; };\n",
                a->tip_mass, a->tip_length);
    else
        fprintf(f, "    tip = { material = \"%s\"; length = " R "; width = " R
                "; height = " R "; };\n", p->mat[a->tip_material].name,
                a->tip_length, a->tip_width, a->tip_height);
    fprintf(f, "    mass_position = " R ";", a->mass_position);
    write_damping(f, a->use_beta, a->beta, a->damping);
    fprintf(f, " stiffness_model = \"%s\"; }", a->stiffness_model->name);
}

dva_status dva_problem_write(const dva_problem *p, FILE *f, dva_ctx *ctx)
{
    write_string(f, "name", p->name);
    fprintf(f, "\n");
    if (p->description[0]) {
        write_string(f, "description", p->description);
        fprintf(f, "\n");
    }
    write_arm(f, p);
    write_excitation(f, p);
    if (p->device.present)
        fprintf(f, "device = { segment = \"%s\"; position = " R "; mass = " R
                "; };\n", p->arm.seg[p->device.segment].name,
                p->device.position, p->device.mass);
    write_materials(f, p);
    if (p->n_abs) {
        fprintf(f, "absorbers = (\n");
        for (int i = 0; i < p->n_abs; i++) {
            write_absorber(f, p, &p->abs[i]);
            fprintf(f, "%s\n", i + 1 < p->n_abs ? "," : "");
        }
        fprintf(f, ");\n");
    }
    return ferror(f) ? dva_fail(ctx, DVA_EIO, "cannot write the problem file")
                     : DVA_OK;
}
